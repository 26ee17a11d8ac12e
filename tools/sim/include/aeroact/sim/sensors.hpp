#pragma once
// Sensor models: motion capture (rate, latency, noise, dropouts) and IMU (white noise plus
// random-walk bias). Each produces time-stamped samples; the stamp is the capture time, the
// release time is when the sample becomes available (capture + latency).
#include <deque>
#include <random>
#include <vector>

#include "aeroact/sim/vehicle.hpp"

namespace aeroact::sim {

struct MocapParams {
  double rate_hz = 120, latency_s = 0.01, position_noise_m = 0.0005, attitude_noise_rad = 0.003;
  double dropout_rate_hz = 0, dropout_duration_s = 0.5;
  std::string frame_id = "world";
  static MocapParams from_config(const config::Config& cfg);  // `sim.mocap`
};

struct MocapSample {
  double capture_t = 0, release_t = 0;
  Vec3 position;
  Quat orientation;
};

// Scripted dropout windows (for tests and scenarios), on top of the random ones.
struct DropoutWindow {
  double start = 0, duration = 0;
};

class MocapModel {
 public:
  MocapModel(MocapParams params, uint64_t seed);
  // Called every physics step; captures when a frame is due and not dropped.
  void update(double t, const RigidState& truth);
  // Samples whose release time has come, in order.
  std::vector<MocapSample> release(double t);
  void add_dropout(DropoutWindow w) { windows_.push_back(w); }
  bool in_dropout(double t) const;
  uint64_t captured() const { return captured_; }
  uint64_t dropped() const { return dropped_; }

 private:
  MocapParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double next_capture_ = 0;
  double random_dropout_until_ = -1;
  std::vector<DropoutWindow> windows_;
  std::deque<MocapSample> pending_;
  uint64_t captured_ = 0, dropped_ = 0;
};

struct ImuParams {
  double rate_hz = 400, accel_noise = 0.05, gyro_noise = 0.005, accel_bias_walk = 0.001, gyro_bias_walk = 1e-4;
  double accel_bias_initial = 0.05, gyro_bias_initial = 0.005;
  double accel_range = 156.9;                               // m/s^2 (16 g)
  static ImuParams from_config(const config::Config& cfg);  // `sim.imu`
};

struct ImuSample {
  double t = 0;
  Vec3 specific_force;    // body frame, m/s^2 (accelerometer)
  Vec3 angular_velocity;  // body frame, rad/s (gyro)
};

class ImuModel {
 public:
  ImuModel(ImuParams params, uint64_t seed);
  // Called every physics step with the true body specific force and rates. A sample is the mean
  // over the physics steps since the last one (a MEMS IMU's decimation filter): a touchdown's
  // one-step spike shows in the next sample instead of falling between samples.
  void update(double t, const Vec3& specific_force_body, const Vec3& body_rates);
  std::vector<ImuSample> release();
  const Vec3& accel_bias() const { return accel_bias_; }
  const Vec3& gyro_bias() const { return gyro_bias_; }
  const ImuParams& params() const { return params_; }

 private:
  Vec3 noise(double sigma);
  ImuParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Vec3 accel_bias_, gyro_bias_;
  double next_sample_ = 0;
  Vec3 force_sum_ = Vec3::Zero(), rate_sum_ = Vec3::Zero();
  int steps_ = 0;
  std::vector<ImuSample> pending_;
};

}  // namespace aeroact::sim
