#include "aeroact/fc/px4_frames.hpp"

namespace aeroact::fc::frames {
namespace {

// Both are proper rotations (det +1) and their own inverses.
const Eigen::Matrix3d& world_swap() {
  static const Eigen::Matrix3d m = (Eigen::Matrix3d() << 0, 1, 0, 1, 0, 0, 0, 0, -1).finished();
  return m;
}
const Eigen::Matrix3d& body_flip() {
  static const Eigen::Matrix3d m = Eigen::Vector3d(1, -1, -1).asDiagonal();
  return m;
}

}  // namespace

Eigen::Vector3d enu_ned(const Eigen::Vector3d& v) {
  return world_swap() * v;
}

Eigen::Vector3d flu_frd(const Eigen::Vector3d& v) {
  return body_flip() * v;
}

Eigen::Quaterniond attitude_enu_flu_ned_frd(const Eigen::Quaterniond& q) {
  // R_ned_frd = R_ned_enu R_enu_flu R_flu_frd (and the same product the other way round).
  Eigen::Quaterniond out(Eigen::Matrix3d(world_swap() * q.normalized().toRotationMatrix() * body_flip()));
  if (out.w() < 0) out.coeffs() = -out.coeffs();  // one sign for a rotation: w >= 0
  return out;
}

}  // namespace aeroact::fc::frames
