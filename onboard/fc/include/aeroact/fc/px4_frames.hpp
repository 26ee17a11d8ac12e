#pragma once
// ENU/FLU (the stack: world x east, y north, z up; body x forward, y left, z up) to and from
// NED/FRD (PX4: world x north, y east, z down; body x forward, y right, z down), in this one
// place. Each map is its own inverse, so one function per kind serves both directions.
#include <Eigen/Geometry>

namespace aeroact::fc::frames {

// World vectors (positions, velocities): (x, y, z) -> (y, x, -z).
Eigen::Vector3d enu_ned(const Eigen::Vector3d& v);
// Body vectors (rates, accelerations, thrust): (x, y, z) -> (x, -y, -z).
Eigen::Vector3d flu_frd(const Eigen::Vector3d& v);
// Attitude: the body-to-world rotation of one convention in the other's (ENU/FLU <-> NED/FRD).
Eigen::Quaterniond attitude_enu_flu_ned_frd(const Eigen::Quaterniond& q);

}  // namespace aeroact::fc::frames
