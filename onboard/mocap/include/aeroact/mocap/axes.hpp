#pragma once
// Motion-capture frames onto the stack's world frame (z up, ENU-like, metres). Motive streams
// Y-up unless its streaming pane says Z-up; Vicon and Motive's VRPN server are Z-up. A Y-up
// world becomes Z-up by a +90 deg rotation about x: (x, y, z) -> (x, -z, y). The rigid body's
// own axes were the world's when it was created, so its orientation turns the same way:
// q' = r q r^-1 (body forward stays x, body up becomes z).
#include <Eigen/Geometry>
#include <string>

namespace aeroact::mocap {

enum class UpAxis { Y, Z };
UpAxis parse_up_axis(const std::string& text);  // "y" or "z"; throws std::invalid_argument

struct WorldPose {
  Eigen::Vector3d position;
  Eigen::Quaterniond orientation;
};

WorldPose to_z_up(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, UpAxis up);

}  // namespace aeroact::mocap
