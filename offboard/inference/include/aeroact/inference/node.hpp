#pragma once
// The inference service as a DDS participant serving one or more vehicles. Per vehicle (topics
// under /<namespace>/): in CompressedImage (camera), StateSnapshot (estimator/state) and
// Instruction (instruction, latched, from the safety monitor); out ActionChunk
// (policy/action_chunk) and Heartbeat (offboard/heartbeat: ok / degraded while waiting for
// inputs / error while the model fails, with the reason). Inference runs on its own thread at
// inference.rate_hz per vehicle (or back to back), never inside a DDS callback.
#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "aeroact/inference/engine.hpp"
#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/sensor_msgs.hpp"
#include "aeroact/transport/node.hpp"

namespace aeroact::inference {

struct VehicleStats {
  uint64_t chunks = 0, failures = 0, frames_refused = 0;
  uint64_t batched = 0;  // chunks sampled together with other vehicles' (one model call per step)
  std::string last_error;
};

// Where the time of one published chunk went (wall clock, seconds).
struct ChunkTiming {
  double receive_to_publish_s = 0;  // the newest frame's arrival -> the chunk's publish
  double start_to_publish_s = 0;    // inference start -> publish
  double model_s = 0;               // of which in the model
  double emulated_wait_s = 0;       // of which emulated model latency
  size_t batch_size = 1;            // vehicles in the model calls that made it
  // The stages before the start (0 when the frame's arrival is no longer known): in the camera
  // callback (JPEG decode, into the history), waiting for the scheduler (its wake-up, its turn
  // after other vehicles), taking the job (history selection, state match, chunk memory).
  double decode_s = 0, queued_s = 0, prepare_s = 0;
  // The service's own share: receive -> publish minus model and emulated time.
  double overhead_s() const { return receive_to_publish_s - model_s - emulated_wait_s; }
};

// Keeps freed frame-sized buffers (~230 KB per 320x240 frame, twice per decode) in the heap
// instead of returning them to the kernel: glibc maps allocations that large afresh each time,
// and the page faults of touching them cost ~1 ms per frame on a small VM (measured with
// aeroact-bench-inference). Process-wide; called by aeroact-inference at start.
void keep_frame_buffers_in_heap();

// The one conversion of an inference result to its wire message (frame_sent / frame_received
// are the caller's: they come from the frame's arrival). The batch evaluation uses it too.
aeroact_msgs::msg::ActionChunk chunk_message(const ChunkResult& r, uint32_t vehicle_id,
                                             const InferenceSettings& settings, int64_t now_ns);

class InferenceNode {
 public:
  InferenceNode(InferenceSettings settings, transport::Node& node, model::ActionModel& model);
  ~InferenceNode();  // stops the inference and heartbeat threads
  VehicleStats stats(uint32_t vehicle_id) const;
  std::vector<ChunkTiming> timings(uint32_t vehicle_id) const;  // the last 10000 chunks

 private:
  struct Vehicle;
  void schedule_loop();
  void heartbeat_loop();
  std::optional<Job> take_job(Vehicle& v);  // the vehicle's next job, or none (waiting is set)
  // Publishes (or holds) an inference's chunk, or counts its failure; true when published.
  // When the job was taken (from, to) and its inference started: the chunk's timing stages.
  struct JobTimes {
    std::chrono::steady_clock::time_point taking, taken, started;
  };
  bool publish_result(Vehicle& v, std::variant<ChunkResult, std::string>& out, const JobTimes& times,
                      size_t batch_size);
  bool waits_for_fresh_frame(Vehicle& v, int64_t now) const;
  int64_t next_slot(int64_t due_ns, int64_t pass_ns, int64_t period) const;  // rate mode
  int64_t now_ns() const;

  InferenceSettings settings_;
  time::Clock& clock_;  // the node's
  std::unique_ptr<InferenceEngine> engine_;
  std::vector<std::unique_ptr<Vehicle>> vehicles_;
  std::atomic<bool> stop_{false};
  std::mutex wake_mutex_;
  std::condition_variable wake_;  // a frame arrived (back-to-back mode starts on it)
  bool frame_pending_ = false;    // guarded by wake_mutex_
  std::thread scheduler_, heartbeat_;
};

}  // namespace aeroact::inference
