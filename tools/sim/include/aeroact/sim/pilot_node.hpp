#pragma once
// The scripted pilot as a DDS participant: it flies on the simulator's ground truth and status
// (same stamp), answering each tick with a ControlCommand stamped with that tick, which is what
// the lockstep simulator waits for.
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include "aeroact/sim/node.hpp"
#include "aeroact/sim/pilot.hpp"

namespace aeroact::sim {

class PilotNode {
 public:
  PilotNode(const SimNodeSettings& settings, const PilotSettings& pilot, transport::Node& node, double mass,
            double gravity);
  ~PilotNode();
  // Flies until stop is set or no ground truth has come for idle_exit_s after the first.
  // Returns the number of commands sent.
  long run(const std::atomic<bool>& stop, double idle_exit_s);

 private:
  void on_truth(const nav_msgs::msg::Odometry& msg);
  void on_status(const aeroact_msgs::msg::SimStatus& msg);
  void try_fly();

  SimNodeSettings settings_;
  PilotSettings pilot_settings_;
  uint32_t vehicle_id_;  // the node's
  double mass_, gravity_;
  std::unique_ptr<ScriptedPilot> pilot_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::ControlCommand>> command_pub_;
  std::shared_ptr<transport::Subscription<nav_msgs::msg::Odometry>> truth_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::SimStatus>> status_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::Instruction>> instruction_sub_;
  std::mutex mutex_;
  std::map<int64_t, nav_msgs::msg::Odometry> truth_;
  std::map<int64_t, aeroact_msgs::msg::SimStatus> status_;
  std::optional<world::Task> task_;
  uint64_t sequence_ = 0;
  int64_t last_answered_ = -1;
  std::atomic<int64_t> last_data_wall_ns_{0};
};

}  // namespace aeroact::sim
