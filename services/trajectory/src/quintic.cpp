#include "aeroact/trajectory/quintic.hpp"

#include <stdexcept>

namespace aeroact::trajectory {

Quintic1D Quintic1D::from_boundary(double p0, double v0, double a0, double p1, double v1, double a1, double T) {
  if (!(T > 0)) throw std::invalid_argument("quintic: duration must be positive");
  const double D = p1 - p0, T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  Quintic1D q;
  q.c[0] = p0;
  q.c[1] = v0;
  q.c[2] = 0.5 * a0;
  q.c[3] = (20 * D - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T2) / (2 * T3);
  q.c[4] = (-30 * D + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T2) / (2 * T4);
  q.c[5] = (12 * D - 6 * (v1 + v0) * T + (a1 - a0) * T2) / (2 * T5);
  return q;
}

double Quintic1D::eval(double t, int order) const {
  // Horner on the differentiated coefficients: d^k/dt^k sum c_i t^i.
  double result = 0;
  for (int i = 5; i >= order; --i) {
    double factor = 1;
    for (int m = 0; m < order; ++m) factor *= static_cast<double>(i - m);
    result = result * t + factor * c[static_cast<size_t>(i)];
  }
  return result;
}

Quintic3D Quintic3D::from_boundary(const Vec3& p0, const Vec3& v0, const Vec3& a0, const Vec3& p1, const Vec3& v1,
                                   const Vec3& a1, double T) {
  Quintic3D q;
  q.duration = T;
  for (int i = 0; i < 3; ++i)
    q.axis[static_cast<size_t>(i)] = Quintic1D::from_boundary(p0[i], v0[i], a0[i], p1[i], v1[i], a1[i], T);
  return q;
}

KinematicSample Quintic3D::sample(double t) const {
  KinematicSample s;
  for (int i = 0; i < 3; ++i) {
    const auto& q = axis[static_cast<size_t>(i)];
    s.p[i] = q.eval(t, 0);
    s.v[i] = q.eval(t, 1);
    s.a[i] = q.eval(t, 2);
    s.j[i] = q.eval(t, 3);
    s.s[i] = q.eval(t, 4);
  }
  return s;
}

}  // namespace aeroact::trajectory
