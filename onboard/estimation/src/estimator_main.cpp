// aeroact-estimator: mocap-fed state estimation for one vehicle.
#include "aeroact/estimation/node.hpp"
#include "aeroact/runner/runner.hpp"

namespace {

using namespace aeroact;

const char* kUsage = R"(usage: aeroact-estimator [options]

Estimates the vehicle's state from motion capture (geometry_msgs/PoseStamped, as vrpn_mocap and
mocap4ros2 publish it) and the IMU (sensor_msgs/Imu): an error-state Kalman filter on SO(3),
latency-compensated, with an outlier gate; or mocap only (estimator.mode=mocap_only). Publishes
nav_msgs/Odometry, aeroact_msgs/StateSnapshot (with the policy's proprioception) and
aeroact_msgs/EstimatorStatus (health) in the vehicle's namespace (the topics of topics.def).

options:
)";

runner::Running start(const config::Config& cfg, transport::Node& node) {
  auto estimator = std::make_shared<estimation::EstimatorNode>(estimation::EstimatorSettings::from_config(cfg), node);
  auto published = [estimator] { return std::to_string(estimator->published()) + " outputs published"; };
  return {.keep = estimator, .ready = cfg.get<std::string>("estimator.mode"), .summary = published};
}

}  // namespace

int main(int argc, char** argv) {
  return runner::run({.name = "aeroact-estimator", .node_name = "aeroact_estimator", .usage = kUsage, .start = start},
                     argc, argv);
}
