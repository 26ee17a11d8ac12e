#pragma once
// What the mocap clients publish: one geometry_msgs/PoseStamped per configured rigid body
// (mocap.rigid_bodies: Motive's / the tracker's name, or a streaming id, to a vehicle's
// namespace) on <namespace>/mocap/pose, z-up, stamped with the capture time on this host's
// clock, as the estimator and the safety monitor read it. A pose is not published when the
// mocap says the body is not tracked, when its marker error is over the limit or when it is
// degenerate; each is counted, per body.
#include <Eigen/Geometry>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "aeroact/mocap/axes.hpp"
#include "aeroact/msg/geometry_msgs.hpp"
#include "aeroact/time/latency_samples.hpp"
#include "aeroact/transport/node.hpp"

namespace aeroact::config {
class Config;
}

namespace aeroact::mocap {

struct RigidBodyRoute {
  std::string name;               // the mocap system's name for it; empty: match by id
  std::optional<int32_t> id;      // its streaming id (NatNet)
  std::string vehicle_namespace;  // "drone0"; empty: the node's own
};
// mocap.rigid_bodies: [{name: RaceQuad, namespace: drone0}, {id: 3, namespace: drone1}]
std::vector<RigidBodyRoute> rigid_body_routes_from_config(const config::Config& cfg);

// One body's pose as the mocap system gave it (its axes: `up` of PoseOutput).
struct BodyPose {
  std::string name;
  std::optional<int32_t> id;
  int64_t capture_ns = 0, arrival_ns = 0;  // system time
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  bool tracked = true;
  double mean_error_m = 0;
};

struct RouteCounts {
  uint64_t published = 0, untracked = 0, high_error = 0;
};

class PoseOutput {
 public:
  PoseOutput(std::vector<RigidBodyRoute> routes, UpAxis up, std::string frame_id, double max_mean_error_m,
             transport::Node& node);
  // Publishes `pose` if a route wants it; false when none does.
  bool publish(const BodyPose& pose);
  std::vector<RouteCounts> counts() const;
  std::vector<int64_t> latencies_ns() const;  // arrival -> PoseStamped written
  std::string summary() const;                // a line per route and the latency percentiles

 private:
  struct Route {
    RigidBodyRoute config;
    std::unique_ptr<transport::Publisher<geometry_msgs::msg::PoseStamped>> publisher;
    RouteCounts counts;
  };
  UpAxis up_;
  std::string frame_id_;
  double max_mean_error_m_;
  mutable std::mutex mutex_;
  std::vector<Route> routes_;
  time::LatencySamples latencies_;
};

}  // namespace aeroact::mocap
