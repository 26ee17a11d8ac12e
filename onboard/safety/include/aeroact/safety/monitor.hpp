#pragma once
// The safety monitor's logic, free of transport and clocks (the process feeds it time-stamped
// inputs and calls step() at its rate). It owns the flight mode and decides what the flight
// controller gets each step: the tracker's command (policy mode, if valid and fresh), its own
// guard controller's (takeoff, hover, hold, land), motors off (disarmed, killed), or nothing
// (the fc_failsafe action: the flight controller's own failsafe takes over).
#include <array>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "aeroact/control/geometric.hpp"
#include "aeroact/estimation/mocap_filter.hpp"
#include "aeroact/trajectory/quintic.hpp"

namespace aeroact::config {
class Config;
}

namespace aeroact::safety {

using Vec3 = Eigen::Vector3d;

enum class Mode { Disarmed, Armed, Takeoff, Hover, Policy, Hold, Land, Killed };
const char* to_string(Mode m);
uint8_t to_wire(Mode m);  // FlightMode_Constants

enum class Action { None, Hold, Land, FcFailsafe, Kill };  // in order of severity
const char* to_string(Action a);
bool parse_action(const std::string& text, Action& out);

enum class Trigger {
  Geofence,
  Attitude,
  BodyRate,
  Estimator,
  Mocap,
  Reference,
  Offboard,
  TrackerCommand,
  Floor,
  Count
};
const char* to_string(Trigger t);

enum class OperatorRequest { Arm, Disarm, Takeoff, StartMission, Hold, Land, Kill, Reset };
const char* to_string(OperatorRequest r);

struct TriggerSettings {
  bool enabled = true;
  double timeout_s = 0.5;  // silence / age limit where it applies
  double limit = 0;        // tilt (deg), rate (rad/s) or reference age (s)
  Action action = Action::Hold;
};

struct SafetySettings {
  double rate_hz = 100;
  Mode initial_mode = Mode::Disarmed;
  double stop_land_timeout_s = 30;  // asked to stop while airborne: land first, for at most this long
  double stall_after_s = 0.05;      // own step later than this: the host froze (see stalls())
  bool cpu_witness = true;          // the node watches every CPU too (see on_cpu_freeze())
  double takeoff_altitude = 1.2, climb_rate = 0.5, land_descent_rate = 0.4, hold_brake_time_s = 1.5;
  double landed_height = 0.15, landed_time_s = 0.5;
  double arm_max_height = 0.3, arm_max_tilt_deg = 20;
  double max_thrust_ratio = 0.9, max_body_rate = 10;
  Vec3 geofence_min = Vec3(-15, -15, -1), geofence_max = Vec3(15, 15, 4);
  double min_height = 0.25;      // m above the floor: the floor trigger (policy mode) and the hold's lowest point
  double floor_brake_accel = 4;  // m/s^2: the floor trigger fires where braking at this stops at min_height
  // Attitude and body rate are judged only on a measurement at most this old: a mocap pose, the
  // estimator's IMU-propagated state, the IMU's gyro; never on an extrapolation over a gap.
  double measurement_max_age_s = 0.05;
  bool imu_required = true;  // arming needs a fresh IMU sample
  // Touchdown while the FC's own failsafe descends blind (mocap lost): an impact in the IMU
  // (specific force above g by this much), then at rest (|f| within rest_accel of g, |w| below
  // rest_rate) for landed_time_s: disarm.
  double touchdown_impact_accel = 10, touchdown_rest_accel = 0.5, touchdown_rest_rate = 0.2;
  std::array<TriggerSettings, static_cast<size_t>(Trigger::Count)> triggers;
  // The vehicle, for the guard controller and command bounds.
  double mass = 0.6, gravity = 9.81, max_total_thrust = 24;
  control::GeometricGains gains;
  estimation::MocapFilterParams mocap_filter;
  static SafetySettings from_config(const config::Config& cfg);  // `safety`, `vehicle`, `control`
  TriggerSettings& trigger(Trigger t) { return triggers[static_cast<size_t>(t)]; }
  const TriggerSettings& trigger(Trigger t) const { return triggers[static_cast<size_t>(t)]; }
};

struct FcCommand {
  double collective_thrust_n = 0;
  Vec3 body_rates = Vec3::Zero();
  bool arm = false;
  bool from_tracker = false;
};

struct StepResult {
  std::optional<FcCommand> command;  // nullopt: send nothing (fc_failsafe)
  bool mode_changed = false;
};

struct OperatorResult {
  bool accepted = false;
  std::string reason;
};

struct TrackerCommandInput {
  double collective_thrust_n = 0;
  Vec3 body_rates = Vec3::Zero();
};

class SafetyMonitor {
 public:
  explicit SafetyMonitor(SafetySettings settings);

