// The VRPN codec against hand-worked big-endian bytes, the stream reader on partial reads and a
// lost framing, and the stamp mapping against worked cases.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "aeroact/mocap/vrpn_client.hpp"
#include "aeroact/mocap/vrpn_codec.hpp"

namespace {

using namespace aeroact::mocap;
using Bytes = std::vector<uint8_t>;

TEST(VrpnCodec, CookieIsTheMagicAndTheLoggingModePadded) {
  const auto c = vrpn::cookie(7, 35);
  const std::string text = "vrpn: ver. 07.35  0";
  EXPECT_EQ(std::string(c.begin(), c.begin() + 19), text);
  for (size_t i = 19; i < 24; ++i) EXPECT_EQ(c[i], 0) << i;
  EXPECT_EQ(vrpn::check_cookie(c), (std::pair<int, int>(7, 35)));
  EXPECT_EQ(vrpn::check_cookie(vrpn::cookie(7, 33)).second, 33);  // minor versions interoperate
  EXPECT_THROW(vrpn::check_cookie(vrpn::cookie(6, 0)), vrpn::ProtocolError);
  auto http = vrpn::cookie();
  std::memcpy(http.data(), "HTTP/1.1 400 Bad Reques", 23);
  EXPECT_THROW(vrpn::check_cookie(http), vrpn::ProtocolError);
}

TEST(VrpnCodec, MessagesAreBigEndianAndPaddedToEight) {
  // A sender description of "Ab" from sender 3 at 1.5 s: payload = length 3 (with the NUL), "Ab\0".
  const Bytes payload = vrpn::encode_description("Ab");
  EXPECT_EQ(payload, (Bytes{0, 0, 0, 3, 'A', 'b', 0}));
  const Bytes m = vrpn::encode_message(3, vrpn::kSenderDescription, 1'500'000'000, payload);
  const Bytes expected = {0,    0,    0,    31,                     // 24 + 7 payload bytes
                          0,    0,    0,    1,                      // 1 s
                          0,    0x07, 0xA1, 0x20,                   // 500000 us
                          0,    0,    0,    3,                      // sender
                          0xFF, 0xFF, 0xFF, 0xFF,                   // type -1
                          0,    0,    0,    0,                      // header padding to 24
                          0,    0,    0,    3,    'A', 'b', 0, 0};  // payload padded to 8
  EXPECT_EQ(m, expected);
  // Pos_Quat: sensor, padding, then doubles: 1.0 is 3FF0000000000000.
  vrpn::PosQuat p;
  p.sensor = 2;
  p.position = {1.0, -2.0, 0.5};
  p.orientation = {0, 0, 0, 1};
  const Bytes q = vrpn::encode_pos_quat(p);
  ASSERT_EQ(q.size(), 64u);
  EXPECT_EQ(Bytes(q.begin(), q.begin() + 16), (Bytes{0, 0, 0, 2, 0, 0, 0, 0, 0x3F, 0xF0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(Bytes(q.begin() + 16, q.begin() + 24), (Bytes{0xC0, 0, 0, 0, 0, 0, 0, 0}));  // -2.0
  const auto back = vrpn::decode_pos_quat(q);
  EXPECT_EQ(back.sensor, 2);
  EXPECT_EQ(back.position, p.position);
  EXPECT_EQ(back.orientation, p.orientation);
}

TEST(VrpnCodec, StreamReaderTakesPartialReadsAndRefusesALostFraming) {
  Bytes stream;
  for (int i = 0; i < 3; ++i) {
    vrpn::PosQuat p;
    p.position = {double(i), 0, 0};
    const Bytes m = vrpn::encode_message(1, 7, int64_t{i} * 1'000'000'000, vrpn::encode_pos_quat(p));
    stream.insert(stream.end(), m.begin(), m.end());
  }
  std::vector<vrpn::Message> got;
  vrpn::StreamReader reader;
  for (size_t at = 0; at < stream.size(); at += 5)  // five bytes at a time
    reader.feed(std::span<const uint8_t>(stream.data() + at, std::min<size_t>(5, stream.size() - at)),
                [&](const vrpn::Message& m) { got.push_back(m); });
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[2].header.time_ns, 2'000'000'000);
  EXPECT_EQ(got[2].header.type, 7);
  EXPECT_EQ(vrpn::decode_pos_quat(got[2].payload).position[0], 2.0);

  Bytes garbage = {0, 0, 0, 5};  // a length under the header's
  garbage.resize(24, 0);
  vrpn::StreamReader lost;
  EXPECT_THROW(lost.feed(garbage, [](const vrpn::Message&) {}), vrpn::ProtocolError);
  Bytes huge = {0x7F, 0, 0, 0};
  huge.resize(24, 0);
  EXPECT_THROW(vrpn::StreamReader().feed(huge, [](const vrpn::Message&) {}), vrpn::ProtocolError);
}

TEST(VrpnCodec, ShortOrNonFiniteReportsAreRefused) {
  vrpn::PosQuat p;
  p.orientation[1] = std::nan("");
  EXPECT_THROW(vrpn::decode_pos_quat(vrpn::encode_pos_quat(p)), vrpn::ProtocolError);
  EXPECT_THROW(vrpn::decode_pos_quat(Bytes(40, 0)), vrpn::ProtocolError);
  EXPECT_THROW(vrpn::decode_description(Bytes{0, 0, 0, 9, 'a'}), vrpn::ProtocolError);
}

TEST(VrpnStamps, OffsetModeTakesTheSmallestDelayOfTheWindow) {
  StampMapper m("offset", 1.0, 0.0);
  const int64_t s = 1'000'000'000;  // server clock 100 s behind ours, transit 3, 1, 2 ms
  const int64_t off = 100'000'000'000;
  EXPECT_EQ(m.capture_ns(10 * s, 10 * s + off + 3'000'000), 10 * s + off + 3'000'000);
  EXPECT_EQ(m.capture_ns(10 * s + 10'000'000, 10 * s + 10'000'000 + off + 1'000'000),
            10 * s + 10'000'000 + off + 1'000'000);
  // A slower report is moved by the smallest delay seen: 1 ms, not its own 2 ms.
  EXPECT_EQ(m.capture_ns(10 * s + 20'000'000, 10 * s + 20'000'000 + off + 2'000'000),
            10 * s + 20'000'000 + off + 1'000'000);
  // After the window the 1 ms sample is forgotten.
  const int64_t later = 12 * s;
  EXPECT_EQ(m.capture_ns(later, later + off + 4'000'000), later + off + 4'000'000);
  EXPECT_EQ(StampMapper("server", 1, 0).capture_ns(5, 900), 5);
  EXPECT_EQ(StampMapper("arrival", 1, 0.002).capture_ns(5, 10'000'000), 8'000'000);
}

}  // namespace
