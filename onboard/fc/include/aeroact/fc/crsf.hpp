#pragma once
// CRSF (Crossfire / ExpressLRS) RC frames: the alternative to MSP_SET_RAW_RC when the computer
// feeds the FC's serial receiver input (Betaflight serialrx_provider = CRSF, 420000 baud). A
// frame is [address 0xC8][length][type][payload][CRC-8/DVB-S2 over type and payload]; RC
// channels are type 0x16, 16 channels of 11 bits packed little-endian (22 bytes), in CRSF ticks
// (about 172 = 988 us, 992 = 1500 us, 1811 = 2012 us): the scale is Betaflight's reading,
// us = ticks * 1024 / 1639 + 881, inverted, so Betaflight reads each value back within 0.32 us.
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

namespace aeroact::fc::crsf {

inline constexpr uint8_t kAddressFlightController = 0xC8;
inline constexpr uint8_t kTypeRcChannels = 0x16;
inline constexpr int kChannels = 16;

uint16_t ticks_from_us(double us);  // clamped to the 11 bits
double us_from_ticks(uint16_t ticks);

// Channels (us) as one RC-channels frame; channels past the given ones go out at `pad_us`.
std::vector<uint8_t> rc_channels_frame(std::span<const uint16_t> us, uint16_t pad_us = 1500);

struct Frame {
  uint8_t address = 0;
  uint8_t type = 0;
  std::vector<uint8_t> payload;
};
// The 16 channels (ticks) of an RC-channels frame's payload; nullopt if it is not one.
std::optional<std::array<uint16_t, kChannels>> rc_channels(const Frame& f);

// Frames from a byte stream (partial reads, noise between frames); bad CRCs are dropped, counted.
class Parser {
 public:
  explicit Parser(std::function<void(const Frame&)> on_frame) : on_frame_(std::move(on_frame)) {}
  void feed(std::span<const uint8_t> bytes);
  uint64_t frames() const { return frames_; }
  uint64_t bad_crc() const { return bad_crc_; }
  uint64_t skipped_bytes() const { return skipped_; }

 private:
  std::function<void(const Frame&)> on_frame_;
  std::vector<uint8_t> buffer_;
  uint64_t frames_ = 0, bad_crc_ = 0, skipped_ = 0;
};

}  // namespace aeroact::fc::crsf
