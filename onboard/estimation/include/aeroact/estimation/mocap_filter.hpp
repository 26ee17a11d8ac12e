#pragma once
// Mocap-only state estimate (no IMU): per axis a constant-acceleration Kalman filter on
// position (white jerk), attitude from the poses with a body-rate estimate from consecutive
// poses. Predicts forward from the capture time, so latency is compensated by extrapolation.
// The same gate idea as the ESKF: a pose too far from the prediction is rejected; a run of
// rejections resets. The safety monitor uses this filter as its own, independent view.
#include "aeroact/estimation/types.hpp"

namespace aeroact::estimation {

struct MocapFilterParams {
  double jerk_noise = 30.0;           // m/s^3, white jerk density (how fast acceleration may change)
  double mocap_position_std = 0.002;  // m
  double gate_sigma = 6.0;            // reject a position innovation beyond this many sigma (per axis)
  double max_attitude_jump = 0.5;     // rad between consecutive poses (after the rate prediction)
  double rate_smoothing = 0.3;        // 0..1, weight of a new body-rate sample
  int reset_after_rejections = 30;
};

class MocapFilter {
 public:
  explicit MocapFilter(MocapFilterParams params);
  PoseVerdict add_pose(const PoseMeasurement& m);
  bool initialized() const { return initialized_; }
  // The state predicted to time t (at or after the last pose).
  Estimate estimate(double t) const;
  const EstimatorCounters& counters() const { return counters_; }

 private:
  using Mat3x3 = Eigen::Matrix3d;
  void reset(const PoseMeasurement& m);
  void predict(double t);

  MocapFilterParams params_;
  bool initialized_ = false;
  double t_ = 0;                   // time of x_ (the last pose)
  Eigen::Matrix<double, 3, 3> x_;  // columns: axis; rows: p, v, a
  std::array<Mat3x3, 3> P_;        // per axis covariance of (p, v, a)
  Quat q_ = Quat::Identity();
  Vec3 w_ = Vec3::Zero();
  double last_pose_t_ = -1e9;
  int consecutive_rejections_ = 0;
  EstimatorCounters counters_;
};

}  // namespace aeroact::estimation
