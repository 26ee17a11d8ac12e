#pragma once
// The tracker as a DDS participant. In: the estimator's StateSnapshot, ActionChunks from the
// policy, the flight mode. Out: ControlCommand on tracker/command (the safety monitor forwards
// it to the flight controller in policy mode only), TrackerStatus (with refusal reasons) and the
// sampled reference. It takes control on entering policy mode, holding where the vehicle is
// until the first chunk, and steps on every state sample (so it follows simulation time in
// lockstep SITL and the IMU clock in flight), at most at tracker.rate_hz.
#include <atomic>
#include <deque>
#include <memory>
#include <mutex>

#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/geometry_msgs.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/tracker/sequence_guard.hpp"
#include "aeroact/tracker/tracker.hpp"
#include "aeroact/transport/node.hpp"

namespace aeroact::tracker {

// The stage stamps of each chunk go out as a LatencyReport when its first command is computed
// (or when it is refused), on this node's clock: the system clock, or /clock with use_sim_time.
// The one conversion of a wire ActionChunk to the hand-off's input (float rows as they travelled,
// t_exec and the plan start, the observed state). The batch evaluation uses it too.
ChunkInput chunk_input(const aeroact_msgs::msg::ActionChunk& msg);
// What makes a wire chunk unusable before the hand-off looks at it (empty: nothing): stamps
// that are not finite, an observed orientation that is not a rotation.
std::string malformed_chunk(const aeroact_msgs::msg::ActionChunk& msg);

class TrackerNode {
 public:
  TrackerNode(TrackerSettings settings, transport::Node& node);
  ~TrackerNode();
  uint64_t commands() const { return commands_.load(); }

 private:
  void on_state(const aeroact_msgs::msg::StateSnapshot& msg);
  void on_chunk(const aeroact_msgs::msg::ActionChunk& msg, const transport::SampleInfo& info);
  std::string precheck(const aeroact_msgs::msg::ActionChunk& msg) const;
  void on_mode(const aeroact_msgs::msg::FlightMode& msg);
  void publish_status(double t, const TrackerOutput& out);
  int64_t now_ns() const { return clock_.now_ns(); }
  aeroact_msgs::msg::LatencyReport latency_report(const aeroact_msgs::msg::ActionChunk& chunk, int64_t received_ns);
  void publish_report(aeroact_msgs::msg::LatencyReport r, int64_t applied_ns, const std::string& refusal);
  void publish_applied_reports(double t, int64_t applied_ns);

  Tracker tracker_;
  uint32_t vehicle_id_;
  std::mutex mutex_;
  bool in_control_ = false;
  uint8_t mode_ = 0;
  double last_state_t_ = -1, last_step_t_ = -1e9;
  std::optional<control::MeasuredState> state_;
  double state_yaw_ = 0;
  uint64_t sequence_ = 0, accepted_ = 0, refused_ = 0;
  std::string last_refusal_;
  SequenceGuard sequences_;
  std::atomic<uint64_t> commands_{0};
  const time::Clock& clock_;  // the node's
  // The newest ClockOffset (offboard minus onboard), for the reports' conversion.
  double offset_s_ = 0, offset_uncertainty_s_ = -1;
  // Accepted chunks with no command computed from them yet (a planned chunk waits for its
  // t_exec), oldest first.
  std::deque<aeroact_msgs::msg::LatencyReport> pending_reports_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::ControlCommand>> command_pub_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::TrackerStatus>> status_pub_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::TrajectoryReference>> reference_pub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::StateSnapshot>> state_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::ActionChunk>> chunk_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::FlightMode>> mode_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::ClockOffset>> offset_sub_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::LatencyReport>> latency_pub_;
};

}  // namespace aeroact::tracker
