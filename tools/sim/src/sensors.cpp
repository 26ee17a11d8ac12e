#include "aeroact/sim/sensors.hpp"

#include <cmath>

#include "aeroact/config/checked.hpp"

namespace aeroact::sim {
MocapParams MocapParams::from_config(const config::Config& cfg) {
  MocapParams p;
  p.rate_hz = config::get_number(cfg, "sim.mocap.rate_hz", config::Bound::Positive);
  p.latency_s = config::get_number(cfg, "sim.mocap.latency_s", config::Bound::NonNegative);
  p.position_noise_m = config::get_number(cfg, "sim.mocap.position_noise_m", config::Bound::NonNegative);
  p.attitude_noise_rad = config::get_number(cfg, "sim.mocap.attitude_noise_rad", config::Bound::NonNegative);
  p.dropout_rate_hz = config::get_number(cfg, "sim.mocap.dropout_rate_hz", config::Bound::NonNegative);
  p.dropout_duration_s = config::get_number(cfg, "sim.mocap.dropout_duration_s", config::Bound::NonNegative);
  p.frame_id = cfg.get<std::string>("sim.mocap.frame_id");
  return p;
}

ImuParams ImuParams::from_config(const config::Config& cfg) {
  ImuParams p;
  p.rate_hz = config::get_number(cfg, "sim.imu.rate_hz", config::Bound::Positive);
  p.accel_noise = config::get_number(cfg, "sim.imu.accel_noise", config::Bound::NonNegative);
  p.gyro_noise = config::get_number(cfg, "sim.imu.gyro_noise", config::Bound::NonNegative);
  p.accel_bias_walk = config::get_number(cfg, "sim.imu.accel_bias_walk", config::Bound::NonNegative);
  p.gyro_bias_walk = config::get_number(cfg, "sim.imu.gyro_bias_walk", config::Bound::NonNegative);
  p.accel_bias_initial = config::get_number(cfg, "sim.imu.accel_bias_initial", config::Bound::NonNegative);
  p.gyro_bias_initial = config::get_number(cfg, "sim.imu.gyro_bias_initial", config::Bound::NonNegative);
  p.accel_range = config::get_number(cfg, "sim.imu.accel_range", config::Bound::NonNegative);
  return p;
}

MocapModel::MocapModel(MocapParams params, uint64_t seed) : params_(std::move(params)), rng_(seed ^ 0x6d6f636170ULL) {}

bool MocapModel::in_dropout(double t) const {
  if (t < random_dropout_until_) return true;
  for (const auto& w : windows_)
    if (t >= w.start && t < w.start + w.duration) return true;
  return false;
}

void MocapModel::update(double t, const RigidState& truth) {
  // Frames are captured on the mocap's own schedule (every 1/rate), whatever the physics step.
  while (t + 1e-12 >= next_capture_) {
    const double capture = next_capture_;
    next_capture_ += 1.0 / params_.rate_hz;
    if (params_.dropout_rate_hz > 0 && capture >= random_dropout_until_) {
      std::bernoulli_distribution start(std::min(1.0, params_.dropout_rate_hz / params_.rate_hz));
      if (start(rng_)) random_dropout_until_ = capture + params_.dropout_duration_s;
    }
    if (in_dropout(t)) {
      ++dropped_;
      continue;
    }
    // Stamped with the time of the state it measures (the physics step), not the nominal
    // schedule slot, so the stamp is exact.
    MocapSample s;
    s.capture_t = t;
    s.release_t = t + params_.latency_s;
    const double sp = params_.position_noise_m, sa = params_.attitude_noise_rad;
    s.position = truth.p + Vec3(sp * normal_(rng_), sp * normal_(rng_), sp * normal_(rng_));
    const Vec3 dtheta(sa * normal_(rng_), sa * normal_(rng_), sa * normal_(rng_));
    const double angle = dtheta.norm();
    const Quat noise = angle > 0 ? Quat(Eigen::AngleAxisd(angle, dtheta / angle)) : Quat::Identity();
    s.orientation = (truth.q * noise).normalized();
    pending_.push_back(s);
    ++captured_;
  }
}

std::vector<MocapSample> MocapModel::release(double t) {
  std::vector<MocapSample> out;
  while (!pending_.empty() && pending_.front().release_t <= t + 1e-12) {
    out.push_back(pending_.front());
    pending_.pop_front();
  }
  return out;
}

ImuModel::ImuModel(ImuParams params, uint64_t seed) : params_(std::move(params)), rng_(seed ^ 0x696d75ULL) {
  accel_bias_ = noise(params_.accel_bias_initial);
  gyro_bias_ = noise(params_.gyro_bias_initial);
}

Vec3 ImuModel::noise(double sigma) {
  return Vec3(sigma * normal_(rng_), sigma * normal_(rng_), sigma * normal_(rng_));
}

void ImuModel::update(double t, const Vec3& specific_force_body, const Vec3& body_rates) {
  force_sum_ += specific_force_body;
  rate_sum_ += body_rates;
  ++steps_;
  const Vec3 mean_force = force_sum_ / steps_, mean_rate = rate_sum_ / steps_;
  if (t + 1e-12 >= next_sample_) force_sum_.setZero(), rate_sum_.setZero(), steps_ = 0;
  while (t + 1e-12 >= next_sample_) {
    const double dt = 1.0 / params_.rate_hz;
    accel_bias_ += noise(params_.accel_bias_walk * std::sqrt(dt));
    gyro_bias_ += noise(params_.gyro_bias_walk * std::sqrt(dt));
    ImuSample s;
    s.t = t;  // the physics step the sample measures
    // Accelerometers saturate at their range (e.g. a touchdown spike).
    s.specific_force = (mean_force + accel_bias_ + noise(params_.accel_noise))
                           .cwiseMax(-params_.accel_range)
                           .cwiseMin(params_.accel_range);
    s.angular_velocity = mean_rate + gyro_bias_ + noise(params_.gyro_noise);
    pending_.push_back(s);
    next_sample_ += dt;
  }
}

std::vector<ImuSample> ImuModel::release() {
  std::vector<ImuSample> out;
  out.swap(pending_);
  return out;
}

}  // namespace aeroact::sim
