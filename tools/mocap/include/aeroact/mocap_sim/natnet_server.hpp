#pragma once
// A NatNet server standing in for OptiTrack Motive: the fake Motive of the tests and the
// simulator's NatNet adapter (the simulator's mocap goes out as NatNet, as in a real room).
// It answers CONNECT (SERVERINFO with its clock and where it streams), REQUEST_MODELDEF,
// ECHOREQUEST and KEEPALIVE on its command port, and sends frames by multicast to the group's
// data port or by unicast to each connected client. Its clock counts ticks of `tick_hz` on this
// host's system time shifted by `clock_offset_s` (a mocap PC whose clock is not ours).
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "aeroact/link/udp.hpp"
#include "aeroact/mocap/natnet_codec.hpp"

namespace aeroact::mocap_sim {

struct ServerSettings {
  std::string address = "127.0.0.1";  // command socket, and the multicast interface
  uint16_t command_port = 1510;
  uint16_t data_port = 1511;
  bool multicast = true;
  std::string multicast_group = "239.255.42.99";
  mocap::natnet::Version version{3, 0, 0, 0};
  uint64_t tick_hz = 3'312'787;  // what Motive 2.1 announced in ../shared/mocap
  double clock_offset_s = 0;
};

struct StreamedBody {
  std::string name;
  int32_t id = 0;
};

class NatNetServer {
 public:
  NatNetServer(ServerSettings settings, std::vector<StreamedBody> bodies);
  ~NatNetServer();

  uint64_t ticks_at(int64_t system_ns) const;
  // Sends one frame: the bodies' poses (Motive's frame) at `capture_ns` (system time).
  // `mangle` (fault injection) may rewrite the encoded packet before it goes out.
  void send_frame(std::vector<mocap::natnet::RigidBody> bodies, int64_t capture_ns);
  void send_raw(const std::vector<uint8_t>& packet);
  size_t clients() const;
  uint64_t frames_sent() const { return frames_; }

 private:
  void serve_commands();
  ServerSettings settings_;
  std::vector<StreamedBody> bodies_;
  link::UdpSocket command_;
  link::UdpSocket data_;
  mutable std::mutex mutex_;
  std::vector<link::Endpoint> clients_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> frames_{0};
  int32_t frame_number_ = 0;
  std::thread thread_;
};

// The synthetic stream of `aeroact-natnet-server --synthetic`: body k flies a circle of 1 m
// radius about (k, 0, 1.5) (z-up world) at 0.25 Hz, yawing along, so a pose tells its time;
// the tests compare what arrives with this at the stamp that came with it (system time, ns).
struct SyntheticPose {
  double position[3];
  double orientation[4];  // w, x, y, z
};
SyntheticPose synthetic_pose_z_up(int body_index, int64_t t_ns);

}  // namespace aeroact::mocap_sim
