#pragma once
// The tracker: the hand-off's reference followed by OM-MPC, with the geometric SE(3)
// controller as the baseline (controller = se3) and as the fallback whenever a solve does not
// converge within its iteration budget.
#include "aeroact/control/geometric.hpp"
#include "aeroact/control/ommpc.hpp"
#include "aeroact/tracker/handoff.hpp"

namespace aeroact::tracker {

struct TrackerSettings {
  enum class Controller { OmMpc, Se3 } controller = Controller::OmMpc;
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

 private:
  TrackerSettings settings_;
  TrajectoryManager manager_;
  control::OmMpc mpc_;
  control::GeometricController se3_;
  uint64_t fallbacks_ = 0;
};

}  // namespace aeroact::tracker
