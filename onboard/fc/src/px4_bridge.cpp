#include "aeroact/fc/px4_bridge.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "aeroact/config/params.hpp"
#include "aeroact/fc/px4_frames.hpp"
#include "aeroact/log/log.hpp"
#include "aeroact/msg/eigen.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/topics/topics.hpp"
#include "px4_vehicle_status.h"

namespace aeroact::fc {
namespace {

constexpr const char* kLog = "fc-px4";
namespace px4 = px4_msgs::msg;
using Clock = CommandGuard::Clock;

// PX4's writers are best effort + transient local: a best-effort, volatile reader matches them
// and never makes them resend. Its readers are best effort: the setpoint streams are too (a late
// setpoint is worse than none); commands are reliable (matches a best-effort reader all the same).
const transport::Qos kFromPx4 = transport::Qos::sensor(5);
const transport::Qos kStream = transport::Qos::sensor(1);
const transport::Qos kCommands = transport::Qos::control(10);

const char* result_name(uint8_t r) {
  switch (r) {
    case px4::VehicleCommandAck_Constants::VEHICLE_CMD_RESULT_ACCEPTED:
      return "accepted";
    case px4::VehicleCommandAck_Constants::VEHICLE_CMD_RESULT_TEMPORARILY_REJECTED:
      return "temporarily rejected";
    case px4::VehicleCommandAck_Constants::VEHICLE_CMD_RESULT_DENIED:
      return "denied";
    case px4::VehicleCommandAck_Constants::VEHICLE_CMD_RESULT_UNSUPPORTED:
      return "unsupported";
    case px4::VehicleCommandAck_Constants::VEHICLE_CMD_RESULT_FAILED:
      return "failed";
    case px4::VehicleCommandAck_Constants::VEHICLE_CMD_RESULT_IN_PROGRESS:
      return "in progress";
    default:
      return "result ?";
  }
}

std::string command_name(uint32_t c) {
  if (c == px4::VehicleCommand_Constants::VEHICLE_CMD_DO_SET_MODE) return "offboard mode (176)";
  if (c == px4::VehicleCommand_Constants::VEHICLE_CMD_COMPONENT_ARM_DISARM) return "arm/disarm (400)";
  return "command " + std::to_string(c);
}

Eigen::Vector3d vec(const std::array<float, 3>& a) {
  return {a[0], a[1], a[2]};
}

}  // namespace

Px4BridgeSettings Px4BridgeSettings::from_config(const config::Config& cfg) {
  Px4BridgeSettings out;
  const std::string prefix = "fc.px4.";
#define AEROACT_PARAM(...) AEROACT_PARAM_READ(__VA_ARGS__)
#include "aeroact/fc/px4_bridge.params"
#undef AEROACT_PARAM
  parse_px4_release(out.release);  // refuses an unknown one now, naming the key
  if (out.px4_namespace.find('/') != std::string::npos)
    throw config::ConfigError("config key 'fc.px4.px4_namespace': '" + out.px4_namespace +
                              "' has a '/': give the namespace alone (px4_1)");
  return out;
}

template <class Status>
std::shared_ptr<void> Px4Bridge::subscribe_status(const std::string& topic) {
  return node_.create_subscription<Status>(
      node_.resolve(topic), kFromPx4, transport::type_support_as<Status>(kVehicleStatusWireType),
      [this](const Status& s, const transport::SampleInfo&) {
        on_status(s.arming_state() == px4::VehicleStatus_Constants::ARMING_STATE_ARMED, s.failsafe(), s.nav_state());
      });
}

Px4Bridge::Px4Bridge(Px4BridgeSettings settings, ThrustMap thrust, transport::Node& node)
    : settings_(std::move(settings)),
      release_(parse_px4_release(settings_.release)),
      topics_(px4_topics(release_, settings_.px4_namespace)),
      thrust_(std::move(thrust)),
      node_(node),
      retry_(settings_.command_retry_s),
      warmup_(settings_.offboard_warmup_s),
      status_timeout_(settings_.status_timeout_s),
      kill_window_(settings_.force_disarm_window_s),
      guard_(node.vehicle_id(), settings_.command_timeout_s, settings_.max_command_age_s,
             settings_.max_command_future_s) {
  heartbeat_pub_ =
      node.create_publisher<px4::dds_::OffboardControlMode_>(node.resolve(topics_.offboard_control_mode), kStream);
  rates_pub_ =
      node.create_publisher<px4::dds_::VehicleRatesSetpoint_>(node.resolve(topics_.vehicle_rates_setpoint), kStream);
  command_pub_ = node.create_publisher<px4::dds_::VehicleCommand_>(node.resolve(topics_.vehicle_command), kCommands);
  visual_odometry_pub_ =
      node.create_publisher<px4::dds_::VehicleOdometry_>(node.resolve(topics_.vehicle_visual_odometry), kStream);
  status_pub_ = node.create_publisher(topics::kFcStatus);
  if (settings_.publish_odometry) odometry_pub_ = node.create_publisher(topics::kFcOdometry);
  if (settings_.publish_imu) imu_pub_ = node.create_publisher(topics::kImu);

  if (release_ == Px4Release::V1_15)
    status_sub_ = subscribe_status<px4_msgs_v1_15::msg::dds_::VehicleStatus_>(topics_.vehicle_status);
  else
    status_sub_ = subscribe_status<px4_msgs_v1_16::msg::dds_::VehicleStatus_>(topics_.vehicle_status);
  ack_sub_ = node.create_subscription<px4::dds_::VehicleCommandAck_>(
      node.resolve(topics_.vehicle_command_ack), kFromPx4,
      [this](const px4::dds_::VehicleCommandAck_& a, const transport::SampleInfo&) { on_ack(a); });
  if (settings_.publish_odometry || settings_.publish_imu)
    odometry_sub_ = node.create_subscription<px4::dds_::VehicleOdometry_>(
        node.resolve(topics_.vehicle_odometry), kFromPx4,
        [this](const px4::dds_::VehicleOdometry_& o, const transport::SampleInfo&) { on_odometry(o); });
  if (settings_.publish_imu)
    imu_sub_ = node.create_subscription<px4::dds_::SensorCombined_>(
        node.resolve(topics_.sensor_combined), kFromPx4,
        [this](const px4::dds_::SensorCombined_& s, const transport::SampleInfo&) { on_imu(s); });
  pose_sub_ = node.create_subscription(
      topics::kMocapPose.with_depth(10),
      [this](const geometry_msgs::msg::PoseStamped& p, const transport::SampleInfo&) { on_pose(p); });
  safety_sub_ = node.create_subscription(
      topics::kSafetyStatus, [this](const aeroact_msgs::msg::SafetyStatus& m, const transport::SampleInfo&) {
        if (m.action() != aeroact_msgs::msg::SafetyStatus_Constants::ACTION_KILL) return;
        std::lock_guard lock(mutex_);
        kill_said_ = Clock::now();
      });
  command_sub_ = node.create_subscription(topics::kFcCommand, [this](const aeroact_msgs::msg::ControlCommand& m,
                                                                     const transport::SampleInfo&) { on_command(m); });
  log::info(kLog, "PX4 ", to_string(release_), ": heartbeat and rates to ", topics_.offboard_control_mode, ", ",
            topics_.vehicle_rates_setpoint, "; status from ", topics_.vehicle_status);
  supervisor_ = std::thread([this] { supervise(); });
}

Px4Bridge::~Px4Bridge() {
  // Stopping ends the heartbeat (nothing more is written): PX4's offboard-loss failsafe flies.
  command_sub_.reset();
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (supervisor_.joinable()) supervisor_.join();
  safety_sub_.reset();
  pose_sub_.reset();
  imu_sub_.reset();
  odometry_sub_.reset();
  ack_sub_.reset();
  status_sub_.reset();
}

int64_t Px4Bridge::now_us() const {
  return node_.clock().now_ns() / 1000;
}

void Px4Bridge::on_command(const aeroact_msgs::msg::ControlCommand& msg) {
  const auto arrival = Clock::now();
  std::optional<FcCommand> cmd;
  {
    std::lock_guard lock(mutex_);
    if (const auto why = guard_.offer(msg, node_.clock().now_ns(), arrival)) {
      if (const auto line = guard_.report(*why, msg.sequence_number())) log::warn(kLog, *line);
      return;
    }
    cmd = guard_.current(arrival);
    if (!cmd) return;
    // A new stream after a gap: PX4 counts its warm-up from here.
    if (arrival - last_heartbeat_ > std::chrono::duration<double>(settings_.command_timeout_s)) {
      stream_since_ = arrival;
      ++streams_;
    }
    last_heartbeat_ = arrival;
    want_armed_ = cmd->arm;
  }
  const int64_t stamp = now_us();
  px4::dds_::OffboardControlMode_ mode;
  mode.timestamp(static_cast<uint64_t>(stamp));
  mode.body_rate(true);
  px4::dds_::VehicleRatesSetpoint_ rates;
  rates.timestamp(static_cast<uint64_t>(stamp));
  const Eigen::Vector3d frd = frames::flu_frd(Eigen::Vector3d(cmd->rate[0], cmd->rate[1], cmd->rate[2]));
  rates.roll(static_cast<float>(frd.x())), rates.pitch(static_cast<float>(frd.y())),
      rates.yaw(static_cast<float>(frd.z()));
  // PX4 (FRD): thrust along -z; its own battery scaling (MC_BAT_SCALE_EN) does the voltage.
  rates.thrust_body({0.f, 0.f, cmd->arm ? -static_cast<float>(thrust_.throttle(cmd->thrust_n)) : 0.f});
  heartbeat_pub_->publish(mode);
  rates_pub_->publish(rates);
  ++heartbeats_;
  std::lock_guard lock(mutex_);
  command_latency_.add(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - arrival).count());
  wake_.notify_one();
}

