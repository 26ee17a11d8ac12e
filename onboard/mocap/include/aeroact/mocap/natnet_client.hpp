#pragma once
// A NatNet client over UDP, without OptiTrack's SDK: CONNECT on the command port until
// SERVERINFO answers (the server's NatNet version picks the frame layout), REQUEST_MODELDEF for
// the rigid bodies' names (again when a frame says the models changed or brings an unknown id),
// frames from the data port (multicast group or unicast), echo exchanges that map the server's
// clock onto ours, KEEPALIVE in unicast, and a new handshake when the server falls silent.
// Each frame is handed over with its capture time on this host's system clock. Malformed
// packets are refused with a counted reason; the client keeps running.
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "aeroact/mocap/natnet_codec.hpp"
#include "aeroact/mocap/server_clock.hpp"

namespace aeroact::config {
class Config;
}

namespace aeroact::mocap {

struct NatNetSettings {
#define AEROACT_PARAM(type, name, def, bound, unit, doc) type name = type def;
#include "aeroact/mocap/natnet.params"
#undef AEROACT_PARAM
  static NatNetSettings from_config(const config::Config& cfg);  // mocap.natnet
};

struct ReceivedFrame {
  natnet::Frame frame;
  int64_t arrival_ns = 0;     // system time the datagram arrived
  int64_t capture_ns = 0;     // system time of the cameras' mid-exposure (best estimate)
  bool clock_synced = false;  // capture_ns from the echo-synced server clock (else estimated)
};

struct NatNetStats {
  bool connected = false;
  std::string server;  // "Motive 2.1.0.0, NatNet 3.0.0.0"
  natnet::Version version;
  uint64_t frames = 0;
  uint64_t before_handshake = 0;  // frames heard before SERVERINFO gave their layout
  uint64_t handshakes = 0;        // SERVERINFO answers (reconnections count again)
  std::array<uint64_t, natnet::kReasonCount> refused{};
  uint64_t refused_total() const;
  std::optional<int64_t> clock_offset_ns, clock_rtt_ns;
  std::map<int32_t, std::string> rigid_bodies;  // id -> name, from MODELDEF
};

class NatNetClient {
 public:
  using FrameHandler = std::function<void(const ReceivedFrame&)>;
  NatNetClient(NatNetSettings settings, FrameHandler on_frame);
  ~NatNetClient();
  NatNetClient(const NatNetClient&) = delete;
  NatNetClient& operator=(const NatNetClient&) = delete;

  // Runs until `stop`: the handshake, then frames. Throws link::LinkError when the sockets
  // cannot be opened (a wrong local address); everything after that is counted and logged.
  void run(const std::atomic<bool>& stop);
  NatNetStats stats() const;
  std::string rigid_body_name(int32_t id) const;  // "" until MODELDEF named it

 private:
  struct Sockets;
  void handle(const std::vector<uint8_t>& bytes, int64_t arrival_ns);
  void on_server_info(const natnet::ServerInfo& info);
  void refuse(const natnet::DecodeError& e, const char* what);
  void maintain(int64_t now_ns);

  NatNetSettings settings_;
  FrameHandler on_frame_;
  std::unique_ptr<Sockets> sockets_;
  mutable std::mutex mutex_;
  NatNetStats stats_;
  ServerClock clock_;
  std::optional<natnet::Version> forced_version_;
  int64_t last_heard_ns_ = 0, last_connect_ns_ = 0, last_echo_ns_ = 0, last_keepalive_ns_ = 0,
          last_modeldef_request_ns_ = 0;
  uint64_t refused_logged_ = 0;
};

}  // namespace aeroact::mocap
