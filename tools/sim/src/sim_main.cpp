// aeroact-sim: the SITL simulator process (one vehicle, one episode) over DDS.
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "aeroact/runner/runner.hpp"
#include "aeroact/sim/data_files.hpp"
#include "aeroact/sim/fleet.hpp"
#include "aeroact/sim/node.hpp"

namespace {

using namespace aeroact;

struct SimFlags {
  std::string scenario_file, mode, results_file, snapshot_file, path_file;
  long seed = -1;
  double duration = -1;
  bool camera = true, on_ground = false, start_on_mission = false;
  std::vector<sim::DropoutWindow> dropouts;
  std::vector<std::string> others;  // --other-vehicle
  std::string target;               // --target
  std::string fleet_file;           // --fleet
  Eigen::Vector3d start_offset = Eigen::Vector3d::Zero();

  bool parse(cli::Args& args, const std::string& a) {
    if (a == "--scenario")
      scenario_file = args.value();
    else if (a == "--seed")
      seed = static_cast<long>(args.number());
    else if (a == "--mode")
      mode = args.value();
    else if (a == "--duration")
      duration = args.number();
    else if (a == "--no-camera")
      camera = false;
    else if (a == "--on-ground")
      on_ground = true;
    else if (a == "--start-on-mission")
      on_ground = start_on_mission = true;
    else if (a == "--results")
      results_file = args.value();
    else if (a == "--mocap-dropout") {
      const std::string v = args.value();
      const auto colon = v.find(':');
      char* end = nullptr;
      const double at = colon == std::string::npos ? -1 : std::strtod(v.c_str(), &end);
      const std::string rest = colon == std::string::npos ? "" : v.substr(colon + 1);
      const double length = rest == "inf" ? 1e9 : std::strtod(rest.c_str(), nullptr);
      if (colon == std::string::npos || !(at >= 0) || !(length > 0))
        args.usage_error("--mocap-dropout wants AT:SECONDS (e.g. 5:1 or 5:inf), not '" + v + "'");
      dropouts.push_back({at, length});
    } else if (a == "--other-vehicle")
      others.push_back(args.value());
    else if (a == "--fleet")
      fleet_file = args.value();
    else if (a == "--target")
      target = args.value();
    else if (a == "--start-offset") {
      const std::string v = args.value();
      double x = 0, y = 0, z = 0;
      char c1 = 0, c2 = 0;
      std::istringstream in(v);
      if (!(in >> x >> c1 >> y >> c2 >> z) || c1 != ',' || c2 != ',' || !std::isfinite(x + y + z) || !in.eof())
        args.usage_error("--start-offset wants X,Y,Z in metres (e.g. 0,3,0), not '" + v + "'");
      start_offset = {x, y, z};
    } else if (a == "--snapshot")
      snapshot_file = args.value();
    else if (a == "--save-target-path")
      path_file = args.value();
    else
      return false;
    return true;
  }

  // --fleet: this vehicle's entry (by transport.namespace) sets the scenario, its target and
  // start, and the others are the fleet's other vehicles.
  void join_fleet(const config::Config& cfg) {
    if (fleet_file.empty()) return;
    const auto fleet = sim::Fleet::load(sim::cli::find_data_file(fleet_file));
    const auto ns = cfg.get<std::string>("transport.namespace");
    const auto* me = fleet.find(ns);
    if (me == nullptr) throw world::ScenarioError(fleet_file + ": no vehicle with namespace '" + ns + "'");
    if (me->id != cfg.get<uint32_t>("transport.vehicle_id"))
      throw world::ScenarioError(fleet_file + ": " + ns + " is vehicle " + std::to_string(me->id) +
                                 ", this simulator's transport.vehicle_id is " +
                                 std::to_string(cfg.get<uint32_t>("transport.vehicle_id")));
    if (scenario_file.empty()) scenario_file = fleet.scenario_file;
    if (target.empty()) target = me->target;
    start_offset += me->start_offset;
    for (const auto& v : fleet.vehicles)
      if (v.ns != ns) others.push_back(v.ns);
    fleet_file.clear();  // joined once
  }

