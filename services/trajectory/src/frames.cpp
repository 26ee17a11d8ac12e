#include "aeroact/trajectory/frames.hpp"

#include <cmath>

namespace aeroact::trajectory {

double heading_of(const Mat3& R) {
  const double horizontal = std::hypot(R(0, 0), R(1, 0));
  if (horizontal > 1e-9) return std::atan2(R(1, 0), R(0, 0));
  // Body x vertical: body z then points where body x was heading (nose down) or away from it
  // (nose up); take the heading of whichever is continuous with body x.
  const double side = R(2, 0) < 0 ? 1.0 : -1.0;
  return std::atan2(side * R(1, 2), side * R(0, 2));
}

Mat3 yaw_rotation(double yaw) {
  return Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
}

double wrap_angle(double a) {
  a = std::remainder(a, 2 * M_PI);  // [-pi, pi]
  return a <= -M_PI ? a + 2 * M_PI : a;
}

Vec9 proprioception(const VehicleState& state) {
  const Mat3 R = state.orientation.normalized().toRotationMatrix();
  const LocalFrame frame = LocalFrame::at(state.position, R);
  Vec9 s;
  s.segment<3>(0) = frame.vector_to_local(state.velocity);
  s.segment<3>(3) = frame.vector_to_local(state.acceleration);
  s.segment<3>(6) = frame.vector_to_local(R.col(2));
  return s;
}

}  // namespace aeroact::trajectory