void Px4Bridge::on_status(bool armed, bool failsafe, uint8_t nav_state) {
  std::lock_guard lock(mutex_);
  const bool was_heard = px4_.heard;
  if (!was_heard || armed != px4_.armed || failsafe != px4_.failsafe || nav_state != px4_.nav_state) {
    std::ostringstream d;
    d << "PX4 " << (armed ? "armed" : "disarmed") << ", nav_state " << int(nav_state)
      << (nav_state == px4::VehicleStatus_Constants::NAVIGATION_STATE_OFFBOARD ? " (offboard)" : "")
      << (failsafe ? ", in failsafe" : "");
    detail_ = d.str();
    log::info(kLog, detail_);
    status_changed_ = true;
    wake_.notify_one();
  }
  px4_ = {true, armed, failsafe, nav_state, Clock::now()};
}

void Px4Bridge::on_ack(const px4::dds_::VehicleCommandAck_& ack) {
  std::lock_guard lock(mutex_);
  ++acks_;
  last_ack_command_ = ack.command();
  last_ack_result_ = ack.result();
  if (ack.result() != px4::VehicleCommandAck_Constants::VEHICLE_CMD_RESULT_ACCEPTED &&
      ack.result() != px4::VehicleCommandAck_Constants::VEHICLE_CMD_RESULT_IN_PROGRESS) {
    ++commands_refused_;
    detail_ = "PX4 refused " + command_name(ack.command()) + ": " + result_name(ack.result());
    log::warn(kLog, detail_);
  }
  status_changed_ = true;
}

