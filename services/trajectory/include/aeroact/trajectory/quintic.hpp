#pragma once
// Fifth-order polynomial segments with free boundary states (position, velocity, acceleration
// at both ends), the building block of the paper's action space (appendix, "Observation and
// Action Spaces").
#include <Eigen/Core>
#include <array>

namespace aeroact::trajectory {

using Vec3 = Eigen::Vector3d;

// p(t) = c0 + c1 t + ... + c5 t^5 on [0, T].
struct Quintic1D {
  std::array<double, 6> c{};

  // Closed form of the appendix's 6x6 system, with D = p1 - p0:
  //   c0 = p0, c1 = v0, c2 = a0/2,
  //   c3 = (20D - (8v1 + 12v0)T - (3a0 - a1)T^2) / (2T^3),
  //   c4 = (-30D + (14v1 + 16v0)T + (3a0 - 2a1)T^2) / (2T^4),
  //   c5 = (12D - 6(v1 + v0)T + (a1 - a0)T^2) / (2T^5).
  static Quintic1D from_boundary(double p0, double v0, double a0, double p1, double v1, double a1, double T);

  // Derivative of order `order` (0: position ... 4: snap) at t.
  double eval(double t, int order = 0) const;
};

// Position, velocity, acceleration, jerk, snap.
struct KinematicSample {
  Vec3 p = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero(), j = Vec3::Zero(), s = Vec3::Zero();
};

struct Quintic3D {
  std::array<Quintic1D, 3> axis;
  double duration = 0;

  static Quintic3D from_boundary(const Vec3& p0, const Vec3& v0, const Vec3& a0, const Vec3& p1, const Vec3& v1,
                                 const Vec3& a1, double T);
  KinematicSample sample(double t) const;
};

}  // namespace aeroact::trajectory
