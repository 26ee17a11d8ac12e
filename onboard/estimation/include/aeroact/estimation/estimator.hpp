#pragma once
// The estimator as the process uses it: IMU + mocap (ESKF) or mocap only, the mocap stamp
// convention, and health from the age of the last accepted pose and the position uncertainty.
//   ok       - a pose accepted within health.degraded_mocap_age_s;
//   degraded - older (dead reckoning on the IMU, covariance growing) or uncertain;
//   lost     - older than health.lost_mocap_age_s or position std above lost_position_std_m:
//              the state must not be flown on (the safety monitor acts on it).
#include <memory>
#include <string>

#include "aeroact/estimation/eskf.hpp"
#include "aeroact/estimation/mocap_filter.hpp"

namespace aeroact::config {
class Config;
}

namespace aeroact::estimation {

// estimator.health, declared in health.params (defaults, bounds, units).
struct HealthParams {
#define AEROACT_PARAM(type, name, def, bound, unit, doc) type name = type def;
#include "aeroact/estimation/health.params"
#undef AEROACT_PARAM
};

struct EstimatorSettings {
  enum class Mode { ImuMocap, MocapOnly } mode = Mode::ImuMocap;
  EskfParams eskf;
  MocapFilterParams mocap_only;
  HealthParams health;
  double output_rate_hz = 200;
  double mocap_latency_s = 0;  // subtracted from pose stamps (for drivers that stamp on arrival)
  static EstimatorSettings from_config(const config::Config& cfg);  // the `estimator` section
};

class Estimator {
 public:
  explicit Estimator(EstimatorSettings settings);
  void add_imu(const ImuMeasurement& m);
  // `m.t` is the message stamp; the capture time is the stamp minus mocap_latency_s.
  PoseVerdict add_pose(PoseMeasurement m);
  bool initialized() const;
  // The state at time t (the newest IMU time in IMU mode; predicted to t in mocap-only mode).
  Estimate estimate(double t) const;
  Health health(const Estimate& e, double now, std::string* detail = nullptr) const;
  const EstimatorCounters& counters() const;
  const EstimatorSettings& settings() const { return settings_; }

 private:
  EstimatorSettings settings_;
  std::unique_ptr<Eskf> eskf_;
  std::unique_ptr<MocapFilter> mocap_only_;
};

}  // namespace aeroact::estimation
