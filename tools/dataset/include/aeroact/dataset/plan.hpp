#pragma once
// What a dataset's episodes are: episode k's task, seed, target, phrasing, rate, start offset and
// noise, drawn from (seed, k) alone so that a resumed or partial collection matches a full one;
// and the summary printed at the end.
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "aeroact/dataset/collect.hpp"

namespace aeroact::dataset {

struct PlanSettings {
  uint64_t seed = 1000;
  std::vector<std::string> tasks = {"search", "track"};
  std::string search_scenario = "deploy/scenarios/search_yellow_mat.yaml";
  std::string track_scenario = "deploy/scenarios/track_corridor.yaml";
  std::string hold_out = "green crate";
  double chunk_noise = 0.3, chunk_noise_std = 0.1;
  // DAgger: a learned policy (aeroact-train's policy.pt) flies each episode until a time drawn
  // in [0, hand_over_max_s], then the expert takes over ("" the expert flies throughout).
  std::string dagger_checkpoint;
  double hand_over_max_s = 12;
  // The configuration over the defaults that the episodes were flown with (--config, --set):
  // recorded so that --resume refuses a file made with other settings.
  std::string config_file;
  std::vector<std::string> config_sets;
};

// The phrasings an instruction is drawn from ({} is the object's name).
const std::vector<std::string>& search_phrasings();
const std::vector<std::string>& track_phrasings();
std::string phrase(const std::string& pattern, const std::string& object);

EpisodePlan plan_episode(const PlanSettings& settings, const config::Config& cfg, int k);
std::string plan_json(const PlanSettings& settings);  // stored as /data env_args

struct Summary {
  int episodes = 0, successes = 0, collisions = 0, refused_chunks = 0;
  long steps = 0, perturbed = 0;
  double flight_s = 0;
  std::vector<double> sum, sum_sq;  // per action element, over every step's chunk
  long action_rows = 0;
  void add(const EpisodeRecord& record);
  void print(std::ostream& out, int kept_from_before) const;
};

}  // namespace aeroact::dataset
