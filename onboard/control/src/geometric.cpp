#include "aeroact/control/geometric.hpp"

#include <algorithm>
#include <cmath>

namespace aeroact::control {
namespace {

Vec3 vee(const Mat3& S) {
  return Vec3(S(2, 1), S(0, 2), S(1, 0));
}

}  // namespace

GeometricController::GeometricController(GeometricGains gains, double mass, double gravity)
    : gains_(std::move(gains)), mass_(mass), gravity_(gravity) {}

RateSetpoint GeometricController::compute(const trajectory::FlatOutput& ref, const MeasuredState& s) const {
  Vec3 acc = ref.a + gains_.position_gain.cwiseProduct(ref.p - s.p) + gains_.velocity_gain.cwiseProduct(ref.v - s.v) +
             Vec3(0, 0, gravity_);
  // Keep the thrust direction within the tilt limit (and pointing up).
  acc.z() = std::max(acc.z(), 0.2 * gravity_);
  const double max_horizontal = acc.z() * std::tan(gains_.max_tilt_deg * M_PI / 180);
  const double horizontal = std::hypot(acc.x(), acc.y());
  if (horizontal > max_horizontal) {
    acc.x() *= max_horizontal / horizontal;
    acc.y() *= max_horizontal / horizontal;
  }
  // Desired attitude and feedforward rates from the flat outputs with the commanded acceleration.
  trajectory::FlatOutput desired = ref;
  desired.a = acc - Vec3(0, 0, gravity_);
  const trajectory::FlatState flat = trajectory::flat_to_state(desired, gravity_);
  RateSetpoint out;
  out.R_desired = flat.R;
  const Mat3 R = s.R;
  const Vec3 e_R = 0.5 * vee(flat.R.transpose() * R - R.transpose() * flat.R);
  out.attitude_error_rad = std::acos(std::clamp(0.5 * ((flat.R.transpose() * R).trace() - 1), -1.0, 1.0));
  out.collective_thrust_n = mass_ * acc.dot(R.col(2));
  out.collective_thrust_n = std::max(out.collective_thrust_n, 0.0);
  out.body_rates = R.transpose() * flat.R * flat.body_rates - gains_.attitude_gain.cwiseProduct(e_R);
  return out;
}

}  // namespace aeroact::control
