#pragma once
// A scripted, privileged pilot for exercising the simulator: it sees ground truth and the
// target, replans a straight quintic toward a goal every 1 / f_server seconds (search: a
// standoff point beside the named object; track: behind the moving target) and flies it with the
// geometric controller. It is not the learned policy or the tracker (later issues plug those in);
// it exists so the simulator, the metrics and batch/distributed equivalence can be checked.
#include <optional>

#include "aeroact/control/geometric.hpp"
#include "aeroact/sim/flight_controller.hpp"
#include "aeroact/trajectory/quintic.hpp"
#include "aeroact/world/scenario.hpp"

namespace aeroact::sim {

struct PilotObservation {
  double t = 0;
  Vec3 p = Vec3::Zero(), v = Vec3::Zero();
  Quat q = Quat::Identity();
  Vec3 w = Vec3::Zero();
  Vec3 target = Vec3::Zero();  // centre of the target now
  bool armed = false;
};

struct PilotSettings {
  double replan_hz = 2;          // f_server
  double cruise_speed = 1.5;     // m/s for the straight segments
  double search_standoff = 1.5;  // m, horizontal distance kept from the searched object
  double search_altitude = 1.2;  // m
  double track_standoff = 2.5;   // m behind the target
  double takeoff_altitude = 1.2;
  control::GeometricGains gains;
};

class ScriptedPilot {
 public:
  ScriptedPilot(PilotSettings settings, world::Task task, double mass, double gravity);
  // The setpoint for this control tick.
  RateCommand control(const PilotObservation& obs);

 private:
  struct Plan {
    double t0 = 0, duration = 1;
    trajectory::Quintic3D path;
    Vec3 end_v = Vec3::Zero();
  };
  void replan(const PilotObservation& obs);
  trajectory::FlatOutput reference(double t, const PilotObservation& obs) const;

  PilotSettings settings_;
  world::Task task_;
  control::GeometricController controller_;
  std::optional<Plan> plan_;
  double next_replan_ = 0;
  std::optional<double> armed_since_;
  Vec3 last_target_ = Vec3::Zero();
  double last_target_t_ = -1;
  Vec3 target_velocity_ = Vec3::Zero();
  trajectory::FlatOutput last_reference_;
};

}  // namespace aeroact::sim
