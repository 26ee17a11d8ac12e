// aeroact-safety: the safety monitor process (flight modes, failsafes, the FC's input).
#include "aeroact/runner/runner.hpp"
#include "aeroact/safety/node.hpp"

namespace {

using namespace aeroact;

const char* kUsage = R"(usage: aeroact-safety [options]

Owns the flight mode (disarmed, armed, takeoff, hover, policy, hold, land, killed) and what the
flight controller receives on fc/command: the tracker's commands in policy mode only, otherwise
its own guard controller flying on its own mocap view. Failsafe triggers (geofence, floor
clearance, attitude and body rate judged on measurements, estimator, mocap, reference, offboard
heartbeat, tracker commands) take their configured actions (safety.triggers); with mocap lost
for good, an IMU touchdown disarms. Arming needs fresh mocap, estimator status and IMU.
Operator commands arrive on operator/command (see aeroact-operator); modes are published
latched on flight_mode, status on safety/status. On simulation time it steps once per /clock
tick. Asked to stop (SIGINT/SIGTERM) while airborne it lands and disarms first, then exits
(safety.stop_land_timeout_s; without mocap poses it exits at once); a second signal exits now.

options:
)";

runner::Running start(const config::Config& cfg, transport::Node& node) {
  const auto settings = safety::SafetySettings::from_config(cfg);
  auto monitor = std::make_shared<safety::SafetyNode>(settings, node);
  // Its own loop: a step per control period, or per /clock tick on simulation time.
  return {.keep = monitor,
          .ready = safety::to_string(settings.initial_mode),
          .run = [monitor](const std::atomic<bool>& stop) { monitor->run(stop, &runner::second_signal()); },
          .summary = [monitor] { return monitor->summary(); }};
}

}  // namespace

int main(int argc, char** argv) {
  return runner::run({.name = "aeroact-safety", .node_name = "aeroact_safety", .usage = kUsage, .start = start}, argc,
                     argv);
}
