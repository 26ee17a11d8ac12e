#include "aeroact/estimation/estimator.hpp"

#include <cmath>
#include <sstream>

#include "aeroact/config/checked.hpp"
#include "aeroact/config/params.hpp"

namespace aeroact::estimation {
EstimatorSettings EstimatorSettings::from_config(const config::Config& cfg) {
  EstimatorSettings s;
  const auto mode = cfg.get<std::string>("estimator.mode");
  if (mode == "imu_mocap")
    s.mode = Mode::ImuMocap;
  else if (mode == "mocap_only")
    s.mode = Mode::MocapOnly;
  else
    throw config::ConfigError("config key 'estimator.mode': '" + mode + "' is not imu_mocap | mocap_only");
  s.output_rate_hz = config::get_number(cfg, "estimator.output_rate_hz", config::Bound::Positive);
  if (s.output_rate_hz < 100) throw config::ConfigError("config key 'estimator.output_rate_hz': must be >= 100");
  s.mocap_latency_s = config::get_number(cfg, "estimator.mocap_latency_s", config::Bound::NonNegative);
  auto& e = s.eskf;
  e.gravity = config::get_number(cfg, "vehicle.gravity", config::Bound::Positive);
  e.accel_noise = config::get_number(cfg, "estimator.accel_noise", config::Bound::Positive);
  e.gyro_noise = config::get_number(cfg, "estimator.gyro_noise", config::Bound::Positive);
  e.accel_bias_walk = config::get_number(cfg, "estimator.accel_bias_walk", config::Bound::Positive);
  e.gyro_bias_walk = config::get_number(cfg, "estimator.gyro_bias_walk", config::Bound::Positive);
  e.accel_bias_initial = config::get_number(cfg, "estimator.accel_bias_initial", config::Bound::Positive);
  e.gyro_bias_initial = config::get_number(cfg, "estimator.gyro_bias_initial", config::Bound::Positive);
  e.mocap_position_std = config::get_number(cfg, "estimator.mocap_position_std", config::Bound::Positive);
  e.mocap_attitude_std = config::get_number(cfg, "estimator.mocap_attitude_std", config::Bound::Positive);
  e.history_s = config::get_number(cfg, "estimator.history_s", config::Bound::Positive);
  e.gate_chi2 = config::get_number(cfg, "estimator.gate_chi2", config::Bound::Positive);
  e.reset_after_rejections = cfg.get<int>("estimator.reset_after_rejections");
  if (e.reset_after_rejections < 1)
    throw config::ConfigError("config key 'estimator.reset_after_rejections': must be >= 1");
  e.latency_compensation = cfg.get<bool>("estimator.latency_compensation");
  s.mocap_only.jerk_noise = config::get_number(cfg, "estimator.mocap_only.jerk_noise", config::Bound::Positive);
  s.mocap_only.gate_sigma = config::get_number(cfg, "estimator.mocap_only.gate_sigma", config::Bound::Positive);
  s.mocap_only.mocap_position_std = e.mocap_position_std;
  s.mocap_only.reset_after_rejections = e.reset_after_rejections;
  {
    auto& out = s.health;
    const std::string prefix = "estimator.health.";
#define AEROACT_PARAM(...) AEROACT_PARAM_READ(__VA_ARGS__)
#include "aeroact/estimation/health.params"
#undef AEROACT_PARAM
  }
  return s;
}

Estimator::Estimator(EstimatorSettings settings) : settings_(std::move(settings)) {
  if (settings_.mode == EstimatorSettings::Mode::ImuMocap)
    eskf_ = std::make_unique<Eskf>(settings_.eskf);
  else
    mocap_only_ = std::make_unique<MocapFilter>(settings_.mocap_only);
}

void Estimator::add_imu(const ImuMeasurement& m) {
  if (eskf_) eskf_->add_imu(m);
}

PoseVerdict Estimator::add_pose(PoseMeasurement m) {
  m.t -= settings_.mocap_latency_s;
  return eskf_ ? eskf_->add_pose(m) : mocap_only_->add_pose(m);
}

bool Estimator::initialized() const {
  return eskf_ ? eskf_->initialized() : mocap_only_->initialized();
}

Estimate Estimator::estimate(double t) const {
  return eskf_ ? eskf_->estimate() : mocap_only_->estimate(t);
}

const EstimatorCounters& Estimator::counters() const {
  return eskf_ ? eskf_->counters() : mocap_only_->counters();
}

Health Estimator::health(const Estimate& e, double now, std::string* detail) const {
  std::ostringstream why;
  Health h = Health::Ok;
  if (!e.initialized) {
    if (detail) *detail = "waiting for the first mocap pose";
    return Health::Uninitialized;
  }
  const double age = now - e.last_mocap_t;
  const double std_m = std::sqrt(e.position_cov.diagonal().maxCoeff());
  const auto& p = settings_.health;
  if (age > p.lost_mocap_age_s || std_m > p.lost_position_std_m) {
    h = Health::Lost;
    why << "no usable mocap for " << age << " s, position std " << std_m << " m";
  } else if (age > p.degraded_mocap_age_s || std_m > p.degraded_position_std_m) {
    h = Health::Degraded;
    why << "mocap " << age << " s old, position std " << std_m << " m";
  } else {
    why << "ok";
  }
  if (detail) *detail = why.str();
  return h;
}

}  // namespace aeroact::estimation