void Px4Bridge::send_command(uint32_t command, float param1, float param2) {
  px4::dds_::VehicleCommand_ c;
  c.timestamp(static_cast<uint64_t>(now_us()));
  c.command(command);
  c.param1(param1), c.param2(param2);
  c.target_system(static_cast<uint8_t>(settings_.target_system));
  c.target_component(1);
  c.source_system(static_cast<uint8_t>(settings_.source_system));
  c.source_component(static_cast<uint16_t>(settings_.source_component));
  c.from_external(true);
  command_pub_->publish(c);
  ++commands_sent_;
}

void Px4Bridge::pursue(Request& r, const char* what, Clock::time_point now) {
  if (r.gave_up || (r.attempts > 0 && now - r.last_sent < retry_)) return;
  if (r.attempts >= settings_.max_command_attempts) {
    r.gave_up = true;
    detail_ =
        std::string("PX4 did not ") + what + " after " + std::to_string(r.attempts) + " requests (last ack: " +
        (last_ack_result_ == 255 ? "none" : command_name(last_ack_command_) + " " + result_name(last_ack_result_)) +
        ")";
    log::error(kLog, detail_);
    status_changed_ = true;
    return;
  }
  ++r.attempts;
  r.last_sent = now;
  if (r.attempts == 1) log::info(kLog, "asking PX4 to ", what);
  send_command(r.command, r.param1, r.param2);
}

