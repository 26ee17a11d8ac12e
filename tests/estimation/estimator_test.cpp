// The estimators against the simulator's ground truth: accuracy under the configured mocap
// noise and latency (with and without latency compensation), dropouts and recovery, outliers.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <optional>

#include "aeroact/config/config.hpp"
#include "aeroact/estimation/estimator.hpp"
#include "aeroact/sim/pilot.hpp"
#include "aeroact/sim/simulator.hpp"
#include "aeroact/world/scenario.hpp"

namespace {

using namespace aeroact;
using estimation::Health;

struct Errors {
  double position_rmse = 0, velocity_rmse = 0, attitude_rmse = 0;
  double max_position = 0;
  int samples = 0;
  std::vector<std::pair<double, Health>> health;          // (t, health) every 10 ms
  std::vector<std::pair<double, double>> position_error;  // (t, |e_p|) every 10 ms
  estimation::EstimatorCounters counters;
};

using PoseFault = std::function<std::optional<estimation::PoseMeasurement>(const estimation::PoseMeasurement&)>;

// Flies the search scenario with the scripted pilot (speeds up to ~1.5 m/s) and runs the
// estimator on the simulated sensors, sample by sample.
Errors fly(const config::Config& cfg, double duration, const PoseFault& fault = {}, double warmup = 2.0) {
  auto settings = sim::SimSettings::from_config(cfg);
  const auto est_settings = estimation::EstimatorSettings::from_config(cfg);
  const auto scenario =
      world::Scenario::load(std::string(AEROACT_SOURCE_DIR) + "/deploy/scenarios/search_yellow_mat.yaml");
  auto episode = scenario.make_episode(3);
  episode.duration_s = duration;
  sim::Simulator simulator(settings, episode);
  sim::PilotSettings pilot_settings;
  pilot_settings.cruise_speed = 2.0;
  sim::ScriptedPilot pilot(pilot_settings, world::Task::Search, settings.vehicle.mass, settings.gravity);
  estimation::Estimator est(est_settings);
  Errors e;
  double sp = 0, sv = 0, sa = 0;
  long tick = 0;
  while (!simulator.finished()) {
    sim::PilotObservation obs;
    obs.t = simulator.time();
    obs.p = simulator.truth().p, obs.v = simulator.truth().v, obs.q = simulator.truth().q, obs.w = simulator.truth().w;
    obs.target = simulator.target_position();
    obs.armed = true;
    const auto cmd = pilot.control(obs);
    simulator.command(cmd.collective_thrust_n, cmd.body_rates, true);
    ++tick;
    while (simulator.time() + 5e-4 < tick * 0.01) {
      simulator.step();
      for (const auto& s : simulator.imu().release()) est.add_imu({s.t, s.specific_force, s.angular_velocity});
      for (const auto& s : simulator.mocap().release(simulator.time())) {
        estimation::PoseMeasurement m{s.capture_t, s.position, s.orientation};
        if (fault) {
          const auto faulty = fault(m);
          if (!faulty) continue;
          m = *faulty;
        }
        est.add_pose(m);
      }
    }
    const double t = simulator.time();
    const auto estimate = est.estimate(t);
    e.health.emplace_back(t, est.health(estimate, t));
    if (!estimate.initialized) continue;
    const double ep = (estimate.p - simulator.truth().p).norm();
    e.position_error.emplace_back(t, ep);
    if (t < warmup) continue;
    sp += ep * ep;
    sv += (estimate.v - simulator.truth().v).squaredNorm();
    const double ea = Eigen::AngleAxisd(estimate.q.conjugate() * simulator.truth().q).angle();
    sa += ea * ea;
    e.max_position = std::max(e.max_position, ep);
    ++e.samples;
  }
  e.position_rmse = std::sqrt(sp / e.samples);
  e.velocity_rmse = std::sqrt(sv / e.samples);
  e.attitude_rmse = std::sqrt(sa / e.samples);
  e.counters = est.counters();
  return e;
}

config::Config base_config() {
  auto cfg = config::Config::defaults();
  // Estimator noise model matched to the simulator's sensors (defaults of both).
  cfg.set("sim.mocap.latency_s=0.02");
  return cfg;
}

TEST(Estimator, AccuracyUnderMocapNoiseAndLatency) {
  auto cfg = base_config();
  const Errors with = fly(cfg, 12);
  cfg.set("estimator.latency_compensation=false");
  const Errors without = fly(cfg, 12);
  std::cout << "[ figures ] ESKF, mocap 120 Hz, 20 ms latency, 0.5 mm / 0.003 rad noise, flying up to 2 m/s:\n"
            << "            compensated   position RMSE " << with.position_rmse * 1000 << " mm, velocity RMSE "
            << with.velocity_rmse << " m/s, attitude RMSE " << with.attitude_rmse * 180 / M_PI << " deg\n"
            << "            uncompensated position RMSE " << without.position_rmse * 1000 << " mm, velocity RMSE "
            << without.velocity_rmse << " m/s\n";
  EXPECT_LT(with.position_rmse, 0.003);
  EXPECT_LT(with.velocity_rmse, 0.03);
  EXPECT_LT(with.attitude_rmse, 0.005);
  // Applying 20 ms old poses as if they were new lags the estimate behind the motion.
  EXPECT_LT(with.position_rmse, 0.5 * without.position_rmse);
  EXPECT_GT(with.counters.accepted, 1300u);
  EXPECT_EQ(with.counters.rejected, 0u);
}

TEST(Estimator, MocapOnlyMode) {
  auto cfg = base_config();
  cfg.set("estimator.mode=mocap_only");
  const Errors e = fly(cfg, 12);
  std::cout << "[ figures ] mocap-only: position RMSE " << e.position_rmse * 1000 << " mm, velocity RMSE "
            << e.velocity_rmse << " m/s, attitude RMSE " << e.attitude_rmse * 180 / M_PI << " deg\n";
  EXPECT_LT(e.position_rmse, 0.01);
  EXPECT_LT(e.velocity_rmse, 0.15);
  EXPECT_LT(e.attitude_rmse, 0.02);
}

Health health_at(const Errors& e, double t) {
  for (const auto& [ti, h] : e.health)
    if (ti >= t - 1e-9) return h;
  return Health::Uninitialized;
}
double error_at(const Errors& e, double t) {
  for (const auto& [ti, err] : e.position_error)
    if (ti >= t - 1e-9) return err;
  return NAN;
}

TEST(Estimator, SurvivesAndRecoversFromDropouts) {
  for (const double gap : {0.5, 2.0}) {
    auto cfg = base_config();
    const double start = 5.0;
    const Errors e =
        fly(cfg, 10, [&](const estimation::PoseMeasurement& m) -> std::optional<estimation::PoseMeasurement> {
          if (m.t >= start && m.t < start + gap) return std::nullopt;
          return m;
        });
    std::cout << "[ figures ] " << gap << " s dropout: position error at its end " << error_at(e, start + gap) * 1000
              << " mm, 0.3 s after " << error_at(e, start + gap + 0.3) * 1000 << " mm\n";
    EXPECT_EQ(health_at(e, start - 0.05), Health::Ok);
    EXPECT_EQ(health_at(e, start + 0.25), Health::Degraded);
    if (gap >= 2.0) {
      EXPECT_EQ(health_at(e, start + gap - 0.05), Health::Lost);
    }
    // Dead reckoning on the (bias-corrected) IMU keeps the error bounded during the gap.
    EXPECT_LT(error_at(e, start + gap), gap < 1 ? 0.05 : 0.6);
    // Recovered once poses return: healthy again and accurate.
    EXPECT_EQ(health_at(e, start + gap + 0.3), Health::Ok) << "gap " << gap;
    EXPECT_LT(error_at(e, start + gap + 0.3), 0.005) << "gap " << gap;
  }
}

TEST(Estimator, RejectsJumpsSwapsAndFlipsButNotSignFlips) {
  auto cfg = base_config();
  int k = 0;
  const Errors e =
      fly(cfg, 10, [&](const estimation::PoseMeasurement& m) -> std::optional<estimation::PoseMeasurement> {
        ++k;
        auto out = m;
        if (k % 23 == 0) out.position.x() += 0.5;                             // jumps
        if (k > 600 && k <= 610) out.position = Eigen::Vector3d(3, -2, 0.4);  // marker swap: another body
        if (k % 31 == 0)  // a 180-degree flip about z (symmetric marker sets)
          out.orientation = out.orientation * Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()));
        if (k % 7 == 0) out.orientation.coeffs() *= -1;  // q and -q: the same rotation, must be accepted
        return out;
      });
  std::cout << "[ figures ] outliers: " << e.counters.rejected << " rejected, " << e.counters.accepted
            << " accepted, position RMSE " << e.position_rmse * 1000 << " mm, max " << e.max_position * 1000 << " mm\n";
  const int expected_rejections = k / 23 + 10 + k / 31;
  EXPECT_NEAR(static_cast<double>(e.counters.rejected), expected_rejections, 3);
  EXPECT_LT(e.position_rmse, 0.004);
  EXPECT_LT(e.max_position, 0.02);
  EXPECT_EQ(e.counters.resets, 0u);
}

