// aeroact-safety: the safety monitor process (flight modes, failsafes, the FC's input).
#include "aeroact/runner/runner.hpp"
#include "aeroact/safety/node.hpp"

int main(int argc, char** argv) {
  using namespace aeroact;
  runner::Program p;
  p.name = "aeroact-safety";
  p.node_name = "aeroact_safety";
  p.usage = R"(usage: aeroact-safety [options]

Owns the flight mode (disarmed, armed, takeoff, hover, policy, hold, land, killed) and what the
flight controller receives on fc/command: the tracker's commands in policy mode only, otherwise
its own guard controller flying on its own mocap view. Failsafe triggers (geofence, floor
clearance, attitude and body rate judged on measurements, estimator, mocap, reference, offboard
heartbeat, tracker commands) take their configured actions (safety.triggers); with mocap lost
for good, an IMU touchdown disarms. Arming needs fresh mocap, estimator status and IMU.
Operator commands arrive on operator/command (see aeroact-operator); modes are published
latched on flight_mode, status on safety/status. On simulation time it steps once per /clock
tick.

options:
)";
  p.start = [](const config::Config& cfg, transport::Node& node) {
    const auto settings = safety::SafetySettings::from_config(cfg);
    auto monitor = std::make_shared<safety::SafetyNode>(settings, node);
    return runner::Running{monitor,
                           safety::to_string(settings.initial_mode),
                           [monitor](const std::atomic<bool>& stop) { monitor->run(stop); },
                           {},
                           {}};
  };
  return runner::run(p, argc, argv);
}
