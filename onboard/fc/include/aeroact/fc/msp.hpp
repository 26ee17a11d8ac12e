#pragma once
// MultiWii Serial Protocol, as Betaflight speaks it on a UART (or its SITL's TCP port):
//   v1: '$' 'M' dir  size:u8  cmd:u8  payload  checksum (XOR of size, cmd and payload)
//   v2: '$' 'X' dir  flags:u8 cmd:u16 size:u16 payload  crc (CRC-8/DVB-S2 of flags..payload)
// dir is '<' to the flight controller, '>' from it, '!' an error reply. Little-endian.
// MspParser takes bytes as they come (partial frames, garbage between frames) and counts what it
// had to drop.
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace aeroact::fc::msp {

enum Command : uint16_t {
  kApiVersion = 1,
  kFcVariant = 2,
  kStatus = 101,
  kRawImu = 102,
  kRc = 105,
  kAttitude = 108,
  kAnalog = 110,
  kSetRawRc = 200,
};

enum class Version { V1, V2 };

struct Frame {
  Version version = Version::V2;
  char direction = '<';  // '<' request / command, '>' reply, '!' error
  uint16_t command = 0;
  uint8_t flags = 0;  // v2 only
  std::vector<uint8_t> payload;
};

uint8_t crc8_dvb_s2(uint8_t crc, uint8_t byte);
uint8_t crc8_dvb_s2(std::span<const uint8_t> bytes);
// Throws std::invalid_argument when the payload does not fit the version (v1: 255 bytes).
std::vector<uint8_t> encode(const Frame& frame);

struct ParserStats {
  uint64_t frames = 0;
  uint64_t bad_checksum = 0;   // frames dropped whole
  uint64_t garbage_bytes = 0;  // bytes outside any frame
  uint64_t oversize = 0;       // a size over the limit: the header is dropped
};

class Parser {
 public:
  using Handler = std::function<void(const Frame&)>;
  explicit Parser(Handler on_frame, size_t max_payload = 1024) : on_frame_(std::move(on_frame)), max_(max_payload) {}
  void feed(std::span<const uint8_t> bytes);
  const ParserStats& stats() const { return stats_; }

 private:
  enum class State { Idle, Start, Direction, Header, Payload, Check };
  void reset();
  Handler on_frame_;
  size_t max_;
  State state_ = State::Idle;
  Frame frame_;
  std::vector<uint8_t> header_;
  size_t size_ = 0;
  size_t pending_ = 0;  // bytes of the frame so far (garbage accounting when it fails)
  ParserStats stats_;
};

// Little-endian payload helpers.
void put_u16(std::vector<uint8_t>& out, uint16_t v);
int16_t get_i16(std::span<const uint8_t> p, size_t at);
uint16_t get_u16(std::span<const uint8_t> p, size_t at);

}  // namespace aeroact::fc::msp