void Px4Bridge::supervise() {
  namespace vc = px4::VehicleCommand_Constants;
  const auto period = std::chrono::milliseconds(20);
  const auto status_period = std::chrono::duration<double>(1.0 / settings_.status_rate_hz);
  std::unique_lock lock(mutex_);
  bool link_was = false;
  while (!stop_) {
    wake_.wait_for(lock, period);
    if (stop_) break;
    const auto now = Clock::now();
    const bool fresh = guard_.current(now).has_value();
    // The warm-up counts from when PX4's reader matched too: heartbeats before it never arrived.
    lock.unlock();
    const bool matched = heartbeat_pub_->status().matched > 0;
    lock.lock();
    if (!matched)
      heartbeat_matched_since_.reset();
    else if (!heartbeat_matched_since_)
      heartbeat_matched_since_ = now;
    const bool offboard = this->offboard();
    if (fresh && want_armed_) {
      if (arm_request_ && arm_request_->param1 == 0.f) arm_request_.reset();  // a disarm no longer wanted
      if (!offboard && !px4_.armed) {
        // Offboard first (PX4 wants the heartbeat > 1 s before it), then arm in it.
        if (heartbeat_matched_since_ && now - std::max(stream_since_, *heartbeat_matched_since_) >= warmup_) {
          if (!mode_request_)
            mode_request_ = Request{vc::VEHICLE_CMD_DO_SET_MODE, 1.f, vc::PX4_CUSTOM_MAIN_MODE_OFFBOARD};
          pursue(*mode_request_, "enter offboard mode", now);
        }
      } else if (offboard && !px4_.armed) {
        mode_request_.reset();
        if (!arm_request_) arm_request_ = Request{vc::VEHICLE_CMD_COMPONENT_ARM_DISARM, 1.f, 0.f};
        pursue(*arm_request_, "arm", now);
      } else {
        // Armed: in offboard, or PX4 left it (its own failsafe, the pilot): never force it back.
        mode_request_.reset();
        arm_request_.reset();
      }
    } else if (fresh && !want_armed_ && px4_.armed) {
      mode_request_.reset();
      const bool kill = now - kill_said_ < kill_window_;
      if (!arm_request_ || (kill && arm_request_->param2 == 0.f))
        arm_request_ = Request{vc::VEHICLE_CMD_COMPONENT_ARM_DISARM, 0.f, kill ? vc::ARMING_FORCE : 0.f};
      pursue(*arm_request_, kill ? "disarm now (forced: the safety monitor's kill)" : "disarm", now);
    } else {
      // Disarmed and not asked to arm, or no fresh command: nothing to ask; without a fresh
      // command there is no heartbeat either, and PX4's own failsafe is in charge.
      if (!fresh || !want_armed_) mode_request_.reset();
      if (!px4_.armed || !fresh) arm_request_.reset();
    }
    const bool link = this->link(now);
    if (link != link_was) {
      if (!link && px4_.heard) {
        detail_ = "no vehicle_status from PX4 for " + std::to_string(settings_.status_timeout_s) + " s";
        log::warn(kLog, detail_);
      }
      link_was = link;
      status_changed_ = true;
    }
    if (status_changed_ || now - status_sent_ >= status_period) {
      status_changed_ = false;
      status_sent_ = now;
      const auto msg = status_message();
      lock.unlock();
      status_pub_->publish(msg);
      lock.lock();
    }
  }
}

