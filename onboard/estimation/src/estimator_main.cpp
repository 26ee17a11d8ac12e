// aeroact-estimator: mocap-fed state estimation for one vehicle.
#include "aeroact/estimation/node.hpp"
#include "aeroact/runner/runner.hpp"

int main(int argc, char** argv) {
  using namespace aeroact;
  runner::Program p;
  p.name = "aeroact-estimator";
  p.node_name = "aeroact_estimator";
  p.usage = R"(usage: aeroact-estimator [options]

Estimates the vehicle's state from motion capture (geometry_msgs/PoseStamped, as vrpn_mocap and
mocap4ros2 publish it) and the IMU (sensor_msgs/Imu): an error-state Kalman filter on SO(3),
latency-compensated, with an outlier gate; or mocap only (estimator.mode=mocap_only). Publishes
nav_msgs/Odometry, aeroact_msgs/StateSnapshot (with the policy's proprioception) and
aeroact_msgs/EstimatorStatus (health) in the vehicle's namespace (the topics of topics.def).

options:
)";
  p.start = [](const config::Config& cfg, transport::Node& node) {
    auto estimator = std::make_shared<estimation::EstimatorNode>(estimation::EstimatorSettings::from_config(cfg), node);
    return runner::Running{estimator,
                           cfg.get<std::string>("estimator.mode"),
                           {},
                           [estimator] { return std::to_string(estimator->published()) + " outputs published"; },
                           {}};
  };
  return runner::run(p, argc, argv);
}
