#pragma once
// A stand-in for PX4 behind its uXRCE-DDS agent, for the PX4 bridge's tests: a DDS participant
// (either vendor) with the agent's topic names, types and QoS (its readers best effort, its
// writers best effort + transient local), and PX4's offboard rules as PX4 documents them:
//  - offboard mode (176, param2 6) is accepted only after the heartbeat (OffboardControlMode) has
//    streamed `offboard_warmup_s`; arming (400) and disarming are acknowledged;
//  - in offboard, a heartbeat older than COM_OF_LOSS_T (`offboard_loss_s`) is PX4's failsafe:
//    nav_state AUTO_LAND, failsafe set (stale setpoints with a live heartbeat are flown as is);
//  - in the air (set_in_air), only a forced disarm (param2 21196) is accepted.
// It publishes vehicle_status (10 Hz and on change), and vehicle_odometry and sensor_combined
// at 50 Hz with the values given, and records what it received.
#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "aeroact/fc/px4_topics.hpp"
#include "aeroact/transport/node.hpp"
#include "px4_msgs.h"
#include "px4_vehicle_status.h"

namespace aeroact::test {

struct FakePx4Options {
  fc::Px4Release release = fc::Px4Release::V1_16;
  transport::Implementation implementation = transport::Implementation::FastDds;
  uint32_t domain = 0;
  std::string px4_namespace;
  double offboard_warmup_s = 1.0;
  double offboard_loss_s = 0.5;                    // COM_OF_LOSS_T (PX4's default is 1 s)
  px4_msgs::msg::dds_::VehicleOdometry_ odometry;  // what vehicle_odometry says (timestamps set on send)
  px4_msgs::msg::dds_::SensorCombined_ imu;
};

struct ReceivedCommand {
  std::chrono::steady_clock::time_point at;
  px4_msgs::msg::dds_::VehicleCommand_ command;
  uint8_t result = 0;
};

class FakePx4 {
 public:
  using Clock = std::chrono::steady_clock;
  explicit FakePx4(FakePx4Options options);
  ~FakePx4();

  void set_in_air(bool in_air);
  bool armed() const;
  uint8_t nav_state() const;
  bool failsafe() const;
  int failsafes() const;
  std::vector<ReceivedCommand> commands() const;
  std::vector<Clock::time_point> heartbeat_arrivals() const;
  std::optional<px4_msgs::msg::dds_::OffboardControlMode_> last_heartbeat() const;
  std::optional<px4_msgs::msg::dds_::VehicleRatesSetpoint_> last_rates() const;
  std::vector<std::pair<Clock::time_point, px4_msgs::msg::dds_::VehicleOdometry_>> visual_odometry() const;
  bool bridge_matched() const;  // every reader and writer of the bridge's is matched

 private:
  void on_command(const px4_msgs::msg::dds_::VehicleCommand_& c);
  void run();
  void publish_status();  // under mutex_

  FakePx4Options options_;
  fc::Px4Topics topics_;
  std::unique_ptr<transport::Node> node_;
  mutable std::mutex mutex_;
  bool armed_ = false, failsafe_ = false, in_air_ = false;
  uint8_t nav_state_ = 2;  // POSCTL
  int failsafes_ = 0;
  std::optional<Clock::time_point> stream_since_;
  std::vector<Clock::time_point> heartbeats_;
  std::optional<px4_msgs::msg::dds_::OffboardControlMode_> last_heartbeat_;
  std::optional<px4_msgs::msg::dds_::VehicleRatesSetpoint_> last_rates_;
  std::vector<ReceivedCommand> commands_;
  std::vector<std::pair<Clock::time_point, px4_msgs::msg::dds_::VehicleOdometry_>> visual_odometry_;
  std::unique_ptr<transport::Publisher<px4_msgs_v1_15::msg::dds_::VehicleStatus_>> status_v1_15_;
  std::unique_ptr<transport::Publisher<px4_msgs_v1_16::msg::dds_::VehicleStatus_>> status_v1_16_;
  std::unique_ptr<transport::Publisher<px4_msgs::msg::dds_::VehicleCommandAck_>> ack_pub_;
  std::unique_ptr<transport::Publisher<px4_msgs::msg::dds_::VehicleOdometry_>> odometry_pub_;
  std::unique_ptr<transport::Publisher<px4_msgs::msg::dds_::SensorCombined_>> imu_pub_;
  std::unique_ptr<transport::Subscription<px4_msgs::msg::dds_::OffboardControlMode_>> heartbeat_sub_;
  std::unique_ptr<transport::Subscription<px4_msgs::msg::dds_::VehicleRatesSetpoint_>> rates_sub_;
  std::unique_ptr<transport::Subscription<px4_msgs::msg::dds_::VehicleCommand_>> command_sub_;
  std::unique_ptr<transport::Subscription<px4_msgs::msg::dds_::VehicleOdometry_>> visual_odometry_sub_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace aeroact::test
