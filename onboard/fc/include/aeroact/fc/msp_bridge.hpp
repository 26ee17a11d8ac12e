#pragma once
// aeroact-fc-msp's body: fc/command (the safety monitor's) to a Betaflight flight controller as
// MSP_SET_RAW_RC (or as CRSF RC frames to its receiver input), and its telemetry back: MSP_RAW_IMU + MSP_ATTITUDE as
// sensor_msgs/Imu on imu/data, MSP_ANALOG as sensor_msgs/BatteryState on battery. A stale fc/command (the safety
// monitor's fc_failsafe, or a dead link) or a command with arm=false (kill, disarm) sends
// throttle-cut + disarm frames, and so does stopping: Betaflight would otherwise hold the last
// sticks for its failsafe delay (150 ms + 1.5 s by default) before acting on its own. When the
// safety monitor's status says fc_failsafe and a FAILSAFE switch is configured, the frames raise
// it instead (Betaflight's own failsafe procedure lands).
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "aeroact/fc/betaflight.hpp"
#include "aeroact/fc/command_guard.hpp"
#include "aeroact/fc/msp.hpp"
#include "aeroact/fc/thrust_map.hpp"
#include "aeroact/link/stream.hpp"
#include "aeroact/msg/sensor_msgs.hpp"
#include "aeroact/time/latency_samples.hpp"
#include "aeroact/transport/node.hpp"

namespace aeroact::fc {

struct MspBridgeSettings {
#define AEROACT_PARAM(type, name, def, bound, unit, doc) type name = type def;
#include "aeroact/fc/msp_bridge.params"
#undef AEROACT_PARAM
  static MspBridgeSettings from_config(const config::Config& cfg);  // fc.msp
};

class MspBridge {
 public:
  // `crsf`: where the RC frames go as CRSF (fc.msp.crsf_device), or null: MSP_SET_RAW_RC on `stream`.
  MspBridge(MspBridgeSettings settings, BetaflightRc rc, ThrustMap thrust, std::unique_ptr<link::ByteStream> stream,
            transport::Node& node, std::unique_ptr<link::ByteStream> crsf = nullptr);
  ~MspBridge();  // sends the shutdown disarm frames

  std::string summary() const;
  uint64_t rc_frames() const { return rc_frames_.load(); }
  // Blocks until `stop` or until the device link fails (unplugged, closed): true for the
  // latter. The process then exits (code 4) and its launcher's policy decides (restart reopens).
  bool wait_link_lost(const std::atomic<bool>& stop);

 private:
  void writer();
  void reader();
  msp::Frame rc_frame(const std::vector<uint16_t>& channels) const;  // MSP_SET_RAW_RC
  void send_rc(const std::vector<uint16_t>& channels);               // MSP, or CRSF when configured
  void send(const msp::Frame& f);
  void on_reply(const msp::Frame& f);
  void lose_link(const std::string& why);

  MspBridgeSettings settings_;
  BetaflightRc rc_;
  ThrustMap thrust_;
  std::unique_ptr<link::ByteStream> stream_;
  std::unique_ptr<link::ByteStream> crsf_;  // null: RC over MSP
  transport::Node& node_;
  msp::Version version_;
  mutable std::mutex mutex_;  // guard_, battery_v_, attitude_, latencies_, counters
  std::condition_variable wake_, lost_;
  std::string link_lost_;  // why, once the device link failed
  CommandGuard guard_;
  bool new_command_ = false;
  uint64_t last_sent_sequence_ = 0;
  time::LatencySamples latencies_;  // fc/command arrival -> its RC frame written
  double battery_v_ = 0;
  bool have_attitude_ = false;
  double attitude_[3] = {0, 0, 0};  // roll, pitch, yaw (rad, Betaflight's)
  enum class Output { Disarmed, Arming, Fly, FcFailsafe };
  Output output_ = Output::Disarmed;  // what the last frame was
  CommandGuard::Clock::time_point arming_until_{};
  uint64_t fc_failsafe_frames_ = 0, failsafe_episodes_ = 0, imu_published_ = 0, battery_published_ = 0,
           error_replies_ = 0;
  std::atomic<uint64_t> rc_frames_{0};
  msp::Parser parser_;
  std::unique_ptr<transport::Subscription<aeroact_msgs::msg::ControlCommand>> command_sub_;
  std::unique_ptr<transport::Subscription<aeroact_msgs::msg::SafetyStatus>> safety_sub_;
  CommandGuard::Clock::time_point fc_failsafe_said_{};  // the last SafetyStatus saying fc_failsafe
  std::unique_ptr<transport::Publisher<sensor_msgs::msg::Imu>> imu_pub_;
  std::unique_ptr<transport::Publisher<sensor_msgs::msg::BatteryState>> battery_pub_;
  std::mutex write_mutex_;
  std::atomic<bool> stop_writer_{false}, stop_reader_{false};
  std::thread writer_, reader_;
};

}  // namespace aeroact::fc
