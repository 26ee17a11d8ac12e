// aeroact-safety: the safety monitor process (flight modes, failsafes, the FC's input).
#include <csignal>
#include <iostream>

#include "aeroact/config/config.hpp"
#include "aeroact/safety/node.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

const char* kUsage = R"(usage: aeroact-safety [options]

Owns the flight mode (disarmed, armed, takeoff, hover, policy, hold, land, killed) and what the
flight controller receives on fc/command: the tracker's commands in policy mode only, otherwise
its own guard controller flying on its own mocap view. Failsafe triggers (geofence, attitude,
body rate, estimator, mocap, reference, offboard heartbeat, tracker commands) take their
configured actions (safety.triggers). Operator commands arrive on operator/command (see
aeroact-operator); modes are published latched on flight_mode, status on safety/status.

options:
  --config FILE          YAML configuration over deploy/config/defaults.yaml
  --set KEY=VALUE        override one configuration key (repeatable)
  --implementation NAME  fastdds | cyclonedds
  --domain N             DDS domain id
  --network MODE         default | loopback | unicast
  --sim-time             run on /clock (lockstep SITL; same as --set safety.use_sim_time=true)
  --vehicle-id N         this vehicle's id (default 0)
  -h, --help             this text

exit codes: 0 stopped by SIGINT/SIGTERM, 2 usage, 3 configuration/DDS error
)";

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  std::string config_file;
  std::vector<std::string> sets;
  uint32_t vehicle_id = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "aeroact-safety: " << a << " needs a value\n\n" << kUsage;
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--config") {
      config_file = value();
    } else if (a == "--set") {
      sets.push_back(value());
    } else if (a == "--implementation") {
      sets.push_back("transport.implementation=" + value());
    } else if (a == "--domain") {
      sets.push_back("transport.domain_id=" + value());
    } else if (a == "--network") {
      sets.push_back("transport.network=" + value());
    } else if (a == "--sim-time") {
      sets.push_back("safety.use_sim_time=true");
    } else if (a == "--vehicle-id") {
      vehicle_id = static_cast<uint32_t>(std::stoul(value()));
    } else {
      std::cerr << "aeroact-safety: unknown argument '" << a << "'\n\n" << kUsage;
      return 2;
    }
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    auto cfg = config_file.empty() ? config::Config::defaults() : config::Config::load(config_file);
    for (const auto& s : sets) cfg.set(s);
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
