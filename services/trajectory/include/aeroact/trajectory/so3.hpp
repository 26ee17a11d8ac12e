#pragma once
// SO(3) helpers shared by the estimator, the MPC and the simulator: the hat map, exponential
// and logarithm (as quaternions and as matrices) and the left Jacobian.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace aeroact::trajectory::so3 {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

Mat3 hat(const Vec3& v);           // hat(a) b = a x b
Quat exp_quat(const Vec3& phi);    // rotation vector -> unit quaternion
Mat3 exp_matrix(const Vec3& phi);  // rotation vector -> rotation matrix
Vec3 log(const Quat& q);           // the shortest rotation vector (q and -q alike)
Vec3 log(const Mat3& R);           // angle in [0, pi]
Mat3 left_jacobian(const Vec3& phi);
double tilt(const Mat3& R);  // angle between body z and world z, rad

}  // namespace aeroact::trajectory::so3
