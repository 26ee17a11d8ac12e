#pragma once
// Error-state Kalman filter on SO(3) (Sola, "Quaternion kinematics for the error-state Kalman
// filter", 2017): nominal state p, v, q, accelerometer and gyro biases; error state
// [dp, dv, dtheta, dba, dbg] (15) with the right perturbation q_true = q Exp(dtheta).
// IMU samples propagate; mocap poses correct at their capture time: the filter keeps the recent
// states and IMU samples, rewinds to the capture time, updates there and re-propagates to now,
// so mocap latency costs no accuracy. A Mahalanobis gate rejects jumps, marker swaps and flips;
// a run of consecutive rejections (the body really moved, or mocap re-identified it) resets the
// filter on the measurement.
#include <deque>
#include <optional>

#include "aeroact/estimation/types.hpp"

namespace aeroact::estimation {

struct EskfParams {
  double gravity = 9.81;
  double accel_noise = 0.1;        // m/s^2 per IMU sample (std)
  double gyro_noise = 0.01;        // rad/s per IMU sample
  double accel_bias_walk = 0.002;  // m/s^2 / sqrt(s)
  double gyro_bias_walk = 2e-4;    // rad/s / sqrt(s)
  double accel_bias_initial = 0.1;
  double gyro_bias_initial = 0.01;
  double mocap_position_std = 0.002;  // m
  double mocap_attitude_std = 0.01;   // rad
  double history_s = 0.5;             // how far back a late pose can still be applied
  double gate_chi2 = 22.46;           // 6 dof, 99.9 %
  int reset_after_rejections = 30;
  bool latency_compensation = true;  // false: a pose is applied as if captured now (for comparison)
};

class Eskf {
 public:
  using Mat15 = Eigen::Matrix<double, 15, 15>;

  explicit Eskf(EskfParams params);

  void add_imu(const ImuMeasurement& m);
  PoseVerdict add_pose(const PoseMeasurement& m);

  bool initialized() const { return initialized_; }
  Estimate estimate() const;  // at the time of the newest IMU sample
  const EstimatorCounters& counters() const { return counters_; }
  const Mat15& covariance() const { return P_; }
  double time() const { return state_.t; }

 private:
  struct Nominal {
    double t = 0;
    Vec3 p = Vec3::Zero(), v = Vec3::Zero();
    Quat q = Quat::Identity();
    Vec3 ba = Vec3::Zero(), bg = Vec3::Zero();
    Vec3 f = Vec3::Zero(), w = Vec3::Zero();  // last IMU sample (raw)
  };
  struct Entry {
    Nominal state;
    Mat15 P;
  };
  void propagate(Nominal& s, Mat15& P, const ImuMeasurement& m, double t_to) const;
  PoseVerdict update(Nominal& s, Mat15& P, const PoseMeasurement& m);
  void initialize(const PoseMeasurement& m);

  EskfParams params_;
  bool initialized_ = false;
  Nominal state_;
  Mat15 P_ = Mat15::Identity();
  std::deque<Entry> history_;           // state after each IMU sample, oldest first
  std::deque<ImuMeasurement> imu_log_;  // the samples themselves, aligned with history_
  std::optional<ImuMeasurement> last_imu_;
  int consecutive_rejections_ = 0;
  double last_accepted_t_ = -1e9;
  EstimatorCounters counters_;
};

}  // namespace aeroact::estimation
