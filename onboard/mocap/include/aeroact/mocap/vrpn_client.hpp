#pragma once
// A VRPN tracker client over TCP (vrpn_codec.hpp): the cookie handshake, the server's sender and
// type descriptions (announced back for the trackers it wants, so the server sends them), then
// "vrpn_Tracker Pos_Quat" reports; a new connection whenever the server goes away. Each report
// is handed over with its capture time on this host's clock (time_source).
#include <atomic>
#include <deque>
#include <functional>
#include <mutex>
#include <set>
#include <string>

#include "aeroact/mocap/vrpn_codec.hpp"

namespace aeroact::config {
class Config;
}

namespace aeroact::mocap {

struct VrpnSettings {
#define AEROACT_PARAM(type, name, def, bound, unit, doc) type name = type def;
#include "aeroact/mocap/vrpn.params"
#undef AEROACT_PARAM
  static VrpnSettings from_config(const config::Config& cfg);  // mocap.vrpn
};

// The server's stamps onto our clock: stamp + min(arrival - stamp) over a window (the clock
// offset plus the smallest transit), or as they are, or arrival minus a latency.
class StampMapper {
 public:
  StampMapper(std::string source, double window_s, double arrival_latency_s);
  int64_t capture_ns(int64_t server_ns, int64_t arrival_ns);
  void reset() { recent_.clear(); }

 private:
  std::string source_;
  int64_t window_ns_, latency_ns_;
  std::deque<std::pair<int64_t, int64_t>> recent_;  // (arrival, arrival - stamp), minimum kept in front
};

struct VrpnReport {
  std::string tracker;
  vrpn::PosQuat pose;
  int64_t server_ns = 0, arrival_ns = 0, capture_ns = 0;
};

struct VrpnStats {
  bool connected = false;
  uint64_t connections = 0, reports = 0, refused = 0, protocol_errors = 0;
  std::string last_error;
};

class VrpnClient {
 public:
  VrpnClient(VrpnSettings settings, std::set<std::string> trackers, std::function<void(const VrpnReport&)> on_report);
  void run(const std::atomic<bool>& stop);
  VrpnStats stats() const;

 private:
  void session(const std::atomic<bool>& stop);
  VrpnSettings settings_;
  std::set<std::string> trackers_;
  std::function<void(const VrpnReport&)> on_report_;
  StampMapper stamps_;
  mutable std::mutex mutex_;
  VrpnStats stats_;
};

}  // namespace aeroact::mocap
