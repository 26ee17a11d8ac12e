#pragma once
// The inference service as a DDS participant serving one or more vehicles. Per vehicle (topics
// under /<namespace>/): in CompressedImage (camera), StateSnapshot (estimator/state) and
// Instruction (instruction, latched, from the safety monitor); out ActionChunk
// (policy/action_chunk) and Heartbeat (offboard/heartbeat: ok / degraded while waiting for
// inputs / error while the model fails, with the reason). Inference runs on its own thread at
// inference.rate_hz per vehicle (or back to back), never inside a DDS callback.
#include <atomic>
#include <memory>
#include <mutex>
#include <thread>

#include "aeroact/inference/engine.hpp"
#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/rosgraph_msgs.hpp"
#include "aeroact/msg/sensor_msgs.hpp"
#include "aeroact/transport/node.hpp"

namespace aeroact::inference {

struct InferenceTopics {
  std::string camera, state, instruction, chunk, heartbeat;  // relative to each vehicle's namespace
  static InferenceTopics from_config(const config::Config& cfg);
};

struct VehicleStats {
  uint64_t chunks = 0, failures = 0, frames_refused = 0;
  std::string last_error;
};

class InferenceNode {
 public:
  InferenceNode(InferenceSettings settings, InferenceTopics topics, model::ActionModel& model, transport::Node& node);
  ~InferenceNode();  // stops the inference and heartbeat threads
  VehicleStats stats(uint32_t vehicle_id) const;

 private:
  struct Vehicle;
  void schedule_loop();
  void heartbeat_loop();
  bool run_one(Vehicle& v);
  int64_t now_ns() const;

  InferenceSettings settings_;
  InferenceTopics topics_;
  time::SystemClock system_clock_;
  time::SimClock sim_clock_;
  std::unique_ptr<InferenceEngine> engine_;
  std::vector<std::unique_ptr<Vehicle>> vehicles_;
  std::shared_ptr<transport::Subscription<rosgraph_msgs::msg::Clock>> clock_sub_;
  std::atomic<bool> stop_{false};
  std::thread scheduler_, heartbeat_;
};

}  // namespace aeroact::inference
