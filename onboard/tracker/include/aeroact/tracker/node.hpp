#pragma once
// The tracker as a DDS participant. In: the estimator's StateSnapshot, ActionChunks from the
// policy, the flight mode. Out: ControlCommand on tracker/command (the safety monitor forwards
// it to the flight controller in policy mode only), TrackerStatus (with refusal reasons) and the
// sampled reference. It takes control on entering policy mode, holding where the vehicle is
// until the first chunk, and steps on every state sample (so it follows simulation time in
// lockstep SITL and the IMU clock in flight), at most at tracker.rate_hz.
#include <atomic>
#include <memory>
#include <mutex>

#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/geometry_msgs.hpp"
#include "aeroact/tracker/tracker.hpp"
#include "aeroact/transport/node.hpp"

namespace aeroact::tracker {

struct TrackerTopics {
  std::string state, chunk, flight_mode, command, status, reference;
  std::string clock_offset;  // aeroact_msgs/ClockOffset (used with tracker.handoff.use_clock_offset_estimate)
  static TrackerTopics from_config(const config::Config& cfg);
};

class TrackerNode {
 public:
  TrackerNode(TrackerSettings settings, TrackerTopics topics, uint32_t vehicle_id, transport::Node& node);
  ~TrackerNode();
  uint64_t commands() const { return commands_.load(); }

 private:
  void on_state(const aeroact_msgs::msg::StateSnapshot& msg);
  void on_chunk(const aeroact_msgs::msg::ActionChunk& msg);
  void on_mode(const aeroact_msgs::msg::FlightMode& msg);
  void publish_status(double t, const TrackerOutput& out);

  Tracker tracker_;
  TrackerTopics topics_;
  uint32_t vehicle_id_;
  std::mutex mutex_;
  bool in_control_ = false;
  uint8_t mode_ = 0;
  double last_state_t_ = -1, last_step_t_ = -1e9;
  std::optional<control::MeasuredState> state_;
  double state_yaw_ = 0;
  uint64_t sequence_ = 0, accepted_ = 0, refused_ = 0;
  std::string last_refusal_;
  std::atomic<uint64_t> commands_{0};
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::ControlCommand>> command_pub_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::TrackerStatus>> status_pub_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::TrajectoryReference>> reference_pub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::StateSnapshot>> state_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::ActionChunk>> chunk_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::FlightMode>> mode_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::ClockOffset>> offset_sub_;
};

}  // namespace aeroact::tracker
