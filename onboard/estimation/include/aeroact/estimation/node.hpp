#pragma once
// The estimator as a DDS participant: PoseStamped (mocap) and Imu in; Odometry, StateSnapshot
// (acceleration and the policy's proprioception) and EstimatorStatus out, in the vehicle's
// namespace. Runs on the sensors' stamps, so it works on system time and on simulation time.
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "aeroact/estimation/estimator.hpp"
#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/geometry_msgs.hpp"
#include "aeroact/msg/nav_msgs.hpp"
#include "aeroact/msg/sensor_msgs.hpp"
#include "aeroact/transport/node.hpp"

namespace aeroact::estimation {

class EstimatorNode {
 public:
  EstimatorNode(EstimatorSettings settings, transport::Node& node);
  ~EstimatorNode();
  uint64_t published() const { return published_.load(); }

 private:
  void on_imu(const sensor_msgs::msg::Imu& msg);
  void on_pose(const geometry_msgs::msg::PoseStamped& msg);
  // `without_imu`: imu_mocap with poses but no IMU: only a LOST status that says so.
  void publish(double t, bool status_only, const std::string& without_imu = "");
  std::string missing_imu();  // why the IMU is missing, or "" when it is not
  void watchdog();

  Estimator estimator_;
  uint32_t vehicle_id_;
  std::mutex mutex_;
  double next_output_t_ = -1;
  double last_sensor_t_ = -1;                               // newest stamp seen
  std::chrono::steady_clock::time_point last_sensor_wall_;  // when it arrived
  std::string last_verdict_;
  uint64_t imu_samples_ = 0;
  std::chrono::steady_clock::time_point last_imu_wall_, last_no_imu_status_;
  std::optional<std::chrono::steady_clock::time_point> first_pose_wall_;
  bool warned_no_imu_ = false;
  std::shared_ptr<transport::Publisher<nav_msgs::msg::Odometry>> odom_pub_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::StateSnapshot>> state_pub_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::EstimatorStatus>> status_pub_;
  std::shared_ptr<transport::Subscription<sensor_msgs::msg::Imu>> imu_sub_;
  std::shared_ptr<transport::Subscription<geometry_msgs::msg::PoseStamped>> pose_sub_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> published_{0};
  std::thread watchdog_;
};

}  // namespace aeroact::estimation
