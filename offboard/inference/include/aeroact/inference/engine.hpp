#pragma once
// The inference service without DDS: per-vehicle observation state (strided frame history,
// recent state snapshots, the instruction, the previous chunk) and one inference step
// (observation -> model context -> guided flow-matching sample -> chunk with its stamps).
// The DDS node (node.hpp) feeds it and publishes what it returns; the tests drive it directly.
#include <deque>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include "aeroact/inference/execution.hpp"
#include "aeroact/model/model.hpp"
#include "aeroact/observation/history.hpp"
#include "aeroact/sampler/flow.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/trajectory/execution.hpp"

namespace aeroact::config {
class Config;
}

namespace aeroact::inference {

struct VehicleEntry {
  uint32_t id = 0;
  std::string ns;  // ROS namespace of its topics, e.g. drone0
};

struct InferenceSettings {
  std::vector<VehicleEntry> vehicles;
  double rate_hz = 2.0;  // inference frequency per vehicle; 0: back to back (as soon as a new frame)
  double frame_fresh_s = 0.01, frame_wait_s = 0.11;  // rate mode: wait for a fresh frame, this long at most
  // Vehicles due at once share one model call per step (InferenceEngine::run_batch), and their
  // slots share one grid (rate mode) so that they coincide; false: one vehicle at a time.
  bool batch = true;
  observation::HistorySettings history;
  double state_tolerance_s = 0.1;  // the state used must be this close to the newest frame
  sampler::SamplerSettings sampler;
  uint64_t seed = 1;
  sampler::GuidanceMode guidance = sampler::GuidanceMode::Self;
  // t_infer of the guidance index arithmetic: > 0 a fixed value, 0: the expected end-to-end
  // latency (the vehicle's LatencyEstimate), which is what the paper's t_infer stands for.
  double guidance_latency_s = 0;
  // With plan_ahead, guidance keeps chunks consistent rather than covering the latency (the
  // chunk starts at t_exec already): at most this many rows are guided (0: no cap).
  int guidance_max_prefix = 1;
  bool plan_ahead = true;   // plan each chunk from where the vehicle will be at t_exec (execution.hpp)
  double hold_chunk_s = 0;  // SITL/tests: each chunk is published this long after its inference ends
  LatencySettings latency;
  trajectory::YawRule yaw;        // the decoder's (trajectory section), to replay what was sent
  double emulated_latency_s = 0;  // SITL: an inference takes at least this long on the node's clock
  int num_actions = 24, action_dim = 9;
  double t_data = 0.1, segment_duration = 2.0;
  trajectory::ChunkSpec spec() const;
  std::string model_kind = "hover";  // a kind of the program's model registry (registry.hpp)
  double heartbeat_hz = 5.0;
  static InferenceSettings from_config(const config::Config& cfg);  // `inference`, `trajectory`
};

struct ChunkResult {
  uint64_t sequence = 0;
  std::string model_id;
  sampler::Chunk actions;
  int64_t t_obs_ns = 0;
  int64_t t_exec_ns = 0;     // when action 0 starts (0: planned from the observation, at t_obs)
  trajectory::Anchor start;  // what it was planned from (world frame), with t_exec
  observation::VehicleState state;
  int64_t start_ns = 0, end_ns = 0;  // on the node's clock
  sampler::GuidanceMode guidance = sampler::GuidanceMode::None;
  int guided_prefix = 0;
  int padded_frames = 0;
  double model_s = 0;          // spent in the model (its own report for a worker, else timed here)
  double emulated_wait_s = 0;  // spent waiting for inference.model.emulated_latency_s
};

// One inference's inputs, copied out of the channel so that the model runs without its lock.
struct Job {
  observation::Observation obs;
  std::optional<sampler::Chunk> previous;  // the vehicle's previous clean chunk
  int64_t previous_t_obs_ns = 0;
  std::optional<trajectory::SentChunk> previous_sent;  // the same with where it started (plan_ahead)
  double expected_latency_s = 0;                       // L: capture -> chunk onboard, expected
};

// What one vehicle's next inference needs from the ones before it: the previous chunk (guidance),
// where it started (plan_ahead) and the expected latency. The service's channel and the batch
// evaluation keep it alike.
class ChunkMemory {
 public:
  explicit ChunkMemory(const LatencySettings& latency) : latency_(latency) {}
  void fill(Job& job) const;          // previous chunk, its start, the expected latency
  void commit(const ChunkResult& r);  // r (with its sequence number) was published
  // The vehicle's verdict on one of our chunks (its LatencyReport names it by sequence number,
  // t_obs and t_exec; a report of a chunk we did not send - a stranger's, a misrouted one - has
  // other stamps and changes nothing). When it refused the chunk the next one would start from,
  // the next one is not chained onto it - every chunk after a refusal would start where the
  // vehicle is not and be refused too - but onto the newest earlier chunk it did not refuse (the
  // one its tracker flies), or, with none, planned from the observed state. A refusal of a chunk
  // it already accepted is a replay's and changes nothing; an acceptance of a chunk newer than
  // the one chained onto chains onto it. True when the plan start changed.
  struct ChunkId {
    uint64_t sequence = 0;
    int64_t t_obs_ns = 0, t_exec_ns = 0;
  };
  bool on_report(const ChunkId& chunk, bool accepted);
  bool sent(const ChunkId& chunk) const;  // one of the last few chunks committed
  void forget();                          // no previous chunk: the next is planned from the observed state, unguided
  void on_latency(double latency_s) { latency_.add(latency_s); }
  double expected_latency_s() const { return latency_.expected(); }

