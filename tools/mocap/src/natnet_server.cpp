#include "aeroact/mocap_sim/natnet_server.hpp"

#include <cmath>

#include "aeroact/log/log.hpp"
#include "aeroact/time/time.hpp"

namespace aeroact::mocap_sim {
namespace natnet = mocap::natnet;
namespace {

constexpr const char* kLog = "natnet-server";

}  // namespace

NatNetServer::NatNetServer(ServerSettings settings, std::vector<StreamedBody> bodies)
    : settings_(std::move(settings)),
      bodies_(std::move(bodies)),
      command_(settings_.address, settings_.command_port),
      data_(settings_.address, 0) {
  if (settings_.multicast) data_.set_multicast_interface(settings_.address, true);
  thread_ = std::thread([this] { serve_commands(); });
}

NatNetServer::~NatNetServer() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

uint64_t NatNetServer::ticks_at(int64_t system_ns) const {
  const long double s = static_cast<long double>(system_ns) * 1e-9L + settings_.clock_offset_s;
  return static_cast<uint64_t>(s * static_cast<long double>(settings_.tick_hz));
}

size_t NatNetServer::clients() const {
  std::lock_guard lock(mutex_);
  return clients_.size();
}

void NatNetServer::serve_commands() {
  while (!stop_) {
    auto d = command_.receive(std::chrono::milliseconds(50));
    if (!d) continue;
    try {
      const auto id = natnet::message_id(d->bytes);
      std::vector<uint8_t> reply;
      switch (id) {
        case natnet::kConnect: {
          natnet::ServerInfo info;
          info.app_name = "AeroAct NatNet server";
          info.app_version = {2, 1, 0, 0};
          info.natnet_version = settings_.version;
          info.has_connection_info = settings_.version.major >= 3;
          info.clock_frequency_hz = settings_.tick_hz;
          info.data_port = settings_.data_port;
          info.multicast = settings_.multicast;
          info.multicast_group = settings_.multicast_group;
          reply = natnet::encode_server_info(info);
          std::lock_guard lock(mutex_);
          bool known = false;
          for (const auto& c : clients_) known |= c == d->from;
          if (!known) clients_.push_back(d->from);
          log::info(kLog, "client ", d->from.to_string(), " connected");
          break;
        }
        case natnet::kRequestModelDef: {
          natnet::ModelDefinitions defs;
          for (const auto& b : bodies_) {
            defs.rigid_bodies.push_back({b.name, b.id, -1, {}, {}});
            defs.marker_sets.push_back(b.name);
          }
          reply = natnet::encode_model_definitions(defs, settings_.version);
          break;
        }
        case natnet::kEchoRequest:
          reply =
              natnet::encode_echo_response({natnet::decode_echo_request(d->bytes), ticks_at(time::system_now_ns())});
          break;
        case natnet::kDisconnect: {
          std::lock_guard lock(mutex_);
          std::erase(clients_, d->from);
          log::info(kLog, "client ", d->from.to_string(), " disconnected");
          break;
        }
        case natnet::kKeepAlive:
          break;
        default:
          reply = natnet::encode_request(natnet::kUnrecognizedRequest);
      }
      if (!reply.empty()) command_.send_to(reply, d->from);
    } catch (const natnet::DecodeError& e) {
      log::warn(kLog, "request from ", d->from.to_string(), " refused: ", e.what());
    }
  }
}

void NatNetServer::send_raw(const std::vector<uint8_t>& packet) {
  if (settings_.multicast) {
    data_.send_to(packet, {settings_.multicast_group, settings_.data_port});
    return;
  }
  std::lock_guard lock(mutex_);
  // Unicast: to each client's command socket (where its CONNECT came from).
  for (const auto& c : clients_) command_.send_to(packet, c);
}

void NatNetServer::send_frame(std::vector<natnet::RigidBody> bodies, int64_t capture_ns) {
  natnet::Frame f;
  f.frame_number = frame_number_++;
  f.rigid_bodies = std::move(bodies);
  const uint64_t mid = ticks_at(capture_ns);
  f.timestamp_s = static_cast<double>(mid) / static_cast<double>(settings_.tick_hz);
  f.has_tick_stamps = settings_.version.major >= 3;
  f.mid_exposure_ticks = mid;
  // Motive's own pipeline: camera data arrives ~4.5 ms after mid-exposure (../shared/mocap).
  f.data_received_ticks = mid + settings_.tick_hz * 45 / 10000;
  const int64_t now = time::system_now_ns();
  f.transmit_ticks = std::max(ticks_at(now), f.data_received_ticks);
  f.latency_s = static_cast<float>(static_cast<double>(now - capture_ns) * 1e-9);
  send_raw(natnet::encode_frame(f, settings_.version));
  ++frames_;
}

SyntheticPose synthetic_pose_z_up(int body_index, int64_t t_ns) {
  // The phase within the 4 s period, in integers first: system time (~1.8e18 ns) as a double
  // would lose the sub-microsecond part.
  const double phase = 2 * M_PI * static_cast<double>(t_ns % 4'000'000'000) / 4e9;
  SyntheticPose p{};
  p.position[0] = body_index + std::cos(phase);
  p.position[1] = std::sin(phase);
  p.position[2] = 1.5;
  const double yaw = phase + M_PI / 2;
  p.orientation[0] = std::cos(yaw / 2);
  p.orientation[1] = 0;
  p.orientation[2] = 0;
  p.orientation[3] = std::sin(yaw / 2);
  return p;
}

}  // namespace aeroact::mocap_sim
