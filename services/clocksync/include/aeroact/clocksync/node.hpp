#pragma once
// Clock synchronisation over DDS, in the vehicle's namespace. The server (offboard) answers every
// ClockSync on clock/ping with t2 (receipt) and t3 (reply) on clock/pong, stamped on its clock.
// The client (onboard) pings at a rate, feeds the exchanges to an OffsetEstimator, and publishes
// ClockOffset (offboard minus onboard, drift, uncertainty, steps) on clock/offset after every
// answer; a detected clock step is logged with its size.
#include <atomic>
#include <mutex>
#include <thread>

#include "aeroact/clocksync/offset_estimator.hpp"
#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/transport/node.hpp"

namespace aeroact::config {
class Config;
}

namespace aeroact::clocksync {

struct ClockSyncSettings {
  double rate_hz = 10;
  EstimatorSettings estimator;
  // Tests and demonstrations: the server pretends its clock is off by this (and drifting).
  double inject_offset_s = 0, inject_drift_ppm = 0;
  static ClockSyncSettings from_config(const config::Config& cfg);  // `clocksync`
};

// A clock shifted by a fixed offset and drift from another (the server's injected error).
class ShiftedClock : public time::Clock {
 public:
  ShiftedClock(const time::Clock& base, double offset_s, double drift_ppm);
  int64_t now_ns() const override;
  bool wait_until(int64_t ns, std::chrono::milliseconds wall_timeout) override;
  bool simulated() const override { return base_.simulated(); }
  void step(double seconds) { extra_ns_ += time::from_seconds(seconds); }

 private:
  const time::Clock& base_;
  int64_t origin_ns_;
  double offset_s_, drift_;
  std::atomic<int64_t> extra_ns_{0};
};

// Answers the pings of the vehicles in `namespaces` (each on /<ns>/clock/ping, answered on its
// /<ns>/clock/pong); empty: the node's own namespace. One offboard host serves a fleet.
class ClockSyncServer {
 public:
  ClockSyncServer(const time::Clock& clock, transport::Node& node, const std::vector<std::string>& namespaces = {});
  ~ClockSyncServer();
  uint64_t answered() const { return answered_.load(); }

 private:
  const time::Clock& clock_;
  std::atomic<uint64_t> answered_{0};
  std::vector<std::shared_ptr<transport::Subscription<aeroact_msgs::msg::ClockSync>>> ping_subs_;
};

class ClockSyncClient {
 public:
  ClockSyncClient(const ClockSyncSettings& settings, const time::Clock& clock, uint32_t vehicle_id, uint32_t client_id,
                  transport::Node& node);
  ~ClockSyncClient();
  OffsetEstimate estimate() const;
  int steps() const;

 private:
  void on_pong(const aeroact_msgs::msg::ClockSync& m);
  void ping_loop();

  ClockSyncSettings settings_;
  const time::Clock& clock_;
  uint32_t vehicle_id_, client_id_;
  mutable std::mutex mutex_;
  OffsetEstimator estimator_;
  double last_step_s_ = 0;
  uint64_t sequence_ = 0;
  std::atomic<bool> stop_{false};
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::ClockSync>> ping_pub_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::ClockOffset>> offset_pub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::ClockSync>> pong_sub_;
  std::thread thread_;
};

}  // namespace aeroact::clocksync
