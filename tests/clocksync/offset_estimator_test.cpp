// The offset estimator against a simulated pair of clocks: known offset and drift under jitter,
// a constant asymmetric path (the error stays within the reported uncertainty), a clock step
// (detected, reported with its size, the estimate recovers), slow outliers (ignored).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "aeroact/clocksync/offset_estimator.hpp"

namespace {

using namespace aeroact::clocksync;

struct Link {
  double offset_s = 0.25, drift = 50e-6;  // server minus client, at client time 0; d/dt
  double forward_s = 0.001, back_s = 0.001, jitter_mean_s = 0;
  double jitter_uniform = 0;          // each way: its delay times (1 +- this), uniformly (aeroact-link-impair's)
  double step_at_s = -1, step_s = 0;  // server clock jumps at this client time
  std::mt19937_64 rng{3};

  double server_minus_client(double c) const {
    return offset_s + drift * c + (step_at_s >= 0 && c >= step_at_s ? step_s : 0.0);
  }
  Exchange exchange(double c, double extra_forward = 0) {
    std::exponential_distribution<double> jitter(jitter_mean_s > 0 ? 1.0 / jitter_mean_s : 1e9);
    std::uniform_real_distribution<double> spread(1 - jitter_uniform, 1 + jitter_uniform);
    const double df = forward_s * spread(rng) + (jitter_mean_s > 0 ? jitter(rng) : 0) + extra_forward;
    const double db = back_s * spread(rng) + (jitter_mean_s > 0 ? jitter(rng) : 0);
    const double arrive = c + df, leave = arrive + 0.0002;
    auto ns = [](double s) { return static_cast<int64_t>(std::llround(s * 1e9)); };
    return {ns(c), ns(arrive + server_minus_client(arrive)), ns(leave + server_minus_client(leave)), ns(leave + db)};
  }
};

TEST(OffsetEstimator, FindsOffsetAndDriftUnderJitter) {
  Link link;
  link.jitter_mean_s = 0.002;
  OffsetEstimator est;
  double c = 10.0;
  for (int i = 0; i < 300; ++i, c += 0.1) est.add(link.exchange(c));
  const auto e = est.estimate(static_cast<int64_t>(c * 1e9));
  ASSERT_TRUE(e.valid);
  const double error = e.offset_s - link.server_minus_client(c);
  EXPECT_LT(std::abs(error), 0.0005) << "offset " << e.offset_s;
  EXPECT_LE(std::abs(error), e.uncertainty_s);
  EXPECT_NEAR(e.drift, 50e-6, 10e-6);
  EXPECT_EQ(est.steps(), 0);
  // The conversion uses it.
  EXPECT_NEAR(static_cast<double>(est.to_server(static_cast<int64_t>(c * 1e9))) * 1e-9 - c, link.server_minus_client(c),
              0.0005);
}

TEST(OffsetEstimator, AsymmetricPathStaysWithinTheReportedUncertainty) {
  Link link;
  link.drift = 0;
  link.forward_s = 0.005, link.back_s = 0.001;  // theta is off by (5 - 1) / 2 ms, unobservably
  OffsetEstimator est;
  for (int i = 0; i < 100; ++i) est.add(link.exchange(1.0 + 0.1 * i));
  const auto e = est.estimate(11'000'000'000);
  ASSERT_TRUE(e.valid);
  const double error = e.offset_s - link.offset_s;
  EXPECT_NEAR(error, 0.002, 1e-5);
  EXPECT_GE(e.uncertainty_s, std::abs(error));
  EXPECT_NEAR(e.min_delay_s, 0.006, 1e-5);
}

TEST(OffsetEstimator, DetectsAClockStepReportsItAndRecovers) {
  Link link;
  link.jitter_mean_s = 0.001;
  link.step_at_s = 20.0, link.step_s = 0.05;
  OffsetEstimator est;
  std::optional<StepReport> step;
  double detected_at = -1, c = 0.1;
  for (; c < 30.0; c += 0.1) {
    if (auto s = est.add(link.exchange(c)); s && !step) step = s, detected_at = c;
  }
  ASSERT_TRUE(step.has_value());
  EXPECT_EQ(est.steps(), 1);
  EXPECT_GE(detected_at, 20.0);
  EXPECT_LT(detected_at, 21.0);  // within a second (3 confirmations at 10 Hz, a few slow ones skipped)
  EXPECT_NEAR(step->size_s, 0.05, 0.003);
  const auto e = est.estimate(static_cast<int64_t>(c * 1e9));
  ASSERT_TRUE(e.valid);
  EXPECT_LT(std::abs(e.offset_s - link.server_minus_client(c)), 0.0005);
}

TEST(OffsetEstimator, SlowOutliersNeitherStepNorShift) {
  Link link;
  OffsetEstimator est;
  double c = 1.0;
  for (int i = 0; i < 200; ++i, c += 0.1) est.add(link.exchange(c, i % 10 == 5 ? 0.2 : 0.0));  // 200 ms one way
  EXPECT_EQ(est.steps(), 0);
  const auto e = est.estimate(static_cast<int64_t>(c * 1e9));
  EXPECT_LT(std::abs(e.offset_s - link.server_minus_client(c)), 0.0002);
  bool accepted = true;
  est.add({5'000, 1, 2, 4'000}, &accepted);  // received before it was sent
  EXPECT_FALSE(accepted);
}

// The 100 ms link of MissionProcess.OverA100msLinkWithTenPercentLossTheStackStaysSafe: 100 ms
// +- 30 % each way, 10 % of the exchanges lost. Every round trip is within twice the quickest, so
// asymmetries of up to 30 ms once voted for clock steps (9 in a 40 s flight, the estimate off by
// 60 ms); and a drift fitted over the first seconds read 35,000 ppm.
TEST(OffsetEstimator, ALongJitteryLinkIsNoClockStep) {
  Link link;
  link.forward_s = link.back_s = 0.1;
  link.jitter_uniform = 0.3;
  std::bernoulli_distribution lost(0.1);
  OffsetEstimator est;
  double worst = 0, c = 1.0;
  for (int i = 0; i < 400; ++i, c += 0.1) {
    if (lost(link.rng)) continue;
    est.add(link.exchange(c));
    const auto e = est.estimate(static_cast<int64_t>(c * 1e9));
    if (!e.valid || c < 5.0) continue;
    worst = std::max(worst, std::abs(e.offset_s - link.server_minus_client(c)));
    EXPECT_LE(std::abs(e.drift), 500e-6);
  }
  EXPECT_EQ(est.steps(), 0);
  EXPECT_LT(worst, 0.015) << "after the first 4 s";
  const auto e = est.estimate(static_cast<int64_t>(c * 1e9));
  EXPECT_LE(std::abs(e.offset_s - link.server_minus_client(c)), e.uncertainty_s);
  // A real step of 80 ms on the same link is still found.
  link.step_at_s = c, link.step_s = 0.08;
  std::optional<StepReport> step;
  for (int i = 0; i < 100 && !step; ++i, c += 0.1) step = est.add(link.exchange(c));
  ASSERT_TRUE(step.has_value());
  EXPECT_NEAR(step->size_s, 0.08, 0.03);
}

}  // namespace
