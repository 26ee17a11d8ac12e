#pragma once
// OptiTrack NatNet, the wire format of Motive's streaming (no SDK): the packets a client sends
// and receives, for NatNet 2.x to 4.1, whose frame layout depends on the version the server
// announces in SERVERINFO. Every packet starts with a little-endian uint16 message id and a
// uint16 payload size. Decoding refuses a malformed packet with a DecodeError whose Reason the
// client counts; encoding (the server side) exists for the fake Motive of the tests and the
// simulator's NatNet adapter, and writes the same layouts the decoder reads.
#include <array>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace aeroact::mocap::natnet {

enum MessageId : uint16_t {
  kConnect = 0,
  kServerInfo = 1,
  kRequest = 2,
  kResponse = 3,
  kRequestModelDef = 4,
  kModelDef = 5,
  kRequestFrameOfData = 6,
  kFrameOfData = 7,
  kMessageString = 8,
  kDisconnect = 9,
  kKeepAlive = 10,
  kEchoRequest = 12,
  kEchoResponse = 13,
  kUnrecognizedRequest = 100,
};

constexpr uint16_t kDefaultCommandPort = 1510;
constexpr uint16_t kDefaultDataPort = 1511;
constexpr const char* kDefaultMulticastGroup = "239.255.42.99";

struct Version {
  int major = 0, minor = 0, build = 0, revision = 0;
  bool at_least(int maj, int min) const { return major > maj || (major == maj && minor >= min); }
  std::string to_string() const;
  bool operator==(const Version&) const = default;
};
// "3.0", "4.1.0.0": throws std::invalid_argument naming the text.
Version parse_version(const std::string& text);
// The layouts this codec knows: 2.0 .. 4.1.
bool is_supported(const Version& v);

enum class Reason { Truncated, SizeMismatch, WrongMessage, BadCount, NonFinite, UnsupportedVersion };
const char* to_string(Reason r);
constexpr int kReasonCount = 6;

struct DecodeError : std::runtime_error {
  DecodeError(Reason r, const std::string& what) : std::runtime_error(what), reason(r) {}
  Reason reason;
};

using Position = std::array<float, 3>;

struct ServerInfo {
  std::string app_name;
  Version app_version;
  Version natnet_version;
  // NatNet 3.0+: the server's high-resolution clock (frame stamps count its ticks) and where
  // it streams.
  bool has_connection_info = false;
  uint64_t clock_frequency_hz = 0;
  uint16_t data_port = 0;
  bool multicast = false;
  std::string multicast_group;
};

struct RigidBodyDescription {
  std::string name;
  int32_t id = 0;
  int32_t parent_id = -1;
  Position offset{};
  std::vector<Position> markers;  // 3.0+
};

struct ModelDefinitions {
  std::vector<RigidBodyDescription> rigid_bodies;
  std::vector<std::string> marker_sets;
  int skipped = 0;  // descriptions of kinds the client has no use for (skeletons, devices...)
};

struct RigidBody {
  int32_t id = 0;
  Position position{};
  std::array<float, 4> orientation{0, 0, 0, 1};  // x, y, z, w (NatNet's order)
  float mean_error = 0;                          // m, mean marker error
  bool tracking_valid = true;                    // 2.6+: params bit 0
  std::vector<Position> markers;                 // 2.x only: the rigid body's markers
};

struct LabeledMarker {
  int32_t id = 0;  // model id << 16 | marker id
  Position position{};
  float size = 0;
  int16_t params = 0;  // bit 0 occluded, 1 point-cloud solved, 2 model solved
  float residual = 0;  // 3.0+
  int model_id() const { return id >> 16; }
  int marker_id() const { return id & 0xffff; }
};

struct Frame {
  int32_t frame_number = 0;
  std::vector<Position> other_markers;
  std::vector<RigidBody> rigid_bodies;
  std::vector<LabeledMarker> labeled_markers;
  int skeletons = 0, assets = 0, force_plates = 0, devices = 0;  // counted, not kept
  float latency_s = 0;                                           // 2.x only
  uint32_t timecode = 0, timecode_subframe = 0;
  double timestamp_s = 0;  // Motive's frame time, s since it started
  // 3.0+: server clock ticks (ServerInfo::clock_frequency_hz) at the cameras' mid-exposure,
  // when the camera data reached Motive, and when this packet was sent.
  bool has_tick_stamps = false;
  uint64_t mid_exposure_ticks = 0, data_received_ticks = 0, transmit_ticks = 0;
  uint32_t precision_seconds = 0, precision_fraction = 0;  // 4.1+
  int16_t params = 0;                                      // bit 0 recording, bit 1 models changed
};

struct EchoResponse {
  uint64_t request_stamp = 0;  // what the client sent, back
  uint64_t server_ticks = 0;   // the server's clock when it answered
};

// The message id of a packet (throws Truncated/SizeMismatch when the header does not fit).
MessageId message_id(std::span<const uint8_t> packet);

ServerInfo decode_server_info(std::span<const uint8_t> packet);
ModelDefinitions decode_model_definitions(std::span<const uint8_t> packet, const Version& v);
Frame decode_frame(std::span<const uint8_t> packet, const Version& v);
EchoResponse decode_echo_response(std::span<const uint8_t> packet);
uint64_t decode_echo_request(std::span<const uint8_t> packet);

// Client side.
std::vector<uint8_t> encode_connect(const std::string& client_name, const Version& natnet);
std::vector<uint8_t> encode_request(MessageId id);  // REQUEST_MODELDEF, KEEPALIVE, DISCONNECT
std::vector<uint8_t> encode_echo_request(uint64_t stamp);

// Server side (the fake Motive and the simulator's adapter).
std::vector<uint8_t> encode_server_info(const ServerInfo& info);
std::vector<uint8_t> encode_model_definitions(const ModelDefinitions& defs, const Version& v);
std::vector<uint8_t> encode_frame(const Frame& frame, const Version& v);
std::vector<uint8_t> encode_echo_response(const EchoResponse& echo);

}  // namespace aeroact::mocap::natnet
