// The rate-mode flight controller: rate steps against the closed loop the configuration
// defines, mixer saturation, command timeout failsafes, arming checks.
#include <gtest/gtest.h>

#include <cmath>

#include "support/sim_episodes.hpp"

namespace {

using namespace aeroact::sim;
using namespace aeroact::world;

TEST(FlightController, RateStepMatchesConfiguredClosedLoop) {
  auto settings = simtest::default_settings();
  settings.fc.rate_integral_gain.setZero();  // the analytic loop below has no integral action
  Simulator sim(settings, simtest::empty_episode(Vec3(0, 0, 20)));
  const double hover = settings.vehicle.mass * settings.gravity;
  const double step = 0.5;  // rad/s roll
  // Independent model of the loop: tau tau_m w'' + tau w' + w = w_cmd (Euler, fine steps).
  const double tau = settings.fc.rate_time_constant.x(), tau_m = settings.vehicle.motor_time_constant;
  double w = 0, wd = 0, max_error = 0;
  const double h = 1e-5;
  for (int k = 1; k <= 400; ++k) {  // 0.4 s, commanded at 100 Hz as a tracker does
    if (k % 10 == 1) sim.command(hover, Vec3(step, 0, 0), true);
    sim.step();
    for (int i = 0; i < 100; ++i) {
      const double wdd = (step - w - tau * wd) / (tau * tau_m);
      wd += h * wdd;
      w += h * wd;
    }
    max_error = std::max(max_error, std::abs(sim.truth().w.x() - w));
  }
  EXPECT_LT(max_error, 0.02 * step) << "worst deviation from the configured loop (rad/s)";
  EXPECT_NEAR(sim.truth().w.x(), step, 0.01 * step);
  EXPECT_NEAR(sim.truth().w.y(), 0, 1e-6);
}

TEST(FlightController, IntegralActionRemovesSteadyStateErrorUnderDisturbance) {
  auto settings = simtest::default_settings();
  Simulator sim(settings, simtest::empty_episode(Vec3(0, 0, 20)));
  // A constant roll torque (a bent propeller): a proportional loop alone would hold a rate
  // error of tau * torque / J; the integrator removes it.
  const double hover = settings.vehicle.mass * settings.gravity;
  const double torque = 0.002;
  sim.set_disturbance(Vec3::Zero(), Vec3(torque, 0, 0));
  for (int k = 0; k < 300; ++k) {
    sim.command(hover, Vec3::Zero(), true);
    sim.advance_to(sim.time() + 0.01);
  }
  const double proportional_only = settings.fc.rate_time_constant.x() * torque / settings.vehicle.inertia.x();
  EXPECT_GT(proportional_only, 0.05);
  EXPECT_LT(std::abs(sim.truth().w.x()), 0.05 * proportional_only);
}

TEST(FlightController, SaturationKeepsAttitudeAuthorityFirst) {
  auto settings = simtest::default_settings();
  Simulator sim(settings, simtest::empty_episode(Vec3(0, 0, 20)));
  const double max_total = 4 * settings.vehicle.max_motor_thrust;
  sim.command(max_total, Vec3(8, 0, 6), true);  // full thrust and a hard roll with yaw
  for (int k = 0; k < 30; ++k) sim.step();
  EXPECT_TRUE(sim.fc().saturated());
  EXPECT_GT(sim.truth().w.x(), 1.0);  // roll still happens
}

TEST(FlightController, CommandTimeoutDropCutsTheMotors) {
  auto settings = simtest::default_settings();
  settings.fc.failsafe = FcParams::Failsafe::Drop;
  Simulator sim(settings, simtest::empty_episode(Vec3(0, 0, 20)));
  sim.command(settings.vehicle.mass * settings.gravity, Vec3::Zero(), true);
  sim.advance_to(settings.fc.command_timeout_s - 0.01);
  EXPECT_EQ(sim.fc().state(), FlightController::State::Armed);
  sim.advance_to(settings.fc.command_timeout_s + 0.01);
  EXPECT_EQ(sim.fc().state(), FlightController::State::Failsafe);
  EXPECT_NE(sim.fc().reason().find("command timeout"), std::string::npos);
  sim.advance_to(1.0);
  EXPECT_LT(sim.truth().motor_speed.maxCoeff(), 0.01 * settings.vehicle.max_motor_speed);
  EXPECT_LT(sim.truth().v.z(), -3.0);  // falling
}

TEST(FlightController, CommandTimeoutLevelDescendLevelsAndSinksSlowly) {
  auto settings = simtest::default_settings();
  auto episode = simtest::empty_episode(Vec3(0, 0, 20));
  Simulator sim(settings, episode);
  // Tilt the vehicle 20 degrees, then stop commanding.
  sim.mutable_truth().q = Quat(Eigen::AngleAxisd(0.35, Vec3::UnitX()));
  sim.command(settings.vehicle.mass * settings.gravity, Vec3::Zero(), true);
  sim.advance_to(3.0);
  EXPECT_EQ(sim.fc().state(), FlightController::State::Failsafe);
  const double tilt = std::acos(sim.truth().q.toRotationMatrix()(2, 2));
  EXPECT_LT(tilt, 0.03);
  EXPECT_LT(sim.truth().v.z(), -0.1);  // descending
  EXPECT_GT(sim.truth().v.z(), -3.0);  // but not falling
  // Commands resume: the FC leaves the failsafe.
  sim.command(settings.vehicle.mass * settings.gravity, Vec3::Zero(), true);
  EXPECT_EQ(sim.fc().state(), FlightController::State::Armed);
}

TEST(FlightController, ArmingIsRefusedWhenTiltedOrWithThrottleUp) {
  auto settings = simtest::default_settings();
  Simulator sim(settings, simtest::empty_episode(Vec3(0, 0, 0), /*airborne=*/false));
  EXPECT_EQ(sim.fc().state(), FlightController::State::Disarmed);
  sim.command(4 * settings.vehicle.max_motor_thrust * 0.9, Vec3::Zero(), true);
  EXPECT_EQ(sim.fc().state(), FlightController::State::Disarmed);
  EXPECT_NE(sim.fc().reason().find("thrust"), std::string::npos) << sim.fc().reason();
  sim.mutable_truth().q = Quat(Eigen::AngleAxisd(0.6, Vec3::UnitY()));
  sim.command(0, Vec3::Zero(), true);
  EXPECT_EQ(sim.fc().state(), FlightController::State::Disarmed);
  EXPECT_NE(sim.fc().reason().find("tilted"), std::string::npos) << sim.fc().reason();
  sim.mutable_truth().q = Quat::Identity();
  sim.command(0, Vec3::Zero(), true);
  EXPECT_EQ(sim.fc().state(), FlightController::State::Armed);
  // Armed at idle on the ground: the vehicle stays there.
  for (int k = 0; k < 100; ++k) {
    sim.command(0, Vec3::Zero(), true);
    sim.advance_to(sim.time() + 0.01);
  }
  EXPECT_NEAR(sim.truth().p.z(), settings.vehicle.ground_clearance, 1e-9);
  EXPECT_TRUE(sim.events().on_ground);
  EXPECT_FALSE(sim.events().collided);
  sim.command(0, Vec3::Zero(), false);
  EXPECT_EQ(sim.fc().state(), FlightController::State::Disarmed);
}

}  // namespace