TEST(Estimator, PersistentDisagreementResetsOnMocap) {
  auto cfg = base_config();
  // From t = 6 s the mocap frame is shifted by 1 m (a re-calibration): after the configured
  // number of rejections the filter re-initialises on mocap instead of drifting forever.
  const Errors e = fly(cfg, 9, [&](const estimation::PoseMeasurement& m) -> std::optional<estimation::PoseMeasurement> {
    auto out = m;
    if (m.t >= 6.0) out.position.y() += 1.0;
    return out;
  });
  EXPECT_EQ(e.counters.resets, 1u);
  EXPECT_GE(e.counters.rejected, 30u);
}

TEST(Estimator, RefusesInvalidPosesWithoutLosingState) {
  estimation::EstimatorSettings settings;
  estimation::Estimator est(settings);
  estimation::PoseMeasurement bad{0.0, Eigen::Vector3d(NAN, 0, 0), Eigen::Quaterniond::Identity()};
  EXPECT_EQ(est.add_pose(bad), estimation::PoseVerdict::RejectedInvalid);
  EXPECT_FALSE(est.initialized());
  estimation::PoseMeasurement ok{0.0, Eigen::Vector3d(1, 2, 3), Eigen::Quaterniond::Identity()};
  EXPECT_EQ(est.add_pose(ok), estimation::PoseVerdict::Initialized);
  estimation::PoseMeasurement zero_q{0.01, Eigen::Vector3d(1, 2, 3), Eigen::Quaterniond(0, 0, 0, 0)};
  EXPECT_EQ(est.add_pose(zero_q), estimation::PoseVerdict::RejectedInvalid);
  EXPECT_EQ(est.estimate(0.01).p, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(est.counters().invalid, 2u);
}

}  // namespace
