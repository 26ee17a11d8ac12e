// aeroact-mission-eval: the paper's tables for the flight stack's libraries in batch: tracking
// and searching over N episodes per cell of (frequency x guidance x latency x compensation).
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "aeroact/cli/args.hpp"
#include "aeroact/config/config.hpp"
#include "aeroact/eval/mission_eval.hpp"
#include "aeroact/learned/settings.hpp"
#include "aeroact/sim/data_files.hpp"
#include "aeroact/world/scenario.hpp"

namespace {

const char* kUsage = R"(usage: aeroact-mission-eval [options]

Flies every cell of the grid below for N seeded episodes in this process (no DDS): the simulator,
the inference engine with the privileged expert (its sampler and guidance), chunks delivered
after the latency, the tracker (hand-off + OM-MPC) on ground-truth state. Prints the paper's
tracking and searching tables, with the reference's mean peak jump in acceleration and jerk at
chunk switches; progress on stderr.

options:
  --episodes N           episodes per cell (default 20)
  --seed S               first episode seed (default 1)
  --tasks LIST           search,track (default both)
  --rates LIST           inference Hz (default 1,2,5)
  --guidance LIST        none,self,rtc,rtc_hard (default none,self,rtc)
  --latency LIST         seconds from observation to arrival (default 0.184,0.8)
  --compensation LIST    on,off (default on,off)
  --search-scenario F    (default deploy/scenarios/search_yellow_mat.yaml)
  --track-scenario F     (default deploy/scenarios/track_corridor.yaml)
  --checkpoint FILE      fly the learned policy (aeroact-train's policy.pt) instead of the expert:
                         the camera is rendered and the model sees the strided history
  --search-target NAME   search for this object of the scene instead (the unseen-object table)
  --csv FILE             per-episode results
  --trace DIR            each episode's flight (10 Hz: t, position, yaw, velocity, the task's
                         target then -- the search object, the tracked target where it has
                         moved -- and whether the camera sees it, where in the image: -1..1)
                         as DIR/<task>-<rate>hz-<guidance>-seed<N>.csv
  --markdown FILE        the tables (also printed)
)";
const char* kExitCodes = "\nexit codes: 0 done, 2 usage, 3 configuration/scenario error\n";

