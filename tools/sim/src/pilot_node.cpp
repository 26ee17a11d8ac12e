#include "aeroact/sim/pilot_node.hpp"

#include <chrono>
#include <thread>

#include "aeroact/log/log.hpp"
#include "aeroact/sim/wire.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/topics/topics.hpp"

namespace aeroact::sim {

PilotNode::PilotNode(const SimNodeSettings& settings, const PilotSettings& pilot, transport::Node& node, double mass,
                     double gravity)
    : settings_(settings), pilot_settings_(pilot), vehicle_id_(node.vehicle_id()), mass_(mass), gravity_(gravity) {
  command_pub_ = node.create_publisher(topics::kFcCommand);
  instruction_sub_ = node.create_subscription(
      topics::kSimInstruction, [this](const aeroact_msgs::msg::Instruction& msg, const transport::SampleInfo&) {
        std::lock_guard lock(mutex_);
        task_ = msg.task_kind() == aeroact_msgs::msg::Instruction_Constants::TASK_TRACK ? world::Task::Track
                                                                                        : world::Task::Search;
      });
  truth_sub_ = node.create_subscription(topics::kGroundTruth, [this](const nav_msgs::msg::Odometry& msg,
                                                                     const transport::SampleInfo&) { on_truth(msg); });
  status_sub_ = node.create_subscription(topics::kSimStatus, [this](const aeroact_msgs::msg::SimStatus& msg,
                                                                    const transport::SampleInfo&) { on_status(msg); });
}

PilotNode::~PilotNode() {
  truth_sub_.reset();
  status_sub_.reset();
  instruction_sub_.reset();
}

void PilotNode::on_truth(const nav_msgs::msg::Odometry& msg) {
  std::lock_guard lock(mutex_);
  const int64_t stamp = time::to_ns(msg.header().stamp());
  if (stamp <= last_answered_) return;  // a repeat of a tick already answered
  truth_[stamp] = msg;
  try_fly();
}

void PilotNode::on_status(const aeroact_msgs::msg::SimStatus& msg) {
  std::lock_guard lock(mutex_);
  const int64_t stamp = time::to_ns(msg.header().stamp());
  if (stamp <= last_answered_) return;
  status_[stamp] = msg;
  try_fly();
}

void PilotNode::try_fly() {
  last_data_wall_ns_ = time::SystemClock().now_ns();
  if (!task_) return;  // the instruction says which task this is
  if (!pilot_) pilot_ = std::make_unique<ScriptedPilot>(pilot_settings_, *task_, mass_, gravity_);
  // Answer every tick for which both messages are here, oldest first.
  while (!truth_.empty()) {
    const auto it = truth_.begin();
    const auto st = status_.find(it->first);
    if (st == status_.end()) break;
    const RateCommand cmd = pilot_->control(pilot_observation(it->second, st->second));
    command_pub_->publish(command_message(cmd, it->first, vehicle_id_, ++sequence_));
    last_answered_ = it->first;
    status_.erase(status_.begin(), std::next(st));
    truth_.erase(it);
  }
  // Unpaired leftovers older than a second are dropped (a lost sample must not stall us).
  const int64_t newest =
      std::max(truth_.empty() ? 0 : truth_.rbegin()->first, status_.empty() ? 0 : status_.rbegin()->first);
  while (!truth_.empty() && truth_.begin()->first < newest - 1000000000LL) truth_.erase(truth_.begin());
  while (!status_.empty() && status_.begin()->first < newest - 1000000000LL) status_.erase(status_.begin());
}

long PilotNode::run(const std::atomic<bool>& stop, double idle_exit_s) {
  while (!stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const int64_t last = last_data_wall_ns_.load();
    if (last > 0 && time::SystemClock().now_ns() - last > static_cast<int64_t>(idle_exit_s * 1e9)) {
      log::info("pilot", "no ground truth for ", idle_exit_s, " s: the episode is over");
      break;
    }
  }
  std::lock_guard lock(mutex_);
  return static_cast<long>(sequence_);
}

}  // namespace aeroact::sim
