// Rigid-body quadrotor against analytic results: hover equilibrium, free fall with and without
// linear drag, torque-free rotation (momentum and energy), motor lag.
#include <gtest/gtest.h>

#include <cmath>

#include "aeroact/sim/vehicle.hpp"
#include "support/sim_episodes.hpp"

namespace {

using namespace aeroact::sim;
using namespace aeroact::world;

double hover_speed(const VehicleParams& p, double g) {
  return std::sqrt(p.mass * g / 4 / p.thrust_coefficient());
}

TEST(Dynamics, HoverIsAnEquilibrium) {
  const auto settings = simtest::default_settings();
  Quadrotor quad(settings.vehicle, settings.gravity);
  const double w = hover_speed(settings.vehicle, settings.gravity);
  quad.state().p = Vec3(1, 2, 3);
  quad.state().motor_speed = Vec4::Constant(w);
  for (int i = 0; i < 5000; ++i) quad.step(Vec4::Constant(w), 1e-3);
  EXPECT_NEAR((quad.state().p - Vec3(1, 2, 3)).norm(), 0, 1e-9);
  EXPECT_NEAR(quad.state().w.norm(), 0, 1e-12);
  EXPECT_NEAR(quad.acceleration().norm(), 0, 1e-9);
  // The accelerometer reads +g along body z while hovering.
  EXPECT_NEAR(quad.specific_force_body().z(), settings.gravity, 1e-9);
  // The allocation: four equal thrusts give pure collective thrust, no torque.
  const Vec4 wrench = quad.allocation() * quad.motor_thrusts();
  EXPECT_NEAR(wrench[0], settings.vehicle.mass * settings.gravity, 1e-9);
  EXPECT_NEAR(wrench.tail<3>().norm(), 0, 1e-12);
}

TEST(Dynamics, FreeFallWithoutDragIsParabolic) {
  auto params = simtest::default_settings().vehicle;
  params.drag.setZero();
  Quadrotor quad(params, 9.81);
  quad.state().p = Vec3(0, 0, 100);
  quad.state().v = Vec3(1, 0, 2);
  for (int i = 0; i < 2000; ++i) quad.step(Vec4::Zero(), 1e-3);
  const double t = 2.0;
  EXPECT_NEAR(quad.state().p.z(), 100 + 2 * t - 0.5 * 9.81 * t * t, 1e-9);
  EXPECT_NEAR(quad.state().p.x(), t, 1e-9);
  EXPECT_NEAR(quad.state().v.z(), 2 - 9.81 * t, 1e-9);
}

TEST(Dynamics, FreeFallWithLinearDragApproachesTerminalVelocity) {
  const auto params = simtest::default_settings().vehicle;
  Quadrotor quad(params, 9.81);
  quad.state().p = Vec3(0, 0, 1000);
  const double t = 3.0, m = params.mass, d = params.drag.z();
  for (int i = 0; i < 3000; ++i) quad.step(Vec4::Zero(), 1e-3);
  // m dv/dt = -m g - d v  =>  v(t) = -(m g / d)(1 - exp(-d t / m)).
  const double v = -(m * 9.81 / d) * (1 - std::exp(-d * t / m));
  const double z = 1000 - (m * 9.81 / d) * (t - (m / d) * (1 - std::exp(-d * t / m)));
  EXPECT_NEAR(quad.state().v.z(), v, 1e-8);
  EXPECT_NEAR(quad.state().p.z(), z, 1e-8);
}

TEST(Dynamics, TorqueFreeRotationConservesMomentumAndEnergy) {
  const auto params = simtest::default_settings().vehicle;
  Quadrotor quad(params, 0.0);
  quad.state().w = Vec3(3.0, -1.0, 2.0);  // not about a principal axis: it precesses
  const Vec3 J = params.inertia;
  auto momentum = [&] { return Vec3(quad.state().q * Vec3(J.cwiseProduct(quad.state().w))); };
  auto energy = [&] { return 0.5 * quad.state().w.dot(J.cwiseProduct(quad.state().w)); };
  const Vec3 L0 = momentum();
  const double E0 = energy();
  for (int i = 0; i < 2000; ++i) quad.step(Vec4::Zero(), 1e-3);
  EXPECT_LT((momentum() - L0).norm() / L0.norm(), 1e-6);
  EXPECT_NEAR(energy() / E0, 1.0, 1e-6);
  EXPECT_GT((quad.state().w - Vec3(3.0, -1.0, 2.0)).norm(), 0.1);  // it did precess
}

TEST(Dynamics, MotorSpeedFollowsFirstOrderLag) {
  const auto params = simtest::default_settings().vehicle;
  Quadrotor quad(params, 9.81);
  const double tau = params.motor_time_constant, target = 2000;
  for (int i = 0; i < 30; ++i) quad.step(Vec4::Constant(target), 1e-3);
  EXPECT_NEAR(quad.state().motor_speed[0], target * (1 - std::exp(-0.030 / tau)), 1e-6 * target);
}

TEST(Dynamics, YawTorqueComesFromSpinDirections) {
  const auto settings = simtest::default_settings();
  Quadrotor quad(settings.vehicle, settings.gravity);
  const double w = hover_speed(settings.vehicle, settings.gravity);
  // Speed up the clockwise pair (spin -1): their reaction torque turns the body CCW (+z).
  Vec4 cmd = Vec4::Constant(w);
  for (int i = 0; i < 4; ++i)
    if (quad.layout().spin[i] < 0) cmd[i] *= 1.05;
  quad.state().motor_speed = cmd;
  for (int i = 0; i < 100; ++i) quad.step(cmd, 1e-3);
  EXPECT_GT(quad.state().w.z(), 0.1);
  EXPECT_NEAR(quad.state().w.x(), 0, 1e-9);
  EXPECT_NEAR(quad.state().w.y(), 0, 1e-9);
}

}  // namespace
