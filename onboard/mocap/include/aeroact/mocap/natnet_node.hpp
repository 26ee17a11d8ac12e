#pragma once
// aeroact-mocap-natnet's body: a NatNet client whose configured rigid bodies become
// geometry_msgs/PoseStamped on <vehicle namespace>/mocap/pose (z-up world, stamped with the
// capture time on this host's clock), as the estimator and the safety monitor read them.
// A pose is not published when Motive says the body is not tracked, when its mean marker error
// is over the limit or when it is not finite; each such frame is counted.
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "aeroact/mocap/axes.hpp"
#include "aeroact/mocap/natnet_client.hpp"
#include "aeroact/msg/geometry_msgs.hpp"
#include "aeroact/transport/node.hpp"

namespace aeroact::mocap {

// One streamed rigid body: by Motive's name (or its streaming id) to a vehicle's namespace.
struct RigidBodyRoute {
  std::string name;               // Motive's asset name; empty: match by id
  std::optional<int32_t> id;      // Motive's streaming id
  std::string vehicle_namespace;  // "drone0"; empty: the node's own
};
// mocap.rigid_bodies: [{name: RaceQuad, namespace: drone0}, {id: 3, namespace: drone1}]
std::vector<RigidBodyRoute> rigid_body_routes_from_config(const config::Config& cfg);

struct RouteCounts {
  uint64_t published = 0, untracked = 0, high_error = 0;
};

class NatNetNode {
 public:
  NatNetNode(NatNetSettings settings, std::vector<RigidBodyRoute> routes, transport::Node& node);
  void run(const std::atomic<bool>& stop) { client_.run(stop); }
  NatNetStats client_stats() const { return client_.stats(); }
  std::vector<RouteCounts> counts() const;
  // Datagram arrival -> PoseStamped written, ns (the bridge's added latency).
  std::vector<int64_t> latencies_ns() const;
  std::string summary() const;

 private:
  void on_frame(const ReceivedFrame& r);
  struct Route {
    RigidBodyRoute config;
    std::unique_ptr<transport::Publisher<geometry_msgs::msg::PoseStamped>> publisher;
    RouteCounts counts;
  };
  NatNetSettings settings_;
  UpAxis up_;
  mutable std::mutex mutex_;
  std::vector<Route> routes_;
  std::vector<int64_t> latencies_ns_;
  NatNetClient client_;
};

}  // namespace aeroact::mocap
