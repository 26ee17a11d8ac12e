// CRSF RC frames: the tick scale against the CRSF numbers and Betaflight's own decoding, a
// centred frame against its hand-packed bytes, the parser over partial reads, noise and a bad
// CRC.
#include <gtest/gtest.h>

#include <cmath>

#include "aeroact/fc/crsf.hpp"
#include "aeroact/fc/msp.hpp"

namespace {

using namespace aeroact::fc;

TEST(Crsf, TickScale) {
  // CRSF's marks (172 = 988 us, 992 = 1500 us, 1811 = 2012 us) within a tick (Betaflight reads
  // 992 as 1500.8 us, so its 1500 is 991).
  EXPECT_NEAR(crsf::ticks_from_us(988), 172, 1);
  EXPECT_EQ(crsf::ticks_from_us(1500), 991);
  EXPECT_EQ(crsf::ticks_from_us(1501), 992);
  EXPECT_NEAR(crsf::ticks_from_us(2012), 1811, 1);
  EXPECT_EQ(crsf::ticks_from_us(-5000), 0);  // clamped to 11 bits
  EXPECT_EQ(crsf::ticks_from_us(5000), 2047);
  // Betaflight reads a channel as 0.62477120195241 ticks + 881 (rx/crsf.c): within half a tick.
  for (int us = 1000; us <= 2000; ++us) EXPECT_NEAR(0.62477120195241 * crsf::ticks_from_us(us) + 881, us, 0.32) << us;
}

TEST(Crsf, CentredFrameBytes) {
  const std::vector<uint16_t> centred(16, 1501);  // 992 ticks = 0b011'1110'0000 each
  const auto f = crsf::rc_channels_frame(centred);
  ASSERT_EQ(f.size(), 26u);  // address, length, type, 22 payload bytes, CRC
  EXPECT_EQ(f[0], 0xC8);
  EXPECT_EQ(f[1], 24);  // type + payload + CRC
  EXPECT_EQ(f[2], 0x16);
  // Eight 11-bit channels fill 11 bytes, little-endian bit order; 16 channels repeat it.
  const std::vector<uint8_t> eleven{0xE0, 0x03, 0x1F, 0xF8, 0xC0, 0x07, 0x3E, 0xF0, 0x81, 0x0F, 0x7C};
  for (size_t i = 0; i < 22; ++i) EXPECT_EQ(f[3 + i], eleven[i % 11]) << "payload byte " << i;
  EXPECT_EQ(f[25], msp::crc8_dvb_s2(std::span<const uint8_t>(f.data() + 2, 23)));
  // Fewer channels: the rest at the pad value.
  const std::vector<uint16_t> four{1000, 2000, 1500, 1200};
  crsf::Frame parsed;
  crsf::Parser p([&](const crsf::Frame& fr) { parsed = fr; });
  p.feed(crsf::rc_channels_frame(four, 988));
  const auto ch = crsf::rc_channels(parsed);
  ASSERT_TRUE(ch);
  EXPECT_EQ((*ch)[0], crsf::ticks_from_us(1000));
  EXPECT_EQ((*ch)[1], crsf::ticks_from_us(2000));
  EXPECT_EQ((*ch)[3], crsf::ticks_from_us(1200));
  EXPECT_EQ((*ch)[15], crsf::ticks_from_us(988));
}

TEST(Crsf, ParserTakesPartialReadsSkipsNoiseAndDropsBadCrc) {
  std::vector<std::array<uint16_t, 16>> got;
  crsf::Parser p([&](const crsf::Frame& f) {
    if (auto ch = crsf::rc_channels(f)) got.push_back(*ch);
  });
  std::vector<uint16_t> a(16, 1100), b(16, 1900);
  auto fa = crsf::rc_channels_frame(a), fb = crsf::rc_channels_frame(b), bad = fa;
  bad[10] ^= 0x40;                                // a flipped bit: the CRC no longer matches
  std::vector<uint8_t> stream{0x00, 0x13, 0x37};  // noise first
  stream.insert(stream.end(), fa.begin(), fa.end());
  stream.insert(stream.end(), bad.begin(), bad.end());
  stream.insert(stream.end(), fb.begin(), fb.end());
  for (size_t i = 0; i < stream.size(); i += 7)  // in 7-byte reads
    p.feed(std::span<const uint8_t>(stream.data() + i, std::min<size_t>(7, stream.size() - i)));
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0][5], crsf::ticks_from_us(1100));
  EXPECT_EQ(got[1][5], crsf::ticks_from_us(1900));
  EXPECT_EQ(p.bad_crc(), 1u);
  EXPECT_GE(p.skipped_bytes(), 3u);
}

}  // namespace
