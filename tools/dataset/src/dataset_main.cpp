// aeroact-dataset: demonstrations for a learned policy, written to HDF5 (robomimic's layout).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <random>
#include <set>

#include "aeroact/cli/args.hpp"
#include "aeroact/config/config.hpp"
#include "aeroact/dataset/collect.hpp"
#include "aeroact/dataset/plan.hpp"
#include "aeroact/learned/settings.hpp"
#include "aeroact/sim/data_files.hpp"
#include "aeroact/trajectory/settings.hpp"

namespace {

const char* kUsage = R"(usage: aeroact-dataset --out FILE [options]

The privileged expert flies N seeded episodes (the batch closed loop: sampler, hand-off, OM-MPC,
the simulator with its camera rendered) and every camera frame becomes one step: the frame
(JPEG, and 64 x 48 RGB for training), the true state, the proprioception s = [v, a, u_z] and
the chunk label computed from the trajectory flown after it (trajectory::encode_chunk).
Episodes alternate between the tasks; each draws its target (search: any object of the scene
but the held-out one), its phrasing, its inference rate (1, 2 or 5 Hz), a start offset, and
flies some chunks with noise added (DAgger-style: the expert recovers, the data covers it).
Episode k is the same for the same --seed whatever else was collected, so --resume continues
an interrupted file. Progress on stderr; a summary at the end.

options:
  --out FILE             the HDF5 file (refused if it exists, unless --resume or --force)
  --episodes N           episodes in all (default 40)
  --seed S               seed of episode 0's draws (default 1000)
  --tasks LIST           search,track (default both, alternating)
  --search-scenario F    (default deploy/scenarios/search_yellow_mat.yaml)
  --track-scenario F     (default deploy/scenarios/track_corridor.yaml)
  --hold-out NAME        search object never used as a target (default "green crate": the
                         evaluation's unseen object); "" none
  --noise P              probability a chunk is flown with noise (default 0.3)
  --noise-std X          per action element (default 0.1)
  --dagger CHECKPOINT    DAgger: this learned policy (aeroact-train's policy.pt) flies each
                         episode until a drawn time, then the expert takes over; only the
                         expert's steps are labelled (the steps before are flagged perturbed)
  --hand-over-max S      the hand-over time is drawn in [0, S] s (default 12)
  --resume               keep the complete episodes FILE has, collect the rest
  --force                overwrite FILE
)";
const char* kExitCodes = "\nexit codes: 0 done, 2 usage, 3 configuration/scenario/file error\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  dataset::PlanSettings plans;
  std::string out;
  bool resume = false, force = false;
  int episodes = 40;
  cli::Args args("aeroact-dataset", std::string(kUsage) + cli::kCommonHelp + kExitCodes, argc, argv);
  args.parse([&](const std::string& a) {
    if (a == "--out")
      out = args.value();
    else if (a == "--episodes")
      episodes = static_cast<int>(args.number());
    else if (a == "--seed")
      plans.seed = static_cast<uint64_t>(args.number());
    else if (a == "--tasks")
      plans.tasks = cli::split_list(args.value());
    else if (a == "--search-scenario")
      plans.search_scenario = args.value();
    else if (a == "--track-scenario")
      plans.track_scenario = args.value();
    else if (a == "--hold-out")
      plans.hold_out = args.value();
    else if (a == "--noise")
      plans.chunk_noise = args.number();
    else if (a == "--noise-std")
      plans.chunk_noise_std = args.number();
    else if (a == "--dagger")
      plans.dagger_checkpoint = args.value();
    else if (a == "--hand-over-max")
      plans.hand_over_max_s = args.number();
    else if (a == "--resume")
      resume = true;
    else if (a == "--force")
      force = true;
    else
      return false;
    return true;
  });
  if (out.empty()) args.usage_error("--out FILE is required");
  if (episodes < 1) args.usage_error("--episodes must be at least 1");
  if (plans.tasks.empty()) args.usage_error("--tasks: none given");
  for (const auto& t : plans.tasks)
    if (t != "search" && t != "track") args.usage_error("--tasks: '" + t + "' is not search | track");
  if (!(plans.chunk_noise >= 0 && plans.chunk_noise <= 1)) args.usage_error("--noise must be in [0, 1]");
  if (resume && force) args.usage_error("--resume and --force exclude each other");
  if (!(plans.hand_over_max_s >= 0)) args.usage_error("--hand-over-max must be at least 0");
  plans.config_file = args.config_file();
  plans.config_sets = args.user_sets();
  try {
    const auto cfg = args.load();
    plans.search_scenario = sim::cli::find_data_file(plans.search_scenario);
    plans.track_scenario = sim::cli::find_data_file(plans.track_scenario);
    dataset::CollectSettings settings;
    const auto traj = trajectory::TrajectorySettings::from_config(cfg);
    settings.spec = traj.spec;
    settings.yaw = traj.yaw;
    std::unique_ptr<learned::LearnedModel> dagger;
    if (!plans.dagger_checkpoint.empty()) {
      auto ls = learned::settings_of(cfg);
      ls.checkpoint = plans.dagger_checkpoint;
      dagger = std::make_unique<learned::LearnedModel>(ls);
      settings.model = dagger.get();
      std::cerr << "aeroact-dataset: DAgger with " << dagger->info().id << "\n";
    }
    const bool exists = std::filesystem::exists(out);
    if (exists && !resume && !force) {
      std::cerr << "aeroact-dataset: " << out << " exists (--resume to continue it, --force to overwrite)\n";
      return 3;
    }
    const std::string env_args = dataset::plan_json(plans);
    dataset::File file(out, exists && resume ? dataset::File::Mode::ReadWrite : dataset::File::Mode::Truncate);
    std::set<int> have;
    if (exists && resume) {
      auto data = file.open_group("data");
      if (data.attr_string("env_args") != env_args) {
        std::cerr << "aeroact-dataset: " << out << " was collected with other settings:\n  "
                  << data.attr_string("env_args") << "\nnot\n  " << env_args << "\n";
        return 3;
      }
      for (const auto& name : data.children()) {
        if (name.find(".partial") != std::string::npos) {
          data.remove(name);  // an interrupted episode
          continue;
        }
        if (name.rfind("demo_", 0) == 0) have.insert(std::stoi(name.substr(5)));
      }
    }
    dataset::start_dataset(file, settings, env_args);
    dataset::Summary summary;
    const auto start = std::chrono::steady_clock::now();
    int done = 0, todo = 0;
    for (int k = 0; k < episodes; ++k) todo += have.count(k) ? 0 : 1;
    for (int k = 0; k < episodes; ++k) {
      if (have.count(k)) continue;
      const auto plan = dataset::plan_episode(plans, cfg, k);
      const auto record = dataset::collect_episode(cfg, plan, settings);
      dataset::write_episode(file, k, record);
      summary.add(record);
      ++done;
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::cerr << "\r" << done << "/" << todo << " episodes (" << summary.steps << " steps), "
                << static_cast<int>(wall) << " s, about " << static_cast<int>(wall / done * (todo - done))
                << " s left   " << std::flush;
    }
    std::cerr << "\n";
    dataset::finish_dataset(file);
    summary.print(std::cout, static_cast<int>(have.size()));
    std::cout << "wrote " << out << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "\naeroact-dataset: " << e.what() << "\n";
    return 3;
  }
}
