#pragma once
// aeroact-fc-px4's body: fc/command (the safety monitor's) to PX4 over its uXRCE-DDS agent, a
// plain DDS participant (no ROS). Each accepted fc/command goes out as the offboard heartbeat
// (OffboardControlMode, body_rate) with a VehicleRatesSetpoint (FRD rates, normalised thrust from
// the thrust map): no fresh fc/command, no heartbeat, and PX4 fails safe after COM_OF_LOSS_T
// (it never fails safe on stale setpoints, only on a missing heartbeat). Arm requests become
// VehicleCommand: offboard mode (176, param2 6) once the heartbeat has streamed
// offboard_warmup_s, then arm (400), sent again until vehicle_status shows them; a disarm just
// after the safety monitor's kill is forced. mocap/pose goes to PX4's EKF2 as
// vehicle_visual_odometry (NED/FRD); vehicle_status and vehicle_command_ack come back as
// fc/status, vehicle_odometry as fc/odometry, sensor_combined as imu/data (ENU/FLU).
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <Eigen/Geometry>

#include "aeroact/fc/command_guard.hpp"
#include "aeroact/fc/px4_topics.hpp"
#include "aeroact/fc/thrust_map.hpp"
#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/geometry_msgs.hpp"
#include "aeroact/msg/nav_msgs.hpp"
#include "aeroact/msg/sensor_msgs.hpp"
#include "aeroact/time/latency_samples.hpp"
#include "aeroact/transport/node.hpp"
#include "px4_msgs.h"

namespace aeroact::config {
class Config;
}

namespace aeroact::fc {

struct Px4BridgeSettings {
#define AEROACT_PARAM(type, name, def, bound, unit, doc) type name = type def;
#include "aeroact/fc/px4_bridge.params"
#undef AEROACT_PARAM
  static Px4BridgeSettings from_config(const config::Config& cfg);  // fc.px4
};

class Px4Bridge {
 public:
  Px4Bridge(Px4BridgeSettings settings, ThrustMap thrust, transport::Node& node);
  ~Px4Bridge();

  std::string summary() const;
  uint64_t heartbeats() const { return heartbeats_.load(); }

 private:
  // What the bridge knows of PX4, from vehicle_status (either release's layout).
  struct Px4State {
    bool heard = false;
    bool armed = false;
    bool failsafe = false;
    uint8_t nav_state = 255;
    CommandGuard::Clock::time_point at{};
  };
  // One VehicleCommand the bridge wants PX4 to carry out, sent until vehicle_status shows it.
  struct Request {
    uint32_t command = 0;
    float param1 = 0, param2 = 0;
    int attempts = 0;
    CommandGuard::Clock::time_point last_sent{};
    bool gave_up = false;
  };

  template <class Status>
  std::shared_ptr<void> subscribe_status(const std::string& topic);
  void on_command(const aeroact_msgs::msg::ControlCommand& msg);
  void on_status(bool armed, bool failsafe, uint8_t nav_state);
  void on_ack(const px4_msgs::msg::dds_::VehicleCommandAck_& ack);
  void on_pose(const geometry_msgs::msg::PoseStamped& pose);
  void on_odometry(const px4_msgs::msg::dds_::VehicleOdometry_& odom);
  void on_imu(const px4_msgs::msg::dds_::SensorCombined_& imu);
  void supervise();
  // Sends `r` if it is due (first time, or command_retry_s after the last); under mutex_.
  void pursue(Request& r, const char* what, CommandGuard::Clock::time_point now);
  void send_command(uint32_t command, float param1, float param2);
  aeroact_msgs::msg::FcStatus status_message() const;    // under mutex_
  bool offboard() const;                                 // PX4's nav_state is OFFBOARD; under mutex_
  bool link(CommandGuard::Clock::time_point now) const;  // vehicle_status heard lately; under mutex_
  int64_t now_us() const;

  Px4BridgeSettings settings_;
  Px4Release release_;
  Px4Topics topics_;
  ThrustMap thrust_;
  transport::Node& node_;
  const std::chrono::duration<double> retry_, warmup_, status_timeout_, kill_window_;

  mutable std::mutex mutex_;
  CommandGuard guard_;
  Px4State px4_;
  bool want_armed_ = false;
  std::optional<Request> mode_request_, arm_request_;
  CommandGuard::Clock::time_point stream_since_{}, last_heartbeat_{}, kill_said_{};
  std::optional<CommandGuard::Clock::time_point> heartbeat_matched_since_;  // PX4's reader matched
  uint64_t commands_sent_ = 0, commands_refused_ = 0, acks_ = 0, streams_ = 0;
  uint32_t last_ack_command_ = 0;
  uint8_t last_ack_result_ = 255;
  std::string detail_ = "starting";
  bool status_changed_ = true;
  CommandGuard::Clock::time_point status_sent_{};
  std::optional<Eigen::Quaterniond> fc_attitude_;  // ENU/FLU, from vehicle_odometry
  int64_t last_pose_sent_ns_ = 0;
  uint64_t poses_sent_ = 0, poses_skipped_ = 0, poses_refused_ = 0, imu_published_ = 0, odometry_published_ = 0;
  time::LatencySamples command_latency_, pose_latency_;
  std::atomic<uint64_t> heartbeats_{0};

  std::unique_ptr<transport::Publisher<px4_msgs::msg::dds_::OffboardControlMode_>> heartbeat_pub_;
  std::unique_ptr<transport::Publisher<px4_msgs::msg::dds_::VehicleRatesSetpoint_>> rates_pub_;
  std::unique_ptr<transport::Publisher<px4_msgs::msg::dds_::VehicleCommand_>> command_pub_;
  std::unique_ptr<transport::Publisher<px4_msgs::msg::dds_::VehicleOdometry_>> visual_odometry_pub_;
  std::unique_ptr<transport::Publisher<aeroact_msgs::msg::FcStatus>> status_pub_;
  std::unique_ptr<transport::Publisher<nav_msgs::msg::Odometry>> odometry_pub_;
  std::unique_ptr<transport::Publisher<sensor_msgs::msg::Imu>> imu_pub_;
  std::shared_ptr<void> status_sub_;
  std::unique_ptr<transport::Subscription<px4_msgs::msg::dds_::VehicleCommandAck_>> ack_sub_;
  std::unique_ptr<transport::Subscription<px4_msgs::msg::dds_::VehicleOdometry_>> odometry_sub_;
  std::unique_ptr<transport::Subscription<px4_msgs::msg::dds_::SensorCombined_>> imu_sub_;
  std::unique_ptr<transport::Subscription<geometry_msgs::msg::PoseStamped>> pose_sub_;
  std::unique_ptr<transport::Subscription<aeroact_msgs::msg::SafetyStatus>> safety_sub_;
  std::unique_ptr<transport::Subscription<aeroact_msgs::msg::ControlCommand>> command_sub_;

  std::condition_variable wake_;
  bool stop_ = false;
  std::thread supervisor_;
};

}  // namespace aeroact::fc
