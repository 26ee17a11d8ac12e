#pragma once
// Differential flatness of the quadrotor (no rotor drag): flat outputs (p, v, a, j, yaw,
// yaw rate) -> attitude, mass-normalised collective thrust and body rates, as in Faessler et
// al., RA-L 2018 (with zero drag): z_b = (a + g e3)/|a + g e3|, x_b = normalize(y_c x z_b),
// y_b = z_b x x_b with y_c = [-sin yaw, cos yaw, 0];
// w_x = -y_b . j / c, w_y = x_b . j / c, w_z = (yaw_rate x_c . x_b + w_y y_c . z_b) / |y_c x z_b|.
#include "aeroact/trajectory/frames.hpp"

namespace aeroact::trajectory {

struct FlatOutput {
  Vec3 p = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero(), j = Vec3::Zero();
  double yaw = 0, yaw_rate = 0;
};

struct FlatState {
  Mat3 R = Mat3::Identity();       // body -> world
  double collective_accel = 0;     // m/s^2 along body z (thrust / mass)
  Vec3 body_rates = Vec3::Zero();  // rad/s, body frame (FLU)
  bool singular = false;           // free fall (|a + g e3| ~ 0) or body z horizontal along y_c
};

inline constexpr double kGravity = 9.81;

FlatState flat_to_state(const FlatOutput& f, double gravity = kGravity);

}  // namespace aeroact::trajectory
