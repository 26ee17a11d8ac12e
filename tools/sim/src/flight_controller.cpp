#include "aeroact/sim/flight_controller.hpp"

#include <algorithm>
#include <cmath>

#include "aeroact/config/checked.hpp"
#include "aeroact/trajectory/so3.hpp"

namespace aeroact::sim {
namespace {

double tilt_deg(const Quat& q) {
  return trajectory::so3::tilt(q.toRotationMatrix()) * 180.0 / M_PI;
}

}  // namespace

const char* to_string(FlightController::State s) {
  switch (s) {
    case FlightController::State::Disarmed:
      return "disarmed";
    case FlightController::State::Armed:
      return "armed";
    case FlightController::State::Failsafe:
      return "failsafe";
  }
  return "?";
}

FcParams FcParams::from_config(const config::Config& cfg) {
  FcParams p;
  p.rate_time_constant = config::get_vec3(cfg, "sim.fc.rate_time_constant", config::Bound::Positive);
  p.rate_integral_gain = config::get_vec3(cfg, "sim.fc.rate_integral_gain");
  p.max_body_rate = config::get_vec3(cfg, "sim.fc.max_body_rate", config::Bound::Positive);
  p.command_timeout_s = cfg.get<double>("sim.fc.command_timeout_s");
  if (!(p.command_timeout_s > 0)) throw config::ConfigError("config key 'sim.fc.command_timeout_s': must be positive");
  const auto fs = cfg.get<std::string>("sim.fc.failsafe");
  if (fs == "drop")
    p.failsafe = Failsafe::Drop;
  else if (fs == "level_descend")
    p.failsafe = Failsafe::LevelDescend;
  else
    throw config::ConfigError("config key 'sim.fc.failsafe': '" + fs + "' is not drop | level_descend");
  p.failsafe_thrust_ratio = cfg.get<double>("sim.fc.failsafe_thrust_ratio");
  p.arm_max_tilt_deg = cfg.get<double>("sim.fc.arm_max_tilt_deg");
  p.arm_max_thrust_ratio = cfg.get<double>("sim.fc.arm_max_thrust_ratio");
  return p;
}

FlightController::FlightController(FcParams params, const Quadrotor& vehicle)
    : params_(std::move(params)), vehicle_(vehicle), mixer_(vehicle.allocation().inverse()) {}

void FlightController::command(const RateCommand& cmd, const RigidState& state) {
  const double max_total = 4 * vehicle_.params().max_motor_thrust;
  if (!cmd.arm) {
    if (state_ != State::Disarmed) reason_ = "disarmed by command";
    state_ = State::Disarmed;
    setpoint_ = cmd;
    last_command_t_ = cmd.t;
    return;
  }
  if (state_ == State::Disarmed) {
    if (tilt_deg(state.q) > params_.arm_max_tilt_deg) {
      reason_ = "arming refused: tilted " + std::to_string(tilt_deg(state.q)) + " deg (max " +
                std::to_string(params_.arm_max_tilt_deg) + ")";
      return;
    }
    if (cmd.collective_thrust_n > params_.arm_max_thrust_ratio * max_total) {
      reason_ = "arming refused: thrust command " + std::to_string(cmd.collective_thrust_n) + " N is not low";
      return;
    }
    integral_.setZero();
    reason_ = "armed";
  } else if (state_ == State::Failsafe) {
    reason_ = "commands resumed";
  }
  state_ = State::Armed;
  setpoint_ = cmd;
  setpoint_.collective_thrust_n = std::clamp(cmd.collective_thrust_n, 0.0, max_total);
  setpoint_.body_rates = cmd.body_rates.cwiseMax(-params_.max_body_rate).cwiseMin(params_.max_body_rate);
  last_command_t_ = cmd.t;
}

void FlightController::start_armed(const RateCommand& cmd) {
  state_ = State::Armed;
  reason_ = "started airborne";
  setpoint_ = cmd;
  last_command_t_ = cmd.t;
  integral_.setZero();
}

Vec4 FlightController::update(double t, const RigidState& state, double dt) {
  const auto& vp = vehicle_.params();
  if (state_ == State::Disarmed) {
    saturated_ = false;
    return Vec4::Zero();
  }
  if (state_ == State::Armed && t - last_command_t_ > params_.command_timeout_s) {
    state_ = State::Failsafe;
    reason_ = "command timeout (" + std::to_string(t - last_command_t_) + " s without a command)";
  }
  double thrust = setpoint_.collective_thrust_n;
  Vec3 rates = setpoint_.body_rates;
  if (state_ == State::Failsafe) {
    if (params_.failsafe == FcParams::Failsafe::Drop) {
      saturated_ = false;
      return Vec4::Zero();
    }
    // Level: rate setpoint that rotates body z back to world z (tilt-only attitude loop).
    const Mat3 R = state.q.toRotationMatrix();
    const Vec3 z_world_in_body = R.transpose() * Vec3(0, 0, 1);
    const Vec3 axis = Vec3(0, 0, 1).cross(z_world_in_body);  // body frame
    rates = Vec3(5.0 * axis.x(), 5.0 * axis.y(), 0.0);
    const double cos_tilt = std::max(R(2, 2), 0.5);
    thrust = params_.failsafe_thrust_ratio * vp.mass * vehicle_.gravity() / cos_tilt;
  }
  // Rate loop: a first-order closed loop with the configured time constant per axis, plus
  // integral action, computed as the torque that gives that angular acceleration.
  const Vec3 error = rates - state.w;
  integral_ += dt * params_.rate_integral_gain.cwiseProduct(error);
  integral_ = integral_.cwiseMax(-5.0).cwiseMin(5.0);
  const Vec3 alpha =
      error.cwiseQuotient(params_.rate_time_constant) + integral_.cwiseQuotient(params_.rate_time_constant);
  const Vec3 J = vp.inertia;
  const Vec3 torque = J.cwiseProduct(alpha) + state.w.cross(J.cwiseProduct(state.w));
  const Vec4 thrusts = mix(thrust, torque);
  Vec4 speeds = (thrusts / vp.thrust_coefficient()).cwiseSqrt();
  return speeds.cwiseMax(vp.idle_fraction * vp.max_motor_speed);
}

Vec4 FlightController::mix(double thrust, const Vec3& torque) {
  const auto& vp = vehicle_.params();
  const double t_min = vp.thrust_coefficient() * std::pow(vp.idle_fraction * vp.max_motor_speed, 2);
  const double t_max = vp.max_motor_thrust;
  const Vec4 collective = mixer_ * Vec4(thrust, 0, 0, 0);
  Vec4 roll_pitch = mixer_ * Vec4(0, torque.x(), torque.y(), 0);
  Vec4 yaw = mixer_ * Vec4(0, 0, 0, torque.z());
  saturated_ = false;
  // Airmode-like priorities: roll/pitch first, then yaw, then collective thrust.
  const double range = t_max - t_min;
  auto spread = [](const Vec4& v) { return v.maxCoeff() - v.minCoeff(); };
  if (spread(roll_pitch) > range) {
    roll_pitch *= range / spread(roll_pitch);
    yaw.setZero();
    saturated_ = true;
  } else if (spread(roll_pitch + yaw) > range) {
    // Largest share of yaw that still fits (spread is convex in the scale: bisect).
    double lo = 0, hi = 1;
    for (int i = 0; i < 30; ++i) {
      const double mid = 0.5 * (lo + hi);
      (spread(roll_pitch + mid * yaw) <= range ? lo : hi) = mid;
    }
    yaw *= lo;
    saturated_ = true;
  }
  Vec4 out = collective + roll_pitch + yaw;
  // Shift the collective so every motor is within range (thrust yields to attitude).
  if (out.maxCoeff() > t_max) {
    out.array() -= out.maxCoeff() - t_max;
    saturated_ = true;
  }
  if (out.minCoeff() < t_min) {
    out.array() += t_min - out.minCoeff();
    if (thrust > 4 * t_min + 1e-9) saturated_ = saturated_ || out.maxCoeff() > t_max;
  }
  return out.cwiseMax(t_min).cwiseMin(t_max);
}

}  // namespace aeroact::sim
