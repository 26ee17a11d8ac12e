#include "aeroact/mocap/natnet_node.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <sstream>

#include "aeroact/config/config.hpp"
#include "aeroact/log/log.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/topics/topics.hpp"

namespace aeroact::mocap {
namespace {

constexpr const char* kLog = "natnet";
constexpr size_t kLatencySamples = 1 << 16;

int64_t system_now_ns() {
  timespec t{};
  clock_gettime(CLOCK_REALTIME, &t);
  return int64_t{t.tv_sec} * 1'000'000'000 + t.tv_nsec;
}

}  // namespace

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

NatNetNode::NatNetNode(NatNetSettings settings, std::vector<RigidBodyRoute> routes, transport::Node& node)
    : settings_(std::move(settings)),
      up_(parse_up_axis(settings_.up_axis)),
      client_(settings_, [this](const ReceivedFrame& r) { on_frame(r); }) {
  for (auto& r : routes) {
    Route route{r, node.create_publisher(topics::kMocapPose.in_namespace(r.vehicle_namespace)), {}};
    routes_.push_back(std::move(route));
  }
}

void NatNetNode::on_frame(const ReceivedFrame& r) {
  std::lock_guard lock(mutex_);
  for (auto& route : routes_) {
    const natnet::RigidBody* body = nullptr;
    for (const auto& b : r.frame.rigid_bodies) {
      const bool match =
          route.config.id ? b.id == *route.config.id : client_.rigid_body_name(b.id) == route.config.name;
      if (match) body = &b;
    }
    if (body == nullptr) continue;
    if (!body->tracking_valid) {
      ++route.counts.untracked;
      continue;
    }
    if (body->mean_error > settings_.max_mean_error_m) {
      ++route.counts.high_error;
      continue;
    }
    const auto& p = body->position;
    const auto& q = body->orientation;
    const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
    if (quat.norm() < 0.5) {  // Motive sends zeros for a body it never saw
      ++route.counts.untracked;
      continue;
    }
    const auto pose = to_z_up(Eigen::Vector3d(p[0], p[1], p[2]), quat, up_);
    geometry_msgs::msg::PoseStamped msg;
    msg.header().stamp(time::from_ns(r.capture_ns));
    msg.header().frame_id(settings_.frame_id);
    auto& out = msg.pose();
    out.position().x(pose.position.x()), out.position().y(pose.position.y()), out.position().z(pose.position.z());
    out.orientation().x(pose.orientation.x()), out.orientation().y(pose.orientation.y()),
        out.orientation().z(pose.orientation.z()), out.orientation().w(pose.orientation.w());
    route.publisher->publish(msg);
    ++route.counts.published;
    if (latencies_ns_.size() < kLatencySamples) latencies_ns_.push_back(system_now_ns() - r.arrival_ns);
  }
}

std::vector<RouteCounts> NatNetNode::counts() const {
  std::lock_guard lock(mutex_);
  std::vector<RouteCounts> out;
  for (const auto& r : routes_) out.push_back(r.counts);
  return out;
}

std::vector<int64_t> NatNetNode::latencies_ns() const {
  std::lock_guard lock(mutex_);
  return latencies_ns_;
}

std::string NatNetNode::summary() const {
  const auto s = client_stats();
  std::ostringstream out;
  out << "frames " << s.frames << " (" << s.handshakes << " handshakes, " << s.before_handshake
      << " before one), refused " << s.refused_total();
  for (int i = 0; i < natnet::kReasonCount; ++i)
    if (s.refused[static_cast<size_t>(i)] > 0)
      out << " [" << natnet::to_string(static_cast<natnet::Reason>(i)) << " " << s.refused[static_cast<size_t>(i)]
          << "]";
  std::lock_guard lock(mutex_);
  for (const auto& r : routes_)
    out << "\n  " << (r.config.name.empty() ? "id " + std::to_string(*r.config.id) : r.config.name) << " -> "
        << (r.config.vehicle_namespace.empty() ? "(own namespace)" : r.config.vehicle_namespace) << ": published "
        << r.counts.published << ", untracked " << r.counts.untracked << ", mean error over limit "
        << r.counts.high_error;
  if (!latencies_ns_.empty()) {
    auto sorted = latencies_ns_;
    std::sort(sorted.begin(), sorted.end());
    const auto at = [&](double q) { return sorted[static_cast<size_t>(q * static_cast<double>(sorted.size() - 1))]; };
    out << "\n  packet in -> PoseStamped out: p50 " << at(0.5) / 1000.0 << " us, p99 " << at(0.99) / 1000.0
        << " us over " << sorted.size() << " poses";
  }
  return out.str();
}

}  // namespace aeroact::mocap
