#include "aeroact/estimation/node.hpp"

#include <cmath>
#include <sstream>

#include "aeroact/config/config.hpp"
#include "aeroact/log/log.hpp"
#include "aeroact/msg/eigen.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/topics/topics.hpp"
#include "aeroact/trajectory/frames.hpp"

namespace aeroact::estimation {
namespace {

constexpr const char* kLog = "estimator";

uint8_t health_code(Health h) {
  namespace C = aeroact_msgs::msg::EstimatorStatus_Constants;
  switch (h) {
    case Health::Uninitialized:
      return C::HEALTH_UNINITIALIZED;
    case Health::Ok:
      return C::HEALTH_OK;
    case Health::Degraded:
      return C::HEALTH_DEGRADED;
    case Health::Lost:
      return C::HEALTH_LOST;
  }
  return C::HEALTH_LOST;
}

}  // namespace

EstimatorNode::EstimatorNode(EstimatorSettings settings, transport::Node& node)
    : estimator_(std::move(settings)), vehicle_id_(node.vehicle_id()) {
  odom_pub_ = node.create_publisher(topics::kOdometry);
  state_pub_ = node.create_publisher(topics::kState);
  status_pub_ = node.create_publisher(topics::kEstimatorStatus);
  imu_sub_ = node.create_subscription(
      topics::kImu.with_depth(50), [this](const sensor_msgs::msg::Imu& m, const transport::SampleInfo&) { on_imu(m); });
  // Mocap drivers publish best effort (vrpn_mocap's default); a best-effort reader matches both.
  pose_sub_ = node.create_subscription(
      topics::kMocapPose.with_depth(10),
      [this](const geometry_msgs::msg::PoseStamped& m, const transport::SampleInfo&) { on_pose(m); });
  watchdog_ = std::thread([this] { watchdog(); });
}

EstimatorNode::~EstimatorNode() {
  stop_ = true;
  if (watchdog_.joinable()) watchdog_.join();
  imu_sub_.reset();
  pose_sub_.reset();
}

void EstimatorNode::on_imu(const sensor_msgs::msg::Imu& msg) {
  std::lock_guard lock(mutex_);
  const double t = time::to_seconds(msg.header().stamp());
  const auto& f = msg.linear_acceleration();
  const auto& w = msg.angular_velocity();
  estimator_.add_imu({t, Vec3(f.x(), f.y(), f.z()), Vec3(w.x(), w.y(), w.z())});
  ++imu_samples_;
  last_imu_wall_ = std::chrono::steady_clock::now();
  if (warned_no_imu_) {
    log::info(kLog, "IMU samples on imu/data again");
    warned_no_imu_ = false;
  }
  last_sensor_t_ = std::max(last_sensor_t_, t);
  last_sensor_wall_ = std::chrono::steady_clock::now();
  if (estimator_.settings().mode == EstimatorSettings::Mode::ImuMocap && estimator_.initialized() &&
      t + 1e-9 >= next_output_t_) {
    next_output_t_ = std::max(next_output_t_ + 1.0 / estimator_.settings().output_rate_hz, t - 1e-3);
    publish(t, false);
  }
}

void EstimatorNode::on_pose(const geometry_msgs::msg::PoseStamped& msg) {
  std::lock_guard lock(mutex_);
  const double t = time::to_seconds(msg.header().stamp());
  const auto& p = msg.pose().position();
  const auto& q = msg.pose().orientation();
  const auto verdict = estimator_.add_pose({t, Vec3(p.x(), p.y(), p.z()), Quat(q.w(), q.x(), q.y(), q.z())});
  if (verdict != PoseVerdict::Accepted) {
    last_verdict_ = to_string(verdict);
    log::debug(kLog, "pose at t=", t, ": ", last_verdict_);
    if (verdict == PoseVerdict::Reset)
      log::warn(kLog, "re-initialised on mocap at t=", t, " after repeated rejections");
  }
  last_sensor_t_ = std::max(last_sensor_t_, t);
  last_sensor_wall_ = std::chrono::steady_clock::now();
  // Without an IMU the poses drive the output (at the mocap rate).
  if (estimator_.settings().mode == EstimatorSettings::Mode::MocapOnly && estimator_.initialized()) publish(t, false);
  // imu_mocap with poses and no IMU would publish nothing at all: say why instead, at 10 Hz.
  if (const auto why = missing_imu(); !why.empty()) {
    const auto now = std::chrono::steady_clock::now();
    if (!warned_no_imu_) log::warn(kLog, why);
    warned_no_imu_ = true;
    if (now - last_no_imu_status_ >= std::chrono::milliseconds(100)) {
      last_no_imu_status_ = now;
      publish(t, true, why);
    }
  }
}

std::string EstimatorNode::missing_imu() {
  if (estimator_.settings().mode != EstimatorSettings::Mode::ImuMocap) return "";
  const auto now = std::chrono::steady_clock::now();
  if (!first_pose_wall_) first_pose_wall_ = now;
  // The IMU may start a little after the mocap (discovery): a grace before the first sample.
  const auto& h = estimator_.settings().health;
  const auto since = imu_samples_ == 0 ? *first_pose_wall_ : last_imu_wall_;
  const double age = std::chrono::duration<double>(now - since).count();
  if (age < (imu_samples_ == 0 ? h.no_imu_grace_s : h.lost_imu_age_s)) return "";
  if (imu_samples_ == 0) return "no IMU on imu/data: use estimator.mode=mocap_only or an FC bridge's IMU";
  if (age < estimator_.settings().health.lost_imu_age_s) return "";
  std::ostringstream why;
  why << "the IMU on imu/data is silent for " << age << " s (an FC bridge down?)";
  return why.str();
}

void EstimatorNode::publish(double t, bool status_only, const std::string& without_imu) {
  const Estimate e = estimator_.estimate(t);
  std::string detail;
  Health health = estimator_.health(e, t, &detail);
  if (!without_imu.empty()) health = Health::Lost, detail = without_imu;
  const auto stamp = time::from_ns(time::from_seconds(e.t));
  if (!status_only && e.initialized && health != Health::Uninitialized) {
    nav_msgs::msg::Odometry odom;
    odom.header().stamp(stamp);
    odom.header().frame_id("world");
    odom.child_frame_id("base_link");
    auto& pose = odom.pose().pose();
    pose.position().x(e.p.x()), pose.position().y(e.p.y()), pose.position().z(e.p.z());
    pose.orientation().x(e.q.x()), pose.orientation().y(e.q.y()), pose.orientation().z(e.q.z()),
        pose.orientation().w(e.q.w());
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        odom.pose().covariance()[i * 6 + j] = e.position_cov(i, j);
        odom.pose().covariance()[(i + 3) * 6 + j + 3] = e.attitude_cov(i, j);
        odom.twist().covariance()[i * 6 + j] = e.velocity_cov(i, j);
      }
    odom.twist().twist().linear(msg::to_vector3(e.q.conjugate() * e.v));
    odom.twist().twist().angular(msg::to_vector3(e.w));
    odom_pub_->publish(odom);

    aeroact_msgs::msg::StateSnapshot state;
    state.stamp(stamp);
    state.position().x(e.p.x()), state.position().y(e.p.y()), state.position().z(e.p.z());
    state.orientation().x(e.q.x()), state.orientation().y(e.q.y()), state.orientation().z(e.q.z()),
        state.orientation().w(e.q.w());
    state.velocity(msg::to_vector3(e.v));
    state.acceleration(msg::to_vector3(e.a));
    trajectory::VehicleState vs;
    vs.position = e.p, vs.velocity = e.v, vs.acceleration = e.a, vs.orientation = e.q;
    const auto s = trajectory::proprioception(vs);
    for (int i = 0; i < 9; ++i) state.proprioception()[i] = s[i];
    state_pub_->publish(state);
  }
  aeroact_msgs::msg::EstimatorStatus status;
  status.header().stamp(time::from_ns(time::from_seconds(t)));
  status.vehicle_id(vehicle_id_);
  status.health(health_code(health));
  status.mode(estimator_.settings().mode == EstimatorSettings::Mode::ImuMocap
                  ? aeroact_msgs::msg::EstimatorStatus_Constants::MODE_IMU_MOCAP
                  : aeroact_msgs::msg::EstimatorStatus_Constants::MODE_MOCAP_ONLY);
  status.detail(last_verdict_.empty() ? detail : detail + "; last refused pose: " + last_verdict_);
  status.mocap_age_s(e.initialized ? t - e.last_mocap_t : -1);
  status.position_std_m(std::sqrt(e.position_cov.diagonal().maxCoeff()));
  status.attitude_std_rad(std::sqrt(e.attitude_cov.diagonal().maxCoeff()));
  const auto& c = estimator_.counters();
  status.mocap_accepted(c.accepted);
  status.mocap_rejected(c.rejected + c.too_old + c.invalid);
  status.imu_samples(c.imu);
  status.accel_bias(msg::to_vector3(e.accel_bias));
  status.gyro_bias(msg::to_vector3(e.gyro_bias));
  status_pub_->publish(status);
  ++published_;
}

void EstimatorNode::watchdog() {
  // When the sensors go quiet nothing drives publish(): report the growing age ourselves, on the
  // sensor time base extrapolated with the local clock, at 10 Hz.
  while (!stop_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::lock_guard lock(mutex_);
    if (last_sensor_t_ < 0) continue;
    const double quiet = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_sensor_wall_).count();
    if (quiet < 0.1) continue;
    publish(last_sensor_t_ + quiet, /*status_only=*/true);
  }
}

}  // namespace aeroact::estimation