bool Px4Bridge::offboard() const {
  return px4_.nav_state == px4::VehicleStatus_Constants::NAVIGATION_STATE_OFFBOARD;
}

bool Px4Bridge::link(Clock::time_point now) const {
  return px4_.heard && now - px4_.at < status_timeout_;
}

aeroact_msgs::msg::FcStatus Px4Bridge::status_message() const {
  const auto now = Clock::now();
  aeroact_msgs::msg::FcStatus s;
  s.header().stamp(time::from_ns(node_.clock().now_ns()));
  s.vehicle_id(node_.vehicle_id());
  s.fc_kind(std::string("px4-") + to_string(release_));
  s.link(link(now));
  s.armed(px4_.armed);
  s.offboard(offboard());
  s.failsafe(px4_.failsafe);
  s.nav_state(px4_.nav_state);
  s.heartbeat(guard_.current(now).has_value());
  s.last_command(last_ack_command_);
  s.last_result(last_ack_result_);
  s.commands_sent(commands_sent_);
  s.commands_refused(commands_refused_);
  s.detail(detail_);
  return s;
}

void Px4Bridge::on_pose(const geometry_msgs::msg::PoseStamped& pose) {
  const auto arrival = Clock::now();
  const int64_t stamp_ns = time::to_ns(pose.header().stamp());
  const Eigen::Vector3d p = msg::from_msg(pose.pose().position());
  const Eigen::Quaterniond q_enu = msg::from_msg(pose.pose().orientation());
  {
    std::lock_guard lock(mutex_);
    if (!p.allFinite() || !std::isfinite(q_enu.norm()) || q_enu.norm() < 0.5) {
      if (++poses_refused_ <= 3) log::warn(kLog, "mocap/pose with a non-finite position or no rotation: not sent");
      return;
    }
    // The newest pose at most odometry_rate_hz (a 120 Hz mocap would crowd EKF2's buffer).
    if (stamp_ns - last_pose_sent_ns_ < time::from_seconds(1.0 / settings_.odometry_rate_hz) * 9 / 10) {
      ++poses_skipped_;
      return;
    }
    last_pose_sent_ns_ = stamp_ns;
  }
  namespace oc = px4::VehicleOdometry_Constants;
  px4::dds_::VehicleOdometry_ v;
  v.timestamp(static_cast<uint64_t>(now_us()));
  v.timestamp_sample(static_cast<uint64_t>(stamp_ns / 1000));
  v.pose_frame(oc::POSE_FRAME_NED);
  const Eigen::Vector3d ned = frames::enu_ned(p);
  v.position({static_cast<float>(ned.x()), static_cast<float>(ned.y()), static_cast<float>(ned.z())});
  const Eigen::Quaterniond q = frames::attitude_enu_flu_ned_frd(q_enu);
  v.q({static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())});
  v.velocity_frame(oc::VELOCITY_FRAME_UNKNOWN);
  v.velocity({NAN, NAN, NAN});  // mocap gives pose only: EKF2 fuses no velocity from it
  v.angular_velocity({NAN, NAN, NAN});
  const auto pv = static_cast<float>(settings_.position_variance);
  const auto ov = static_cast<float>(settings_.orientation_variance);
  v.position_variance({pv, pv, pv});
  v.orientation_variance({ov, ov, ov});
  v.velocity_variance({NAN, NAN, NAN});
  v.quality(100);
  visual_odometry_pub_->publish(v);
  std::lock_guard lock(mutex_);
  ++poses_sent_;
  pose_latency_.add(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - arrival).count());
}

