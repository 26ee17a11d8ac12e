#include "aeroact/fc/crsf.hpp"

#include <algorithm>
#include <cmath>

#include "aeroact/fc/msp.hpp"

namespace aeroact::fc::crsf {
namespace {

constexpr int kMaxFrame = 64;  // CRSF: at most 64 bytes in all

bool is_address(uint8_t b) {
  return b == kAddressFlightController || b == 0xEA || b == 0xEE || b == 0xEC;  // FC, radio, TX module, RX
}

}  // namespace

// Betaflight's reading (rx/crsf.c: 0.62477120195241 ticks + 881), inverted.
uint16_t ticks_from_us(double us) {
  const double ticks = std::round((us - 881.0) * 1639.0 / 1024.0);
  return static_cast<uint16_t>(std::clamp(ticks, 0.0, 2047.0));
}

double us_from_ticks(uint16_t ticks) {
  return static_cast<double>(ticks) * 1024.0 / 1639.0 + 881.0;
}

std::vector<uint8_t> rc_channels_frame(std::span<const uint16_t> us, uint16_t pad_us) {
  std::vector<uint8_t> payload(22, 0);
  // 16 x 11 bits, little-endian bit order: channel i starts at bit 11 i.
  for (int i = 0; i < kChannels; ++i) {
    const uint32_t v = ticks_from_us(i < static_cast<int>(us.size()) ? us[i] : pad_us);
    const int bit = 11 * i;
    for (int b = 0; b < 11; ++b)
      if (v & (1u << b)) payload[(bit + b) / 8] |= static_cast<uint8_t>(1u << ((bit + b) % 8));
  }
  std::vector<uint8_t> frame(payload.size() + 4);
  frame[0] = kAddressFlightController;
  frame[1] = static_cast<uint8_t>(payload.size() + 2);  // type, payload, CRC
  frame[2] = kTypeRcChannels;
  std::copy(payload.begin(), payload.end(), frame.begin() + 3);
  frame.back() = msp::crc8_dvb_s2(std::span<const uint8_t>(frame.data() + 2, payload.size() + 1));
  return frame;
}

std::optional<std::array<uint16_t, kChannels>> rc_channels(const Frame& f) {
  if (f.type != kTypeRcChannels || f.payload.size() != 22) return std::nullopt;
  std::array<uint16_t, kChannels> out{};
  for (int i = 0; i < kChannels; ++i) {
    uint16_t v = 0;
    for (int b = 0; b < 11; ++b) {
      const int bit = 11 * i + b;
      if (f.payload[bit / 8] & (1u << (bit % 8))) v = static_cast<uint16_t>(v | (1u << b));
    }
    out[static_cast<size_t>(i)] = v;
  }
  return out;
}

void Parser::feed(std::span<const uint8_t> bytes) {
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
  size_t at = 0;
  while (buffer_.size() - at >= 2) {
    const uint8_t len = buffer_[at + 1];
    if (!is_address(buffer_[at]) || len < 2 || len > kMaxFrame - 2) {
      ++at, ++skipped_;  // resynchronise on the next address byte
      continue;
    }
    if (buffer_.size() - at < size_t{2} + len) break;                        // the rest of the frame is still coming
    const std::span<const uint8_t> body(buffer_.data() + at + 2, len - 1u);  // type + payload
    if (msp::crc8_dvb_s2(body) != buffer_[at + 1 + len]) {
      ++bad_crc_, ++at, ++skipped_;
      continue;
    }
    Frame f{buffer_[at], body[0], std::vector<uint8_t>(body.begin() + 1, body.end())};
    at += size_t{2} + len;
    ++frames_;
    on_frame_(f);
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(at));
}

}  // namespace aeroact::fc::crsf
