#include "aeroact/mocap/pose_output.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "aeroact/config/config.hpp"
#include "aeroact/msg/eigen.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/topics/topics.hpp"

namespace aeroact::mocap {

std::vector<RigidBodyRoute> rigid_body_routes_from_config(const config::Config& cfg) {
  const auto list = cfg.get<YAML::Node>("mocap.rigid_bodies");
  std::vector<RigidBodyRoute> routes;
  for (size_t i = 0; i < list.size(); ++i) {
    const auto item = list[i];
    const std::string where = "config key 'mocap.rigid_bodies[" + std::to_string(i) + "]'";
    if (!item.IsMap()) throw config::ConfigError(where + ": expected {name: ..., namespace: ...}");
    RigidBodyRoute r;
    for (const auto& kv : item) {
      const auto key = kv.first.as<std::string>();
      if (key == "name")
        r.name = kv.second.as<std::string>();
      else if (key == "id")
        r.id = kv.second.as<int32_t>();
      else if (key == "namespace")
        r.vehicle_namespace = kv.second.as<std::string>();
      else
        throw config::ConfigError(where + ": unknown key '" + key + "' (name, id, namespace)");
    }
    if (r.name.empty() && !r.id) throw config::ConfigError(where + ": needs a name or an id");
    routes.push_back(r);
  }
  if (routes.empty())
    throw config::ConfigError(
        "config key 'mocap.rigid_bodies' is empty: name each rigid body to publish, e.g. "
        "[{name: RaceQuad, namespace: drone0}]");
  return routes;
}

PoseOutput::PoseOutput(std::vector<RigidBodyRoute> routes, UpAxis up, std::string frame_id, double max_mean_error_m,
                       transport::Node& node)
    : up_(up), frame_id_(std::move(frame_id)), max_mean_error_m_(max_mean_error_m) {
  for (auto& r : routes)
    routes_.push_back({r, node.create_publisher(topics::kMocapPose.in_namespace(r.vehicle_namespace)), {}});
}

bool PoseOutput::publish(const BodyPose& body) {
  std::lock_guard lock(mutex_);
  Route* route = nullptr;
  for (auto& r : routes_)
    if (r.config.id ? body.id && *body.id == *r.config.id : body.name == r.config.name) route = &r;
  if (route == nullptr) return false;
  // Untracked, or degenerate (Motive sends zeros for a body it never saw).
  if (!body.tracked || !(body.orientation.norm() > 0.5) || !body.position.allFinite()) {
    ++route->counts.untracked;
    return true;
  }
  if (body.mean_error_m > max_mean_error_m_) {
    ++route->counts.high_error;
    return true;
  }
  const auto pose = to_z_up(body.position, body.orientation, up_);
  geometry_msgs::msg::PoseStamped msg;
  msg.header().stamp(time::from_ns(body.capture_ns));
  msg.header().frame_id(frame_id_);
  auto& out = msg.pose();
  out.position(msg::to_point(pose.position));
  out.orientation(msg::to_quaternion(pose.orientation));
  route->publisher->publish(msg);
  ++route->counts.published;
  latencies_.add(time::system_now_ns() - body.arrival_ns);
  return true;
}

std::vector<RouteCounts> PoseOutput::counts() const {
  std::lock_guard lock(mutex_);
  std::vector<RouteCounts> out;
  for (const auto& r : routes_) out.push_back(r.counts);
  return out;
}

std::vector<int64_t> PoseOutput::latencies_ns() const {
  std::lock_guard lock(mutex_);
  return latencies_.values();
}

std::string PoseOutput::summary() const {
  std::lock_guard lock(mutex_);
  std::ostringstream out;
  for (const auto& r : routes_)
    out << "\n  " << (r.config.name.empty() ? "id " + std::to_string(*r.config.id) : r.config.name) << " -> "
        << (r.config.vehicle_namespace.empty() ? "(own namespace)" : r.config.vehicle_namespace) << ": published "
        << r.counts.published << ", untracked " << r.counts.untracked << ", mean error over limit "
        << r.counts.high_error;
  if (const auto l = latencies_.describe("poses"); !l.empty()) out << "\n  packet in -> PoseStamped out: " << l;
  return out.str();
}

}  // namespace aeroact::mocap