  config::Config apply(config::Config cfg) {
    join_fleet(cfg);
    if (!mode.empty()) cfg.set("sim.clock.mode=" + mode);
    if (seed >= 0) cfg.set("sim.seed=" + std::to_string(seed));
    if (!camera) cfg.set("sim.camera.enabled=false");
    if (!others.empty()) {
      std::string list;
      for (const auto& o : others) list += (list.empty() ? "" : ", ") + o;
      cfg.set("sim.fleet.others=[" + list + "]");
    }
    return cfg;
  }

  world::Episode episode(const config::Config& cfg, const sim::SimSettings& settings) const {
    const auto scenario = world::Scenario::load(
        sim::cli::find_data_file(scenario_file.empty() ? cfg.get<std::string>("sim.scenario") : scenario_file));
    auto e = scenario.make_episode(settings.seed);
    if (duration > 0) e.duration_s = duration;
    if (on_ground) e.airborne = false;
    e.start_position += start_offset;
    if (!target.empty()) {
      // Another object of the same world to fly to (a fleet: one task per vehicle); the world
      // itself, drawn from the seed, is unchanged.
      if (e.task != world::Task::Search)
        throw world::ScenarioError("--target: only a search scenario has objects to pick");
      const auto* o = e.scene.find(target);
      if (o == nullptr || o->category == "wall")
        throw world::ScenarioError("--target '" + target + "': the scenario has no such object (" +
                                   e.scene.object_names() + ")");
      e.target = target;
      e.instruction = "fly to the " + target;
    }
    return e;
  }
};

// The simulator, its renderer and its DDS node, and how the episode went.
struct SimProcess {
  SimProcess(const sim::SimSettings& settings, world::Episode episode) : simulator(settings, std::move(episode)) {}
  sim::Simulator simulator;
  std::unique_ptr<sim::Renderer> renderer;
  std::unique_ptr<sim::SimNode> node;
  sim::SimRunStats stats;
  bool interrupted = false;
};

void report(const SimProcess& p, const std::string& results_file) {
  const auto& simulator = p.simulator;
  const auto result = simulator.result();
  std::cout << "episode done: t=" << simulator.time() << " s, wall " << p.stats.wall_s << " s (real-time factor "
            << simulator.time() / std::max(p.stats.wall_s, 1e-9) << "), " << p.stats.commands << " commands, "
            << p.stats.commands_refused << " refused, " << p.stats.frames << " frames, " << p.stats.lockstep_timeouts
            << " lockstep timeouts, at most " << p.stats.max_behind_s * 1000 << " ms behind real time\n";
  if (simulator.events().collided)
    std::cout << "collision with '" << simulator.events().collision_with << "' at t=" << simulator.events().collision_t
              << " s\n";
  std::cout << "metrics: task " << world::to_string(result.task) << ", final distance " << result.final_distance
            << " m, min distance " << result.min_distance << " m, in-view " << 100 * result.in_view_rate
            << " %, centered " << 100 * result.centered_rate << " %, collided " << (result.collided ? "yes" : "no")
            << ", success " << (result.success ? "yes" : "no") << std::endl;
  if (!results_file.empty()) {
    std::ofstream out(results_file);
    sim::write_json(out, {result}, sim::aggregate({result}));
  }
}

}  // namespace

