// Mocap and IMU: rates, latency, noise and bias statistics against their configuration,
// dropouts.
#include <gtest/gtest.h>

#include <cmath>

#include "support/sim_episodes.hpp"

namespace {

using namespace aeroact::sim;
using namespace aeroact::world;

TEST(Mocap, RateLatencyAndNoiseMatchConfig) {
  MocapParams p;
  p.rate_hz = 120;
  p.latency_s = 0.025;
  p.position_noise_m = 0.002;
  p.attitude_noise_rad = 0.01;
  MocapModel mocap(p, 42);
  RigidState truth;
  truth.p = Vec3(1, 2, 3);
  std::vector<MocapSample> all;
  for (int k = 1; k <= 10000; ++k) {  // 10 s at 1 kHz
    const double t = k * 1e-3;
    mocap.update(t, truth);
    for (const auto& s : mocap.release(t)) {
      EXPECT_NEAR(s.release_t - s.capture_t, p.latency_s, 1e-12);
      EXPECT_LE(s.release_t, t + 1e-12);
      EXPECT_GT(s.release_t, t - 1e-3 - 1e-12);  // released in the step it became due
      all.push_back(s);
    }
  }
  EXPECT_NEAR(static_cast<double>(all.size()), 10.0 * 120 - 0.025 * 120, 2);
  double sum2 = 0, ang2 = 0;
  for (const auto& s : all) {
    sum2 += (s.position - truth.p).squaredNorm();
    ang2 += std::pow(Eigen::AngleAxisd(s.orientation).angle(), 2);
  }
  const double sigma = std::sqrt(sum2 / (3.0 * all.size()));
  const double sigma_angle = std::sqrt(ang2 / (3.0 * all.size()));
  EXPECT_NEAR(sigma, p.position_noise_m, 0.05 * p.position_noise_m);
  EXPECT_NEAR(sigma_angle, p.attitude_noise_rad, 0.05 * p.attitude_noise_rad);
}

TEST(Mocap, DropoutWindowsAndRandomDropouts) {
  MocapParams p;
  p.latency_s = 0;
  MocapModel mocap(p, 1);
  mocap.add_dropout({2.0, 0.5});
  RigidState truth;
  std::vector<double> captures;
  for (int k = 1; k <= 4000; ++k) {
    mocap.update(k * 1e-3, truth);
    for (const auto& s : mocap.release(k * 1e-3)) captures.push_back(s.capture_t);
  }
  for (double t : captures) EXPECT_FALSE(t >= 2.0 && t < 2.5) << t;
  EXPECT_NEAR(static_cast<double>(mocap.dropped()), 0.5 * 120, 1.5);

  p.dropout_rate_hz = 0.5;
  p.dropout_duration_s = 0.2;
  MocapModel random(p, 7);
  for (int k = 1; k <= 100000; ++k) random.update(k * 1e-3, truth);  // 100 s
  // Expected share lost: rate * duration / (1 + rate * duration) ~ 9%.
  const double lost = static_cast<double>(random.dropped()) / (random.dropped() + random.captured());
  EXPECT_NEAR(lost, 0.1 / 1.1, 0.04);
}

TEST(Imu, NoiseAndBiasStatisticsMatchConfig) {
  ImuParams p;
  p.rate_hz = 400;
  p.accel_noise = 0.08;
  p.gyro_noise = 0.01;
  p.accel_bias_walk = 0;
  p.gyro_bias_walk = 0;
  ImuModel imu(p, 3);
  const Vec3 f(0.1, -0.2, 9.81), w(0.5, 0, -0.3);
  std::vector<ImuSample> all;
  for (int k = 1; k <= 20000; ++k) {
    imu.update(k * 1e-3, f, w);
    for (const auto& s : imu.release()) all.push_back(s);
  }
  EXPECT_NEAR(static_cast<double>(all.size()), 20 * 400, 1);
  Vec3 mean_f = Vec3::Zero(), mean_w = Vec3::Zero();
  for (const auto& s : all) mean_f += s.specific_force, mean_w += s.angular_velocity;
  mean_f /= all.size();
  mean_w /= all.size();
  // Means are truth plus the (constant here) bias.
  EXPECT_LT((mean_f - f - imu.accel_bias()).norm(), 4 * p.accel_noise / std::sqrt(all.size()) * 3);
  EXPECT_LT((mean_w - w - imu.gyro_bias()).norm(), 4 * p.gyro_noise / std::sqrt(all.size()) * 3);
  double var_f = 0, var_w = 0;
  for (const auto& s : all) {
    var_f += (s.specific_force - mean_f).squaredNorm();
    var_w += (s.angular_velocity - mean_w).squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(var_f / (3.0 * all.size())), p.accel_noise, 0.03 * p.accel_noise);
  EXPECT_NEAR(std::sqrt(var_w / (3.0 * all.size())), p.gyro_noise, 0.03 * p.gyro_noise);
  // Samples are taken at physics steps (1 ms here): spacing within one step of 1 / rate.
  for (size_t i = 1; i < all.size(); ++i) EXPECT_NEAR(all[i].t - all[i - 1].t, 1.0 / p.rate_hz, 1e-3 + 1e-9);
}

// A sample is the mean over its interval's physics steps: a one-step touchdown spike (1 ms of
// 500 m/s^2 within a 2.5 ms sample) shows as 1/2.5 of it in the next sample, not never.
TEST(Imu, ASampleAveragesItsIntervalSoAOneStepSpikeIsSeen) {
  ImuParams p;
  p.rate_hz = 400;
  p.accel_noise = p.gyro_noise = p.accel_bias_walk = p.gyro_bias_walk = 0;
  p.accel_bias_initial = p.gyro_bias_initial = 0;
  p.accel_range = 1000;
  ImuModel imu(p, 1);
  const Vec3 g(0, 0, 9.81);
  std::vector<ImuSample> all;
  for (int k = 0; k <= 20; ++k) {
    imu.update(k * 1e-3, k == 11 ? Vec3(0, 0, 500) : g, Vec3::Zero());
    for (const auto& s : imu.release()) all.push_back(s);
  }
  double peak = 0;
  for (const auto& s : all) peak = std::max(peak, s.specific_force.z());
  // The spike's sample covers 2 or 3 steps (1 ms physics, 2.5 ms samples): (500 + 9.81 k) / (k + 1).
  EXPECT_TRUE(std::abs(peak - (500 + 9.81) / 2) < 1e-9 || std::abs(peak - (500 + 2 * 9.81) / 3) < 1e-9) << peak;
  for (const auto& s : all) {
    if (s.specific_force.z() != peak) {
      EXPECT_NEAR(s.specific_force.z(), 9.81, 1e-12) << "only one sample sees it";
    }
  }
}

TEST(Imu, BiasRandomWalkGrowsAsSqrtTime) {
  ImuParams p;
  p.accel_bias_initial = 0;
  p.accel_bias_walk = 0.01;
  // Over many independent runs the bias after T seconds has std walk * sqrt(T).
  const double T = 4.0;
  double sum2 = 0;
  const int runs = 200;
  for (int r = 0; r < runs; ++r) {
    ImuModel imu(p, 1000 + r);
    for (int k = 1; k <= 400 * 4; ++k) imu.update(k / 400.0, Vec3::Zero(), Vec3::Zero());
    sum2 += imu.accel_bias().squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(sum2 / (3.0 * runs)), p.accel_bias_walk * std::sqrt(T),
              0.15 * p.accel_bias_walk * std::sqrt(T));
}

TEST(Imu, HoveringVehicleReadsGravityOnBodyZ) {
  const auto settings = simtest::default_settings();
  Simulator sim(settings, simtest::empty_episode(Vec3(0, 0, 5)));
  while (sim.time() < 0.5) {
    sim.command(settings.vehicle.mass * settings.gravity, Vec3::Zero(), true);
    sim.advance_to(sim.time() + 0.01);
  }
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (const auto& s : sim.imu().release()) sum += s.specific_force, ++n;
  ASSERT_GT(n, 150);
  EXPECT_NEAR((sum / n).z(), settings.gravity, 0.2);
}

}  // namespace

namespace {

TEST(Imu, RestingOnTheFloorReadsGravityToo) {
  using namespace aeroact::sim;
  const auto settings = simtest::default_settings();
  Simulator sim(settings, simtest::empty_episode(Vec3(0, 0, 0), /*airborne=*/false));
  sim.command(0, Vec3::Zero(), true);  // armed at idle: thrust below weight, the floor holds it
  sim.advance_to(0.2);
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (const auto& s : sim.imu().release()) sum += s.specific_force, ++n;
  ASSERT_GT(n, 50);
  EXPECT_NEAR((sum / n).z(), settings.gravity, 0.1);
  EXPECT_NEAR(sim.acceleration().norm(), 0, 1e-12);
}

}  // namespace
