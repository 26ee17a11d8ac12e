// The server-clock mapping against hand-worked exchanges, and the Y-up -> Z-up conversion
// against rotations worked by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "aeroact/mocap/axes.hpp"
#include "aeroact/mocap/server_clock.hpp"

namespace {

using namespace aeroact::mocap;

constexpr uint64_t kHz = 3'312'787;  // Motive 2.1's clock (the golden SERVERINFO)

TEST(ServerClock, TicksToNanosecondsIsExactAndDoesNotOverflow) {
  ServerClock c(kHz);
  EXPECT_EQ(c.ticks_to_ns(kHz), 1'000'000'000);
  // kHz / 2 = 1656393 ticks = 499999849.07 ns: truncated, not rounded.
  EXPECT_EQ(c.ticks_to_ns(kHz * 3 + kHz / 2), 3'499'999'849);
  // A year of ticks: ticks * 1e9 would overflow 64 bits, the split does not.
  const uint64_t year = kHz * 365ULL * 86400ULL;
  EXPECT_EQ(c.ticks_to_ns(year), 365LL * 86400LL * 1'000'000'000LL);
}

TEST(ServerClock, SymmetricExchangeGivesTheOffset) {
  ServerClock c(kHz);
  EXPECT_FALSE(c.synced());
  // The server's clock reads 100 s when ours reads 1000.002 s (the midpoint of 1000..1000.004).
  ASSERT_TRUE(c.add_exchange(1'000'000'000'000, 1'000'004'000'000, 100 * kHz));
  ASSERT_TRUE(c.synced());
  EXPECT_EQ(*c.offset_ns(), 900'002'000'000);
  EXPECT_EQ(*c.to_local_ns(101 * kHz), 1'001'002'000'000);
  EXPECT_EQ(*c.round_trip_ns(), 4'000'000);
}

TEST(ServerClock, TheSmallestRoundTripWinsAndSlowOnesAreRefused) {
  ServerClock c(kHz, 4, 20'000'000);
  const int64_t offset = 5'000'000'000;  // ours - server's, true
  // Server time at our time t is t - offset. An exchange leaving at t with outbound delay a and
  // return delay b: the server stamps at t + a, we receive at t + a + b.
  auto exchange = [&](int64_t t, int64_t a, int64_t b) {
    const uint64_t ticks = static_cast<uint64_t>(t + a - offset) * kHz / 1'000'000'000ULL;
    return c.add_exchange(t, t + a + b, ticks);
  };
  const int64_t t0 = 10'000'000'000;
  ASSERT_TRUE(exchange(t0, 6'000'000, 1'000'000));  // asymmetric: error (a - b) / 2 = 2.5 ms
  EXPECT_NEAR(static_cast<double>(*c.offset_ns() - offset), -2.5e6, 1e3);
  ASSERT_TRUE(exchange(t0 + 500'000'000, 300'000, 300'000));  // fast and symmetric: within a tick
  EXPECT_NEAR(static_cast<double>(*c.offset_ns() - offset), 0, 1e3);
  ASSERT_TRUE(exchange(t0 + 1'000'000'000, 9'000'000, 200'000));  // slower: not chosen
  EXPECT_NEAR(static_cast<double>(*c.offset_ns() - offset), 0, 1e3);
  EXPECT_FALSE(exchange(t0 + 1'500'000'000, 15'000'000, 15'000'000));  // 30 ms round trip: refused
  EXPECT_FALSE(c.add_exchange(t0, t0 - 1, 0));                         // received before sent
  c.reset();
  EXPECT_FALSE(c.synced());
  ServerClock no_frequency;
  EXPECT_FALSE(no_frequency.add_exchange(0, 1000, 5));
}

TEST(Axes, MotiveYUpBecomesZUp) {
  const Eigen::Quaterniond identity = Eigen::Quaterniond::Identity();
  // One metre up in Motive (y) is one metre up here (z); Motive's +z points to -y here.
  const auto up = to_z_up({0, 1, 0}, identity, UpAxis::Y);
  EXPECT_TRUE(up.position.isApprox(Eigen::Vector3d(0, 0, 1), 1e-12));
  EXPECT_TRUE(to_z_up({0, 0, 1}, identity, UpAxis::Y).position.isApprox(Eigen::Vector3d(0, -1, 0), 1e-12));
  EXPECT_TRUE(to_z_up({2, 0, 0}, identity, UpAxis::Y).position.isApprox(Eigen::Vector3d(2, 0, 0), 1e-12));
  // A body as created (axes along the world's) stays level and facing x.
  EXPECT_TRUE(up.orientation.isApprox(identity, 1e-12));
  // A yaw about Motive's up axis is the same yaw about ours.
  for (double yaw : {0.3, -1.2, 2.9}) {
    const Eigen::Quaterniond motive(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()));
    const Eigen::Quaterniond ours(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
    EXPECT_TRUE(to_z_up({0, 0, 0}, motive, UpAxis::Y).orientation.isApprox(ours, 1e-12)) << yaw;
  }
  // -0.4 rad about Motive's z (our -y) is +0.4 about our y: the nose goes down.
  const Eigen::Quaterniond pitch(Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitZ()));
  const auto p = to_z_up({0, 0, 0}, pitch, UpAxis::Y);
  const Eigen::Vector3d forward = p.orientation * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(forward.z(), std::sin(-0.4), 1e-12);
  // Z-up streams pass through, normalised.
  const Eigen::Quaterniond q(2, 0, 0, 0);
  EXPECT_TRUE(to_z_up({1, 2, 3}, q, UpAxis::Z).orientation.isApprox(identity, 1e-12));
  EXPECT_THROW(parse_up_axis("x"), std::invalid_argument);
}

}  // namespace
