// aeroact-sim-pilot: the simulator's scripted privileged pilot as its own process over DDS.
#include "aeroact/control/config.hpp"
#include "aeroact/runner/runner.hpp"
#include "aeroact/sim/pilot_node.hpp"
#include "aeroact/sim/simulator.hpp"

int main(int argc, char** argv) {
  using namespace aeroact;
  double replan_hz = 2, idle_exit = 3;
  runner::Program p;
  p.name = "aeroact-sim-pilot";
  p.node_name = "aeroact_sim_pilot";
  p.usage = R"(usage: aeroact-sim-pilot [options]

Flies the simulated vehicle on ground truth (sim/ground_truth + sim/status) toward the episode's
target, publishing ControlCommand on fc/command stamped with each tick it answers: a stand-in for
the flight stack, for checking the simulator and its lockstep clock. Reads the task from the
episode's instruction.

options:
  --replan-hz F          replanning frequency (the policy's f_server; default 2)
  --idle-exit S          exit when no ground truth came for S seconds (default 3)
)";
  p.exit_codes = "0 done (idle or stopped by SIGINT/SIGTERM), 2 usage, 3 configuration/DDS error";
  p.flag = [&](cli::Args& args, const std::string& a) {
    if (a == "--replan-hz") {
      replan_hz = args.number();
      if (!(replan_hz > 0)) args.usage_error("--replan-hz must be positive");
    } else if (a == "--idle-exit") {
      idle_exit = args.number();
    } else {
      return false;
    }
    return true;
  };
  p.start = [&](const config::Config& cfg, transport::Node& node) {
    const auto settings = sim::SimSettings::from_config(cfg);
    sim::PilotSettings pilot;
    pilot.replan_hz = replan_hz;
    pilot.gains = control::geometric_gains_from_config(cfg);
    auto pilot_node = std::make_shared<sim::PilotNode>(sim::SimNodeSettings::from_config(cfg), pilot, node,
                                                       settings.vehicle.mass, settings.gravity);
    auto sent = std::make_shared<long>(0);
    runner::Running r;
    r.keep = pilot_node;
    r.run = [pilot_node, sent, idle_exit](const std::atomic<bool>& stop) { *sent = pilot_node->run(stop, idle_exit); };
    r.summary = [sent] { return std::to_string(*sent) + " commands sent"; };
    return r;
  };
  return runner::run(p, argc, argv);
}
