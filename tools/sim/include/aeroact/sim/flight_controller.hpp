#pragma once
// What a flight controller in rate mode does (Betaflight/PX4 "acro" with an offboard setpoint):
// it takes collective thrust and body rates, closes a body-rate loop, mixes to motors with
// saturation (attitude authority first, as airmode does), and falls back to a failsafe when
// commands stop. Arming is refused when tilted or with thrust commanded, as real FCs do.
#include <string>

#include "aeroact/sim/vehicle.hpp"

namespace aeroact::sim {

struct FcParams {
  Vec3 rate_time_constant = Vec3(0.06, 0.06, 0.10);
  Vec3 rate_integral_gain = Vec3(2.0, 2.0, 1.0);
  Vec3 max_body_rate = Vec3(12, 12, 6);
  double command_timeout_s = 0.25;
  enum class Failsafe { Drop, LevelDescend } failsafe = Failsafe::LevelDescend;
  double failsafe_thrust_ratio = 0.85;
  double arm_max_tilt_deg = 25;
  double arm_max_thrust_ratio = 0.3;
  static FcParams from_config(const config::Config& cfg);  // the `sim.fc` section
};

struct RateCommand {
  double t = 0;  // simulation time the command was received
  double collective_thrust_n = 0;
  Vec3 body_rates = Vec3::Zero();
  bool arm = false;
};

class FlightController {
 public:
  enum class State { Disarmed, Armed, Failsafe };

  FlightController(FcParams params, const Quadrotor& vehicle);

  // A new setpoint. Arming (arm=true while disarmed) is checked against the current attitude.
  void command(const RateCommand& cmd, const RigidState& state);
  // Armed and flying this setpoint without the arming checks (an episode that starts airborne).
  void start_armed(const RateCommand& cmd);
  // Motor speed commands for this loop iteration at time t.
  Vec4 update(double t, const RigidState& state, double dt);

  State state() const { return state_; }
  const std::string& reason() const { return reason_; }  // last refusal / failsafe cause
  bool saturated() const { return saturated_; }
  double last_command_time() const { return last_command_t_; }

 private:
  Vec4 mix(double thrust, const Vec3& torque);

  FcParams params_;
  const Quadrotor& vehicle_;
  Eigen::Matrix4d mixer_;  // inverse allocation
  State state_ = State::Disarmed;
  std::string reason_ = "not armed yet";
  RateCommand setpoint_;
  double last_command_t_ = -1e9;
  Vec3 integral_ = Vec3::Zero();
  bool saturated_ = false;
};

const char* to_string(FlightController::State s);

}  // namespace aeroact::sim
