#pragma once
// Inputs and outputs of the state estimators. Times are seconds on the sensors' time base
// (the stamps of the messages: system time on the aircraft, simulation time in lockstep SITL).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <string>

namespace aeroact::estimation {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

struct ImuMeasurement {
  double t = 0;
  Vec3 specific_force = Vec3::Zero();    // body frame, m/s^2
  Vec3 angular_velocity = Vec3::Zero();  // body frame, rad/s
};

struct PoseMeasurement {
  double t = 0;  // capture time
  Vec3 position = Vec3::Zero();
  Quat orientation = Quat::Identity();  // body -> world
};

// A pose fit to use: finite, its quaternion close to unit (then normalised). False for anything
// else, which both filters refuse as RejectedInvalid.
inline bool normalized_pose(const PoseMeasurement& in, PoseMeasurement& out) {
  const double norm = in.orientation.norm();
  if (!in.position.allFinite() || !std::isfinite(norm) || norm < 0.9 || norm > 1.1 || !std::isfinite(in.t))
    return false;
  out = in;
  out.orientation.normalize();
  return true;
}

enum class Health { Uninitialized, Ok, Degraded, Lost };
const char* to_string(Health h);

struct Estimate {
  double t = 0;
  bool initialized = false;
  Vec3 p = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero();  // world (ENU)
  Quat q = Quat::Identity();
  Vec3 w = Vec3::Zero();  // body rates
  Vec3 accel_bias = Vec3::Zero(), gyro_bias = Vec3::Zero();
  Mat3 position_cov = Mat3::Zero(), velocity_cov = Mat3::Zero(), attitude_cov = Mat3::Zero();
  double last_mocap_t = -1e9;  // capture time of the last accepted pose
};

// What the outlier gate and the bookkeeping say about each pose.
enum class PoseVerdict { Accepted, Initialized, RejectedOutlier, RejectedTooOld, RejectedInvalid, Reset };
const char* to_string(PoseVerdict v);

struct EstimatorCounters {
  uint64_t imu = 0, accepted = 0, rejected = 0, too_old = 0, invalid = 0, resets = 0;
};

}  // namespace aeroact::estimation
