#pragma once
// VRPN's TCP protocol, as far as a tracker client needs it (Motive and Vicon Tracker both serve
// it; this covers Vicon without its SDK). Each side first sends a 24-byte cookie
// ("vrpn: ver. 07.35  0", NUL-padded; majors must match). Then messages, all big-endian and
// 8-byte aligned: a header of five int32 (length = 24 + payload bytes, time s, time us, sender
// id, type id) padded to 24, then the payload padded to a multiple of 8. Senders and types are
// numbered by each side and announced by description messages (type -1 / -2: the id in the
// sender field, a length-prefixed name); a server sends a message only for the sender and type
// names its peer announced back. "vrpn_Tracker Pos_Quat": int32 sensor, 4 bytes padding,
// 3 doubles position, 4 doubles quaternion (x, y, z, w).
#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace aeroact::mocap::vrpn {

constexpr uint16_t kDefaultPort = 3883;
constexpr size_t kCookieSize = 24;
constexpr size_t kHeaderSize = 24;
constexpr int32_t kSenderDescription = -1, kTypeDescription = -2, kUdpDescription = -3, kLogDescription = -4,
                  kDisconnectMessage = -5;
constexpr const char* kPosQuatType = "vrpn_Tracker Pos_Quat";
constexpr const char* kControlSender = "VRPN Control";
constexpr int kMajorVersion = 7;

struct ProtocolError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::array<uint8_t, kCookieSize> cookie(int major = kMajorVersion, int minor = 35);
// The peer's version; throws ProtocolError on anything but a VRPN 7.x cookie.
std::pair<int, int> check_cookie(std::span<const uint8_t> bytes);

struct Header {
  uint32_t length = 0;  // header (24) + payload bytes (unpadded)
  int64_t time_ns = 0;  // the sender's clock
  int32_t sender = 0, type = 0;
  size_t payload_bytes() const { return length - kHeaderSize; }
};

struct Message {
  Header header;
  std::vector<uint8_t> payload;  // unpadded
};

std::vector<uint8_t> encode_message(int32_t sender, int32_t type, int64_t time_ns, std::span<const uint8_t> payload);
std::vector<uint8_t> encode_description(const std::string& name);  // a description's payload
std::string decode_description(std::span<const uint8_t> payload);

struct PosQuat {
  int32_t sensor = 0;
  std::array<double, 3> position{};
  std::array<double, 4> orientation{0, 0, 0, 1};  // x, y, z, w
};
std::vector<uint8_t> encode_pos_quat(const PosQuat& p);
PosQuat decode_pos_quat(std::span<const uint8_t> payload);  // ProtocolError when short or non-finite

// Cuts a TCP byte stream into messages (partial reads welcome). A length that cannot be
// (under 24, or over `max_message`) loses the framing: ProtocolError, the connection must go.
class StreamReader {
 public:
  explicit StreamReader(size_t max_message = 1 << 20) : max_(max_message) {}
  void feed(std::span<const uint8_t> bytes, const std::function<void(const Message&)>& on_message);

 private:
  size_t max_;
  std::vector<uint8_t> buffer_;
};

}  // namespace aeroact::mocap::vrpn
