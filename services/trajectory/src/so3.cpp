#include "aeroact/trajectory/so3.hpp"

#include <algorithm>
#include <cmath>

namespace aeroact::trajectory::so3 {

Mat3 hat(const Vec3& v) {
  Mat3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Quat exp_quat(const Vec3& phi) {
  const double angle = phi.norm();
  if (angle < 1e-10) return Quat(1, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
  return Quat(Eigen::AngleAxisd(angle, phi / angle));
}

Mat3 exp_matrix(const Vec3& phi) {
  const double a = phi.norm();
  if (a < 1e-10) return Mat3::Identity() + hat(phi);
  return Eigen::AngleAxisd(a, phi / a).toRotationMatrix();
}

Vec3 log(const Quat& q_in) {
  Quat q = q_in.normalized();
  if (q.w() < 0) q.coeffs() *= -1;  // q and -q are the same rotation
  const Vec3 v = q.vec();
  const double s = v.norm();
  if (s < 1e-10) return 2.0 * v;
  return 2.0 * std::atan2(s, q.w()) * v / s;
}

Vec3 log(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  Vec3 v = aa.angle() * aa.axis();
  if (aa.angle() > M_PI) v = (aa.angle() - 2 * M_PI) * aa.axis();
  return v;
}

Mat3 left_jacobian(const Vec3& phi) {
  const double a = phi.norm();
  const Mat3 P = hat(phi);
  if (a < 1e-6) return Mat3::Identity() + 0.5 * P;
  return Mat3::Identity() + (1 - std::cos(a)) / (a * a) * P + (a - std::sin(a)) / (a * a * a) * P * P;
}

double tilt(const Mat3& R) {
  return std::acos(std::clamp(R(2, 2), -1.0, 1.0));
}

}  // namespace aeroact::trajectory::so3
