#pragma once
// Batch evaluation: simulator and pilot linked into one process, no DDS, deterministic from the
// seed. The loop is the same as the distributed lockstep one (aeroact-sim + a pilot process):
// at every control tick the pilot sees the tick's ground-truth messages and its command applies
// from that tick on.
#include <functional>
#include <string>
#include <vector>

#include "aeroact/sim/pilot.hpp"
#include "aeroact/sim/simulator.hpp"

namespace aeroact::sim {

struct BatchEpisode {
  EpisodeResult result;
  RigidState final_state;
  double sim_time = 0;
  long control_ticks = 0;
};

BatchEpisode run_scripted_episode(const SimSettings& settings, const world::Episode& episode,
                                  const PilotSettings& pilot, double control_tick_s);

// Simulation ticks expressed as exact nanoseconds (what travels in stamps).
inline int64_t tick_ns(long k, double tick_s) {
  return static_cast<int64_t>(k) * static_cast<int64_t>(tick_s * 1e9 + 0.5);
}

}  // namespace aeroact::sim
