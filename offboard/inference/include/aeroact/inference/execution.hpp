#pragma once
// Planning a chunk from where the vehicle will be (the service's side of the hand-off): a chunk
// computed from an observation at t_obs cannot start before it reaches the tracker, so it is
// planned to start at t_exec = t_obs + L, L the expected end-to-end latency, from the reference
// the tracker will be flying then. The service knows that reference: it is the chunks it sent,
// decoded exactly as the tracker decodes them (trajectory::ChunkReference::chained from each
// chunk's plan start, on float rows as they travel) and sampled at t_exec as the tracker samples
// its committed reference there. t_exec is not rounded to the previous chunk's action grid: that
// would add up to t_data of latency; guidance pairs new action i with previous action s + i,
// s = floor((t_exec - previous t_exec) / t_data).
#include <cstdint>
#include <deque>
#include <optional>

#include "aeroact/sampler/flow.hpp"
#include "aeroact/trajectory/chunk.hpp"

namespace aeroact::inference {

// The expected latency L from measured ones (capture -> chunk received onboard, from the
// tracker's LatencyReports): a high percentile over a window plus a margin; a fixed value when
// configured; `initial_s` until the first measurement.
struct LatencySettings {
  double fixed_s = 0;  // > 0: always this
  double percentile = 95;
  double margin_s = 0.03;
  double initial_s = 0.3;
  int window = 50;
};

class LatencyEstimate {
 public:
  explicit LatencyEstimate(LatencySettings s = {}) : s_(s) {}
  void add(double latency_s);  // non-finite or negative values are ignored
  double expected() const;
  size_t count() const { return samples_.size(); }

 private:
  LatencySettings s_;
  std::deque<double> samples_;
};

// What the service sent last for a vehicle: the chunk and where it started.
struct SentChunk {
  sampler::Chunk actions;  // as published (canonical ranges)
  int64_t t_exec_ns = 0;
  trajectory::Anchor start;  // world frame, t = 0 at t_exec
};

struct PlannedStart {
  int64_t t_exec_ns = 0;
  trajectory::Anchor start;  // world frame, t = 0 at t_exec
  // Whole actions of the previous chunk started by t_exec (the guidance shift s); -1 when the
  // start is not on the previous chunk (none, or it has run out by t_exec).
  int shift = -1;
};

// t_exec and the start for an observation at t_obs (observed: the state the policy saw, yaw of
// its body), given the previous chunk and the expected latency.
PlannedStart plan_start(int64_t t_obs_ns, const trajectory::Anchor& observed, double expected_latency_s,
                        const std::optional<SentChunk>& previous, const trajectory::ChunkSpec& spec,
                        const trajectory::YawRule& yaw);

// Consistency of two consecutive chunks: the RMS world-frame distance between their references
// (each decoded from its own start, origin t_exec, or t_obs for an observation-anchored chunk)
// at every t_data over the time both cover. -1 when they do not overlap.
double chunk_consistency_rms(const SentChunk& previous, const SentChunk& next, const trajectory::ChunkSpec& spec,
                             const trajectory::YawRule& yaw);

}  // namespace aeroact::inference
