#include "aeroact/estimation/mocap_filter.hpp"

#include <cmath>

#include "aeroact/trajectory/so3.hpp"

namespace aeroact::estimation {
namespace {

Eigen::Matrix3d transition(double dt) {
  Eigen::Matrix3d F;
  F << 1, dt, 0.5 * dt * dt, 0, 1, dt, 0, 0, 1;
  return F;
}

// Discrete white-jerk process noise of a constant-acceleration model.
Eigen::Matrix3d process_noise(double dt, double q) {
  const double d2 = dt * dt, d3 = d2 * dt, d4 = d3 * dt, d5 = d4 * dt;
  Eigen::Matrix3d Q;
  Q << d5 / 20, d4 / 8, d3 / 6, d4 / 8, d3 / 3, d2 / 2, d3 / 6, d2 / 2, dt;
  return Q * q * q;
}

}  // namespace

MocapFilter::MocapFilter(MocapFilterParams params) : params_(std::move(params)) {
  x_.setZero();
}

void MocapFilter::reset(const PoseMeasurement& m) {
  t_ = m.t;
  x_.setZero();
  x_.row(0) = m.position.transpose();
  for (auto& P : P_) P = Eigen::Vector3d(std::pow(params_.mocap_position_std, 2), 1.0, 10.0).asDiagonal();
  q_ = m.orientation.normalized();
  w_.setZero();
  last_pose_t_ = m.t;
  initialized_ = true;
  consecutive_rejections_ = 0;
}

void MocapFilter::predict(double t) {
  const double dt = t - t_;
  if (dt <= 0) return;
  const auto F = transition(dt);
  const auto Q = process_noise(dt, params_.jerk_noise);
  for (int axis = 0; axis < 3; ++axis) {
    x_.col(axis) = F * x_.col(axis);
    P_[axis] = F * P_[axis] * F.transpose() + Q;
  }
  t_ = t;
}

PoseVerdict MocapFilter::add_pose(const PoseMeasurement& in) {
  PoseMeasurement m;
  if (!normalized_pose(in, m)) {
    ++counters_.invalid;
    return PoseVerdict::RejectedInvalid;
  }
  if (!initialized_) {
    reset(m);
    return PoseVerdict::Initialized;
  }
  if (m.t <= t_) {
    ++counters_.too_old;
    return PoseVerdict::RejectedTooOld;
  }
  const double dt = m.t - t_;
  // Gate: position innovation per axis and attitude against the rate prediction.
  const auto F = transition(dt);
  const auto Q = process_noise(dt, params_.jerk_noise);
  bool outlier = false;
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Vector3d x = F * x_.col(axis);
    const Eigen::Matrix3d P = F * P_[axis] * F.transpose() + Q;
    const double s = P(0, 0) + std::pow(params_.mocap_position_std, 2);
    if (std::abs(m.position[axis] - x(0)) > params_.gate_sigma * std::sqrt(s)) outlier = true;
  }
  const Quat predicted = q_ * trajectory::so3::exp_quat(w_ * dt);
  if (trajectory::so3::log(predicted.conjugate() * m.orientation).norm() > params_.max_attitude_jump) outlier = true;
  if (outlier) {
    ++counters_.rejected;
    if (++consecutive_rejections_ >= params_.reset_after_rejections) {
      ++counters_.resets;
      reset(m);
      return PoseVerdict::Reset;
    }
    return PoseVerdict::RejectedOutlier;
  }
  consecutive_rejections_ = 0;
  predict(m.t);
  for (int axis = 0; axis < 3; ++axis) {
    const double s = P_[axis](0, 0) + std::pow(params_.mocap_position_std, 2);
    const Eigen::Vector3d k = P_[axis].col(0) / s;
    const double r = m.position[axis] - x_(0, axis);
    x_.col(axis) += k * r;
    const Eigen::Matrix3d I_KH = Eigen::Matrix3d::Identity() - k * Eigen::RowVector3d(1, 0, 0);
    P_[axis] = I_KH * P_[axis] * I_KH.transpose() + k * k.transpose() * std::pow(params_.mocap_position_std, 2);
  }
  const Vec3 rate_sample = trajectory::so3::log(q_.conjugate() * m.orientation) / dt;
  w_ = (1 - params_.rate_smoothing) * w_ + params_.rate_smoothing * rate_sample;
  q_ = m.orientation;
  last_pose_t_ = m.t;
  ++counters_.accepted;
  return PoseVerdict::Accepted;
}

Estimate MocapFilter::estimate(double t) const {
  Estimate e;
  e.initialized = initialized_;
  e.last_mocap_t = last_pose_t_;
  const double dt = std::max(0.0, t - t_);
  e.t = std::max(t, t_);
  const auto F = transition(dt);
  const auto Q = process_noise(dt, params_.jerk_noise);
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Vector3d x = F * x_.col(axis);
    const Eigen::Matrix3d P = F * P_[axis] * F.transpose() + Q;
    e.p[axis] = x(0), e.v[axis] = x(1), e.a[axis] = x(2);
    e.position_cov(axis, axis) = P(0, 0);
    e.velocity_cov(axis, axis) = P(1, 1);
  }
  e.q = (q_ * trajectory::so3::exp_quat(w_ * dt)).normalized();
  e.w = w_;
  e.attitude_cov = Mat3::Identity() * 1e-4;
  return e;
}

}  // namespace aeroact::estimation
