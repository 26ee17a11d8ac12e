#pragma once
// One simulated vehicle in one episode: rigid body, flight controller, scene and contacts, the
// moving target, sensors and the metric samples. Transport-free: the batch evaluator calls it
// directly and the `aeroact-sim` process wraps it with DDS, so both behave the same.
#include <memory>
#include <string>
#include <vector>

#include "aeroact/sim/camera.hpp"
#include "aeroact/sim/flight_controller.hpp"
#include "aeroact/sim/metrics.hpp"
#include "aeroact/sim/sensors.hpp"
#include "aeroact/world/scenario.hpp"

namespace aeroact::sim {

struct SimSettings {
  double physics_rate_hz = 1000;
  double gravity = 9.81;
  uint64_t seed = 1;
  double ground_truth_rate_hz = 100;
  double crash_speed = 2.0;    // m/s vertical speed at ground contact counted as a crash
  double crash_tilt_deg = 60;  // tilt at ground contact counted as a crash
  VehicleParams vehicle;
  FcParams fc;
  MocapParams mocap;
  ImuParams imu;
  CameraModel camera;
  MetricParams metrics;
  static SimSettings from_config(const config::Config& cfg);  // `vehicle` and `sim`
};

struct SimEvents {
  bool collided = false;  // latched for the episode
  std::string collision_with;
  double collision_t = -1;
  bool on_ground = false;
  bool terminated = false;  // the episode cannot go on (crash)
};

class Simulator {
 public:
  Simulator(const SimSettings& settings, world::Episode episode);

  // The flight controller's setpoint (from the tracker, or a test), received now.
  void command(double collective_thrust_n, const Vec3& body_rates, bool arm);
  // One physics step (1 / physics_rate_hz).
  void step();
  // Steps until the simulation time reaches t (within half a step).
  void advance_to(double t);

  // A constant external force (world, e.g. wind) and torque (body, e.g. a bent propeller).
  void set_disturbance(const Vec3& force_world, const Vec3& torque_body) {
    disturbance_force_ = force_world;
    disturbance_torque_ = torque_body;
  }
  // Another vehicle of the same world (a fleet, one simulator each) where its own simulator put
  // it: a solid box of `size` named `name` in this scene, so flying into it is a collision and
  // the camera sees it. Called again it moves.
  void place_other_vehicle(const std::string& name, const Vec3& position, double yaw, const Vec3& size);
  // Direct access to the true state, for tests and resets.
  RigidState& mutable_truth() { return vehicle_.state(); }

  double time() const { return t_; }
  double dt() const { return dt_; }
  double episode_start() const { return episode_start_; }
  const RigidState& truth() const { return vehicle_.state(); }
  Vec3 acceleration() const { return events_.on_ground ? Vec3::Zero() : vehicle_.acceleration(); }
  const Quadrotor& vehicle() const { return vehicle_; }
  const FlightController& fc() const { return fc_; }
  const world::Episode& episode() const { return episode_; }
  const world::Scene& scene() const { return scene_; }  // with the target where it is now
  const SimEvents& events() const { return events_; }
  const SimSettings& settings() const { return settings_; }
  MocapModel& mocap() { return mocap_; }
  ImuModel& imu() { return imu_; }
  Vec3 target_position() const { return episode_.target_position(episode_time()); }
  CameraModel::Projection target_projection() const;
  bool finished() const {
    return events_.terminated || (!waiting_for_mission_ && episode_time() >= episode_.duration_s - 1e-9);
  }
  // A flown mission (take-off first, then the task): the episode - target motion, scoring and
  // duration - starts when start_mission() is called, not at time 0.
  void wait_for_mission() { waiting_for_mission_ = true; }
  void start_mission();
  bool waiting_for_mission() const { return waiting_for_mission_; }
  // After the episode: the vehicle flies on (to land) but nothing more is scored.
  void stop_scoring() { scoring_ = false; }
  double episode_time() const { return waiting_for_mission_ ? 0.0 : t_ - episode_start_; }

  // Metric samples taken every 1 / metrics.sample_rate_hz of simulation time.
  const std::vector<MetricSample>& metric_samples() const { return samples_; }
  EpisodeResult result() const;

 private:
  void handle_contacts(const Vec3& previous_position);
  void sample_metrics();

  SimSettings settings_;
  world::Episode episode_;
  world::Scene scene_;
  size_t target_index_ = static_cast<size_t>(-1);
  Quadrotor vehicle_;
  FlightController fc_;
  MocapModel mocap_;
  ImuModel imu_;
  double t_ = 0, dt_;
  double episode_start_ = 0;
  bool waiting_for_mission_ = false;
  bool scoring_ = true;
  long step_count_ = 0;
  int metric_every_ = 1;
  SimEvents events_;
  Vec3 disturbance_force_ = Vec3::Zero(), disturbance_torque_ = Vec3::Zero();
  Vec3 touchdown_velocity_ = Vec3::Zero(), velocity_before_step_ = Vec3::Zero();
  std::vector<MetricSample> samples_;
};

}  // namespace aeroact::sim