  // Inputs, each with the time it was received (monitor time base).
  void on_mocap(const estimation::PoseMeasurement& pose);
  void on_estimator_status(double t, bool lost);
  // The estimator's attitude (IMU-propagated: a measurement through a mocap gap), at its stamp.
  void on_estimator_state(double t, const Eigen::Quaterniond& q);
  // One IMU sample (body frame): gyro rates and specific force, at its stamp.
  void on_imu(double t, const Vec3& gyro, const Vec3& specific_force);
  void on_tracker_command(double t, const TrackerCommandInput& cmd);
  // Forwarding on receipt (real time): the tracker's command goes to the flight controller the
  // moment it arrives, so its delay is the transport's, not the phase of this monitor's loop
  // (up to a whole period, a random 0-10 ms at 100 Hz). After on_tracker_command: the command to
  // send now (forwarding on, policy mode and a valid command), else nothing. While it is on,
  // step() sends no tracker command of its own (its checks, triggers and the guard run as before).
  std::optional<FcCommand> command_to_forward() const;
  void set_forward_on_receipt(bool on) { forward_on_receipt_ = on; }
  void on_tracker_status(double t, double reference_age_s);
  void on_offboard_heartbeat(double t);
  // Part of the host froze: some CPU ran nothing of the monitor's process from `from` to `to`
  // (host::CpuWitness; a stopped virtual CPU), while this monitor went on. Whatever ran there,
  // the tracker say, was frozen as well and could not speak, so the silence triggers leave that
  // time out as for the monitor's own stalls (the same cap applies). A freeze still going on is
  // reported again each step, `to` growing; each is counted once.
  void on_cpu_freeze(double from, double to);
  OperatorResult on_operator(double t, OperatorRequest request, const std::string& instruction = "");
  // The process is asked to stop: an airborne vehicle lands first (true while it is landing);
  // disarmed, armed on the ground or killed: nothing to land (false).
  bool land_before_stopping(double t);

  StepResult step(double t);

  Mode mode() const { return mode_; }
  Mode previous_mode() const { return previous_mode_; }
  const std::string& reason() const { return reason_; }  // of the last transition
  Action last_action() const { return last_action_; }
  uint32_t active_triggers() const { return active_; }  // bit i: Trigger(i)
  double mocap_age(double t) const { return t - last_mocap_t_; }
  double heartbeat_age(double t) const { return t - last_heartbeat_t_; }
  double reference_age() const { return reference_age_; }
  bool estimator_healthy(double t) const;
  const std::string& instruction() const { return instruction_; }
  const estimation::MocapFilter& view() const { return view_; }
  uint64_t invalid_tracker_commands() const { return invalid_commands_; }
  // Steps that came over stall_after_s after the one before: the host froze (on a 2-core SITL
  // laptop or a loaded companion computer every process stops together), so no input could be
  // heard then. A silence trigger judges the time the monitor was awake to hear: frozen time is
  // left out, up to twice the trigger's timeout, so a dead input is caught within three times its
  // timeout even by a monitor whose every step is late.
  uint64_t stalls() const { return stalls_count_; }
  double last_stall_s() const { return last_stall_s_; }  // how long the last one lasted
  uint64_t cpu_freezes() const { return cpu_freezes_; }  // on_cpu_freeze() stretches, counted once each

 private:
  // The tracker's command as the FC gets it (policy mode and a valid command), else nothing.
  std::optional<FcCommand> tracker_fc_command() const;
  void transition(double t, Mode to, const std::string& why);
  void take_action(double t, Action a, const std::string& why);
  void check_triggers(double t, const estimation::Estimate& s);
  void plan_hold(double t, const estimation::Estimate& s);
  struct Measured {
    double value;        // tilt (deg) or body-rate norm (rad/s)
    const char* source;  // mocap | estimator | imu
  };
  std::optional<Measured> measured_tilt(double t) const;
  std::optional<Measured> measured_rate(double t) const;
  bool touched_down(double t) const;
  FcCommand guard(double t, const estimation::Estimate& s, const trajectory::FlatOutput& ref) const;
  bool airborne() const;
  // Silence since `last_heard`, without the frozen time (at most 2 x `timeout` of it).
  double silence(double t, double last_heard, double timeout) const;

  SafetySettings settings_;
  control::GeometricController controller_;
  estimation::MocapFilter view_;
  Mode mode_, previous_mode_;
  std::string reason_ = "start";
  std::string instruction_;
  Action last_action_ = Action::None;
  uint32_t active_ = 0;
  double last_mocap_t_ = -1e9, last_estimator_t_ = -1e9, last_heartbeat_t_ = -1e9;
  double last_tracker_command_t_ = -1e9, last_tracker_status_t_ = -1e9;
  double estimator_heard_t_ = -1e9;  // a real status, not the start-up grace
  double last_state_t_ = -1e9, last_imu_t_ = -1e9;
  Eigen::Quaterniond estimator_q_ = Eigen::Quaterniond::Identity();
  Vec3 gyro_ = Vec3::Zero();
  double impact_t_ = -1e9, rest_since_ = -1;
  bool estimator_lost_ = true;
  bool started_ = false;
  bool ground_known_ = false;  // a pose has said whether a monitor started disarmed is on the ground
  bool hold_planned_ = false;  // segment_ holds a plan (takeoff or hold)
  double reference_age_ = 0;
  std::optional<TrackerCommandInput> tracker_command_;
  bool tracker_command_invalid_ = false;
  bool forward_on_receipt_ = false;
  uint64_t invalid_commands_ = 0;
  double last_step_t_ = -1e9;
  std::deque<std::pair<double, double>> stalls_;  // frozen stretches, the last 10 s
  uint64_t stalls_count_ = 0, cpu_freezes_ = 0;
  double cpu_freeze_from_ = -1e9;  // start of the last on_cpu_freeze() stretch
  void add_frozen(double from, double to);
  double last_stall_s_ = 0;
  double policy_since_ = 0;
  // Guard references.
  double segment_t0_ = 0, segment_duration_ = 1;
  trajectory::Quintic3D segment_;
  double yaw_ = 0;
  double landed_since_ = -1;
  bool fc_failsafe_ = false;  // land by the flight controller's own failsafe (no commands)
  Vec3 land_xy_ = Vec3::Zero();
  double land_z0_ = 0, land_t0_ = 0;
};

}  // namespace aeroact::safety
