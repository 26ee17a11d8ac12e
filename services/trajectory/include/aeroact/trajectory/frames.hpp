#pragma once
// The yaw-aligned local frame of the paper's appendix: its x axis lies in the vertical plane of
// the body x axis, its z axis points up (world is ENU, body is FLU). It is the world frame
// rotated about z by the heading of body x, with its origin at the vehicle.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace aeroact::trajectory {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec9 = Eigen::Matrix<double, 9, 1>;

// Heading of the body x axis projected on the horizontal plane. When body x is vertical
// (|R(2,0)| ~ 1, which a flying quadrotor never reaches), the heading body x had just before is
// used: that of body z when nose down, of body -z when nose up.
double heading_of(const Mat3& R_world_body);

Mat3 yaw_rotation(double yaw);    // Rz(yaw)
double wrap_angle(double angle);  // to (-pi, pi]

struct LocalFrame {
  Vec3 origin = Vec3::Zero();
  double yaw = 0;

  static LocalFrame at(const Vec3& position, const Mat3& R_world_body) { return {position, heading_of(R_world_body)}; }
  Mat3 rotation() const { return yaw_rotation(yaw); }  // local -> world
  Vec3 point_to_world(const Vec3& p_local) const { return origin + rotation() * p_local; }
  Vec3 point_to_local(const Vec3& p_world) const { return rotation().transpose() * (p_world - origin); }
  Vec3 vector_to_world(const Vec3& v_local) const { return rotation() * v_local; }
  Vec3 vector_to_local(const Vec3& v_world) const { return rotation().transpose() * v_world; }
};

// Full rigid-body state in the world frame.
struct VehicleState {
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Vec3 acceleration = Vec3::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body -> world
};

// s = [v^l, a^l, u_z^l]: velocity, acceleration and the body z unit vector in the local frame.
Vec9 proprioception(const VehicleState& state);

}  // namespace aeroact::trajectory
