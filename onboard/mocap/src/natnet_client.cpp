#include "aeroact/mocap/natnet_client.hpp"

#include <numeric>

#include "aeroact/config/params.hpp"
#include "aeroact/link/udp.hpp"
#include "aeroact/log/log.hpp"
#include "aeroact/time/time.hpp"

namespace aeroact::mocap {
namespace {

constexpr const char* kLog = "natnet";

int64_t seconds_ns(double s) {
  return static_cast<int64_t>(s * 1e9);
}

}  // namespace

NatNetSettings NatNetSettings::from_config(const config::Config& cfg) {
  NatNetSettings out;
  const std::string prefix = "mocap.natnet.";
#define AEROACT_PARAM(...) AEROACT_PARAM_READ(__VA_ARGS__)
#include "aeroact/mocap/natnet.params"
#undef AEROACT_PARAM
  if (out.transmission != "multicast" && out.transmission != "unicast")
    throw config::ConfigError("config key 'mocap.natnet.transmission': '" + out.transmission +
                              "', expected multicast or unicast");
  if (out.version != "auto") {
    try {
      if (!natnet::is_supported(natnet::parse_version(out.version)))
        throw config::ConfigError("config key 'mocap.natnet.version': NatNet " + out.version +
                                  " is not supported (2.0 .. 4.1, or auto)");
    } catch (const std::invalid_argument& e) {
      throw config::ConfigError("config key 'mocap.natnet.version': " + std::string(e.what()));
    }
  }
  return out;
}

uint64_t NatNetStats::refused_total() const {
  return std::accumulate(refused.begin(), refused.end(), uint64_t{0});
}

// The command socket (CONNECT and its replies; unicast frames too) and the data socket.
struct NatNetClient::Sockets {
  link::UdpSocket command;
  link::UdpSocket data;
  link::Endpoint server;
  Sockets(const NatNetSettings& s)
      : command(s.local_address, 0),
        data(s.transmission == "multicast" ? "0.0.0.0" : s.local_address, static_cast<uint16_t>(s.data_port),
             /*reuse=*/true),
        server{s.server_address, static_cast<uint16_t>(s.command_port)} {
    if (s.transmission == "multicast") data.join_multicast(s.multicast_group, s.local_address);
  }
  void send(const std::vector<uint8_t>& packet) { command.send_to(packet, server); }
};

NatNetClient::NatNetClient(NatNetSettings settings, FrameHandler on_frame)
    : settings_(std::move(settings)),
      on_frame_(std::move(on_frame)),
      clock_(0, 8, seconds_ns(settings_.echo_max_rtt_s)) {
  if (settings_.version != "auto") forced_version_ = natnet::parse_version(settings_.version);
}

NatNetClient::~NatNetClient() {
  if (sockets_) {
    try {
      sockets_->send(natnet::encode_request(natnet::kDisconnect));
    } catch (const link::LinkError&) {
    }
  }
}

NatNetStats NatNetClient::stats() const {
  std::lock_guard lock(mutex_);
  NatNetStats s = stats_;
  s.clock_offset_ns = clock_.offset_ns();
  s.clock_rtt_ns = clock_.round_trip_ns();
  return s;
}

std::string NatNetClient::rigid_body_name(int32_t id) const {
  std::lock_guard lock(mutex_);
  const auto it = stats_.rigid_bodies.find(id);
  return it == stats_.rigid_bodies.end() ? "" : it->second;
}

void NatNetClient::run(const std::atomic<bool>& stop) {
  sockets_ = std::make_unique<Sockets>(settings_);
  log::info(kLog, "connecting to ", settings_.server_address, ":", settings_.command_port, " (", settings_.transmission,
            settings_.transmission == "multicast" ? " " + settings_.multicast_group : "", ", data port ",
            settings_.data_port, ")");
  const link::UdpSocket* both[] = {&sockets_->command, &sockets_->data};
  while (!stop) {
    maintain(time::system_now_ns());
    const unsigned ready = link::wait_readable(both, std::chrono::milliseconds(20));
    for (int i = 0; i < 2; ++i) {
      if ((ready & (1u << i)) == 0) continue;
      auto d = (i == 0 ? sockets_->command : sockets_->data).receive(std::chrono::milliseconds(0));
      if (d) handle(d->bytes, d->arrival_ns);
    }
  }
}

// The handshake and the periodic requests, by the clock.
void NatNetClient::maintain(int64_t now) {
  std::unique_lock lock(mutex_);
  if (stats_.connected && now - last_heard_ns_ > seconds_ns(settings_.server_timeout_s)) {
    log::warn(kLog, "nothing from the server for ", settings_.server_timeout_s, " s: connecting again");
    stats_.connected = false;
    clock_.reset();
  }
  const bool connected = stats_.connected;
  const bool named = !stats_.rigid_bodies.empty();
  lock.unlock();
  if (!connected) {
    if (now - last_connect_ns_ >= seconds_ns(settings_.connect_retry_s)) {
      last_connect_ns_ = now;
      sockets_->send(natnet::encode_connect("AeroAct", {3, 0, 0, 0}));
    }
    return;
  }
  if (now - last_echo_ns_ >= seconds_ns(settings_.echo_interval_s)) {
    last_echo_ns_ = now;
    sockets_->send(natnet::encode_echo_request(static_cast<uint64_t>(time::system_now_ns())));
  }
  if (settings_.transmission == "unicast" && now - last_keepalive_ns_ >= seconds_ns(settings_.keepalive_interval_s)) {
    last_keepalive_ns_ = now;
    sockets_->send(natnet::encode_request(natnet::kKeepAlive));
  }
  if (!named && now - last_modeldef_request_ns_ >= seconds_ns(settings_.connect_retry_s)) {
    last_modeldef_request_ns_ = now;
    sockets_->send(natnet::encode_request(natnet::kRequestModelDef));
  }
}

void NatNetClient::refuse(const natnet::DecodeError& e, const char* what) {
  uint64_t total = 0;
  {
    std::lock_guard lock(mutex_);
    ++stats_.refused[static_cast<size_t>(e.reason)];
    total = stats_.refused_total();
  }
  // Every refusal is counted; the log says the first ones and then every hundredth.
  if (total <= 10 || total % 100 == 0)
    log::warn(kLog, what, " refused (", natnet::to_string(e.reason), "): ", e.what(), " [", total, " refused so far]");
}

void NatNetClient::on_server_info(const natnet::ServerInfo& info) {
  std::lock_guard lock(mutex_);
  const natnet::Version v = forced_version_ ? *forced_version_ : info.natnet_version;
  stats_.server = info.app_name + " " + info.app_version.to_string() + ", NatNet " + info.natnet_version.to_string();
  if (!natnet::is_supported(v)) {
    log::error(kLog, "server ", stats_.server, ": NatNet ", v.to_string(),
               " is not supported (2.0 .. 4.1); set mocap.natnet.version to force a layout");
    return;
  }
  ++stats_.handshakes;
  stats_.connected = true;
  stats_.version = v;
  stats_.rigid_bodies.clear();
  last_modeldef_request_ns_ = 0;
  clock_.set_frequency(info.has_connection_info ? info.clock_frequency_hz : 0);
  log::info(kLog, "connected: ", stats_.server, forced_version_ ? " (layout forced to " + v.to_string() + ")" : "",
            info.has_connection_info
                ? ", clock " + std::to_string(info.clock_frequency_hz) + " Hz, " +
                      (info.multicast ? "multicast " + info.multicast_group : std::string("unicast")) + " data port " +
                      std::to_string(info.data_port)
                : std::string());
  if (info.has_connection_info && info.data_port != settings_.data_port)
    log::warn(kLog, "the server streams to data port ", info.data_port, ", this client listens on ",
              settings_.data_port, " (mocap.natnet.data_port)");
  if (info.has_connection_info && info.multicast != (settings_.transmission == "multicast"))
    log::warn(kLog, "the server streams ", info.multicast ? "multicast" : "unicast", ", this client expects ",
              settings_.transmission, " (mocap.natnet.transmission)");
}

void NatNetClient::handle(const std::vector<uint8_t>& bytes, int64_t arrival_ns) {
  natnet::MessageId id;
  try {
    id = natnet::message_id(bytes);
  } catch (const natnet::DecodeError& e) {
    refuse(e, "packet");
    return;
  }
  {
    std::lock_guard lock(mutex_);
    last_heard_ns_ = arrival_ns;
  }
  try {
    switch (id) {
      case natnet::kServerInfo:
        on_server_info(natnet::decode_server_info(bytes));
        return;
      case natnet::kModelDef: {
        std::unique_lock lock(mutex_);
        if (!stats_.connected) return;
        const auto defs = natnet::decode_model_definitions(bytes, stats_.version);
        stats_.rigid_bodies.clear();
        std::string names;
        for (const auto& b : defs.rigid_bodies) {
          stats_.rigid_bodies[b.id] = b.name;
          names += (names.empty() ? "" : ", ") + b.name + " (id " + std::to_string(b.id) + ")";
        }
        lock.unlock();
        log::info(kLog, "rigid bodies: ", names.empty() ? "none" : names);
        return;
      }
      case natnet::kEchoResponse: {
        const auto echo = natnet::decode_echo_response(bytes);
        std::lock_guard lock(mutex_);
        const bool first = !clock_.synced();
        if (clock_.add_exchange(static_cast<int64_t>(echo.request_stamp), arrival_ns, echo.server_ticks) && first)
          log::info(kLog, "server clock synced: offset ", *clock_.offset_ns(), " ns, round trip ",
                    *clock_.round_trip_ns() / 1000, " us");
        return;
      }
      case natnet::kFrameOfData: {
        std::unique_lock lock(mutex_);
        if (!stats_.connected) {  // no layout before SERVERINFO
          ++stats_.before_handshake;
          return;
        }
        ReceivedFrame r;
        r.frame = natnet::decode_frame(bytes, stats_.version);
        r.arrival_ns = arrival_ns;
        ++stats_.frames;
        const auto& f = r.frame;
        if (f.has_tick_stamps && clock_.synced()) {
          r.capture_ns = *clock_.to_local_ns(f.mid_exposure_ticks);
          r.clock_synced = true;
        } else if (f.has_tick_stamps && clock_.frequency() > 0 && f.transmit_ticks >= f.mid_exposure_ticks) {
          // Until synced: the server's own latency (exposure -> transmit) and an assumed transit.
          r.capture_ns = arrival_ns - clock_.ticks_to_ns(f.transmit_ticks - f.mid_exposure_ticks) -
                         seconds_ns(settings_.fallback_transit_s);
        } else {
          r.capture_ns = arrival_ns - seconds_ns(settings_.fallback_transit_s);
        }
        bool unknown = false;
        for (const auto& b : f.rigid_bodies) unknown |= !stats_.rigid_bodies.contains(b.id);
        if ((f.params & 0x02) != 0 || unknown) {
          // The models changed (or an id nobody named): ask again, at most once a retry period.
          const int64_t now = time::system_now_ns();
          if (now - last_modeldef_request_ns_ >= seconds_ns(settings_.connect_retry_s)) {
            last_modeldef_request_ns_ = now;
            sockets_->send(natnet::encode_request(natnet::kRequestModelDef));
          }
        }
        lock.unlock();
        on_frame_(r);
        return;
      }
      default:
        return;  // MESSAGESTRING, RESPONSE, ECHOREQUEST (not ours)...
    }
  } catch (const natnet::DecodeError& e) {
    refuse(e, id == natnet::kFrameOfData ? "frame" : "reply");
  }
}

}  // namespace aeroact::mocap
