#pragma once
// Planning a chunk from where the vehicle will be (the hand-off's contract, both sides): a chunk
// computed from an observation at t_obs cannot start before it reaches the tracker, so it is
// planned to start at t_exec = t_obs + L, L the expected end-to-end latency, from the reference
// the tracker will be flying then. The sender knows that reference: it is the chunks it sent,
// decoded exactly as the tracker decodes them (ChunkReference::chained from each chunk's plan
// start, on the float rows that travelled) and sampled at t_exec as the tracker samples its
// committed reference there. t_exec is not rounded to the previous chunk's action grid (that
// would add up to t_data of latency); guidance pairs new action i with previous action s + i,
// s = floor((t_exec - previous t_exec) / t_data).
#include <cstdint>
#include <optional>
#include <vector>

#include "aeroact/trajectory/chunk.hpp"

namespace aeroact::trajectory {

// A chunk as it was sent: its rows (the wire's float values) and where it started.
struct SentChunk {
  std::vector<float> rows;
  int64_t t_exec_ns = 0;  // its time origin (t_obs for an observation-anchored chunk)
  Anchor start;           // world frame, t = 0 at t_exec
};

// The reference the tracker flies for a sent chunk (decoded as the tracker decodes it).
ChunkReference decode_sent(const SentChunk& chunk, const ChunkSpec& spec, const YawRule& yaw);

struct PlannedStart {
  int64_t t_exec_ns = 0;
  Anchor start;  // world frame, t = 0 at t_exec
  // Whole actions of the previous chunk started by t_exec (the guidance shift s); -1 when the
  // start is not on the previous chunk (none, or it has run out by t_exec).
  int shift = -1;
};

// t_exec and the start for an observation at t_obs (observed: the state the policy saw, the yaw
// of its body), given the previous sent chunk and the expected latency L: t_exec = t_obs + L, but
// at least t_data after the previous chunk's t_exec (chunks never start out of order).
PlannedStart plan_start(int64_t t_obs_ns, const Anchor& observed, double expected_latency_s,
                        const std::optional<SentChunk>& previous, const ChunkSpec& spec, const YawRule& yaw);

// Consistency of two consecutive chunks: the RMS world-frame distance between their references
// at every t_data over the time both cover; -1 when they do not overlap.
double chunk_consistency_rms(const SentChunk& previous, const SentChunk& next, const ChunkSpec& spec,
                             const YawRule& yaw);

}  // namespace aeroact::trajectory
