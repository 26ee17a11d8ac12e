// aeroact-safety: the safety monitor process (flight modes, failsafes, the FC's input).
#include <csignal>
#include <iostream>

#include "aeroact/cli/args.hpp"
#include "aeroact/safety/node.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

const char* kUsage = R"(usage: aeroact-safety [options]

Owns the flight mode (disarmed, armed, takeoff, hover, policy, hold, land, killed) and what the
flight controller receives on fc/command: the tracker's commands in policy mode only, otherwise
its own guard controller flying on its own mocap view. Failsafe triggers (geofence, floor
clearance, attitude and body rate judged on measurements, estimator, mocap, reference, offboard
heartbeat, tracker commands) take their configured actions (safety.triggers); with mocap lost
for good, an IMU touchdown disarms. Arming needs fresh mocap, estimator status and IMU. Operator commands arrive on operator/command (see
aeroact-operator); modes are published latched on flight_mode, status on safety/status.

options:
  --sim-time             run on /clock (lockstep SITL; same as --set safety.use_sim_time=true)
  --vehicle-id N         this vehicle's id (default 0)
)";
const char* kExitCodes = "\nexit codes: 0 stopped by SIGINT/SIGTERM, 2 usage, 3 configuration/DDS error\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  uint32_t vehicle_id = 0;
  cli::Args args("aeroact-safety", std::string(kUsage) + cli::kCommonHelp + kExitCodes, argc, argv);
  args.parse([&](const std::string& a) {
    if (a == "--vehicle-id") {
      vehicle_id = static_cast<uint32_t>(args.number());
      return true;
    }
    if (a == "--sim-time") {
      args.set("safety.use_sim_time=true");
      return true;
    }
    return false;
  });
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const auto cfg = args.load();
    const auto settings = safety::SafetySettings::from_config(cfg);
    const auto topics = safety::SafetyTopics::from_config(cfg);
    auto options = transport::NodeOptions::from_config(cfg, "aeroact_safety", transport::process_environment());
    transport::Node node(options);
    safety::SafetyNode monitor(settings, topics, vehicle_id, cfg.get<bool>("safety.use_sim_time"), node);
    std::cout << "aeroact-safety ready (" << safety::to_string(settings.initial_mode) << ")" << std::endl;
    monitor.run(g_stop);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "aeroact-safety: " << e.what() << "\n";
    return 3;
  }
}