void Px4Bridge::on_odometry(const px4::dds_::VehicleOdometry_& o) {
  namespace oc = px4::VehicleOdometry_Constants;
  const auto& qa = o.q();
  if (!std::isfinite(qa[0])) return;  // PX4: attitude unknown
  const Eigen::Quaterniond q_enu = frames::attitude_enu_flu_ned_frd(Eigen::Quaterniond(qa[0], qa[1], qa[2], qa[3]));
  {
    std::lock_guard lock(mutex_);
    fc_attitude_ = q_enu;
  }
  if (!odometry_pub_) return;
  nav_msgs::msg::Odometry out;
  out.header().stamp(time::from_ns(static_cast<int64_t>(o.timestamp_sample()) * 1000));
  out.header().frame_id("world");
  out.child_frame_id("base_link");
  out.pose().pose().position(msg::to_point(frames::enu_ned(vec(o.position()))));
  out.pose().pose().orientation(msg::to_quaternion(q_enu));
  // nav_msgs/Odometry's twist is in the child (body) frame.
  Eigen::Vector3d v_body(NAN, NAN, NAN);
  if (o.velocity_frame() == oc::VELOCITY_FRAME_NED || o.velocity_frame() == oc::VELOCITY_FRAME_FRD)
    v_body = q_enu.conjugate() * frames::enu_ned(vec(o.velocity()));
  else if (o.velocity_frame() == oc::VELOCITY_FRAME_BODY_FRD)
    v_body = frames::flu_frd(vec(o.velocity()));
  out.twist().twist().linear(msg::to_vector3(v_body));
  out.twist().twist().angular(msg::to_vector3(frames::flu_frd(vec(o.angular_velocity()))));
  for (int i = 0; i < 3; ++i) {
    out.pose().covariance()[i * 7] = o.position_variance()[i];
    out.pose().covariance()[21 + i * 7] = o.orientation_variance()[i];
    out.twist().covariance()[i * 7] = o.velocity_variance()[i];
  }
  odometry_pub_->publish(out);
  std::lock_guard lock(mutex_);
  ++odometry_published_;
}

void Px4Bridge::on_imu(const px4::dds_::SensorCombined_& s) {
  sensor_msgs::msg::Imu imu;
  imu.header().stamp(time::from_ns(static_cast<int64_t>(s.timestamp()) * 1000));
  imu.header().frame_id("base_link");
  imu.angular_velocity(msg::to_vector3(frames::flu_frd(vec(s.gyro_rad()))));
  imu.linear_acceleration(msg::to_vector3(frames::flu_frd(vec(s.accelerometer_m_s2()))));
  {
    std::lock_guard lock(mutex_);
    if (fc_attitude_) {
      imu.orientation(msg::to_quaternion(*fc_attitude_));
    } else {
      imu.orientation_covariance()[0] = -1;  // ROS: no orientation
    }
    ++imu_published_;
  }
  imu_pub_->publish(imu);
}

std::string Px4Bridge::summary() const {
  std::lock_guard lock(mutex_);
  std::ostringstream out;
  out << "PX4 " << to_string(release_) << ": " << heartbeats_.load() << " heartbeats + rate setpoints in " << streams_
      << " streams, fc/command accepted " << guard_.accepted() << ", refused: " << guard_.describe_refusals()
      << "\n  vehicle commands sent " << commands_sent_ << ", acks " << acks_ << ", refused by PX4 "
      << commands_refused_ << "; last: " << detail_ << "\n  mocap -> visual odometry: sent " << poses_sent_
      << ", skipped (rate) " << poses_skipped_ << ", refused " << poses_refused_ << "; imu/data " << imu_published_
      << ", fc/odometry " << odometry_published_;
  if (const auto l = command_latency_.describe("commands"); !l.empty())
    out << "\n  fc/command in -> setpoint out: " << l;
  if (const auto l = pose_latency_.describe("poses"); !l.empty()) out << "\n  mocap/pose in -> odometry out: " << l;
  return out.str();
}

}  // namespace aeroact::fc
