#pragma once
// Eigen <-> geometry_msgs conversions, in one place for every node that publishes or reads them.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "aeroact/msg/geometry_msgs.hpp"

namespace aeroact::msg {

inline geometry_msgs::msg::Vector3 to_vector3(const Eigen::Vector3d& v) {
  geometry_msgs::msg::Vector3 m;
  m.x(v.x()), m.y(v.y()), m.z(v.z());
  return m;
}
inline geometry_msgs::msg::Point to_point(const Eigen::Vector3d& p) {
  geometry_msgs::msg::Point m;
  m.x(p.x()), m.y(p.y()), m.z(p.z());
  return m;
}
inline geometry_msgs::msg::Quaternion to_quaternion(const Eigen::Quaterniond& q) {
  geometry_msgs::msg::Quaternion m;
  m.x(q.x()), m.y(q.y()), m.z(q.z()), m.w(q.w());
  return m;
}
inline Eigen::Vector3d from_msg(const geometry_msgs::msg::Vector3& v) {
  return {v.x(), v.y(), v.z()};
}
inline Eigen::Vector3d from_msg(const geometry_msgs::msg::Point& p) {
  return {p.x(), p.y(), p.z()};
}
inline Eigen::Quaterniond from_msg(const geometry_msgs::msg::Quaternion& q) {
  return {q.w(), q.x(), q.y(), q.z()};
}

}  // namespace aeroact::msg
