// Quintic segments against the appendix's 6x6 system solved independently, boundary conditions,
// derivatives against finite differences; local-frame transforms against hand-worked cases.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "aeroact/trajectory/frames.hpp"
#include "aeroact/trajectory/quintic.hpp"

namespace aeroact::trajectory {
namespace {

TEST(Quintic, ClosedFormEqualsTheAppendixSystem) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-5, 5);
  for (int trial = 0; trial < 200; ++trial) {
    const double T = 0.2 + std::abs(u(rng));
    const double p0 = u(rng), v0 = u(rng), a0 = u(rng), p1 = u(rng), v1 = u(rng), a1 = u(rng);
    Eigen::Matrix<double, 6, 6> M;
    M << 1, 0, 0, 0, 0, 0,                                               //
        0, 1, 0, 0, 0, 0,                                                //
        0, 0, 2, 0, 0, 0,                                                //
        1, T, T * T, std::pow(T, 3), std::pow(T, 4), std::pow(T, 5),     //
        0, 1, 2 * T, 3 * T * T, 4 * std::pow(T, 3), 5 * std::pow(T, 4),  //
        0, 0, 2, 6 * T, 12 * T * T, 20 * std::pow(T, 3);
    Eigen::Matrix<double, 6, 1> b;
    b << p0, v0, a0, p1, v1, a1;
    const Eigen::Matrix<double, 6, 1> expected = M.fullPivLu().solve(b);
    const auto q = Quintic1D::from_boundary(p0, v0, a0, p1, v1, a1, T);
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(q.c[static_cast<size_t>(i)], expected[i], 1e-9 * (1 + std::abs(expected[i]))) << "c" << i;
    }
  }
}

TEST(Quintic, ReproducesBoundaryConditions) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-8, 8);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 p0(u(rng), u(rng), u(rng)), v0(u(rng), u(rng), u(rng)), a0(u(rng), u(rng), u(rng));
    const Vec3 p1(u(rng), u(rng), u(rng)), v1(u(rng), u(rng), u(rng)), a1(u(rng), u(rng), u(rng));
    const auto q = Quintic3D::from_boundary(p0, v0, a0, p1, v1, a1, 2.0);
    const auto s0 = q.sample(0), s1 = q.sample(2.0);
    EXPECT_LT((s0.p - p0).norm(), 1e-9);
    EXPECT_LT((s0.v - v0).norm(), 1e-9);
    EXPECT_LT((s0.a - a0).norm(), 1e-9);
    EXPECT_LT((s1.p - p1).norm(), 1e-9);
    EXPECT_LT((s1.v - v1).norm(), 1e-9);
    EXPECT_LT((s1.a - a1).norm(), 1e-9);
  }
}

TEST(Quintic, DerivativesMatchFiniteDifferences) {
  const auto q = Quintic3D::from_boundary(Vec3(0, 0, 0), Vec3(1, -2, 0.5), Vec3(0.3, 0, -1), Vec3(3, 1, -0.5),
                                          Vec3(0, 1, 0), Vec3(-1, 0.5, 0), 2.0);
  const double h = 1e-5;
  for (double t = 0.1; t < 1.95; t += 0.17) {
    const auto m = q.sample(t - h), c = q.sample(t), p = q.sample(t + h);
    EXPECT_LT(((p.p - m.p) / (2 * h) - c.v).norm(), 1e-6);
    EXPECT_LT(((p.v - m.v) / (2 * h) - c.a).norm(), 1e-6);
    EXPECT_LT(((p.a - m.a) / (2 * h) - c.j).norm(), 1e-5);
    EXPECT_LT(((p.j - m.j) / (2 * h) - c.s).norm(), 1e-4);
  }
}

TEST(Quintic, RefusesNonPositiveDuration) {
  EXPECT_THROW(Quintic1D::from_boundary(0, 0, 0, 1, 0, 0, 0.0), std::invalid_argument);
}

Mat3 ry(double a) {
  return Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix();
}
Mat3 rx(double a) {
  return Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix();
}

TEST(LocalFrame, HeadingIgnoresPitchAndRoll) {
  EXPECT_NEAR(heading_of(yaw_rotation(0.7) * ry(0.4) * rx(-0.3)), 0.7, 1e-12);
  EXPECT_NEAR(heading_of(yaw_rotation(-2.5) * ry(-1.2)), -2.5, 1e-12);
  // Body x straight down or up (pitch +-90 deg): the heading it had just before is kept.
  EXPECT_NEAR(heading_of(yaw_rotation(0.5) * ry(M_PI_2)), 0.5, 1e-9);
  EXPECT_NEAR(heading_of(yaw_rotation(0.5) * ry(-M_PI_2)), 0.5, 1e-9);
  EXPECT_NEAR(heading_of(yaw_rotation(0.5) * ry(M_PI_2 - 1e-6)), 0.5, 1e-9);
}

TEST(LocalFrame, YawedNinetyDegreesMovingAlongWorldY) {
  VehicleState s;
  s.position = Vec3(4, 5, 1);
  s.velocity = Vec3(0, 2, 0);
  s.acceleration = Vec3(-1, 0, 0.5);
  s.orientation = Eigen::Quaterniond(yaw_rotation(M_PI_2));
  const Vec9 p = proprioception(s);
  // Local x is world y, local y is world -x.
  EXPECT_NEAR((p.segment<3>(0) - Vec3(2, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((p.segment<3>(3) - Vec3(0, 1, 0.5)).norm(), 0, 1e-12);
  EXPECT_NEAR((p.segment<3>(6) - Vec3(0, 0, 1)).norm(), 0, 1e-12);
}

TEST(LocalFrame, PitchedNoseDownShowsBodyZForward) {
  VehicleState s;
  s.orientation = Eigen::Quaterniond(yaw_rotation(M_PI_4) * ry(M_PI / 6));  // 30 deg nose down, heading 45 deg
  const Vec9 p = proprioception(s);
  // Body z tilts toward body x: (sin 30, 0, cos 30) in the yaw-aligned frame.
  EXPECT_NEAR((p.segment<3>(6) - Vec3(0.5, 0, std::sqrt(3) / 2)).norm(), 0, 1e-12);
}

TEST(LocalFrame, WorldLocalRoundTrip) {
  const LocalFrame f{Vec3(1, -2, 3), 2.2};
  const Vec3 x(0.3, -4, 7);
  EXPECT_LT((f.point_to_world(f.point_to_local(x)) - x).norm(), 1e-12);
  EXPECT_LT((f.vector_to_local(f.vector_to_world(x)) - x).norm(), 1e-12);
  EXPECT_NEAR(f.point_to_local(f.origin).norm(), 0, 1e-12);
}

TEST(LocalFrame, WrapAngle) {
  EXPECT_NEAR(wrap_angle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(-0.5), -0.5, 1e-12);
}

}  // namespace
}  // namespace aeroact::trajectory
