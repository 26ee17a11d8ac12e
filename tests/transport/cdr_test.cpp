// The shared CDR encoding: every type round-trips, bytes match hand-worked XCDR1 layouts, key
// hashes follow the RTPS rule, and damaged payloads are refused with a reason.
#include <gtest/gtest.h>

#include <regex>

#include "aeroact/msg/random_fill.hpp"
#include "aeroact/transport/cdr.hpp"

namespace aeroact {
namespace {

using transport::Bytes;

template <class T>
class EveryType : public ::testing::Test {};
template <class Tuple>
struct ToTypes;
template <class... T>
struct ToTypes<std::tuple<T...>> {
  using type = ::testing::Types<T...>;
};
using AllTypes = ToTypes<msg::AllMessageTypes>::type;
TYPED_TEST_SUITE(EveryType, AllTypes);

TYPED_TEST(EveryType, RoundTripsThroughCdr) {
  msg::RandomSource rng(42);
  for (int i = 0; i < 20; ++i) {
    TypeParam sent;
    msg::fill_random(sent, rng);
    Bytes cdr = transport::serialize(sent);
    ASSERT_GE(cdr.size(), 4u);
    EXPECT_EQ(cdr[0], 0x00);
    EXPECT_EQ(cdr[1], 0x01) << "little-endian plain CDR";
    EXPECT_EQ(cdr.size() % 4, 0u);
    TypeParam received;
    EXPECT_EQ(transport::deserialize(cdr, received), "");
    EXPECT_TRUE(received == sent);
  }
}

TYPED_TEST(EveryType, HasRos2WireTypeName) {
  const auto& name = transport::type_support<TypeParam>().name;
  EXPECT_TRUE(std::regex_match(name, std::regex("[a-z_]+::msg::dds_::[A-Z][A-Za-z0-9]*_"))) << name;
}

TYPED_TEST(EveryType, RefusesEveryTruncation) {
  msg::RandomSource rng(7);
  TypeParam sent;
  msg::fill_random(sent, rng);
  Bytes cdr = transport::serialize(sent);
  const size_t padding = cdr[3] & 3u;
  for (size_t len = 0; len + padding < cdr.size(); ++len) {
    TypeParam out;
    std::span<const uint8_t> cut(cdr.data(), len);
    EXPECT_NE(transport::deserialize(cut, out), "") << "length " << len << " of " << cdr.size();
  }
}

TEST(Cdr, TimeMatchesHandWorkedBytes) {
  builtin_interfaces::msg::Time t;
  t.sec(-2);
  t.nanosec(5);
  Bytes expected = {0x00, 0x01, 0x00, 0x00, 0xfe, 0xff, 0xff, 0xff, 0x05, 0x00, 0x00, 0x00};
  EXPECT_EQ(transport::serialize(t), expected);
}

TEST(Cdr, HeaderStringIsLengthPrefixedNulTerminatedAndPadded) {
  std_msgs::msg::Header h;
  h.stamp().sec(1);
  h.stamp().nanosec(2);
  h.frame_id("ab");
  // sec, nanosec, string length 3 (with NUL), 'a' 'b' NUL, one byte of padding (options = 1).
  Bytes expected = {0x00, 0x01, 0x00, 0x01, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 'a', 'b', 0, 0};
  EXPECT_EQ(transport::serialize(h), expected);
}

TEST(Cdr, DoubleAfterUint32IsAlignedToEightFromPayloadStart) {
  // ControlCommand: Header{Time, string ""}, uint32 vehicle_id, uint64 ... alignment is
  // relative to the end of the encapsulation header (XCDR1 rule).
  aeroact_msgs::msg::ControlCommand c;
  c.vehicle_id(9);
  c.sequence_number(0x0102030405060708ULL);
  Bytes cdr = transport::serialize(c);
  // Time (8) + string length 1 + NUL (5) -> 13, pad to 16, vehicle_id at 16..19, pad to 24,
  // sequence_number at 24..31 (offsets from the payload start, after the 4-byte header).
  ASSERT_GE(cdr.size(), 4u + 32u);
  EXPECT_EQ(cdr[4 + 8], 1);   // string length
  EXPECT_EQ(cdr[4 + 16], 9);  // vehicle_id
  EXPECT_EQ(cdr[4 + 24], 0x08);
  EXPECT_EQ(cdr[4 + 31], 0x01);
}

TEST(Cdr, KeyHashIsBigEndianKeyPaddedToSixteenBytes) {
  aeroact_msgs::msg::Heartbeat hb;
  hb.vehicle_id(0x01020304);
  hb.node_id(7);
  hb.node_name("tracker");
  const auto& ts = transport::type_support<aeroact_msgs::msg::Heartbeat>();
  ASSERT_TRUE(ts.keyed);
  transport::KeyHash key{};
  ASSERT_TRUE(ts.key_hash(transport::serialize(hb), key));
  transport::KeyHash expected = {1, 2, 3, 4, 0, 0, 0, 7, 0, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(key, expected);
  EXPECT_FALSE(transport::type_support<geometry_msgs::msg::PoseStamped>().keyed);
}

TEST(Cdr, RefusesOtherEncapsulations) {
  geometry_msgs::msg::Point p;
  Bytes cdr = transport::serialize(p);
  for (uint8_t kind : {0x02, 0x03, 0x06, 0x07, 0x0a}) {  // PL_CDR, XCDR2 forms
    cdr[1] = kind;
    geometry_msgs::msg::Point out;
    auto error = transport::deserialize(cdr, out);
    EXPECT_NE(error.find("XCDR1"), std::string::npos) << error;
  }
}

TEST(Cdr, RefusesAPayloadOfAnotherType) {
  nav_msgs::msg::Odometry odom;
  msg::RandomSource rng(3);
  msg::fill_random(odom, rng);
  geometry_msgs::msg::Point p;
  auto error = transport::deserialize(transport::serialize(odom), p);
  EXPECT_NE(error.find("left over"), std::string::npos) << error;
}

TEST(Cdr, RefusesAnAbsurdSequenceLengthWithoutAllocatingIt) {
  sensor_msgs::msg::CompressedImage img;
  img.format("jpeg");
  img.data() = {1, 2, 3, 4};
  Bytes cdr = transport::serialize(img);
  // Header(Time 8, frame_id "" 5 -> 13, pad 16), format len 5 "jpeg\0" -> 25, pad 28: data length.
  const size_t length_at = 4 + 28;
  ASSERT_EQ(cdr[length_at], 4);
  cdr[length_at] = 0xf0;
  cdr[length_at + 1] = cdr[length_at + 2] = cdr[length_at + 3] = 0xff;
  sensor_msgs::msg::CompressedImage out;
  EXPECT_NE(transport::deserialize(cdr, out), "");
  EXPECT_LT(out.data().capacity(), 1u << 20);
}

}  // namespace
}  // namespace aeroact
