// aeroact-fc-msp: fc/command to a Betaflight flight controller over MSP, its telemetry back.
#include "aeroact/config/config.hpp"
#include "aeroact/fc/msp_bridge.hpp"
#include "aeroact/runner/runner.hpp"

namespace {

using namespace aeroact;

const char* kUsage = R"(usage: aeroact-fc-msp [options]

Flies a Betaflight flight controller from fc/command (the safety monitor's ControlCommand):
MSP_SET_RAW_RC at fc.msp.rc_rate_hz and on every new command, body rates through Betaflight's
linear ACTUAL rates (fc.msp.rc), collective thrust through the hover-calibrated thrust map
(fc.thrust), the arm switch on an AUX channel. A stale fc/command, a disarm (kill) and stopping
this process send throttle-cut + disarm frames. With fc.msp.crsf_device the RC frames go as CRSF
to the FC's receiver input instead (MSP stays the telemetry link). Publishes the FC's IMU and attitude
(sensor_msgs/Imu on imu/data) and battery (sensor_msgs/BatteryState on battery).
The README's Betaflight section lists the FC settings this assumes and a props-off bench test.

options:
  --device PATH|tcp:HOST:PORT   the FC's MSP port (fc.msp.device)
  --baud N                      serial speed (fc.msp.baud)
  --crsf-device PATH            RC as CRSF on this port (fc.msp.crsf_device; fc.msp.crsf_baud)
)";

bool flag(cli::Args& args, const std::string& a) {
  if (a == "--device") {
    args.set("fc.msp.device=" + args.value());
    return true;
  }
  if (a == "--crsf-device") {
    args.set("fc.msp.crsf_device=" + args.value());
    return true;
  }
  if (a == "--baud") {
    args.set("fc.msp.baud=" + std::to_string(static_cast<long>(args.number())));
    return true;
  }
  return false;
}

runner::Running start(const config::Config& cfg, transport::Node& node) {
  const auto settings = fc::MspBridgeSettings::from_config(cfg);
  fc::ThrustMap thrust(fc::ThrustMapSettings::from_config(cfg),
                       cfg.get<double>("vehicle.mass") * cfg.get<double>("vehicle.gravity"));
  auto stream = link::open_stream(settings.device, settings.baud);
  auto crsf = settings.crsf_device.empty() ? nullptr : link::open_stream(settings.crsf_device, settings.crsf_baud);
  auto bridge = std::make_shared<fc::MspBridge>(settings, fc::BetaflightRc(fc::BetaflightRcSettings::from_config(cfg)),
                                                thrust, std::move(stream), node, std::move(crsf));
  auto lost = std::make_shared<std::atomic<bool>>(false);
  return {.keep = bridge,
          .ready = settings.device,
          .run = [bridge, lost](const std::atomic<bool>& stop) { *lost = bridge->wait_link_lost(stop); },
          .summary = [bridge] { return bridge->summary(); },
          .exit_code = [lost] { return *lost ? 4 : 0; }};
}

}  // namespace

int main(int argc, char** argv) {
  return runner::run(
      {.name = "aeroact-fc-msp", .node_name = "aeroact_fc_msp", .usage = kUsage, .flag = flag, .start = start}, argc,
      argv);
}
