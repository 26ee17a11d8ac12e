// The link delay line against its definition: holds uniform in delay x [1 - j, 1 + j] (mean,
// bounds and quantiles of the uniform distribution), packets leave by release time, ties in
// arrival order, nothing lost on shutdown.
#include <gtest/gtest.h>

#include <algorithm>

#include "aeroact/impair/delay_line.hpp"

namespace {

using aeroact::impair::DelayLine;

TEST(DelayLine, HoldsAreUniformAroundTheDelay) {
  DelayLine line(0.030, 0.3, 7);
  const int n = 20000;
  // One packet every 0.1 ms, released as they fall due.
  int64_t t = 0;
  std::vector<uint32_t> out;
  for (int i = 0; i < n; ++i, t += 100'000) {
    line.push(static_cast<uint32_t>(i), t);
    for (auto id : line.pop_due(t)) out.push_back(id);
  }
  for (; line.held() > 0; t += 100'000)
    for (auto id : line.pop_due(t)) out.push_back(id);
  ASSERT_EQ(out.size(), static_cast<size_t>(n));
  EXPECT_EQ(line.held(), 0u);
  // Released when popped: the holds are the drawn ones rounded up to the 0.1 ms pop grid.
  EXPECT_NEAR(line.hold_quantile(0.0), 0.021, 0.0002);
  EXPECT_NEAR(line.hold_quantile(0.99), 0.021 + 0.99 * 0.018, 0.0005);
  EXPECT_NEAR(line.hold_quantile(0.5), 0.030, 0.0005);
  EXPECT_NEAR(line.hold_quantile(0.1), 0.021 + 0.1 * 0.018, 0.0005);
  // They overtake one another: the output is not the input order, but every id is there once.
  EXPECT_FALSE(std::is_sorted(out.begin(), out.end()));
  std::sort(out.begin(), out.end());
  for (int i = 0; i < n; ++i) ASSERT_EQ(out[i], static_cast<uint32_t>(i));
}

TEST(DelayLine, WithoutJitterPacketsKeepTheirOrderAndExactHold) {
  DelayLine line(0.1, 0.0, 1);
  line.push(1, 0);
  line.push(2, 0);
  line.push(3, 50'000'000);
  EXPECT_EQ(line.next_release_ns(), 100'000'000);
  EXPECT_TRUE(line.pop_due(99'999'999).empty());
  EXPECT_EQ(line.pop_due(100'000'000), (std::vector<uint32_t>{1, 2}));
  EXPECT_EQ(line.next_release_ns(), 150'000'000);
  EXPECT_EQ(line.pop_due(150'000'000), (std::vector<uint32_t>{3}));
  EXPECT_EQ(line.next_release_ns(), -1);
  EXPECT_DOUBLE_EQ(line.hold_mean(), 0.1);
}

TEST(DelayLine, ShutdownLetsEverythingHeldThroughAndBadSettingsAreRefused) {
  DelayLine line(1.0, 0.3, 1);
  for (uint32_t i = 0; i < 5; ++i) line.push(i, 0);
  EXPECT_EQ(line.pop_all().size(), 5u);
  EXPECT_EQ(line.held(), 0u);
  EXPECT_EQ(line.released(), 0u);  // cut short: not counted as holds
  EXPECT_THROW(DelayLine(-0.01, 0.3, 1), std::invalid_argument);
  EXPECT_THROW(DelayLine(0.01, 1.5, 1), std::invalid_argument);
}

}  // namespace
