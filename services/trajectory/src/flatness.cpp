#include "aeroact/trajectory/flatness.hpp"

#include <cmath>

namespace aeroact::trajectory {

FlatState flat_to_state(const FlatOutput& f, double g) {
  FlatState s;
  const Vec3 thrust = f.a + Vec3(0, 0, g);
  s.collective_accel = thrust.norm();
  if (s.collective_accel < 1e-6) {  // free fall: attitude undetermined, keep level
    s.singular = true;
    s.R = yaw_rotation(f.yaw);
    s.body_rates = Vec3(0, 0, f.yaw_rate);
    return s;
  }
  const Vec3 z_b = thrust / s.collective_accel;
  const Vec3 x_c(std::cos(f.yaw), std::sin(f.yaw), 0);
  const Vec3 y_c(-std::sin(f.yaw), std::cos(f.yaw), 0);
  const Vec3 cross = y_c.cross(z_b);
  const double cross_norm = cross.norm();
  if (cross_norm < 1e-9) {
    s.singular = true;
    s.R = yaw_rotation(f.yaw);
    return s;
  }
  const Vec3 x_b = cross / cross_norm;
  const Vec3 y_b = z_b.cross(x_b);
  s.R.col(0) = x_b;
  s.R.col(1) = y_b;
  s.R.col(2) = z_b;
  const double wx = -y_b.dot(f.j) / s.collective_accel;
  const double wy = x_b.dot(f.j) / s.collective_accel;
  const double wz = (f.yaw_rate * x_c.dot(x_b) + wy * y_c.dot(z_b)) / cross_norm;
  s.body_rates = Vec3(wx, wy, wz);
  return s;
}

}  // namespace aeroact::trajectory
