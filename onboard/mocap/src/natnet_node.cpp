#include "aeroact/mocap/natnet_node.hpp"

#include <sstream>

namespace aeroact::mocap {

NatNetNode::NatNetNode(NatNetSettings settings, std::vector<RigidBodyRoute> routes, transport::Node& node)
    : output_(std::move(routes), parse_up_axis(settings.up_axis), settings.frame_id, settings.max_mean_error_m, node),
      client_(settings, [this](const ReceivedFrame& r) { on_frame(r); }) {}

void NatNetNode::on_frame(const ReceivedFrame& r) {
  for (const auto& b : r.frame.rigid_bodies) {
    BodyPose pose;
    pose.name = client_.rigid_body_name(b.id);
    pose.id = b.id;
    pose.capture_ns = r.capture_ns;
    pose.arrival_ns = r.arrival_ns;
    pose.position = Eigen::Vector3d(b.position[0], b.position[1], b.position[2]);
    pose.orientation = Eigen::Quaterniond(b.orientation[3], b.orientation[0], b.orientation[1], b.orientation[2]);
    pose.tracked = b.tracking_valid;
    pose.mean_error_m = b.mean_error;
    output_.publish(pose);
  }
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
  return out.str() + output_.summary();
}

}  // namespace aeroact::mocap