int main(int argc, char** argv) {
  SimFlags flags;
  runner::Program p;
  p.name = "aeroact-sim";
  p.node_name = "aeroact_sim";
  p.takes_sim_time = false;
  p.usage = R"(usage: aeroact-sim [options]

Simulates one quadrotor through one episode of a scenario and publishes, in the vehicle's
namespace: mocap/pose (PoseStamped), imu/data (Imu), camera/image/compressed (JPEG),
camera/camera_info, sim/ground_truth (Odometry), sim/status (SimStatus), sim/instruction; in lockstep
also /clock. It flies the ControlCommands it receives on fc/command. At the end it prints the
episode's metrics (paper appendix) and writes them if asked.

options:
  --scenario FILE        scenario YAML (default: config sim.scenario)
  --seed N               episode seed (default: config sim.seed)
  --mode MODE            realtime | lockstep (default: config sim.clock.mode)
  --duration S           run the episode for S seconds (default: the scenario's duration)
  --no-camera            do not render or publish images
  --on-ground            start the episode on the floor, disarmed (default: as the scenario says)
  --start-on-mission     fly a mission: start on the floor and begin the episode (target motion,
                         scoring, duration) when the safety monitor starts the mission
  --results FILE         write the episode's metrics as JSON
  --fleet FILE           fly as one vehicle of a fleet file (deploy/scenarios/fleet_*.yaml): its
                         entry for transport.namespace gives the scenario, target and start, the
                         other entries the other vehicles
  --target NAME          search this object of the scene instead of the scenario's (the same
                         world; the instruction becomes "fly to the NAME")
  --start-offset X,Y,Z   start this far from the scenario's start, m (a fleet: apart)
  --other-vehicle NS     another vehicle of this world, simulated by its own aeroact-sim: heard
                         on NS/sim/ground_truth, it is a solid box here (repeatable; sim.fleet)
  --mocap-dropout AT:S   fault injection: no mocap from AT s after the episode start for S s
                         (S = inf: never back); repeatable
  --snapshot FILE        render the episode's first camera frame to FILE (JPEG) and exit
  --save-target-path F   write the episode's target path (CSV, tracking) and exit
)";
  p.exit_codes = "0 episode flown to its end, 1 interrupted, 2 usage, 3 configuration/scenario/DDS error";
  p.flag = [&flags](cli::Args& args, const std::string& a) { return flags.parse(args, a); };
  // A snapshot or a saved target path needs no DDS.
  p.offline = [&flags](const config::Config& base) -> std::optional<int> {
    if (flags.path_file.empty() && flags.snapshot_file.empty()) return std::nullopt;
    const auto cfg = flags.apply(base);
    const auto settings = sim::SimSettings::from_config(cfg);
    const auto episode = flags.episode(cfg, settings);
    if (!flags.path_file.empty()) {
      std::ofstream(flags.path_file) << episode.target_path.to_csv();
      std::cout << "target path (" << episode.target_path.t.size() << " samples) written to " << flags.path_file
                << "\n";
      return 0;
    }
    sim::Simulator simulator(settings, episode);
    sim::Renderer renderer(settings.camera);
    const auto image = renderer.render(simulator.scene(), simulator.truth().p, simulator.truth().q);
    const auto jpeg = sim::encode_jpeg(image, settings.camera.jpeg_quality);
    std::ofstream(flags.snapshot_file, std::ios::binary)
        .write(reinterpret_cast<const char*>(jpeg.data()), static_cast<std::streamsize>(jpeg.size()));
    std::cout << "first frame (" << image.width << "x" << image.height << ") written to " << flags.snapshot_file
              << "\n";
    return 0;
  };
  p.start = [&flags](const config::Config& base, transport::Node& node) {
    const auto cfg = flags.apply(base);
    const auto settings = sim::SimSettings::from_config(cfg);
    auto node_settings = sim::SimNodeSettings::from_config(cfg);
    const auto episode = flags.episode(cfg, settings);
    node_settings.episode = static_cast<uint32_t>(settings.seed);
    node_settings.start_on_mission = flags.start_on_mission;
    node_settings.mocap_dropouts = flags.dropouts;
    auto process = std::make_shared<SimProcess>(settings, episode);
    if (settings.camera.enabled) process->renderer = std::make_unique<sim::Renderer>(settings.camera);
    process->node = std::make_unique<sim::SimNode>(node_settings, node, process->simulator, process->renderer.get());
    runner::Running r;
    r.keep = process;
    r.ready = "scenario '" + episode.scenario + "' seed " + std::to_string(settings.seed) + ", instruction \"" +
              episode.instruction + "\"";
    SimProcess* sp = process.get();
    r.run = [sp](const std::atomic<bool>& stop) {
      sp->stats = sp->node->run(stop);
      sp->interrupted = stop;
    };
    r.summary = [sp, results = flags.results_file] {
      report(*sp, results);
      return std::string();
    };
    r.exit_code = [sp] { return sp->interrupted ? 1 : 0; };
    return r;
  };
  return runner::run(p, argc, argv);
}