 private:
  struct Sent {
    uint64_t sequence = 0;
    int64_t t_exec_ns = 0;
    bool accepted = false;
    sampler::Chunk actions;
    int64_t t_obs_ns = 0;
    std::optional<trajectory::SentChunk> sent;
    bool refused = false;
  };
  std::deque<Sent> recent_;      // the last few committed, oldest first
  std::optional<Sent> chained_;  // what the next chunk starts from (none: the observed state)
  LatencyEstimate latency_;
};

// Everything the service knows about one vehicle.
class VehicleChannel {
 public:
  VehicleChannel(VehicleEntry entry, const InferenceSettings& settings);
  const VehicleEntry& entry() const { return entry_; }

  // Each returns "" when accepted, else the reason it was refused (nothing changed).
  std::string on_frame(int64_t stamp_ns, const std::string& format, std::vector<uint8_t> data, int64_t now_ns);
  std::string on_state(const observation::VehicleState& state);
  std::string on_instruction(const std::string& text, uint8_t task_kind);
  // A measured capture -> chunk-onboard latency (the tracker's LatencyReport).
  void on_latency(double latency_s) { memory_.on_latency(latency_s); }
  // The tracker's verdict on one of our chunks (its LatencyReport; ChunkMemory::on_report).
  bool on_report(const ChunkMemory::ChunkId& chunk, bool accepted) { return memory_.on_report(chunk, accepted); }
  bool sent(const ChunkMemory::ChunkId& chunk) const { return memory_.sent(chunk); }

  // What is missing before an inference can run ("" when ready): frames, state, instruction.
  std::string not_ready() const;
  bool has_new_frame() const { return history_.newest_stamp_ns() > last_t_obs_ns_; }
  // The observation for the newest frame, or the reason there is none.
  std::variant<observation::Observation, std::string> observation() const;
  std::variant<Job, std::string> prepare() const;
  // Records a published chunk: the next inference is guided by it; returns its sequence number.
  uint64_t commit(const ChunkResult& r);
  std::mt19937_64& rng() { return rng_; }  // the scheduler thread's only

  const observation::StridedHistory& history() const { return history_; }
  uint64_t frames_refused() const { return frames_refused_; }

 private:
  VehicleEntry entry_;
  double state_tolerance_s_;
  observation::StridedHistory history_;
  std::deque<observation::VehicleState> states_;  // increasing stamps, a few seconds
  std::string instruction_;
  uint8_t task_kind_ = 0;
  bool has_instruction_ = false;
  ChunkMemory memory_;         // the previous chunk (guidance, plan start), the expected latency
  int64_t last_t_obs_ns_ = 0;  // newest frame inferred on
  uint64_t sequence_ = 0;
  uint64_t frames_refused_ = 0;
  std::mt19937_64 rng_;
};

class InferenceEngine {
 public:
  // Not thread-safe: one thread runs inferences (the model is called from it only).
  InferenceEngine(InferenceSettings settings, model::ActionModel& model, time::Clock& clock);
  // One inference on the vehicle's newest observation. Returns the chunk, or why there is none
  // (not ready, model error, non-finite output): the channel's previous chunk is kept then.
  std::variant<ChunkResult, std::string> infer(VehicleChannel& channel);
  // The same in steps, for callers that hold a lock around prepare and commit only.
  std::variant<ChunkResult, std::string> run(const Job& job, std::mt19937_64& rng);
  // Several vehicles' jobs (each with its vehicle's generator) sampled in lock step, each model
  // call made once for all of them (ActionModel's batched forms). One result per job, in order;
  // a model error fails them all, a bad output only its own.
  std::vector<std::variant<ChunkResult, std::string>> run_batch(const std::vector<const Job*>& jobs,
                                                                const std::vector<std::mt19937_64*>& rngs);
  const InferenceSettings& settings() const { return settings_; }
  // Waits on the engine's clock (wall or simulation time).
  void wait_until(int64_t t_ns) const;

 private:
  InferenceSettings settings_;
  model::ActionModel& model_;
  time::Clock& clock_;
};

}  // namespace aeroact::inference
