// aeroact-estimator: mocap-fed state estimation for one vehicle.
#include <csignal>
#include <iostream>
#include <thread>

#include "aeroact/config/config.hpp"
#include "aeroact/estimation/node.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

const char* kUsage = R"(usage: aeroact-estimator [options]

Estimates the vehicle's state from motion capture (geometry_msgs/PoseStamped, as vrpn_mocap and
mocap4ros2 publish it) and the IMU (sensor_msgs/Imu): an error-state Kalman filter on SO(3),
latency-compensated, with an outlier gate; or mocap only (estimator.mode=mocap_only). Publishes
nav_msgs/Odometry, aeroact_msgs/StateSnapshot (with the policy's proprioception) and
aeroact_msgs/EstimatorStatus (health) in the vehicle's namespace (estimator.topics.*).

options:
  --config FILE          YAML configuration over deploy/config/defaults.yaml
  --set KEY=VALUE        override one configuration key (repeatable)
  --implementation NAME  fastdds | cyclonedds
  --domain N             DDS domain id
  --network MODE         default | loopback | unicast
  --vehicle-id N         the vehicle id put in the status (default 0)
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
        std::cerr << "aeroact-estimator: " << a << " needs a value\n\n" << kUsage;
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
      std::cerr << "aeroact-estimator: unknown argument '" << a << "'\n\n" << kUsage;
      return 2;
    }
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    auto cfg = config_file.empty() ? config::Config::defaults() : config::Config::load(config_file);
    for (const auto& s : sets) cfg.set(s);
    const auto settings = estimation::EstimatorSettings::from_config(cfg);
    const auto topics = estimation::EstimatorTopics::from_config(cfg);
    auto options = transport::NodeOptions::from_config(cfg, "aeroact_estimator", transport::process_environment());
    transport::Node node(options);
    estimation::EstimatorNode estimator(settings, topics, vehicle_id, node);
    std::cout << "aeroact-estimator ready (" << cfg.get<std::string>("estimator.mode") << ")" << std::endl;
    while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::cout << "aeroact-estimator: " << estimator.published() << " outputs published" << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "aeroact-estimator: " << e.what() << "\n";
    return 3;
  }
}
