#pragma once
// Batch evaluation of the flight stack's libraries in one process, without DDS: the simulator,
// the inference engine (sampler + guidance) serving the privileged expert, chunks delivered
// after a fixed latency (executed against t_obs, or - compensation off - as if observed on
// arrival), and the tracker (hand-off + OM-MPC) flying the simulator on ground-truth state.
// One episode per (cell, seed); the paper's metrics plus the reference's discontinuity at chunk
// switches (peak jump in acceleration and jerk).
#include <string>
#include <vector>

#include "aeroact/sampler/flow.hpp"
#include "aeroact/sim/metrics.hpp"
#include "aeroact/tracker/handoff.hpp"

namespace aeroact::config {
class Config;
}

namespace aeroact::eval {

struct Cell {
  std::string scenario_file;
  double rate_hz = 2;
  sampler::GuidanceMode guidance = sampler::GuidanceMode::Self;
  double latency_s = 0.184;
  bool compensate = true;
  std::string label() const;  // "self, 0.184 s, comp"
};

struct EpisodeOutcome {
  sim::EpisodeResult result;
  double peak_accel_jump = 0, peak_jerk_jump = 0;  // reference at chunk switches
  tracker::SwitchGap mean_gap, peak_gap;           // |after - before| of p, v, a, j at the switches
  double consistency_m = -1;                       // mean RMS world distance of consecutive chunks over their overlap
  int chunks_accepted = 0, chunks_refused = 0, chunks_late = 0;
  std::string first_refusal;
};

EpisodeOutcome run_episode(const config::Config& cfg, const Cell& cell, uint64_t seed);

struct CellSummary {
  Cell cell;
  sim::TableRow row;
  double peak_accel_jump = 0, peak_jerk_jump = 0;  // mean over episodes of each one's peak
  double mean_dp = 0, mean_dv = 0;                 // mean over episodes of the mean switch gap
  double consistency_m = 0;                        // mean over episodes (those with a value)
  double refused_per_episode = 0, late_per_episode = 0;
};

std::vector<CellSummary> summarise(const std::vector<std::pair<Cell, EpisodeOutcome>>& outcomes);
void write_markdown(std::ostream& out, const std::vector<CellSummary>& cells);
void write_csv(std::ostream& out, const std::vector<std::pair<Cell, EpisodeOutcome>>& outcomes);

}  // namespace aeroact::eval
