// aeroact-sim-pilot: the simulator's scripted privileged pilot as its own process over DDS.
#include <csignal>
#include <iostream>

#include "aeroact/sim/data_files.hpp"
#include "aeroact/sim/pilot_node.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

const char* kUsage = R"(usage: aeroact-sim-pilot [options]

Flies the simulated vehicle on ground truth (sim/ground_truth + sim/status) toward the episode's
target, publishing ControlCommand on fc/command stamped with each tick it answers: a stand-in for
the flight stack, for checking the simulator and its lockstep clock. Reads the task from the
episode's instruction.

options:
  --replan-hz F          replanning frequency (the policy's f_server; default 2)
  --idle-exit S          exit when no ground truth came for S seconds (default 3)
)";

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  double replan_hz = 2, idle_exit = 3;
  const std::string usage =
      std::string(kUsage) + aeroact::cli::kCommonHelp + "\nexit codes: 0 done, 2 usage, 3 configuration/DDS error\n";
  aeroact::cli::Args args("aeroact-sim-pilot", usage, argc, argv);
  args.parse([&](const std::string& a) {
    if (a == "--replan-hz") {
      replan_hz = args.number();
      if (!(replan_hz > 0)) args.usage_error("--replan-hz must be positive");
    } else if (a == "--idle-exit") {
      idle_exit = args.number();
    } else {
      return false;
    }
    return true;
  });
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const auto cfg = args.load();
    const auto settings = sim::SimSettings::from_config(cfg);
    const auto node_settings = sim::SimNodeSettings::from_config(cfg);
    sim::PilotSettings pilot;
    pilot.replan_hz = replan_hz;
    pilot.gains = control::GeometricGains::from_config(cfg);
    auto options = transport::NodeOptions::from_config(cfg, "aeroact_sim_pilot", transport::process_environment());
    transport::Node node(options);
    sim::PilotNode pilot_node(node_settings, pilot, settings.vehicle.mass, settings.gravity, node);
    std::cout << "aeroact-sim-pilot ready" << std::endl;
    const long sent = pilot_node.run(g_stop, idle_exit);
    std::cout << "aeroact-sim-pilot: " << sent << " commands sent" << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "aeroact-sim-pilot: " << e.what() << "\n";
    return 3;
  }
}
