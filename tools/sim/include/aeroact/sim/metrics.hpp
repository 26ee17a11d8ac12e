#pragma once
// The paper's closed-loop metrics (appendix, "Evaluation Metrics" and "Additional Experimental
// Results"), computed from per-step samples of an episode.
//   d(t) = |p(t) - g(t)|; final distance d(T), T = K - 1 the last valid step;
//   tracking: in-view rate (target centre in the frustum), centered rate (normalized offset
//     <= tau_c), view success (in-view rate >= 80%), collision (any terminated/collision);
//   search: success = (env success or exists t: d(t) <= tau_s) and not collided; collision;
//     final distance.
// The policy is queried every n_replan = max(1, round(1 / (f_server dt))) simulation steps.
#include <iosfwd>
#include <string>
#include <vector>

#include "aeroact/world/scenario.hpp"

namespace aeroact::config {
class Config;
}

namespace aeroact::sim {

int replan_period_steps(double f_server_hz, double dt);

struct MetricParams {
  double centered_threshold = 0.25;    // tau_c
  double search_success_radius = 2.0;  // tau_s
  double view_success_ratio = 0.8;
  double sample_rate_hz = 50;
  static MetricParams from_config(const config::Config& cfg);  // `sim.metrics`
};

struct MetricSample {
  double t = 0;
  double distance = 0;
  bool in_view = false, centered = false;
  bool collision = false, terminated = false;
  bool env_success = false;
};

struct EpisodeResult {
  std::string scenario;
  world::Task task = world::Task::Search;
  uint64_t seed = 0;
  double frequency_hz = 0;  // inference frequency the episode ran at (0: not a policy run)
  std::string label;        // free text column (model, guidance, latency...)
  int steps = 0;            // K
  double final_distance = 0;
  double min_distance = 0;
  double in_view_rate = 0, centered_rate = 0;
  bool view_success = false;
  bool collided = false;     // exists t: terminated or collision
  bool reached = false;      // env success or exists t: d <= tau_s
  bool success = false;      // search: reached and not collided; track: view_success
  bool ended_early = false;  // the samples stop before the episode's duration (a crash)
  double end_time_s = 0;     // episode time of the last sample
};

// duration_s > 0: the episode's scheduled length. Samples that an early end left out (from the
// last sample to duration_s, at sample_rate_hz) count as neither in view nor centered, and the
// episode as terminated; the final distance stays d at the last valid sample.
EpisodeResult score_episode(const std::vector<MetricSample>& samples, world::Task task, const MetricParams& params,
                            double duration_s = 0);

// One row of the paper's tables: the mean over episodes of one (task, frequency, label).
struct TableRow {
  world::Task task = world::Task::Search;
  double frequency_hz = 0;
  std::string label;
  int episodes = 0;
  double view_success = 0, in_view = 0, centered = 0;  // percent
  double success = 0, collision = 0;                   // percent
  double final_distance = 0;                           // m
};

std::vector<TableRow> aggregate(const std::vector<EpisodeResult>& results);
// The two tables in the paper's layout (Markdown), tracking first.
void print_tables(std::ostream& out, const std::vector<TableRow>& rows);
void write_csv(std::ostream& out, const std::vector<EpisodeResult>& results);
void write_json(std::ostream& out, const std::vector<EpisodeResult>& results, const std::vector<TableRow>& rows);

}  // namespace aeroact::sim
