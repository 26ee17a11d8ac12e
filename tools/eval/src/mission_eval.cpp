#include "aeroact/eval/mission_eval.hpp"

#include <cmath>
#include <deque>
#include <iomanip>
#include <map>
#include <ostream>
#include <random>
#include <sstream>

#include "aeroact/config/config.hpp"
#include "aeroact/expert/expert.hpp"
#include "aeroact/inference/engine.hpp"
#include "aeroact/sim/simulator.hpp"
#include "aeroact/tracker/delivery.hpp"
#include "aeroact/tracker/tracker.hpp"
#include "aeroact/trajectory/frames.hpp"

namespace aeroact::eval {

std::string Cell::label() const {
  std::ostringstream s;
  s << sampler::to_string(guidance) << ", " << latency_s << " s, " << (compensate ? "comp" : "no comp");
  return s.str();
}

EpisodeOutcome run_episode(const config::Config& base, const Cell& cell, uint64_t seed) {
  auto cfg = base;
  cfg.set("sim.camera.enabled=false");  // the expert is privileged; in-view is geometric
  cfg.set("expert.scenario=" + cell.scenario_file);
  const auto sim_settings = sim::SimSettings::from_config(cfg);
  const auto tracker_settings = tracker::TrackerSettings::from_config(cfg);
  auto inference_settings = inference::InferenceSettings::from_config(cfg);
  inference_settings.guidance = cell.guidance;
  inference_settings.guidance_latency_s = std::max(cell.latency_s, 1e-3);  // t_infer of the index arithmetic
  inference_settings.emulated_latency_s = 0;                               // delivery is delayed below
  const auto scenario = sim::Scenario::load(cell.scenario_file);
  const auto episode = scenario.make_episode(seed);
  sim::Simulator sim(sim_settings, episode);
  tracker::Tracker tracker(tracker_settings);
  tracker.manager().hold(0, episode.start_position, episode.start_yaw);
  expert::ExpertModel expert(expert::ExpertSettings::from_config(cfg));
  time::SimClock clock;
  inference::InferenceEngine engine(inference_settings, expert, clock);
  std::mt19937_64 rng(seed * 7919 + 17);

  tracker::DelayedDelivery delivered;
  std::optional<sampler::Chunk> previous;
  int64_t previous_t_obs = 0;
  EpisodeOutcome out;
  const double dt = 1.0 / tracker_settings.rate_hz;
  const double period = 1.0 / cell.rate_hz;
  double next_inference = 0;
  long tick = 0;
  uint64_t sequence = 0;
  while (!sim.finished()) {
    const double t = sim.time();
    const auto& truth = sim.truth();
    const double yaw = trajectory::heading_of(truth.q.toRotationMatrix());
    if (t + 1e-9 >= next_inference) {
      inference::Job job;
      auto& o = job.obs;
      o.t_obs_ns = time::from_seconds(t);
      o.state.stamp_ns = o.t_obs_ns;
      o.state.position = truth.p, o.state.velocity = truth.v, o.state.acceleration = sim.acceleration();
      o.state.orientation = truth.q;
      o.instruction = episode.instruction;
      o.privileged.valid = true;
      o.privileged.scenario = episode.scenario;
      o.privileged.seed = episode.seed;
      o.privileged.episode_time_s = sim.episode_time();
      o.privileged.target_position = sim.target_position();
      job.previous = previous;
      job.previous_t_obs_ns = previous_t_obs;
      job.previous_inference_s = cell.latency_s;
      clock.set(o.t_obs_ns);
      auto r = engine.run(job, rng);
      if (auto* chunk = std::get_if<inference::ChunkResult>(&r)) {
        previous = chunk->actions;
        previous_t_obs = o.t_obs_ns;
        tracker::ChunkInput c;
        c.sequence = ++sequence;
        c.t_obs = t;
        c.rows = model::rows_of(chunk->actions);
        c.observed = trajectory::Anchor{0, truth.p, truth.v, sim.acceleration(), yaw};
        delivered.send(t + cell.latency_s, c);
      } else {
        ++out.chunks_refused;
        if (out.first_refusal.empty()) out.first_refusal = std::get<std::string>(r);
      }
      next_inference += period;
    }
    delivered.deliver(t, tracker.manager(), cell.compensate);
    control::MeasuredState s{truth.p, truth.v, truth.q.toRotationMatrix(), truth.w};
    const auto cmd = tracker.compute(t, s);
    sim.command(cmd.setpoint.collective_thrust_n, cmd.setpoint.body_rates, true);
    ++tick;
    sim.advance_to(tick * dt);
  }
  out.chunks_accepted = delivered.accepted;
  out.chunks_refused += delivered.refused;
  if (out.first_refusal.empty()) out.first_refusal = delivered.first_refusal;
  out.peak_accel_jump = delivered.peak_accel_jump, out.peak_jerk_jump = delivered.peak_jerk_jump;
  out.result = sim.result();
  out.result.frequency_hz = cell.rate_hz;
  out.result.label = cell.label();
  return out;
}

std::vector<CellSummary> summarise(const std::vector<std::pair<Cell, EpisodeOutcome>>& outcomes) {
  std::vector<CellSummary> cells;
  std::map<std::string, size_t> index;
  std::map<std::string, std::vector<sim::EpisodeResult>> results;
  for (const auto& [cell, o] : outcomes) {
    const std::string key = cell.scenario_file + "|" + std::to_string(cell.rate_hz) + "|" + cell.label();
    if (!index.count(key)) {
      index[key] = cells.size();
      cells.push_back({cell, {}, 0, 0, 0});
    }
    auto& c = cells[index[key]];
    results[key].push_back(o.result);
    c.peak_accel_jump += o.peak_accel_jump;
    c.peak_jerk_jump += o.peak_jerk_jump;
    c.refused_per_episode += o.chunks_refused;
  }
  for (const auto& [key, i] : index) {
    auto& c = cells[i];
    const auto rows = sim::aggregate(results[key]);
    c.row = rows.front();
    const double n = static_cast<double>(results[key].size());
    c.peak_accel_jump /= n, c.peak_jerk_jump /= n, c.refused_per_episode /= n;
  }
  return cells;
}

void write_markdown(std::ostream& out, const std::vector<CellSummary>& cells) {
  out << std::fixed << std::setprecision(1);
  for (auto task : {sim::Task::Track, sim::Task::Search}) {
    bool any = false;
    for (const auto& c : cells) any |= c.row.task == task;
    if (!any) continue;
    if (task == sim::Task::Track) {
      out << "Tracking (percent; distance in m; jumps: mean per-episode peak at chunk switches)\n\n"
          << "| Guidance, latency, compensation | Freq. | Episodes | View succ. | In-view | Centered | Dist. | Coll. "
             "| Accel jump m/s² | Jerk jump m/s³ | Refused/ep. |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
    } else {
      out << "Searching (percent; distance in m; jumps: mean per-episode peak at chunk switches)\n\n"
          << "| Guidance, latency, compensation | Freq. | Episodes | Success | Collision | Final dist. "
             "| Accel jump m/s² | Jerk jump m/s³ | Refused/ep. |\n|---|---|---|---|---|---|---|---|---|\n";
    }
    for (const auto& c : cells) {
      if (c.row.task != task) continue;
      const auto& r = c.row;
      out << "| " << c.cell.label() << " | " << std::setprecision(0) << r.frequency_hz << " Hz | " << r.episodes
          << " | " << std::setprecision(1);
      if (task == sim::Task::Track)
        out << r.view_success << " | " << r.in_view << " | " << r.centered << " | " << std::setprecision(3)
            << r.final_distance << " | " << std::setprecision(1) << r.collision;
      else
        out << r.success << " | " << r.collision << " | " << std::setprecision(3) << r.final_distance;
      out << std::setprecision(2) << " | " << c.peak_accel_jump << " | " << c.peak_jerk_jump << " | "
          << std::setprecision(1) << c.refused_per_episode << " |\n";
    }
    out << "\n";
  }
}

void write_csv(std::ostream& out, const std::vector<std::pair<Cell, EpisodeOutcome>>& outcomes) {
  out << "scenario,task,seed,rate_hz,guidance,latency_s,compensate,success,collided,in_view_rate,centered_rate,"
         "view_success,final_distance,peak_accel_jump,peak_jerk_jump,chunks_accepted,chunks_refused\n";
  for (const auto& [cell, o] : outcomes) {
    const auto& r = o.result;
    out << r.scenario << "," << sim::to_string(r.task) << "," << r.seed << "," << cell.rate_hz << ","
        << sampler::to_string(cell.guidance) << "," << cell.latency_s << "," << (cell.compensate ? 1 : 0) << ","
        << r.success << "," << r.collided << "," << r.in_view_rate << "," << r.centered_rate << "," << r.view_success
        << "," << r.final_distance << "," << o.peak_accel_jump << "," << o.peak_jerk_jump << "," << o.chunks_accepted
        << "," << o.chunks_refused << "\n";
  }
}

}  // namespace aeroact::eval
