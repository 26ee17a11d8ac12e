#pragma once
// The safety monitor as a DDS participant (see monitor.hpp for the logic and
// deploy/config/defaults.yaml `safety` for every topic and limit).
#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include "aeroact/host/cpu_witness.hpp"
#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/geometry_msgs.hpp"
#include "aeroact/msg/sensor_msgs.hpp"
#include "aeroact/safety/monitor.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/transport/node.hpp"

namespace aeroact::safety {

class SafetyNode {
 public:
  SafetyNode(SafetySettings settings, transport::Node& node);
  ~SafetyNode();
  // Steps at settings.rate_hz on the system clock, or on every /clock tick with use_sim_time,
  // until `stop`; asked to stop while airborne it lands and disarms first (at most
  // stop_land_timeout_s, while mocap poses still come), unless `now` (a second signal) is set.
  void run(const std::atomic<bool>& stop, const std::atomic<bool>* now = nullptr);
  // The closing lines: final mode, invalid tracker commands, own stalls.
  std::string summary();

 private:
  double now() const;
  // Under `stop`: true once the process may exit (landed, nothing to land, out of time or poses).
  bool may_exit(const std::atomic<bool>* now_flag);
  void step(double t);
  // Reports a CPU that ran nothing of ours lately to the monitor, and logs each such freeze.
  void watch_cpus(double t);
  void publish_fc(double stamp_s, const FcCommand& command);
  void publish_mode(double t);
  void on_operator(const aeroact_msgs::msg::OperatorCommand& msg);

  SafetyMonitor monitor_;
  SafetySettings settings_;
  uint32_t vehicle_id_;
  time::Clock& clock_;  // the node's
  std::recursive_mutex mutex_;
  uint64_t command_sequence_ = 0;
  long steps_ = 0;
  uint64_t stalls_logged_ = 0;
  // Real time with safety.cpu_witness: one thread per CPU (host/cpu_witness.hpp).
  std::unique_ptr<host::CpuWitness> witness_;
  host::CpuWitness::Silence freeze_;  // the one going on (cpu -1: none)
  // Stopping while airborne: when it began, and the last mocap pose's arrival (wall clock).
  std::optional<std::chrono::steady_clock::time_point> stopping_since_;
  std::chrono::steady_clock::time_point last_pose_arrival_{};
  std::map<uint64_t, aeroact_msgs::msg::OperatorAck> answered_;  // re-sent requests get the same answer

  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::ControlCommand>> fc_pub_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::FlightMode>> mode_pub_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::SafetyStatus>> status_pub_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::Instruction>> instruction_pub_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::OperatorAck>> ack_pub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::OperatorCommand>> operator_sub_;
  std::shared_ptr<transport::Subscription<geometry_msgs::msg::PoseStamped>> mocap_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::EstimatorStatus>> estimator_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::StateSnapshot>> state_sub_;
  std::shared_ptr<transport::Subscription<sensor_msgs::msg::Imu>> imu_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::ControlCommand>> tracker_cmd_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::TrackerStatus>> tracker_status_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::Heartbeat>> heartbeat_sub_;
  std::atomic<int64_t> pending_tick_{-1};
};

}  // namespace aeroact::safety
