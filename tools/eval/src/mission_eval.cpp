#include "aeroact/eval/mission_eval.hpp"

#include <cmath>
#include <deque>
#include <iomanip>
#include <map>
#include <optional>
#include <ostream>
#include <random>
#include <sstream>

#include "aeroact/config/config.hpp"
#include "aeroact/expert/expert.hpp"
#include "aeroact/inference/engine.hpp"
#include "aeroact/inference/node.hpp"
#include "aeroact/observation/history.hpp"
#include "aeroact/sim/renderer.hpp"
#include "aeroact/sim/simulator.hpp"
#include "aeroact/tracker/delivery.hpp"
#include "aeroact/tracker/node.hpp"
#include "aeroact/tracker/tracker.hpp"
#include "aeroact/trajectory/execution.hpp"
#include "aeroact/trajectory/frames.hpp"

namespace aeroact::eval {

std::string Cell::label() const {
  std::ostringstream s;
  s << sampler::to_string(guidance) << ", " << latency_s << " s, " << (compensate ? "comp" : "no comp");
  return s.str();
}

EpisodeOutcome run_episode(const config::Config& base, const Cell& cell, uint64_t seed, const FlightOptions& options) {
  auto cfg = base;
  // The expert is privileged and in-view is geometric: frames are rendered only for a model
  // that sees them (or a dataset).
  cfg.set(std::string("sim.camera.enabled=") + (options.camera ? "true" : "false"));
  cfg.set("expert.scenario=" + cell.scenario_file);
  // The simulator's world fences the tracker's chunks (deploy/config/sitl_world.yaml).
  cfg.set("safety.triggers.geofence.min=[-45.0, -45.0, -1.0]");
  cfg.set("safety.triggers.geofence.max=[45.0, 45.0, 4.0]");
  const auto sim_settings = sim::SimSettings::from_config(cfg);
  const auto tracker_settings = tracker::TrackerSettings::from_config(cfg);
  auto inference_settings = inference::InferenceSettings::from_config(cfg);
  inference_settings.guidance = cell.guidance;
  // Compensation on: planned from where the vehicle will be (t_exec = t_obs + the expected
  // latency, measured from the chunks' arrivals as the live service measures it from the
  // tracker's reports) and executed against time. Off: planned from the observation and
  // executed from arrival, as if it were fresh.
  inference_settings.plan_ahead = cell.compensate;
  inference_settings.emulated_latency_s = 0;  // delivery is delayed below
  const auto scenario = world::Scenario::load(cell.scenario_file);
  auto episode = scenario.make_episode(seed);
  if (!options.target.empty()) {
    if (episode.task != world::Task::Search)
      throw world::ScenarioError("another target: only a search scenario has objects to pick");
    const auto names = episode.scene.object_names();
    bool known = false;
    for (const auto& o : episode.scene.objects) known |= o.name == options.target && o.category != "wall";
    if (!known)
      throw world::ScenarioError("target '" + options.target + "': the scenario has no such object (" + names + ")");
    episode.target = options.target;
    episode.instruction = "fly to the " + options.target;
  }
  if (!options.instruction.empty()) episode.instruction = options.instruction;
  episode.start_position += options.start_offset;
  episode.start_yaw = trajectory::wrap_angle(episode.start_yaw + options.start_yaw_offset);
  sim::Simulator sim(sim_settings, episode);
  tracker::Tracker tracker(tracker_settings);
  tracker.manager().hold(0, episode.start_position, episode.start_yaw);
  expert::ExpertModel expert(expert::ExpertSettings::from_config(cfg));
  model::ActionModel& model = options.model ? *options.model : expert;
  time::SimClock clock;
  inference::InferenceEngine engine(inference_settings, model, clock);
  const bool hand_over = options.model && options.expert_from_s >= 0;
  std::optional<inference::InferenceEngine> expert_engine;
  if (hand_over) expert_engine.emplace(inference_settings, expert, clock);
  std::mt19937_64 rng(seed * 7919 + 17);
  std::mt19937_64 noise_rng(options.noise_seed * 104729 + seed);
  std::normal_distribution<double> noise(0.0, options.chunk_noise_std);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  double perturbed_until = -1;
  // The camera as the simulator process has it: rendered at its rate, JPEG-encoded, decoded by
  // the service's decoder into the strided history.
  std::unique_ptr<sim::Renderer> renderer;
  if (options.camera) renderer = std::make_unique<sim::Renderer>(sim_settings.camera);
  observation::StridedHistory history(inference_settings.history);
  double next_frame = 0;

  tracker::DelayedDelivery delivered;
  inference::ChunkMemory memory(inference_settings.latency);
  std::deque<std::pair<double, double>> arrivals;  // (arrival, latency) not yet measured
  std::optional<trajectory::SentChunk> last_sent;
  double consistency_sum = 0;
  int consistency_n = 0;
  EpisodeOutcome out;
  const double dt = 1.0 / tracker_settings.rate_hz;
  const double period = 1.0 / cell.rate_hz;
  double next_inference = 0;
  long tick = 0;
  uint64_t sequence = 0;
  std::map<uint64_t, inference::ChunkMemory::ChunkId> sent_ids;  // what the refusals name
  while (!sim.finished()) {
    const double t = sim.time();
    const auto& truth = sim.truth();
    TickSample tick_sample;
    tick_sample.t = t;
    tick_sample.truth.stamp_ns = time::from_seconds(t);
    tick_sample.truth.position = truth.p, tick_sample.truth.velocity = truth.v;
    tick_sample.truth.acceleration = sim.acceleration(), tick_sample.truth.orientation = truth.q;
    const auto s9 = trajectory::proprioception({truth.p, truth.v, sim.acceleration(), truth.q});
    for (int i = 0; i < 9; ++i) tick_sample.truth.proprioception[i] = s9[i];
    // The model's last chunk is flown until the expert's first one arrives (a period and the
    // latency after the hand-over).
    tick_sample.perturbed = t < perturbed_until || (hand_over && t < options.expert_from_s + period + cell.latency_s);
    if (options.on_tick) {  // only an observer reads where the target is (the grid has none)
      tick_sample.target_position = sim.target_position();
      if (const auto seen = sim.target_projection(); sim::in_view(seen)) {
        tick_sample.target_in_view = true;
        tick_sample.target_image_x = 2 * seen.u / sim_settings.camera.width - 1;
        tick_sample.target_image_y = 2 * seen.v / sim_settings.camera.height - 1;
      }
    }
    if (renderer && t + 1e-9 >= next_frame) {
      next_frame += 1.0 / sim_settings.camera.rate_hz;
      const auto image = renderer->render(sim.scene(), truth.p, truth.q);
      auto frame = std::make_shared<observation::Frame>();
      frame->stamp_ns = std::max<int64_t>(1, time::from_seconds(t));  // 0 is "not set"
      frame->jpeg = sim::encode_jpeg(image, sim_settings.camera.jpeg_quality);
      if (const auto why = observation::decode_jpeg(frame->jpeg, *frame); !why.empty())
        throw std::runtime_error("camera frame at " + std::to_string(t) + " s: " + why);
      if (const auto why = history.push_decoded(frame, frame->stamp_ns); !why.empty())
        throw std::runtime_error("camera frame at " + std::to_string(t) + " s refused: " + why);
      tick_sample.frame = frame;
    }
    if (options.on_tick) options.on_tick(tick_sample);
    // Latency reports reach the service when their chunk has arrived onboard.
    while (!arrivals.empty() && arrivals.front().first <= t + 1e-9) {
      memory.on_latency(arrivals.front().second);
      arrivals.pop_front();
    }
    if (t + 1e-9 >= next_inference) {
      inference::Job job;
      auto& o = job.obs;
      o.t_obs_ns = time::from_seconds(t);
      o.state.stamp_ns = o.t_obs_ns;
      o.state.position = truth.p, o.state.velocity = truth.v, o.state.acceleration = sim.acceleration();
      o.state.orientation = truth.q;
      o.state.proprioception = tick_sample.truth.proprioception;
      o.instruction = episode.instruction;
      o.task_kind = episode.task == world::Task::Search ? 1 : 2;  // Instruction_Constants::TASK_*
      if (renderer) {
        auto selection = history.select();
        o.frames = std::move(selection.frames);
        o.padded = selection.padded;
        o.t_obs_ns = selection.t_newest_ns;  // the newest frame's capture (this tick's)
      }
      expert.on_truth(o.vehicle_id, o.t_obs_ns,
                      expert::EpisodeTruth{episode.scenario, episode.seed, sim.episode_time()});
      memory.fill(job);
      clock.set(o.t_obs_ns);
      auto r = (hand_over && t + 1e-9 >= options.expert_from_s ? *expert_engine : engine).run(job, rng);
      ++out.inferences;
      if (auto* chunk = std::get_if<inference::ChunkResult>(&r)) {
        chunk->sequence = ++sequence;
        memory.commit(*chunk);
        sent_ids[sequence] = {sequence, chunk->t_obs_ns, chunk->t_exec_ns};
        // The wire conversions of the live path, both ways (float rows, t_exec, plan start).
        auto c = tracker::chunk_input(inference::chunk_message(*chunk, 0, inference_settings, o.t_obs_ns));
        if (options.chunk_noise > 0 && uniform(noise_rng) < options.chunk_noise) {
          for (auto& x : c.rows) x = static_cast<float>(x + noise(noise_rng));
          // Flown from its start until the next chunk takes over (one period, after the latency).
          perturbed_until = t + cell.latency_s + period;
        }
        delivered.send(t + cell.latency_s, c);
        arrivals.emplace_back(t + cell.latency_s, cell.latency_s);
        const trajectory::SentChunk sent{c.rows, chunk->t_exec_ns > 0 ? chunk->t_exec_ns : chunk->t_obs_ns,
                                         chunk->start};
        if (last_sent) {
          const double rms =
              trajectory::chunk_consistency_rms(*last_sent, sent, inference_settings.spec(), inference_settings.yaw);
          if (rms >= 0) consistency_sum += rms, ++consistency_n;
        }
        last_sent = sent;
      } else {
        ++out.chunks_refused;
        if (out.first_refusal.empty()) out.first_refusal = std::get<std::string>(r);
      }
      next_inference += period;
    }
    delivered.deliver(t, tracker.manager(), cell.compensate);
    // A refusal reaches the service (its LatencyReport): as the live service does, the next
    // chunk is not chained onto the refused one.
    if (delivered.last_refused_sequence != 0) memory.on_report(sent_ids.at(delivered.last_refused_sequence), false);
    delivered.last_refused_sequence = 0;
    control::MeasuredState s{truth.p, truth.v, truth.q.toRotationMatrix(), truth.w};
    const auto cmd = tracker.compute(t, s);
    sim.command(cmd.setpoint.collective_thrust_n, cmd.setpoint.body_rates, true);
    tracker.command_sent(t, cmd.setpoint);
    ++tick;
    sim.advance_to(tick * dt);
  }
  out.chunks_accepted = delivered.accepted;
  out.chunks_refused += delivered.refused;
  out.chunks_late = delivered.late;
  if (out.first_refusal.empty()) out.first_refusal = delivered.first_refusal;
  out.peak_gap = delivered.peak;
  out.mean_gap = delivered.mean();
  out.peak_accel_jump = delivered.peak.a, out.peak_jerk_jump = delivered.peak.j;
  out.consistency_m = consistency_n ? consistency_sum / consistency_n : -1;
  out.result = sim.result();
  out.instruction = episode.instruction, out.target = episode.target;
  if (episode.task == world::Task::Search)
    for (const auto& o : episode.scene.objects)
      if (o.name == episode.target) out.target_position = o.shape.centre;
  out.result.frequency_hz = cell.rate_hz;
  out.result.label = cell.label();
  return out;
}

std::vector<CellSummary> summarise(const std::vector<std::pair<Cell, EpisodeOutcome>>& outcomes) {
  std::vector<CellSummary> cells;
  std::map<std::string, size_t> index;
  std::map<std::string, std::vector<sim::EpisodeResult>> results;
  std::map<std::string, int> consistency_n;
  for (const auto& [cell, o] : outcomes) {
    const std::string key = cell.scenario_file + "|" + std::to_string(cell.rate_hz) + "|" + cell.label();
    if (!index.count(key)) {
      index[key] = cells.size();
      CellSummary fresh;
      fresh.cell = cell;
      cells.push_back(fresh);
    }
    auto& c = cells[index[key]];
    results[key].push_back(o.result);
    c.peak_accel_jump += o.peak_accel_jump;
    c.peak_jerk_jump += o.peak_jerk_jump;
    c.mean_dp += o.mean_gap.p;
    c.mean_dv += o.mean_gap.v;
    if (o.consistency_m >= 0) c.consistency_m += o.consistency_m, ++consistency_n[key];
    c.refused_per_episode += o.chunks_refused;
    c.late_per_episode += o.chunks_late;
  }
  for (const auto& [key, i] : index) {
    auto& c = cells[i];
    const auto rows = sim::aggregate(results[key]);
    c.row = rows.front();
    const double n = static_cast<double>(results[key].size());
    c.peak_accel_jump /= n, c.peak_jerk_jump /= n, c.refused_per_episode /= n, c.late_per_episode /= n;
    c.mean_dp /= n, c.mean_dv /= n;
    c.consistency_m = consistency_n[key] ? c.consistency_m / consistency_n[key] : -1;
  }
  return cells;
}

void write_markdown(std::ostream& out, const std::vector<CellSummary>& cells) {
  out << std::fixed << std::setprecision(1);
  for (auto task : {world::Task::Track, world::Task::Search}) {
    bool any = false;
    for (const auto& c : cells) any |= c.row.task == task;
    if (!any) continue;
    if (task == world::Task::Track) {
      out << "Tracking (percent; distance in m; switch gaps: Δp, Δv mean per switch, Δa, Δj mean per-episode peak; "
             "consistency: RMS world distance of consecutive chunks over their overlap)\n\n"
          << "| Guidance, latency, compensation | Freq. | Episodes | View succ. | In-view | Centered | Dist. | Coll. "
             "| Δp m | Δv m/s | Δa m/s² | Δj m/s³ | Consist. m | Refused/ep. | Late/ep. |\n"
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    } else {
      out << "Searching (percent; distance in m; switch gaps and consistency as above)\n\n"
          << "| Guidance, latency, compensation | Freq. | Episodes | Success | Collision | Final dist. "
             "| Δp m | Δv m/s | Δa m/s² | Δj m/s³ | Consist. m | Refused/ep. | Late/ep. |\n"
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    }
    for (const auto& c : cells) {
      if (c.row.task != task) continue;
      const auto& r = c.row;
      out << "| " << c.cell.label() << " | " << std::setprecision(0) << r.frequency_hz << " Hz | " << r.episodes
          << " | " << std::setprecision(1);
      if (task == world::Task::Track)
        out << r.view_success << " | " << r.in_view << " | " << r.centered << " | " << std::setprecision(3)
            << r.final_distance << " | " << std::setprecision(1) << r.collision;
      else
        out << r.success << " | " << r.collision << " | " << std::setprecision(3) << r.final_distance;
      out << std::setprecision(3) << " | " << c.mean_dp << " | " << c.mean_dv << std::setprecision(2) << " | "
          << c.peak_accel_jump << " | " << c.peak_jerk_jump << " | " << std::setprecision(3) << c.consistency_m << " | "
          << std::setprecision(1) << c.refused_per_episode << " | " << c.late_per_episode << " |\n";
    }
    out << "\n";
  }
}

void write_csv(std::ostream& out, const std::vector<std::pair<Cell, EpisodeOutcome>>& outcomes) {
  out << "scenario,task,seed,rate_hz,guidance,latency_s,compensate,success,collided,in_view_rate,centered_rate,"
         "view_success,final_distance,ended_early,end_time_s,mean_dp,mean_dv,mean_da,mean_dj,peak_accel_jump,"
         "peak_jerk_jump,consistency_m,chunks_accepted,chunks_refused,chunks_late\n";
  for (const auto& [cell, o] : outcomes) {
    const auto& r = o.result;
    out << r.scenario << "," << world::to_string(r.task) << "," << r.seed << "," << cell.rate_hz << ","
        << sampler::to_string(cell.guidance) << "," << cell.latency_s << "," << (cell.compensate ? 1 : 0) << ","
        << r.success << "," << r.collided << "," << r.in_view_rate << "," << r.centered_rate << "," << r.view_success
        << "," << r.final_distance << "," << r.ended_early << "," << r.end_time_s << "," << o.mean_gap.p << ","
        << o.mean_gap.v << "," << o.mean_gap.a << "," << o.mean_gap.j << "," << o.peak_accel_jump << ","
        << o.peak_jerk_jump << "," << o.consistency_m << "," << o.chunks_accepted << "," << o.chunks_refused << ","
        << o.chunks_late << "\n";
  }
}

}  // namespace aeroact::eval