// One episode's flight for a look behind the tables (what a metric alone can hide).
void write_trace(const std::string& dir, const aeroact::eval::Cell& cell, uint64_t seed,
                 const aeroact::eval::EpisodeOutcome& outcome, const std::vector<aeroact::eval::TickSample>& ticks) {
  std::filesystem::create_directories(dir);
  const auto task = aeroact::world::to_string(outcome.result.task);
  std::ostringstream name;
  name << dir << "/" << task << "-" << cell.rate_hz << "hz-" << aeroact::sampler::to_string(cell.guidance) << "-seed"
       << seed << ".csv";
  std::ofstream out(name.str());
  if (!out) throw std::runtime_error("--trace: cannot write " + name.str());
  out << "# " << task << " '" << outcome.instruction << "', seed " << seed << ", success " << outcome.result.success
      << ", collided " << outcome.result.collided << "\n";
  out << "t,x,y,z,yaw,vx,vy,vz,target_x,target_y,target_z,target_in_view,target_image_x,target_image_y\n";
  out << std::setprecision(9);
  for (const auto& t : ticks) {
    const auto& s = t.truth;
    // The target where it is at this tick (a tracked one moves), not where the episode began.
    const auto& target = t.target_position;
    out << t.t << "," << s.position.x() << "," << s.position.y() << "," << s.position.z() << ","
        << aeroact::trajectory::heading_of(s.orientation.toRotationMatrix()) << "," << s.velocity.x() << ","
        << s.velocity.y() << "," << s.velocity.z() << "," << target.x() << "," << target.y() << "," << target.z() << ","
        << t.target_in_view << "," << t.target_image_x << "," << t.target_image_y << "\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  int episodes = 20;
  uint64_t seed = 1;
  std::vector<std::string> tasks = {"search", "track"}, rates = {"1", "2", "5"}, guidance = {"none", "self", "rtc"},
                           latency = {"0.184", "0.8"}, compensation = {"on", "off"};
  std::string search_file = "deploy/scenarios/search_yellow_mat.yaml",
              track_file = "deploy/scenarios/track_corridor.yaml";
  std::string csv, markdown, checkpoint, search_target, trace;
  cli::Args args("aeroact-mission-eval", std::string(kUsage) + cli::kCommonHelp + kExitCodes, argc, argv);
  args.parse([&](const std::string& a) {
    if (a == "--episodes")
      episodes = static_cast<int>(args.number());
    else if (a == "--seed")
      seed = static_cast<uint64_t>(args.number());
    else if (a == "--tasks")
      tasks = cli::split_list(args.value());
    else if (a == "--rates")
      rates = cli::split_list(args.value());
    else if (a == "--guidance")
      guidance = cli::split_list(args.value());
    else if (a == "--latency")
      latency = cli::split_list(args.value());
    else if (a == "--compensation")
      compensation = cli::split_list(args.value());
    else if (a == "--search-scenario")
      search_file = args.value();
    else if (a == "--track-scenario")
      track_file = args.value();
    else if (a == "--trace")
      trace = args.value();
    else if (a == "--checkpoint")
      checkpoint = args.value();
    else if (a == "--search-target")
      search_target = args.value();
    else if (a == "--csv")
      csv = args.value();
    else if (a == "--markdown")
      markdown = args.value();
    else
      return false;
    return true;
  });
  try {
    const auto cfg = args.load();
    std::vector<eval::Cell> cells;
    for (const auto& task : tasks) {
      if (task != "search" && task != "track") args.usage_error("--tasks: '" + task + "' is not search | track");
      for (const auto& r : rates)
        for (const auto& g : guidance)
          for (const auto& l : latency)
            for (const auto& c : compensation) {
              eval::Cell cell;
              cell.scenario_file = sim::cli::find_data_file(task == "search" ? search_file : track_file);
              cell.rate_hz = std::stod(r);
              if (!(cell.rate_hz > 0)) args.usage_error("--rates: '" + r + "' is not a positive frequency");
              if (!sampler::parse_guidance(g, cell.guidance)) args.usage_error("--guidance: '" + g + "' is unknown");
              cell.latency_s = std::stod(l);
              if (c != "on" && c != "off") args.usage_error("--compensation: '" + c + "' is not on | off");
              cell.compensate = c == "on";
              cells.push_back(cell);
            }
    }
    if (episodes < 1) args.usage_error("--episodes must be at least 1");
    std::unique_ptr<learned::LearnedModel> learned;
    eval::FlightOptions options;
    if (!checkpoint.empty()) {
      auto ls = learned::settings_of(cfg);
      ls.checkpoint = checkpoint;
      learned = std::make_unique<learned::LearnedModel>(ls);
      options.model = learned.get();
      options.camera = true;
      std::cerr << "aeroact-mission-eval: flying " << learned->info().id << "\n";
    }
    std::vector<std::pair<eval::Cell, eval::EpisodeOutcome>> outcomes;
    const size_t total = cells.size() * static_cast<size_t>(episodes);
    const auto start = std::chrono::steady_clock::now();
    size_t done = 0;
    // --search-target applies to the search scenario's cells (the path cells carry).
    const std::string search_path = search_target.empty() ? "" : sim::cli::find_data_file(search_file);
    for (const auto& cell : cells) {
      for (int e = 0; e < episodes; ++e) {
        auto o = options;
        if (!search_target.empty() && cell.scenario_file == search_path) o.target = search_target;
        const uint64_t episode_seed = seed + static_cast<uint64_t>(e);
        std::vector<eval::TickSample> ticks;
        if (!trace.empty())
          o.on_tick = [&ticks](const eval::TickSample& t) {  // 10 Hz of the control ticks
            if (ticks.empty() || t.t >= ticks.back().t + 0.1 - 1e-9) ticks.push_back(t);
          };
        outcomes.emplace_back(cell, eval::run_episode(cfg, cell, episode_seed, o));
        if (!trace.empty()) write_trace(trace, cell, episode_seed, outcomes.back().second, ticks);
        ++done;
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::cerr << "\r" << done << "/" << total << " episodes, " << static_cast<int>(wall) << " s, about "
                  << static_cast<int>(wall / static_cast<double>(done) * static_cast<double>(total - done))
                  << " s left   " << std::flush;
      }
    }
    std::cerr << "\n";
    const auto summary = eval::summarise(outcomes);
    eval::write_markdown(std::cout, summary);
    if (!markdown.empty()) {
      std::ofstream out(markdown);
      eval::write_markdown(out, summary);
    }
    if (!csv.empty()) {
      std::ofstream out(csv);
      eval::write_csv(out, outcomes);
    }
    return 0;
  } catch (const std::invalid_argument&) {
    std::cerr << "aeroact-mission-eval: a list value is not a number\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "aeroact-mission-eval: " << e.what() << "\n";
    return 3;
  }
}
