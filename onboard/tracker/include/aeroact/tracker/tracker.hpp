#pragma once
// The tracker: the hand-off's reference followed by OM-MPC, with the geometric SE(3)
// controller as the baseline (controller = se3) and as the fallback whenever a solve does not
// converge within its iteration budget.
#include "aeroact/control/geometric.hpp"
#include "aeroact/control/ommpc.hpp"
#include "aeroact/tracker/handoff.hpp"

#include <vector>

namespace aeroact::tracker {

// The command path's delay as the tracker models it: a command computed now acts at the flight
// controller command_delay_s later, whose rate loop answers like a first-order lag.
struct DelayModel {
  double command_delay_s = 0;                          // 0: no prediction
  Vec3 rate_time_constant_s = Vec3(0.06, 0.06, 0.10);  // roll, pitch, yaw
};

// The state at t + delay, from the measured state at t and the commands already sent (oldest
// first, with the time each was sent): each acts from its send time + delay, rates through the
// first-order lag, collective thrust at once; rigid body, gravity, no drag.
struct SentCommand {
  double t = 0;
  control::RateSetpoint setpoint;
};
control::MeasuredState predict_over_delay(const control::MeasuredState& state, double t,
                                          const std::vector<SentCommand>& sent, const DelayModel& model, double mass,
                                          double gravity);

struct TrackerSettings {
  enum class Controller { OmMpc, Se3 } controller = Controller::OmMpc;
  DelayModel delay;
  control::OmMpcSettings mpc;
  control::GeometricGains gains;
  HandoffSettings handoff;
  double rate_hz = 100;
  double mass = 0.6, gravity = 9.81;
  static TrackerSettings from_config(const config::Config& cfg);  // `tracker`, `control`, `vehicle`
};

struct TrackerOutput {
  control::RateSetpoint setpoint;
  bool fallback = false;  // the SE(3) controller produced this command
  bool converged = true;
  int iterations = 0;
  double solve_time_s = 0;
  trajectory::FlatOutput reference;
  Vec3 position_error = Vec3::Zero(), velocity_error = Vec3::Zero();
  double attitude_error_rad = 0;
  ReferenceState reference_state = ReferenceState::Idle;
};

class Tracker {
 public:
  explicit Tracker(TrackerSettings settings);
  TrajectoryManager& manager() { return manager_; }
  const TrajectoryManager& manager() const { return manager_; }
  TrackerOutput compute(double t, const control::MeasuredState& state);
  // The same on any reference (benchmarks: a reference set without chunks).
  TrackerOutput compute_on(const control::FlatReference& reference, double t, const control::MeasuredState& state);
  const TrackerSettings& settings() const { return settings_; }
  uint64_t fallbacks() const { return fallbacks_; }
  // A command computed at t went to the flight controller (the delay model predicts with the
  // commands really sent: none while another controller flies, e.g. the safety monitor's guard).
  void command_sent(double t, const control::RateSetpoint& setpoint);

 private:
  TrackerSettings settings_;
  TrajectoryManager manager_;
  control::OmMpc mpc_;
  control::GeometricController se3_;
  uint64_t fallbacks_ = 0;
  std::vector<SentCommand> sent_;  // the commands sent over the last command_delay_s (and the one acting)
};

}  // namespace aeroact::tracker
