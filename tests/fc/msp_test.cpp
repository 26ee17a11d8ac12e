// The MSP codec against hand-worked frames and the CRC catalogue's check value, the parser on
// partial reads, garbage and bad checksums; the thrust and rate maps against their formulas;
// the command guard's refusals.
#include <gtest/gtest.h>

#include <cmath>

#include "aeroact/fc/betaflight.hpp"
#include "aeroact/fc/command_guard.hpp"
#include "aeroact/fc/msp.hpp"
#include "aeroact/fc/thrust_map.hpp"
#include "aeroact/time/time.hpp"

namespace {

using namespace aeroact;
using namespace aeroact::fc;
using Bytes = std::vector<uint8_t>;

TEST(Msp, Crc8DvbS2MatchesTheCatalogueCheckValue) {
  const std::string check = "123456789";  // CRC-8/DVB-S2: poly 0xD5, init 0, not reflected
  EXPECT_EQ(msp::crc8_dvb_s2(Bytes(check.begin(), check.end())), 0xBC);
}

TEST(Msp, EncodesHandWorkedFrames) {
  // v1 request: '$' 'M' '<' size 0, cmd 108, checksum 0 ^ 108.
  EXPECT_EQ(msp::encode({msp::Version::V1, '<', msp::kAttitude, 0, {}}), (Bytes{'$', 'M', '<', 0x00, 0x6C, 0x6C}));
  // v1 SET_RAW_RC of 1500, 1500, 1000, 1500 us: checksum 0x08 ^ 0xC8 ^ payload bytes = 0xF2.
  EXPECT_EQ(msp::encode({msp::Version::V1, '<', msp::kSetRawRc, 0, {0xDC, 0x05, 0xDC, 0x05, 0xE8, 0x03, 0xDC, 0x05}}),
            (Bytes{'$', 'M', '<', 0x08, 0xC8, 0xDC, 0x05, 0xDC, 0x05, 0xE8, 0x03, 0xDC, 0x05, 0xF2}));
  // v2 request: flags 0, cmd 108 (LE u16), size 0 (LE u16), CRC-8/DVB-S2 of those 5 bytes,
  // worked bit by bit: 0x6C -> 0xEE, then three zero bytes -> 0x7E, 0xC3, 0xD8.
  EXPECT_EQ(msp::encode({msp::Version::V2, '<', msp::kAttitude, 0, {}}),
            (Bytes{'$', 'X', '<', 0x00, 0x6C, 0x00, 0x00, 0x00, 0xD8}));
  EXPECT_THROW(msp::encode({msp::Version::V1, '<', 300, 0, {}}), std::invalid_argument);
}

TEST(Msp, ParserTakesPartialReadsSkipsGarbageAndDropsBadChecksums) {
  std::vector<msp::Frame> got;
  msp::Parser parser([&](const msp::Frame& f) { got.push_back(f); });
  const Bytes a = msp::encode({msp::Version::V2, '>', msp::kRawImu, 0, {1, 2, 3, 4, 5, 6}});
  const Bytes b = msp::encode({msp::Version::V1, '>', msp::kAnalog, 0, {160, 0, 1}});
  Bytes bad = msp::encode({msp::Version::V2, '>', msp::kAttitude, 0, {9, 9}});
  bad.back() ^= 0x5A;
  Bytes bad_v1 = msp::encode({msp::Version::V1, '>', msp::kAttitude, 0, {7}});
  bad_v1.back() ^= 0x01;
  Bytes stream = {'x', '$', 'q', 0x00};  // 4 garbage bytes (a '$' not followed by M or X among them)
  stream.insert(stream.end(), a.begin(), a.end());
  stream.insert(stream.end(), bad.begin(), bad.end());
  stream.insert(stream.end(), {'$', '$'});  // a repeated start: the first '$' is garbage
  stream.insert(stream.end(), b.begin() + 1, b.end());
  stream.insert(stream.end(), bad_v1.begin(), bad_v1.end());
  stream.insert(stream.end(), a.begin(), a.end());
  for (uint8_t byte : stream) parser.feed(std::span<const uint8_t>(&byte, 1));  // one byte at a time
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].command, msp::kRawImu);
  EXPECT_EQ(got[0].payload, (Bytes{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(got[0].version, msp::Version::V2);
  EXPECT_EQ(got[1].command, msp::kAnalog);
  EXPECT_EQ(got[1].version, msp::Version::V1);
  EXPECT_EQ(got[2].payload, got[0].payload);
  EXPECT_EQ(parser.stats().bad_checksum, 2u);
  EXPECT_EQ(parser.stats().garbage_bytes, 5u);
  EXPECT_EQ(parser.stats().frames, 3u);
}

TEST(Msp, OversizeFramesAreDropped) {
  int got = 0;
  msp::Parser parser([&](const msp::Frame&) { ++got; }, 64);
  Bytes big = msp::encode({msp::Version::V2, '>', msp::kRc, 0, Bytes(100, 7)});
  const Bytes small = msp::encode({msp::Version::V2, '>', msp::kRc, 0, Bytes(10, 7)});
  parser.feed(big);
  parser.feed(small);
  EXPECT_EQ(parser.stats().oversize, 1u);
  EXPECT_EQ(got, 1);  // the small frame after the dropped header and its payload
}

TEST(ThrustMap, FollowsTheSquareLawFromTheHoverCalibration) {
  ThrustMapSettings s;
  s.hover_throttle = 0.4, s.reference_voltage_v = 16.0, s.min_voltage_v = 12.0, s.max_throttle = 0.9;
  const double weight = 0.6 * 9.81;
  const ThrustMap m(s, weight);
  EXPECT_NEAR(m.throttle(weight), 0.4, 1e-12);
  EXPECT_NEAR(m.throttle(2 * weight), 0.4 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(m.thrust(0.4), weight, 1e-12);
  EXPECT_NEAR(m.throttle(0.25 * weight), 0.2, 1e-12);
  // A pack at 90 % of the reference voltage gives (0.9)^2 of the thrust: throttle / 0.9.
  EXPECT_NEAR(m.throttle(weight, 14.4), 0.4 / 0.9, 1e-12);
  EXPECT_NEAR(m.throttle(weight, 8.0), 0.4 / 0.75, 1e-12);  // below min_voltage_v: as at 12 V
  EXPECT_EQ(m.throttle(100 * weight), 0.9);
  EXPECT_EQ(m.throttle(-1), 0.0);
  EXPECT_EQ(m.throttle(NAN), 0.0);
  s.voltage_compensation = false;
  EXPECT_NEAR(ThrustMap(s, weight).throttle(weight, 14.4), 0.4, 1e-12);
}

TEST(BetaflightRc, MapsRatesAndThrottleToSticksByTheFormula) {
  BetaflightRcSettings s;  // AETR, 8 channels, AUX1 arms, 670/670/400 deg/s
  const BetaflightRc rc(s);
  const double d = M_PI / 180;
  // Roll right half stick, nose up a quarter (FLU wy < 0 raises the nose: pitch stick back),
  // yaw left 10 % (FLU wz > 0 is counter-clockwise: yaw stick left).
  const auto ch = rc.fly({0.5 * 670 * d, -0.25 * 670 * d, 0.1 * 400 * d}, 0.35);
  ASSERT_EQ(ch.size(), 8u);
  EXPECT_EQ(ch[0], 1750);  // A
  EXPECT_EQ(ch[1], 1375);  // E
  EXPECT_EQ(ch[2], 1350);  // T: 1000 + 0.35 * 1000
  EXPECT_EQ(ch[3], 1450);  // R
  EXPECT_EQ(ch[4], 1900);  // AUX1: armed
  EXPECT_EQ(ch[5], 1500);
  // Saturation and the failsafe frame.
  const auto full = rc.fly({100, -100, 100}, 2.0);
  EXPECT_EQ(full[0], 2000);
  EXPECT_EQ(full[1], 1000);
  EXPECT_EQ(full[2], 2000);
  EXPECT_EQ(full[3], 1000);
  const auto off = rc.disarmed();
  EXPECT_EQ(off[2], 1000);
  EXPECT_EQ(off[4], 1000);
  EXPECT_EQ(off[0], 1500);
  // decode() inverts fly() to the microsecond's resolution.
  const Vec3 w(1.1, -2.3, 0.7);
  const auto back = rc.decode(rc.fly(w, 0.5));
  EXPECT_LT((back.body_rates - w).norm(), 3 * 670 * d / 1000);
  EXPECT_NEAR(back.throttle, 0.5, 1e-3);
  EXPECT_TRUE(back.armed);
  EXPECT_FALSE(rc.decode(off).armed);
}

TEST(BetaflightRc, OtherChannelMapsAndBadOnes) {
  BetaflightRcSettings s;
  s.channel_map = "TAER";
  s.arm_channel = 6;
  const auto ch = BetaflightRc(s).fly({0, 0, 0}, 0.0);
  EXPECT_EQ(ch[0], 1000);  // T first
  EXPECT_EQ(ch[5], 1900);
  EXPECT_EQ(ch[4], 1500);
  for (const char* bad : {"AETT", "AET", "AETRX", "aetr"}) {
    s.channel_map = bad;
    EXPECT_THROW(BetaflightRc{s}, std::invalid_argument) << bad;
  }
  s.channel_map = "AETR";
  s.arm_channel = 9;  // beyond 8 channels
  EXPECT_THROW(BetaflightRc{s}, std::invalid_argument);
  s.arm_channel = 5;
  EXPECT_EQ(BetaflightRc(s).failsafe(), BetaflightRc(s).disarmed());  // no FAILSAFE switch: disarm
  s.failsafe_channel = 6;
  const auto fs = BetaflightRc(s).failsafe();
  EXPECT_EQ(fs[5], 1900);      // the switch on
  EXPECT_EQ(fs[4], 1900);      // still armed
  EXPECT_EQ(fs[2], 1000);      // throttle low: Betaflight's procedure sets its own
  for (int bad : {3, 5, 9}) {  // a stick channel, the arm switch, beyond the channels
    s.failsafe_channel = bad;
    EXPECT_THROW(BetaflightRc{s}, std::invalid_argument) << bad;
  }
}

aeroact_msgs::msg::ControlCommand command(uint64_t seq, int64_t stamp_ns, double thrust = 5.0, uint32_t vehicle = 0) {
  aeroact_msgs::msg::ControlCommand c;
  c.sequence_number(seq);
  c.header().stamp(time::from_ns(stamp_ns));
  c.collective_thrust_n(thrust);
  c.vehicle_id(vehicle);
  c.arm(true);
  return c;
}

TEST(CommandGuard, RefusesWhatMustNotFlyAndGoesStale) {
  using Clock = CommandGuard::Clock;
  CommandGuard g(0, 0.03, 0.1, 0.05);
  const int64_t now = 1'000'000'000'000;
  const auto t0 = Clock::now();
  EXPECT_FALSE(g.current(t0));
  EXPECT_FALSE(g.offer(command(1, now), now, t0));
  ASSERT_TRUE(g.current(t0 + std::chrono::milliseconds(10)));
  EXPECT_EQ(g.current(t0)->sequence, 1u);
  EXPECT_EQ(g.offer(command(2, now, NAN), now, t0), Refusal::NonFinite);
  EXPECT_EQ(g.offer(command(1, now), now, t0), Refusal::Replay);
  EXPECT_EQ(g.offer(command(3, now - 200'000'000), now, t0), Refusal::Stale);
  EXPECT_EQ(g.offer(command(3, now + 60'000'000), now, t0), Refusal::Future);
  EXPECT_EQ(g.offer(command(3, now, 5.0, 7), now, t0), Refusal::WrongVehicle);
  EXPECT_FALSE(g.offer(command(3, now), now, t0 + std::chrono::milliseconds(5)));
  // Stale 30 ms after the last accepted one arrived.
  EXPECT_TRUE(g.current(t0 + std::chrono::milliseconds(34)));
  EXPECT_FALSE(g.current(t0 + std::chrono::milliseconds(36)));
  // After a stale gap a restarted publisher may start its sequence again.
  EXPECT_FALSE(g.offer(command(1, now), now, t0 + std::chrono::milliseconds(100)));
  EXPECT_EQ(g.accepted(), 3u);
  EXPECT_EQ(g.refused()[static_cast<size_t>(Refusal::Replay)], 1u);
  // The log line: the first three refusals of a reason, then every 100th.
  EXPECT_EQ(g.report(Refusal::Replay, 9).value_or(""), "fc/command 9 refused: sequence not increasing (1 so far)");
  for (int i = 2; i <= 100; ++i) {
    g.offer(command(1, now), now, t0 + std::chrono::milliseconds(100));
    EXPECT_EQ(g.report(Refusal::Replay, 1).has_value(), i <= 3 || i == 100) << i;
  }
}

}  // namespace
