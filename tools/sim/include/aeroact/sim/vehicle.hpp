#pragma once
// Rigid-body quadrotor: X frame, four motors with first-order speed lag, thrust and yaw torque
// proportional to speed squared, linear body-frame drag, RK4 integration. World ENU, body FLU.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>

namespace aeroact::config {
class Config;
}

namespace aeroact::sim {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Vec4 = Eigen::Vector4d;

struct VehicleParams {
  std::string name = "cinewhoop35";
  double mass = 0.6;
  Vec3 inertia = Vec3(1.3e-3, 1.3e-3, 2.2e-3);
  double arm_length = 0.075;
  double max_motor_thrust = 6.0;
  double max_motor_speed = 3500.0;
  double idle_fraction = 0.05;
  double motor_time_constant = 0.03;
  double torque_coefficient = 0.012;
  Vec3 drag = Vec3(0.2, 0.2, 0.3);
  double radius = 0.1;
  double ground_clearance = 0.03;

  double thrust_coefficient() const { return max_motor_thrust / (max_motor_speed * max_motor_speed); }
  double hover_thrust(double gravity) const { return mass * gravity; }
  // The `vehicle` section; throws config::ConfigError naming a missing or bad key.
  static VehicleParams from_config(const config::Config& cfg);
};

// Motor i sits at angle 45 + 90 i degrees (front-left, rear-left, rear-right, front-right seen
// from above, counter-clockwise from front-left) and spins with direction spin[i] (+1: CCW,
// whose reaction torque on the body is clockwise, i.e. -z).
struct MotorLayout {
  std::array<Vec3, 4> position;
  std::array<double, 4> spin;
  static MotorLayout x_frame(double arm_length);
  // [thrust; torque_x; torque_y; torque_z] = allocation * motor_thrusts.
  Eigen::Matrix4d allocation(double torque_coefficient) const;
};

struct RigidState {
  Vec3 p = Vec3::Zero();
  Vec3 v = Vec3::Zero();
  Quat q = Quat::Identity();  // body -> world
  Vec3 w = Vec3::Zero();      // body rates, body frame
  Vec4 motor_speed = Vec4::Zero();
};

class Quadrotor {
 public:
  Quadrotor(VehicleParams params, double gravity);

  // Advances dt with the motor speed commands held (rad/s), RK4. External force (world) and
  // torque (body) are added, for contacts and tests.
  void step(const Vec4& motor_speed_command, double dt, const Vec3& external_force = Vec3::Zero(),
            const Vec3& external_torque = Vec3::Zero());

  RigidState& state() { return state_; }
  const RigidState& state() const { return state_; }
  const VehicleParams& params() const { return params_; }
  const MotorLayout& layout() const { return layout_; }
  const Eigen::Matrix4d& allocation() const { return allocation_; }
  double gravity() const { return gravity_; }

  // World-frame acceleration and body specific force (what an accelerometer reads) of the
  // current state with the current motor speeds.
  Vec3 acceleration() const { return last_acceleration_; }
  Vec3 specific_force_body() const;
  Vec4 motor_thrusts() const;

 private:
  struct Derivative {
    Vec3 dp, dv, dw;
    Vec3 dtheta;  // body-frame rotation rate (= w)
    Vec4 dmotor;
  };
  Derivative derivative(const RigidState& s, const Vec4& command, const Vec3& f_ext, const Vec3& tau_ext) const;

  VehicleParams params_;
  MotorLayout layout_;
  Eigen::Matrix4d allocation_;
  double gravity_;
  RigidState state_;
  Vec3 last_acceleration_ = Vec3::Zero();
  Vec3 last_external_force_ = Vec3::Zero();
};

}  // namespace aeroact::sim
