#include "aeroact/sim/vehicle.hpp"

#include <cmath>

#include "aeroact/config/checked.hpp"
#include "aeroact/trajectory/so3.hpp"

namespace aeroact::sim {
VehicleParams VehicleParams::from_config(const config::Config& cfg) {
  VehicleParams p;
  p.name = cfg.get<std::string>("vehicle.name");
  p.mass = config::get_number(cfg, "vehicle.mass", config::Bound::Positive);
  p.inertia = config::get_vec3(cfg, "vehicle.inertia", config::Bound::Positive);
  p.arm_length = config::get_number(cfg, "vehicle.arm_length", config::Bound::Positive);
  p.max_motor_thrust = config::get_number(cfg, "vehicle.max_motor_thrust", config::Bound::Positive);
  p.max_motor_speed = config::get_number(cfg, "vehicle.max_motor_speed", config::Bound::Positive);
  p.idle_fraction = cfg.get<double>("vehicle.idle_fraction");
  if (p.idle_fraction < 0 || p.idle_fraction >= 1)
    throw config::ConfigError("config key 'vehicle.idle_fraction': must be in [0, 1)");
  p.motor_time_constant = config::get_number(cfg, "vehicle.motor_time_constant", config::Bound::Positive);
  p.torque_coefficient = config::get_number(cfg, "vehicle.torque_coefficient", config::Bound::Positive);
  p.drag = config::get_vec3(cfg, "vehicle.drag");
  p.radius = config::get_number(cfg, "vehicle.radius", config::Bound::Positive);
  p.ground_clearance = config::get_number(cfg, "vehicle.ground_clearance", config::Bound::Positive);
  return p;
}

MotorLayout MotorLayout::x_frame(double arm_length) {
  MotorLayout m;
  for (int i = 0; i < 4; ++i) {
    const double angle = M_PI / 4 + i * M_PI / 2;
    m.position[i] = Vec3(arm_length * std::cos(angle), arm_length * std::sin(angle), 0);
    m.spin[i] = (i % 2 == 0) ? 1.0 : -1.0;  // diagonal pairs spin alike
  }
  return m;
}

Eigen::Matrix4d MotorLayout::allocation(double torque_coefficient) const {
  Eigen::Matrix4d a;
  for (int i = 0; i < 4; ++i) {
    // Thrust along body z at position r: torque r x (0, 0, T) = (r_y T, -r_x T, 0); the
    // propeller's drag torque opposes its spin.
    a(0, i) = 1;
    a(1, i) = position[i].y();
    a(2, i) = -position[i].x();
    a(3, i) = -spin[i] * torque_coefficient;
  }
  return a;
}

Quadrotor::Quadrotor(VehicleParams params, double gravity)
    : params_(std::move(params)),
      layout_(MotorLayout::x_frame(params_.arm_length)),
      allocation_(layout_.allocation(params_.torque_coefficient)),
      gravity_(gravity) {}

Vec4 Quadrotor::motor_thrusts() const {
  return params_.thrust_coefficient() * state_.motor_speed.array().square();
}

Quadrotor::Derivative Quadrotor::derivative(const RigidState& s, const Vec4& command, const Vec3& f_ext,
                                            const Vec3& tau_ext) const {
  Derivative d;
  const Vec4 thrusts = params_.thrust_coefficient() * s.motor_speed.array().square();
  const Vec4 wrench = allocation_ * thrusts;
  const Mat3 R = s.q.toRotationMatrix();
  const Vec3 v_body = R.transpose() * s.v;
  const Vec3 drag_world = R * (-params_.drag.cwiseProduct(v_body));
  const Vec3 force = R * Vec3(0, 0, wrench[0]) + drag_world + f_ext;
  d.dp = s.v;
  d.dv = force / params_.mass - Vec3(0, 0, gravity_);
  const Vec3 J = params_.inertia;
  const Vec3 Jw = J.cwiseProduct(s.w);
  d.dw = (wrench.tail<3>() + tau_ext - s.w.cross(Jw)).cwiseQuotient(J);
  d.dtheta = s.w;
  d.dmotor = (command - s.motor_speed) / params_.motor_time_constant;
  return d;
}

void Quadrotor::step(const Vec4& motor_speed_command, double dt, const Vec3& external_force,
                     const Vec3& external_torque) {
  const Vec4 command = motor_speed_command.cwiseMax(0).cwiseMin(params_.max_motor_speed);
  auto advance = [&](const RigidState& s, const Derivative& d, double h) {
    RigidState out = s;
    out.p += h * d.dp;
    out.v += h * d.dv;
    out.w += h * d.dw;
    out.q = (s.q * trajectory::so3::exp_quat(h * d.dtheta)).normalized();
    out.motor_speed += h * d.dmotor;
    return out;
  };
  const RigidState& s0 = state_;
  const Derivative k1 = derivative(s0, command, external_force, external_torque);
  const Derivative k2 = derivative(advance(s0, k1, dt / 2), command, external_force, external_torque);
  const Derivative k3 = derivative(advance(s0, k2, dt / 2), command, external_force, external_torque);
  const Derivative k4 = derivative(advance(s0, k3, dt), command, external_force, external_torque);
  Derivative sum;
  sum.dp = (k1.dp + 2 * k2.dp + 2 * k3.dp + k4.dp) / 6;
  sum.dv = (k1.dv + 2 * k2.dv + 2 * k3.dv + k4.dv) / 6;
  sum.dw = (k1.dw + 2 * k2.dw + 2 * k3.dw + k4.dw) / 6;
  // Body rates are integrated on the manifold: the RK4 average of the body-frame rotation rate.
  sum.dtheta = (k1.dtheta + 2 * k2.dtheta + 2 * k3.dtheta + k4.dtheta) / 6;
  sum.dmotor = (k1.dmotor + 2 * k2.dmotor + 2 * k3.dmotor + k4.dmotor) / 6;
  state_ = advance(s0, sum, dt);
  last_external_force_ = external_force;
  last_acceleration_ = derivative(state_, command, external_force, external_torque).dv;
}

Vec3 Quadrotor::specific_force_body() const {
  // Accelerometers read acceleration minus gravity, in the body frame.
  return state_.q.toRotationMatrix().transpose() * (last_acceleration_ + Vec3(0, 0, gravity_));
}

}  // namespace aeroact::sim
