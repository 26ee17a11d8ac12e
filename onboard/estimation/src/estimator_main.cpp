// aeroact-estimator: mocap-fed state estimation for one vehicle.
#include <csignal>
#include <iostream>
#include <thread>

#include "aeroact/cli/args.hpp"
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
  --vehicle-id N         the vehicle id put in the status (default 0)
)";
const char* kExitCodes = "\nexit codes: 0 stopped by SIGINT/SIGTERM, 2 usage, 3 configuration/DDS error\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  uint32_t vehicle_id = 0;
  cli::Args args("aeroact-estimator", std::string(kUsage) + cli::kCommonHelp + kExitCodes, argc, argv);
  args.parse([&](const std::string& a) {
    if (a == "--vehicle-id") {
      vehicle_id = static_cast<uint32_t>(args.number());
      return true;
    }
    return false;
  });
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const auto cfg = args.load();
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
