// aeroact-tracker: follows the policy's action chunks with OM-MPC (SE(3) fallback).
#include <csignal>
#include <iostream>
#include <thread>

#include "aeroact/config/config.hpp"
#include "aeroact/tracker/node.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

const char* kUsage = R"(usage: aeroact-tracker [options]

Turns ActionChunks (policy/action_chunk) into a time-indexed reference (absolute time from each
chunk's t_obs; stale chunks refused, passed actions skipped, switches continuous, braking to a
hover when chunks run out) and tracks it with OM-MPC on the estimator's state, publishing
ControlCommand on tracker/command, TrackerStatus on tracker/status (solver figures, errors,
refusal reasons) and TrajectoryReference on tracker/reference. It is in control only while the
safety monitor's flight mode is policy.

options:
  --config FILE          YAML configuration over deploy/config/defaults.yaml
  --set KEY=VALUE        override one configuration key (repeatable)
  --implementation NAME  fastdds | cyclonedds
  --domain N             DDS domain id
  --network MODE         default | loopback | unicast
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
        std::cerr << "aeroact-tracker: " << a << " needs a value\n\n" << kUsage;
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
    } else if (a == "--vehicle-id") {
      vehicle_id = static_cast<uint32_t>(std::stoul(value()));
    } else {
      std::cerr << "aeroact-tracker: unknown argument '" << a << "'\n\n" << kUsage;
      return 2;
    }
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    auto cfg = config_file.empty() ? config::Config::defaults() : config::Config::load(config_file);
    for (const auto& s : sets) cfg.set(s);
    const auto settings = tracker::TrackerSettings::from_config(cfg);
    const auto topics = tracker::TrackerTopics::from_config(cfg);
    auto options = transport::NodeOptions::from_config(cfg, "aeroact_tracker", transport::process_environment());
    transport::Node node(options);
    tracker::TrackerNode tracker_node(settings, topics, vehicle_id, node);
    std::cout << "aeroact-tracker ready (" << cfg.get<std::string>("tracker.controller") << ")" << std::endl;
    while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::cout << "aeroact-tracker: " << tracker_node.commands() << " commands sent" << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "aeroact-tracker: " << e.what() << "\n";
    return 3;
  }
}
