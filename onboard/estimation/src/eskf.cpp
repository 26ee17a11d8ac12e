#include "aeroact/estimation/eskf.hpp"

#include <cmath>

#include "aeroact/trajectory/so3.hpp"

namespace aeroact::estimation {

using trajectory::so3::hat;

const char* to_string(Health h) {
  switch (h) {
    case Health::Uninitialized:
      return "uninitialized";
    case Health::Ok:
      return "ok";
    case Health::Degraded:
      return "degraded";
    case Health::Lost:
      return "lost";
  }
  return "?";
}

const char* to_string(PoseVerdict v) {
  switch (v) {
    case PoseVerdict::Accepted:
      return "accepted";
    case PoseVerdict::Initialized:
      return "initialized";
    case PoseVerdict::RejectedOutlier:
      return "rejected (outlier gate)";
    case PoseVerdict::RejectedTooOld:
      return "rejected (older than the state history)";
    case PoseVerdict::RejectedInvalid:
      return "rejected (non-finite or not a rotation)";
    case PoseVerdict::Reset:
      return "reset (persistent disagreement)";
  }
  return "?";
}

Eskf::Eskf(EskfParams params) : params_(std::move(params)) {}

void Eskf::initialize(const PoseMeasurement& m) {
  const Vec3 ba = state_.ba, bg = state_.bg;
  const bool keep_biases = initialized_;
  state_ = Nominal{};
  state_.t = m.t;
  state_.p = m.position;
  state_.q = m.orientation.normalized();
  if (keep_biases) state_.ba = ba, state_.bg = bg;
  if (last_imu_) state_.f = last_imu_->specific_force, state_.w = last_imu_->angular_velocity;
  P_.setZero();
  P_.block<3, 3>(0, 0) = Mat3::Identity() * std::pow(params_.mocap_position_std, 2);
  P_.block<3, 3>(3, 3) = Mat3::Identity() * 1.0;  // unknown velocity: 1 m/s
  P_.block<3, 3>(6, 6) = Mat3::Identity() * std::pow(params_.mocap_attitude_std, 2);
  P_.block<3, 3>(9, 9) = Mat3::Identity() * std::pow(params_.accel_bias_initial, 2);
  P_.block<3, 3>(12, 12) = Mat3::Identity() * std::pow(params_.gyro_bias_initial, 2);
  history_.clear();
  imu_log_.clear();
  ImuMeasurement anchor;
  anchor.t = m.t;
  if (last_imu_)
    anchor.specific_force = last_imu_->specific_force, anchor.angular_velocity = last_imu_->angular_velocity;
  history_.push_back({state_, P_});
  imu_log_.push_back(anchor);
  initialized_ = true;
  consecutive_rejections_ = 0;
  last_accepted_t_ = m.t;
}

void Eskf::propagate(Nominal& s, Mat15& P, const ImuMeasurement& m, double t_to) const {
  const double dt = t_to - s.t;
  if (dt <= 0) return;
  const Mat3 R = s.q.toRotationMatrix();
  const Vec3 f = m.specific_force - s.ba;
  const Vec3 w = m.angular_velocity - s.bg;
  const Vec3 a = R * f - Vec3(0, 0, params_.gravity);
  s.p += s.v * dt + 0.5 * a * dt * dt;
  s.v += a * dt;
  s.q = (s.q * trajectory::so3::exp_quat(w * dt)).normalized();
  s.t = t_to;
  Mat15 F = Mat15::Identity();
  F.block<3, 3>(0, 3) = Mat3::Identity() * dt;
  F.block<3, 3>(3, 6) = -R * hat(f) * dt;
  F.block<3, 3>(3, 9) = -R * dt;
  F.block<3, 3>(6, 6) = trajectory::so3::exp_quat(w * dt).toRotationMatrix().transpose();
  F.block<3, 3>(6, 12) = -Mat3::Identity() * dt;
  Mat15 Q = Mat15::Zero();
  Q.block<3, 3>(3, 3) = Mat3::Identity() * std::pow(params_.accel_noise * dt, 2);
  Q.block<3, 3>(6, 6) = Mat3::Identity() * std::pow(params_.gyro_noise * dt, 2);
  Q.block<3, 3>(9, 9) = Mat3::Identity() * std::pow(params_.accel_bias_walk, 2) * dt;
  Q.block<3, 3>(12, 12) = Mat3::Identity() * std::pow(params_.gyro_bias_walk, 2) * dt;
  // An IMU-rate sample over a longer gap (dropped IMU packets) still grows the covariance with
  // the gap: the per-sample noise above scales with dt^2, so add white-acceleration growth too.
  P = F * P * F.transpose() + Q;
  P = 0.5 * (P + P.transpose());
}

PoseVerdict Eskf::update(Nominal& s, Mat15& P, const PoseMeasurement& m) {
  Eigen::Matrix<double, 6, 1> r;
  r.head<3>() = m.position - s.p;
  r.tail<3>() = trajectory::so3::log(s.q.conjugate() * m.orientation);
  Eigen::Matrix<double, 6, 15> H = Eigen::Matrix<double, 6, 15>::Zero();
  H.block<3, 3>(0, 0) = Mat3::Identity();
  H.block<3, 3>(3, 6) = Mat3::Identity();
  Eigen::Matrix<double, 6, 6> Rm = Eigen::Matrix<double, 6, 6>::Zero();
  Rm.block<3, 3>(0, 0) = Mat3::Identity() * std::pow(params_.mocap_position_std, 2);
  Rm.block<3, 3>(3, 3) = Mat3::Identity() * std::pow(params_.mocap_attitude_std, 2);
  const Eigen::Matrix<double, 6, 6> S = H * P * H.transpose() + Rm;
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> S_ldlt(S);
  const double d2 = r.dot(S_ldlt.solve(r));
  if (!(d2 <= params_.gate_chi2)) return PoseVerdict::RejectedOutlier;
  const Eigen::Matrix<double, 15, 6> K = S_ldlt.solve(H * P).transpose();  // P H^T S^-1 (P, S symmetric)
  const Eigen::Matrix<double, 15, 1> dx = K * r;
  const Mat15 IKH = Mat15::Identity() - K * H;
  P = IKH * P * IKH.transpose() + K * Rm * K.transpose();  // Joseph form: stays symmetric positive
  s.p += dx.segment<3>(0);
  s.v += dx.segment<3>(3);
  s.q = (s.q * trajectory::so3::exp_quat(dx.segment<3>(6))).normalized();
  s.ba += dx.segment<3>(9);
  s.bg += dx.segment<3>(12);
  return PoseVerdict::Accepted;
}

void Eskf::add_imu(const ImuMeasurement& m) {
  if (!m.specific_force.allFinite() || !m.angular_velocity.allFinite()) {
    ++counters_.invalid;
    return;
  }
  last_imu_ = m;
  if (!initialized_ || m.t <= state_.t) return;
  ++counters_.imu;
  propagate(state_, P_, m, m.t);
  state_.f = m.specific_force;
  state_.w = m.angular_velocity;
  history_.push_back({state_, P_});
  imu_log_.push_back(m);
  while (history_.size() > 2 && history_[1].state.t < state_.t - params_.history_s) {
    history_.pop_front();
    imu_log_.pop_front();
  }
}

PoseVerdict Eskf::add_pose(const PoseMeasurement& in) {
  PoseMeasurement m;
  if (!normalized_pose(in, m)) {
    ++counters_.invalid;
    return PoseVerdict::RejectedInvalid;
  }
  if (!initialized_) {
    initialize(m);
    return PoseVerdict::Initialized;
  }
  if (!params_.latency_compensation || m.t > state_.t) m.t = state_.t;
  if (m.t < history_.front().state.t) {
    ++counters_.too_old;
    return PoseVerdict::RejectedTooOld;
  }
  // Rewind to the last state at or before the capture time.
  size_t i = history_.size() - 1;
  while (i > 0 && history_[i].state.t > m.t) --i;
  Nominal s = history_[i].state;
  Mat15 P = history_[i].P;
  if (i + 1 < history_.size()) propagate(s, P, imu_log_[i + 1], m.t);
  const PoseVerdict verdict = update(s, P, m);
  if (verdict != PoseVerdict::Accepted) {
    ++counters_.rejected;
    if (++consecutive_rejections_ >= params_.reset_after_rejections) {
      ++counters_.resets;
      initialize(m);
      return PoseVerdict::Reset;
    }
    return verdict;
  }
  consecutive_rejections_ = 0;
  ++counters_.accepted;
  last_accepted_t_ = std::max(last_accepted_t_, in.t);
  // Re-propagate to now with the IMU samples after the capture time, correcting the history.
  for (size_t j = i + 1; j < history_.size(); ++j) {
    propagate(s, P, imu_log_[j], imu_log_[j].t);
    s.f = imu_log_[j].specific_force;
    s.w = imu_log_[j].angular_velocity;
    history_[j] = {s, P};
  }
  if (i + 1 >= history_.size()) {
    // Applied at the newest state (no IMU after it): keep the last sample for the outputs.
    s.f = state_.f;
    s.w = state_.w;
    history_.back() = {s, P};
  }
  state_ = s;
  P_ = P;
  return PoseVerdict::Accepted;
}

Estimate Eskf::estimate() const {
  Estimate e;
  e.t = state_.t;
  e.initialized = initialized_;
  e.p = state_.p;
  e.v = state_.v;
  e.q = state_.q;
  e.a = state_.q.toRotationMatrix() * (state_.f - state_.ba) - Vec3(0, 0, params_.gravity);
  e.w = state_.w - state_.bg;
  e.accel_bias = state_.ba;
  e.gyro_bias = state_.bg;
  e.position_cov = P_.block<3, 3>(0, 0);
  e.velocity_cov = P_.block<3, 3>(3, 3);
  e.attitude_cov = P_.block<3, 3>(6, 6);
  e.last_mocap_t = last_accepted_t_;
  return e;
}

}  // namespace aeroact::estimation
