// aeroact-sim-eval: batch evaluation, simulator and pilot in one process (no DDS), the paper's
// tables over many seeded episodes and inference frequencies.
#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>

#include "aeroact/control/config.hpp"
#include "aeroact/sim/batch.hpp"
#include "aeroact/sim/data_files.hpp"
#include "aeroact/sim/node.hpp"

namespace {

const char* kUsage = R"(usage: aeroact-sim-eval [options]

Runs seeded episodes of each scenario at each inference (replanning) frequency with the scripted
pilot, and prints the paper's tracking and searching tables (appendix metrics). Deterministic:
the same options give the same numbers.

options:
  --scenario FILE        scenario YAML (repeatable; default: both deploy/scenarios/ files)
  --episodes N           episodes per scenario and frequency (default 20, as in the paper)
  --frequencies LIST     comma-separated f_server in Hz (default 1,2,5)
  --seed N               first seed (default: config sim.seed); episode i uses seed + i
  --csv FILE             per-episode results
  --json FILE            per-episode results and the tables
  --markdown FILE        the tables
  --config FILE, --set KEY=VALUE   configuration, as everywhere
  -h, --help             this text

exit codes: 0 done, 2 usage, 3 configuration/scenario error
)";

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  std::vector<std::string> scenarios;
  std::vector<double> frequencies = {1, 2, 5};
  int episodes = 20;
  long seed = -1;
  std::string csv_file, json_file, md_file;
  aeroact::cli::Args args("aeroact-sim-eval", kUsage, argc, argv);
  args.parse([&](const std::string& a) {
    if (a == "--scenario") {
      scenarios.push_back(args.value());
    } else if (a == "--episodes") {
      episodes = static_cast<int>(args.number());
      if (episodes < 1) args.usage_error("--episodes must be at least 1");
    } else if (a == "--frequencies") {
      frequencies.clear();
      std::stringstream list(args.value());
      std::string item;
      while (std::getline(list, item, ',')) {
        try {
          frequencies.push_back(std::stod(item));
        } catch (const std::exception&) {
          args.usage_error("--frequencies: '" + item + "' is not a number");
        }
        if (!(frequencies.back() > 0)) args.usage_error("frequencies must be positive");
      }
    } else if (a == "--seed") {
      seed = static_cast<long>(args.number());
    } else if (a == "--csv") {
      csv_file = args.value();
    } else if (a == "--json") {
      json_file = args.value();
    } else if (a == "--markdown") {
      md_file = args.value();
    } else {
      return false;
    }
    return true;
  });
  if (scenarios.empty())
    scenarios = {"deploy/scenarios/track_corridor.yaml", "deploy/scenarios/search_yellow_mat.yaml"};
  try {
    const auto cfg = args.load();
    const auto settings = sim::SimSettings::from_config(cfg);
    const auto node_settings = sim::SimNodeSettings::from_config(cfg);
    const uint64_t first_seed = seed >= 0 ? static_cast<uint64_t>(seed) : settings.seed;
    sim::PilotSettings pilot;
    pilot.gains = control::geometric_gains_from_config(cfg);
    std::vector<world::Scenario> loaded;
    for (const auto& s : scenarios) loaded.push_back(world::Scenario::load(sim::cli::find_data_file(s)));

    std::vector<sim::EpisodeResult> results;
    const int total = static_cast<int>(loaded.size() * frequencies.size()) * episodes;
    double sim_seconds = 0;
    const auto start = std::chrono::steady_clock::now();
    for (const auto& scenario : loaded)
      for (double f : frequencies)
        for (int e = 0; e < episodes; ++e) {
          pilot.replan_hz = f;
          const auto out =
              sim::run_scripted_episode(settings, scenario.make_episode(first_seed + e), pilot, node_settings.tick_s);
          auto r = out.result;
          r.label = "scripted";
          results.push_back(r);
          sim_seconds += out.sim_time;
          const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          std::cerr << "\r[" << results.size() << "/" << total << "] " << scenario.name << " " << f << " Hz seed "
                    << first_seed + e << (r.success ? " success" : " fail   ") << "  ("
                    << static_cast<int>(sim_seconds / wall) << "x real time)   " << std::flush;
        }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cerr << "\n";
    const auto rows = sim::aggregate(results);
    sim::print_tables(std::cout, rows);
    std::cout << "\n"
              << results.size() << " episodes, " << sim_seconds << " s simulated in " << wall
              << " s wall: real-time factor " << sim_seconds / wall << " (dynamics + FC at " << settings.physics_rate_hz
              << " Hz, control at " << 1 / node_settings.tick_s << " Hz, no rendering)\n";
    if (!csv_file.empty()) {
      std::ofstream out(csv_file);
      sim::write_csv(out, results);
    }
    if (!json_file.empty()) {
      std::ofstream out(json_file);
      sim::write_json(out, results, rows);
    }
    if (!md_file.empty()) {
      std::ofstream out(md_file);
      sim::print_tables(out, rows);
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "aeroact-sim-eval: " << e.what() << "\n";
    return 3;
  }
}
