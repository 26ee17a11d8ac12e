// Latency statistics from LatencyReports: stages from the stamps, percentiles against values
// computed by hand (numpy's linear rule), drops and stamps out of order counted, report files.
#include <gtest/gtest.h>

#include <filesystem>

#include "aeroact/latency/report.hpp"
#include "aeroact/time/time.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;

aeroact_msgs::msg::LatencyReport report(uint64_t seq, double capture_s, std::array<double, 6> stages_ms) {
  aeroact_msgs::msg::LatencyReport r;
  r.vehicle_id(2);
  r.chunk_sequence(seq);
  double t = capture_s;
  auto stamp = [](double s) { return time::from_ns(time::from_seconds(s)); };
  r.capture(stamp(t));
  t += stages_ms[0] * 1e-3, r.sent_onboard(stamp(t));
  t += stages_ms[1] * 1e-3, r.received_offboard(stamp(t));
  t += stages_ms[2] * 1e-3, r.inference_start(stamp(t));
  t += stages_ms[3] * 1e-3, r.inference_end(stamp(t));
  t += stages_ms[4] * 1e-3, r.received_onboard(stamp(t));
  t += stages_ms[5] * 1e-3, r.first_action_applied(stamp(t));
  r.accepted(true);
  r.clock_offset_s(0.0);
  r.clock_offset_uncertainty_s(0.0002);
  return r;
}

TEST(Latency, StagesAreTheDifferencesOfConsecutiveStampsAndEndToEndTheirSum) {
  const auto c = latency::from_report(report(1, 100.0, {1, 2, 3, 40, 5, 6}));
  const double expected[] = {1, 2, 3, 40, 5, 6, 57};
  for (int k = 0; k < latency::kStages; ++k) {
    ASSERT_TRUE(c.stage_s[k]) << k;
    EXPECT_NEAR(*c.stage_s[k] * 1e3, expected[k], 1e-6) << latency::kStageNames[k];
  }
  EXPECT_TRUE(c.out_of_order.empty());
}

TEST(Latency, AStampBeforeItsPredecessorBeyondTheOffsetUncertaintyIsFlagged) {
  // received offboard 0.1 ms before sent: within the 0.2 ms uncertainty, not flagged
  EXPECT_TRUE(latency::from_report(report(1, 5.0, {1, -0.1, 3, 4, 5, 6})).out_of_order.empty());
  const auto c = latency::from_report(report(2, 5.0, {1, -3, 3, 4, 5, 6}));
  EXPECT_EQ(c.out_of_order, "received_offboard before sent_onboard");
  auto r = report(3, 5.0, {1, 2, 3, 4, 5, 6});
  r.first_action_applied(time::from_ns(0));  // refused: never applied
  r.accepted(false);
  const auto refused = latency::from_report(r);
  EXPECT_FALSE(refused.stage_s[5]);
  EXPECT_FALSE(refused.stage_s[6]);
}

TEST(Latency, PercentilesFollowTheLinearRule) {
  // numpy.percentile([1..10], [50, 95, 99]) = 5.5, 9.55, 9.91
  std::vector<double> v{10, 9, 8, 7, 6, 5, 4, 3, 2, 1};
  const auto p = latency::percentiles(v);
  EXPECT_DOUBLE_EQ(p.p50, 5.5);
  EXPECT_NEAR(p.p95, 9.55, 1e-12);
  EXPECT_NEAR(p.p99, 9.91, 1e-12);
  EXPECT_DOUBLE_EQ(p.max, 10);
  EXPECT_DOUBLE_EQ(p.mean, 5.5);
  EXPECT_DOUBLE_EQ(latency::percentile({3.0}, 99), 3.0);
}

TEST(Latency, TheAccumulatorCountsRefusedAndMissingChunksAndKeepsItsWindow) {
  latency::LatencyAccumulator acc(2.0);  // the last 2 s of captures
  for (uint64_t k = 1; k <= 40; ++k) {
    if (k == 7 || k == 8) continue;  // lost before the tracker
    auto r = report(k, 10.0 + 0.1 * static_cast<double>(k), {1, 1, 1, static_cast<double>(k), 1, 1});
    if (k == 20) r.accepted(false), r.refusal("stale"), r.first_action_applied(time::from_ns(0));
    acc.add(latency::from_report(r));
  }
  const auto s = acc.summarize();
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].vehicle_id, 2u);
  EXPECT_EQ(s[0].reports, 38u);
  EXPECT_EQ(s[0].refused, 1u);
  EXPECT_EQ(s[0].missing, 2u);
  EXPECT_EQ(s[0].last_refusal, "chunk 20: stale");
  EXPECT_NEAR(s[0].rate_hz, 10.0, 1e-6);
  // Window: captures 18.0 .. 14.0 s of chunks 21..40 -> inference stage 20..40 ms.
  EXPECT_EQ(s[0].stages[3].count, 21u);
  EXPECT_NEAR(s[0].stages[3].p50 * 1e3, 30.0, 1e-6);
  EXPECT_NEAR(s[0].stages[3].max * 1e3, 40.0, 1e-6);
}

TEST(Latency, TheReportWritesTheSummaryTheTableAndThePictures) {
  const auto dir = test::temp_dir("latency-report");
  latency::LatencyAccumulator acc;
  for (uint64_t k = 1; k <= 30; ++k)
    acc.add(latency::from_report(report(k, 1.0 + 0.5 * static_cast<double>(k), {2, 0.3, 25, 3, 0.4, 2})));
  const auto files = latency::write_report(dir.string(), acc, "test");
  ASSERT_EQ(files.size(), 4u);
  const std::string md = test::read_file(dir / "latency.md");
  EXPECT_NE(md.find("| end to end | 30 | 32.70 |"), std::string::npos) << md;
  const std::string csv = test::read_file(dir / "latency.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 31);
  for (const auto* png : {"histograms_2.png", "time_series_2.png"}) {
    const auto bytes = test::read_file(dir / png);
    ASSERT_GT(bytes.size(), 1000u) << png;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
  }
}

}  // namespace
