#include "aeroact/dataset/plan.hpp"

#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>

#include "aeroact/json/json.hpp"
#include "aeroact/world/scenario.hpp"

namespace aeroact::dataset {

const std::vector<std::string>& search_phrasings() {
  static const std::vector<std::string> p = {"fly to the {}", "go to the {}", "find the {}", "search for the {}",
                                             "head to the {}"};
  return p;
}

const std::vector<std::string>& track_phrasings() {
  static const std::vector<std::string> p = {"follow the {}", "track the {}", "keep the {} in view", "chase the {}"};
  return p;
}

std::string phrase(const std::string& pattern, const std::string& object) {
  const auto at = pattern.find("{}");
  return at == std::string::npos ? pattern : pattern.substr(0, at) + object + pattern.substr(at + 2);
}

EpisodePlan plan_episode(const PlanSettings& s, const config::Config&, int k) {
  EpisodePlan plan;
  const auto& task = s.tasks[static_cast<size_t>(k) % s.tasks.size()];
  plan.scenario_file = task == "search" ? s.search_scenario : s.track_scenario;
  plan.seed = s.seed + static_cast<uint64_t>(k);
  std::mt19937_64 rng(plan.seed * 2654435761ULL + 97);
  auto pick = [&](size_t n) { return std::uniform_int_distribution<size_t>(0, n - 1)(rng); };
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto scenario = world::Scenario::load(plan.scenario_file);
  if (task == "search") {
    std::vector<std::string> targets;
    for (const auto& o : scenario.objects)
      if (o.category != "wall" && o.name != s.hold_out) targets.push_back(o.name);
    if (targets.empty()) throw world::ScenarioError(plan.scenario_file + ": no object to fly to but the held-out one");
    plan.target = targets[pick(targets.size())];
    plan.instruction = phrase(search_phrasings()[pick(search_phrasings().size())], plan.target);
  } else {
    plan.instruction = phrase(track_phrasings()[pick(track_phrasings().size())], scenario.target);
  }
  const double rates[] = {1, 2, 5};
  plan.rate_hz = rates[pick(3)];
  plan.start_offset = trajectory::Vec3(0.5 * unit(rng), 0.5 * unit(rng), 0.2 * unit(rng));
  plan.start_yaw_offset = 0.3 * unit(rng);
  plan.chunk_noise = s.chunk_noise, plan.chunk_noise_std = s.chunk_noise_std;
  // Drawn last: the draws above stay those of a dataset without DAgger.
  if (!s.dagger_checkpoint.empty()) plan.expert_from_s = s.hand_over_max_s * 0.5 * (1 + unit(rng));
  return plan;
}

std::string plan_json(const PlanSettings& s) {
  std::ostringstream j;
  j << "{\"generator\": \"aeroact-dataset\", \"seed\": " << s.seed << ", \"tasks\": [";
  for (size_t i = 0; i < s.tasks.size(); ++i) j << (i ? ", " : "") << json::quoted(s.tasks[i]);
  j << "], \"search_scenario\": " << json::quoted(s.search_scenario)
    << ", \"track_scenario\": " << json::quoted(s.track_scenario) << ", \"hold_out\": " << json::quoted(s.hold_out)
    << ", \"chunk_noise\": " << s.chunk_noise << ", \"chunk_noise_std\": " << s.chunk_noise_std;
  if (!s.dagger_checkpoint.empty())
    j << ", \"dagger_checkpoint\": " << json::quoted(s.dagger_checkpoint)
      << ", \"hand_over_max_s\": " << s.hand_over_max_s;
  // Only when given: the env_args of files made with the defaults stay as they were.
  if (!s.config_file.empty()) j << ", \"config\": " << json::quoted(s.config_file);
  if (!s.config_sets.empty()) {
    j << ", \"set\": [";
    for (size_t i = 0; i < s.config_sets.size(); ++i) j << (i ? ", " : "") << json::quoted(s.config_sets[i]);
    j << "]";
  }
  j << "}";
  return j.str();
}

void Summary::add(const EpisodeRecord& r) {
  ++episodes;
  successes += r.outcome.result.success ? 1 : 0;
  collisions += r.outcome.result.collided ? 1 : 0;
  refused_chunks += r.outcome.chunks_refused;
  steps += static_cast<long>(r.steps());
  for (auto p : r.perturbed) perturbed += p;
  if (!r.flown.empty()) flight_s += r.flown.back().t - r.flown.front().t;
  if (sum.empty()) sum.assign(9, 0.0), sum_sq.assign(9, 0.0);
  for (size_t i = 0; i < r.actions.size(); ++i) {
    sum[i % 9] += r.actions[i];
    sum_sq[i % 9] += static_cast<double>(r.actions[i]) * r.actions[i];
  }
  action_rows += static_cast<long>(r.actions.size() / 9);
}

void Summary::print(std::ostream& out, int kept) const {
  out << std::fixed << std::setprecision(2);
  out << "episodes collected " << episodes << " (kept from before " << kept << "): " << successes << " succeeded, "
      << collisions << " collided, " << refused_chunks << " chunks refused\n";
  out << "steps " << steps << " (frames; " << perturbed << " flown with noise or by the DAgger policy), flight "
      << flight_s / 3600.0 << " h\n";
  static const char* names[] = {"r", "theta", "psi", "v_end.x", "v_end.y", "v_end.z", "a_end.x", "a_end.y", "a_end.z"};
  if (action_rows > 0) {
    out << "action labels (mean +- std over " << action_rows << " actions):";
    for (int i = 0; i < 9; ++i) {
      const double m = sum[i] / action_rows, v = std::max(0.0, sum_sq[i] / action_rows - m * m);
      out << " " << names[i] << " " << m << "+-" << std::sqrt(v);
    }
    out << "\n";
  }
}

}  // namespace aeroact::dataset
