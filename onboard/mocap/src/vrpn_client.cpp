#include "aeroact/mocap/vrpn_client.hpp"

#include <map>
#include <thread>

#include "aeroact/config/params.hpp"
#include "aeroact/link/stream.hpp"
#include "aeroact/log/log.hpp"
#include "aeroact/time/time.hpp"

namespace aeroact::mocap {
namespace {

constexpr const char* kLog = "vrpn";

std::chrono::milliseconds ms(double s) {
  return std::chrono::milliseconds(static_cast<int64_t>(s * 1000));
}

}  // namespace

VrpnSettings VrpnSettings::from_config(const config::Config& cfg) {
  VrpnSettings out;
  const std::string prefix = "mocap.vrpn.";
#define AEROACT_PARAM(...) AEROACT_PARAM_READ(__VA_ARGS__)
#include "aeroact/mocap/vrpn.params"
#undef AEROACT_PARAM
  if (out.time_source != "offset" && out.time_source != "server" && out.time_source != "arrival")
    throw config::ConfigError("config key 'mocap.vrpn.time_source': '" + out.time_source +
                              "', expected offset, server or arrival");
  return out;
}

StampMapper::StampMapper(std::string source, double window_s, double arrival_latency_s)
    : source_(std::move(source)),
      window_ns_(static_cast<int64_t>(window_s * 1e9)),
      latency_ns_(static_cast<int64_t>(arrival_latency_s * 1e9)) {}

int64_t StampMapper::capture_ns(int64_t server_ns, int64_t arrival_ns) {
  if (source_ == "server") return server_ns;
  if (source_ == "arrival") return arrival_ns - latency_ns_;
  // A monotonic deque of the window's minimum of (arrival - stamp).
  const int64_t d = arrival_ns - server_ns;
  while (!recent_.empty() && recent_.back().second >= d) recent_.pop_back();
  recent_.emplace_back(arrival_ns, d);
  while (recent_.front().first < arrival_ns - window_ns_) recent_.pop_front();
  return server_ns + recent_.front().second;
}

VrpnClient::VrpnClient(VrpnSettings settings, std::set<std::string> trackers,
                       std::function<void(const VrpnReport&)> on_report)
    : settings_(std::move(settings)),
      trackers_(std::move(trackers)),
      on_report_(std::move(on_report)),
      stamps_(settings_.time_source, settings_.offset_window_s, settings_.arrival_latency_s) {}

VrpnStats VrpnClient::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

void VrpnClient::run(const std::atomic<bool>& stop) {
  while (!stop) {
    try {
      session(stop);
    } catch (const std::exception& e) {
      std::lock_guard lock(mutex_);
      if (stats_.last_error != e.what()) log::warn(kLog, settings_.server, ":", settings_.port, ": ", e.what());
      stats_.last_error = e.what();
      if (dynamic_cast<const vrpn::ProtocolError*>(&e) != nullptr) ++stats_.protocol_errors;
    }
    {
      std::lock_guard lock(mutex_);
      if (stats_.connected && !stop) log::warn(kLog, "connection to ", settings_.server, " lost: connecting again");
      stats_.connected = false;
    }
    stamps_.reset();  // a restarted server may have another clock
    const auto until = std::chrono::steady_clock::now() + ms(settings_.reconnect_interval_s);
    while (!stop && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void VrpnClient::session(const std::atomic<bool>& stop) {
  auto stream = link::open_stream("tcp:" + settings_.server + ":" + std::to_string(settings_.port), 0,
                                  ms(settings_.connect_timeout_s));
  const auto ours = vrpn::cookie();
  stream->write(ours);
  std::vector<uint8_t> theirs;
  std::vector<uint8_t> buffer(4096);
  const auto deadline = std::chrono::steady_clock::now() + ms(settings_.connect_timeout_s);
  while (theirs.size() < vrpn::kCookieSize) {
    if (stop) return;
    if (std::chrono::steady_clock::now() > deadline) throw vrpn::ProtocolError("no VRPN cookie from the server");
    const size_t n = stream->read(std::span<uint8_t>(buffer.data(), vrpn::kCookieSize - theirs.size()),
                                  std::chrono::milliseconds(50));
    theirs.insert(theirs.end(), buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(n));
  }
  const auto [major, minor] = vrpn::check_cookie(theirs);
  {
    std::lock_guard lock(mutex_);
    stats_.connected = true;
    ++stats_.connections;
    stats_.last_error.clear();
  }
  log::info(kLog, "connected to ", settings_.server, ":", settings_.port, " (VRPN ", major, ".", minor, ")");

  std::map<int32_t, std::string> senders;  // the server's ids of the trackers we asked for
  int32_t pos_quat = INT32_MIN;
  vrpn::StreamReader reader;
  auto on_message = [&](const vrpn::Message& m) {
    const int64_t arrival = time::system_now_ns();
    switch (m.header.type) {
      case vrpn::kSenderDescription: {
        const auto name = vrpn::decode_description(m.payload);
        if (trackers_.contains(name) || name == vrpn::kControlSender) {
          // Announced back under the same id: now the server sends this tracker's reports.
          stream->write(vrpn::encode_message(m.header.sender, vrpn::kSenderDescription, arrival, m.payload));
          if (name != vrpn::kControlSender) {
            senders[m.header.sender] = name;
            log::info(kLog, "tracker ", name, " is sender ", m.header.sender);
          }
        }
        return;
      }
      case vrpn::kTypeDescription: {
        const auto name = vrpn::decode_description(m.payload);
        if (name == vrpn::kPosQuatType) pos_quat = m.header.sender;
        stream->write(vrpn::encode_message(m.header.sender, vrpn::kTypeDescription, arrival, m.payload));
        return;
      }
      case vrpn::kDisconnectMessage:
        throw vrpn::ProtocolError("the server said goodbye");
      default:
        break;
    }
    if (m.header.type != pos_quat) return;
    const auto s = senders.find(m.header.sender);
    if (s == senders.end()) return;  // a tracker nobody asked for
    VrpnReport r;
    try {
      r.pose = vrpn::decode_pos_quat(m.payload);
    } catch (const vrpn::ProtocolError& e) {
      std::lock_guard lock(mutex_);
      if (++stats_.refused <= 10 || stats_.refused % 100 == 0)
        log::warn(kLog, s->second, ": report refused: ", e.what(), " [", stats_.refused, " so far]");
      return;
    }
    r.tracker = s->second;
    r.server_ns = m.header.time_ns;
    r.arrival_ns = arrival;
    r.capture_ns = stamps_.capture_ns(r.server_ns, arrival);
    {
      std::lock_guard lock(mutex_);
      ++stats_.reports;
    }
    on_report_(r);
  };
  while (!stop) {
    const size_t n = stream->read(buffer, std::chrono::milliseconds(50));  // throws when the server is gone
    if (n > 0) reader.feed(std::span<const uint8_t>(buffer.data(), n), on_message);
  }
}

}  // namespace aeroact::mocap
