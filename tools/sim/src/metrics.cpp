#include "aeroact/sim/metrics.hpp"

#include <cmath>
#include <iomanip>
#include <map>
#include <ostream>
#include <tuple>

#include "aeroact/config/config.hpp"
#include "aeroact/json/json.hpp"

namespace aeroact::sim {

int replan_period_steps(double f_server_hz, double dt) {
  if (!(f_server_hz > 0) || !(dt > 0)) return 1;
  return std::max(1, static_cast<int>(std::lround(1.0 / (f_server_hz * dt))));
}

MetricParams MetricParams::from_config(const config::Config& cfg) {
  MetricParams p;
  p.centered_threshold = cfg.get<double>("sim.metrics.centered_threshold");
  p.search_success_radius = cfg.get<double>("sim.metrics.search_success_radius");
  p.view_success_ratio = cfg.get<double>("sim.metrics.view_success_ratio");
  p.sample_rate_hz = cfg.get<double>("sim.metrics.sample_rate_hz");
  if (!(p.sample_rate_hz > 0)) throw config::ConfigError("config key 'sim.metrics.sample_rate_hz': must be positive");
  return p;
}

EpisodeResult score_episode(const std::vector<MetricSample>& samples, world::Task task, const MetricParams& params,
                            double duration_s) {
  EpisodeResult r;
  r.task = task;
  r.steps = static_cast<int>(samples.size());
  if (samples.empty()) return r;
  r.end_time_s = samples.back().t;
  // Metric ticks the episode still had after its last sample (its end, e.g. a crash between ticks).
  const double period = 1.0 / params.sample_rate_hz;
  int missing = 0;
  if (duration_s > 0 && samples.back().t < duration_s - 0.5 * period)
    missing = static_cast<int>(std::floor((duration_s - samples.back().t) / period + 1e-6));
  r.ended_early = missing > 0;
  int view = 0, centre = 0;
  bool env_success = false, within = false;
  r.min_distance = samples.front().distance;
  for (const auto& s : samples) {
    view += s.in_view;
    centre += s.centered;
    r.collided = r.collided || s.collision || s.terminated;
    env_success = env_success || s.env_success;
    within = within || s.distance <= params.search_success_radius;
    r.min_distance = std::min(r.min_distance, s.distance);
  }
  r.final_distance = samples.back().distance;  // d(T), T = K - 1
  const int scored = r.steps + missing;        // the episode's own length, not the samples taken
  r.in_view_rate = static_cast<double>(view) / scored;
  r.centered_rate = static_cast<double>(centre) / scored;
  r.view_success = r.in_view_rate >= params.view_success_ratio;
  r.reached = env_success || within;
  r.success = task == world::Task::Search ? (r.reached && !r.collided) : r.view_success;
  return r;
}

std::vector<TableRow> aggregate(const std::vector<EpisodeResult>& results) {
  std::map<std::tuple<int, double, std::string>, TableRow> rows;
  for (const auto& e : results) {
    auto& row = rows[{e.task == world::Task::Track ? 0 : 1, e.frequency_hz, e.label}];
    row.task = e.task;
    row.frequency_hz = e.frequency_hz;
    row.label = e.label;
    ++row.episodes;
    row.view_success += e.view_success;
    row.in_view += e.in_view_rate;
    row.centered += e.centered_rate;
    row.success += e.success;
    row.collision += e.collided;
    row.final_distance += e.final_distance;
  }
  std::vector<TableRow> out;
  for (auto& [key, row] : rows) {
    const double n = row.episodes;
    row.view_success *= 100 / n;
    row.in_view *= 100 / n;
    row.centered *= 100 / n;
    row.success *= 100 / n;
    row.collision *= 100 / n;
    row.final_distance /= n;
    out.push_back(row);
  }
  return out;
}

void print_tables(std::ostream& out, const std::vector<TableRow>& rows) {
  out << std::fixed;
  bool header = false;
  for (const auto& r : rows) {
    if (r.task != world::Task::Track) continue;
    if (!header) {
      out << "Tracking ("
          << "percent; distance in m)\n\n"
          << "| Label | Freq. | Episodes | View succ. | In-view | Centered | Dist. | Coll. |\n"
          << "|---|---|---|---|---|---|---|---|\n";
      header = true;
    }
    out << "| " << (r.label.empty() ? "-" : r.label) << " | " << std::setprecision(0) << r.frequency_hz << " Hz | "
        << r.episodes << " | " << std::setprecision(1) << r.view_success << " | " << r.in_view << " | " << r.centered
        << " | " << std::setprecision(3) << r.final_distance << " | " << std::setprecision(1) << r.collision << " |\n";
  }
  if (header) out << "\n";
  header = false;
  for (const auto& r : rows) {
    if (r.task != world::Task::Search) continue;
    if (!header) {
      out << "Searching (percent; distance in m)\n\n"
          << "| Label | Freq. | Episodes | Success | Collision | Final dist. |\n|---|---|---|---|---|---|\n";
      header = true;
    }
    out << "| " << (r.label.empty() ? "-" : r.label) << " | " << std::setprecision(0) << r.frequency_hz << " Hz | "
        << r.episodes << " | " << std::setprecision(1) << r.success << " | " << r.collision << " | "
        << std::setprecision(3) << r.final_distance << " |\n";
  }
  out << std::defaultfloat;
}

void write_csv(std::ostream& out, const std::vector<EpisodeResult>& results) {
  out << "scenario,task,seed,frequency_hz,label,steps,final_distance,min_distance,in_view_rate,centered_rate,"
         "view_success,collided,reached,success,ended_early,end_time_s\n";
  out << std::setprecision(6);
  for (const auto& e : results)
    out << e.scenario << ',' << to_string(e.task) << ',' << e.seed << ',' << e.frequency_hz << ',' << e.label << ','
        << e.steps << ',' << e.final_distance << ',' << e.min_distance << ',' << e.in_view_rate << ','
        << e.centered_rate << ',' << e.view_success << ',' << e.collided << ',' << e.reached << ',' << e.success << ','
        << e.ended_early << ',' << e.end_time_s << '\n';
}

void write_json(std::ostream& out, const std::vector<EpisodeResult>& results, const std::vector<TableRow>& rows) {
  out << std::setprecision(10) << "{\n  \"episodes\": [\n";
  for (size_t i = 0; i < results.size(); ++i) {
    const auto& e = results[i];
    out << "    {\"scenario\": " << json::quoted(e.scenario) << ", \"task\": \"" << to_string(e.task)
        << "\", \"seed\": " << e.seed << ", \"frequency_hz\": " << e.frequency_hz
        << ", \"label\": " << json::quoted(e.label) << ", \"steps\": " << e.steps
        << ", \"final_distance\": " << e.final_distance << ", \"min_distance\": " << e.min_distance
        << ", \"in_view_rate\": " << e.in_view_rate << ", \"centered_rate\": " << e.centered_rate
        << ", \"view_success\": " << (e.view_success ? "true" : "false")
        << ", \"collided\": " << (e.collided ? "true" : "false") << ", \"reached\": " << (e.reached ? "true" : "false")
        << ", \"success\": " << (e.success ? "true" : "false")
        << ", \"ended_early\": " << (e.ended_early ? "true" : "false") << ", \"end_time_s\": " << e.end_time_s << "}"
        << (i + 1 < results.size() ? "," : "") << "\n";
  }
  out << "  ],\n  \"tables\": [\n";
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    out << "    {\"task\": \"" << to_string(r.task) << "\", \"frequency_hz\": " << r.frequency_hz
        << ", \"label\": " << json::quoted(r.label) << ", \"episodes\": " << r.episodes
        << ", \"view_success\": " << r.view_success << ", \"in_view\": " << r.in_view
        << ", \"centered\": " << r.centered << ", \"success\": " << r.success << ", \"collision\": " << r.collision
        << ", \"final_distance\": " << r.final_distance << "}" << (i + 1 < rows.size() ? "," : "") << "\n";
  }
  out << "  ]\n}\n";
}

}  // namespace aeroact::sim
