// aeroact-fc-px4: fc/command to PX4 over its uXRCE-DDS agent, PX4's state back.
#include "aeroact/config/config.hpp"
#include "aeroact/fc/px4_bridge.hpp"
#include "aeroact/runner/runner.hpp"

namespace {

using namespace aeroact;

const char* kUsage = R"(usage: aeroact-fc-px4 [options]

Flies a PX4 flight controller from fc/command (the safety monitor's ControlCommand), over PX4's
uXRCE-DDS agent (MicroXRCEAgent: a DDS participant like this one, no ROS needed). Each fresh
fc/command goes out as the offboard heartbeat (OffboardControlMode, body_rate) and a
VehicleRatesSetpoint (FRD body rates, thrust normalised by the thrust map fc.thrust): with no
fresh fc/command the heartbeat stops and PX4's own offboard-loss failsafe (COM_OF_LOSS_T,
COM_OBL_RC_ACT) flies. Arm requests become VehicleCommand: offboard mode, then arm; a disarm
right after the safety monitor's kill is forced. mocap/pose goes to PX4's EKF2 as
vehicle_visual_odometry (NED/FRD, at most fc.px4.odometry_rate_hz). PX4's vehicle_status and
command acks come back as fc/status, vehicle_odometry as fc/odometry, sensor_combined as
imu/data. The README's PX4 section lists the PX4 parameters this assumes and a props-off test.

options:
  --release 1.15|1.16       the PX4 release (fc.px4.release): topic names, vehicle_status layout
  --px4-namespace NAME      PX4's uXRCE-DDS namespace (fc.px4.px4_namespace)
)";

bool flag(cli::Args& args, const std::string& a) {
  if (a == "--release") {
    args.set("fc.px4.release=" + args.value());
    return true;
  }
  if (a == "--px4-namespace") {
    args.set("fc.px4.px4_namespace=\"" + args.value() + "\"");  // quoted: empty stays a string
    return true;
  }
  return false;
}

runner::Running start(const config::Config& cfg, transport::Node& node) {
  auto settings = fc::Px4BridgeSettings::from_config(cfg);
  fc::ThrustMap thrust(fc::ThrustMapSettings::from_config(cfg),
                       cfg.get<double>("vehicle.mass") * cfg.get<double>("vehicle.gravity"));
  const std::string ready = "PX4 " + settings.release;
  auto bridge = std::make_shared<fc::Px4Bridge>(std::move(settings), thrust, node);
  return {.keep = bridge, .ready = ready, .summary = [bridge] { return bridge->summary(); }};
}

}  // namespace

int main(int argc, char** argv) {
  return runner::run(
      {.name = "aeroact-fc-px4", .node_name = "aeroact_fc_px4", .usage = kUsage, .flag = flag, .start = start}, argc,
      argv);
}
