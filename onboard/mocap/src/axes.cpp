#include "aeroact/mocap/axes.hpp"

#include <cmath>
#include <stdexcept>

namespace aeroact::mocap {

UpAxis parse_up_axis(const std::string& text) {
  if (text == "y" || text == "Y") return UpAxis::Y;
  if (text == "z" || text == "Z") return UpAxis::Z;
  throw std::invalid_argument("up axis '" + text + "': expected y (Motive's default) or z");
}

WorldPose to_z_up(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, UpAxis up) {
  if (up == UpAxis::Z) return {p, q.normalized()};
  const Eigen::Quaterniond r(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
  return {r * p, (r * q.normalized() * r.conjugate()).normalized()};
}

}  // namespace aeroact::mocap
