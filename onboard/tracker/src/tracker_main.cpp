// aeroact-tracker: follows the policy's action chunks with OM-MPC (SE(3) fallback).
#include <csignal>
#include <iostream>
#include <thread>

#include "aeroact/cli/args.hpp"
#include "aeroact/tracker/node.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

const char* kUsage = R"(usage: aeroact-tracker [options]

Turns ActionChunks (policy/action_chunk) into a time-indexed reference (absolute time from each
chunk's t_exec or t_obs; stale, late, replayed, malformed and flipped-frame chunks refused, and
any whose reference would leave the fence or go below its floor clearance; switches continuous,
braking to a hover when chunks run out) and tracks it with OM-MPC on the estimator's state, publishing
ControlCommand on tracker/command, TrackerStatus on tracker/status (solver figures, errors,
refusal reasons) and TrajectoryReference on tracker/reference. It is in control only while the
safety monitor's flight mode is policy.

options:
  --vehicle-id N         this vehicle's id (default 0)
  --sim-time             stage stamps on /clock (lockstep SITL; tracker.use_sim_time)

Each chunk's stage stamps (capture ... first command) go out as a LatencyReport on
latency/report (aeroact-latency shows them).
)";
const char* kExitCodes = "\nexit codes: 0 stopped by SIGINT/SIGTERM, 2 usage, 3 configuration/DDS error\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  uint32_t vehicle_id = 0;
  cli::Args args("aeroact-tracker", std::string(kUsage) + cli::kCommonHelp + kExitCodes, argc, argv);
  args.parse([&](const std::string& a) {
    if (a == "--vehicle-id") {
      vehicle_id = static_cast<uint32_t>(args.number());
      return true;
    }
    if (a == "--sim-time") {
      args.set("tracker.use_sim_time=true");
      return true;
    }
    return false;
  });
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const auto cfg = args.load();
    const auto settings = tracker::TrackerSettings::from_config(cfg);
    const auto topics = tracker::TrackerTopics::from_config(cfg);
    auto options = transport::NodeOptions::from_config(cfg, "aeroact_tracker", transport::process_environment());
    transport::Node node(options);
    tracker::TrackerNode tracker_node(settings, topics, vehicle_id, node, cfg.get<bool>("tracker.use_sim_time"));
    std::cout << "aeroact-tracker ready (" << cfg.get<std::string>("tracker.controller") << ")" << std::endl;
    while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::cout << "aeroact-tracker: " << tracker_node.commands() << " commands sent" << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "aeroact-tracker: " << e.what() << "\n";
    return 3;
  }
}
