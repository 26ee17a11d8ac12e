#include "aeroact/tracker/node.hpp"

#include <cmath>

#include "aeroact/config/config.hpp"
#include "aeroact/log/log.hpp"
#include "aeroact/msg/eigen.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/topics/topics.hpp"
#include "aeroact/trajectory/so3.hpp"

namespace aeroact::tracker {
namespace {

constexpr const char* kLog = "tracker";

}  // namespace

TrackerNode::TrackerNode(TrackerSettings settings, transport::Node& node)
    : tracker_(std::move(settings)), vehicle_id_(node.vehicle_id()), clock_(node.clock()) {
  using transport::SampleInfo;
  command_pub_ = node.create_publisher(topics::kTrackerCommand);
  status_pub_ = node.create_publisher(topics::kTrackerStatus);
  reference_pub_ = node.create_publisher(topics::kTrackerReference);
  latency_pub_ = node.create_publisher(topics::kLatencyReport);
  offset_sub_ = node.create_subscription(
      topics::kClockOffset, [this](const aeroact_msgs::msg::ClockOffset& m, const SampleInfo&) {
        if (!m.valid() || !std::isfinite(m.offset_s()) || m.vehicle_id() != vehicle_id_) return;
        std::lock_guard lock(mutex_);
        offset_s_ = m.offset_s();
        offset_uncertainty_s_ = m.uncertainty_s();
        if (tracker_.settings().handoff.use_clock_offset_estimate) tracker_.manager().set_clock_offset(m.offset_s());
      });
  mode_sub_ = node.create_subscription(
      topics::kFlightMode, [this](const aeroact_msgs::msg::FlightMode& m, const SampleInfo&) { on_mode(m); });
  chunk_sub_ = node.create_subscription(topics::kActionChunk, [this](const aeroact_msgs::msg::ActionChunk& m,
                                                                     const SampleInfo& info) { on_chunk(m, info); });
  state_sub_ = node.create_subscription(
      topics::kState, [this](const aeroact_msgs::msg::StateSnapshot& m, const SampleInfo&) { on_state(m); });
}

TrackerNode::~TrackerNode() {
  offset_sub_.reset();
  state_sub_.reset();
  chunk_sub_.reset();
  mode_sub_.reset();
}

void TrackerNode::on_mode(const aeroact_msgs::msg::FlightMode& msg) {
  std::lock_guard lock(mutex_);
  if (msg.vehicle_id() != vehicle_id_) return;
  mode_ = msg.mode();
  const bool policy = mode_ == aeroact_msgs::msg::FlightMode_Constants::POLICY;
  if (policy && !in_control_ && state_) {
    // Take over where the vehicle is; chunks move it from there.
    tracker_.manager().hold(last_state_t_, state_->p, state_yaw_, state_->v);
    log::info(kLog, "in control (policy mode), holding at the current position until the first chunk");
  }
  if (!policy && in_control_) log::info(kLog, "control handed back (mode ", static_cast<int>(mode_), ")");
  in_control_ = policy && state_.has_value();
}

std::string malformed_chunk(const aeroact_msgs::msg::ActionChunk& msg) {
  const auto& q = msg.state().orientation();
  const double norm = std::sqrt(q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z());
  if (!(std::abs(norm - 1) < 0.1))
    return "malformed: state.orientation is not a unit quaternion (norm " + std::to_string(norm) + ")";
  for (const auto* stamp : {&msg.t_obs(), &msg.t_exec()})
    if (stamp->sec() < 0 || stamp->nanosec() >= 1000000000u)
      return "malformed: a stamp (t_obs / t_exec) is not a valid time";
  if (time::to_ns(msg.t_obs()) == 0) return "malformed: t_obs is zero";
  return "";
}

ChunkInput chunk_input(const aeroact_msgs::msg::ActionChunk& msg) {
  ChunkInput c;
  c.sequence = msg.sequence_number();
  c.t_obs = time::to_seconds(msg.t_obs());
  c.t_exec = time::to_ns(msg.t_exec()) == 0 ? 0.0 : time::to_seconds(msg.t_exec());
  if (c.t_exec != 0) {
    const auto& an = msg.anchor();
    c.planned = trajectory::Anchor{0, msg::from_msg(an.position()), msg::from_msg(an.velocity()),
                                   msg::from_msg(an.acceleration()), an.yaw()};
  }
  c.rows.assign(msg.actions().begin(), msg.actions().end());
  const auto& st = msg.state();
  c.observed.p = msg::from_msg(st.position());
  c.observed.v = msg::from_msg(st.velocity());
  c.observed.a = msg::from_msg(st.acceleration());
  c.observed.yaw = trajectory::heading_of(msg::from_msg(st.orientation()).normalized().toRotationMatrix());
  return c;
}

aeroact_msgs::msg::LatencyReport TrackerNode::latency_report(const aeroact_msgs::msg::ActionChunk& chunk,
                                                             int64_t received_ns) {
  // Offboard stamps onto our clock: onboard = offboard - (offboard minus onboard).
  const int64_t offset = time::from_seconds(offset_s_);
  auto onboard = [&](const time::Stamp& offboard) {
    const int64_t t = time::to_ns(offboard);
    return time::from_ns(t == 0 ? 0 : t - offset);
  };
  aeroact_msgs::msg::LatencyReport r;
  r.header().frame_id("onboard");
  r.vehicle_id(vehicle_id_);
  r.chunk_sequence(chunk.sequence_number());
  r.capture(chunk.t_obs());
  r.t_exec(chunk.t_exec());
  r.sent_onboard(chunk.frame_sent());
  r.received_offboard(onboard(chunk.frame_received()));
  r.inference_start(onboard(chunk.inference_start()));
  r.inference_end(onboard(chunk.inference_end()));
  r.received_onboard(time::from_ns(received_ns));
  r.clock_offset_s(offset_s_);
  r.clock_offset_uncertainty_s(offset_uncertainty_s_);
  return r;
}

void TrackerNode::publish_report(aeroact_msgs::msg::LatencyReport r, int64_t applied_ns, const std::string& refusal) {
  r.header().stamp(time::from_ns(now_ns()));
  r.first_action_applied(time::from_ns(applied_ns));
  r.accepted(refusal.empty());
  r.refusal(refusal);
  latency_pub_->publish(r);
}

void TrackerNode::publish_applied_reports(double t, int64_t applied_ns) {
  // The chunk flown now had its first command; older ones never flew (a newer one took over first).
  const uint64_t flown = tracker_.manager().sequence_at(t);
  while (!pending_reports_.empty() && flown != 0 && pending_reports_.front().chunk_sequence() <= flown) {
    const bool applied = pending_reports_.front().chunk_sequence() == flown;
    publish_report(pending_reports_.front(), applied ? applied_ns : 0,
                   applied ? "" : "superseded before its first command");
    pending_reports_.pop_front();
  }
}

// Why a chunk cannot go to the hand-off at all (empty: it can), cheapest checks first.
std::string TrackerNode::precheck(const aeroact_msgs::msg::ActionChunk& msg) const {
  if (msg.vehicle_id() != vehicle_id_) return "vehicle_id " + std::to_string(msg.vehicle_id()) + " is not this vehicle";
  const auto& spec = tracker_.settings().handoff.spec;
  if (std::abs(msg.t_data() - spec.t_data) > 1e-6 || std::abs(msg.segment_duration() - spec.segment_duration) > 1e-6)
    return "t_data / segment_duration " + std::to_string(msg.t_data()) + " / " +
           std::to_string(msg.segment_duration()) + " differ from the configured action space";
  if (!in_control_) return "not in policy mode";
  return malformed_chunk(msg);
}

void TrackerNode::on_chunk(const aeroact_msgs::msg::ActionChunk& msg, const transport::SampleInfo& info) {
  const int64_t received = now_ns();
  std::lock_guard lock(mutex_);
  auto report = latency_report(msg, received);
  const double now = last_state_t_;
  std::string reason = sequences_.check(info.writer_guid, msg.sequence_number());
  if (reason.empty()) {
    sequences_.record(info.writer_guid, msg.sequence_number());
    reason = precheck(msg);
  }
  if (reason.empty()) {
    if (state_ && tracker_.manager().reanchor_if_far(now, state_->p, state_yaw_, state_->v))
      log::warn(kLog, "the vehicle is more than ", tracker_.settings().handoff.reanchor_distance_m,
                " m from its reference: holding where it is; chunk ", msg.sequence_number(), " starts there");
    const ChunkInput c = chunk_input(msg);
    const auto v = tracker_.manager().accept(now, c);
    if (v.accepted) {
      ++accepted_;  // its report goes out with the first command computed from it
      pending_reports_.push_back(std::move(report));
      if (pending_reports_.size() > 64) pending_reports_.pop_front();
      log::debug(kLog, "chunk ", c.sequence, " accepted (switch in ", v.switch_t - now, " s, ", v.skipped_actions,
                 " actions already past, plan start ", v.plan_mismatch_m, " m from the committed reference",
                 v.reanchored ? ": re-anchored on it, " + v.reanchor_reason : std::string(), ")");
      return;
    }
    reason = v.reason;
  }
  ++refused_;
  publish_report(std::move(report), 0, reason);
  last_refusal_ = "chunk " + std::to_string(msg.sequence_number()) + ": " + reason;
  log::warn(kLog, "refused ", last_refusal_);
}

void TrackerNode::on_state(const aeroact_msgs::msg::StateSnapshot& msg) {
  std::lock_guard lock(mutex_);
  const double t = time::to_seconds(msg.stamp());
  const auto& p = msg.position();
  const auto& v = msg.velocity();
  const auto& q = msg.orientation();
  const Eigen::Quaterniond quat(q.w(), q.x(), q.y(), q.z());
  if (!std::isfinite(t) || !std::isfinite(p.x() + p.y() + p.z() + v.x() + v.y() + v.z()) ||
      std::abs(quat.norm() - 1) > 0.1) {
    log::warn(kLog, "refused a state sample: non-finite values or not a rotation");
    return;
  }
  control::MeasuredState s;
  s.p = Vec3(p.x(), p.y(), p.z());
  s.v = Vec3(v.x(), v.y(), v.z());
  s.R = quat.normalized().toRotationMatrix();
  // Body rates are not in the snapshot: from the attitude change since the last sample.
  if (state_ && t > last_state_t_) s.w = trajectory::so3::log(state_->R.transpose() * s.R) / (t - last_state_t_);
  state_ = s;
  state_yaw_ = trajectory::heading_of(s.R);
  last_state_t_ = t;
  if (!in_control_ && mode_ == aeroact_msgs::msg::FlightMode_Constants::POLICY) {
    tracker_.manager().hold(t, s.p, state_yaw_, s.v);
    in_control_ = true;
  }
  if (t - last_step_t_ < 1.0 / tracker_.settings().rate_hz - 1e-6) return;
  last_step_t_ = t;
  const auto out = tracker_.compute(t, s);
  if (in_control_) {
    aeroact_msgs::msg::ControlCommand c;
    c.header().stamp(msg.stamp());
    c.header().frame_id("base_link");
    c.vehicle_id(vehicle_id_);
    c.sequence_number(++sequence_);
    c.collective_thrust_n(out.setpoint.collective_thrust_n);
    c.body_rates(msg::to_vector3(out.setpoint.body_rates));
    c.source(aeroact_msgs::msg::ControlCommand_Constants::SOURCE_TRACKER);
    c.arm(true);
    command_pub_->publish(c);
    tracker_.command_sent(t, out.setpoint);
    ++commands_;
    publish_applied_reports(t, now_ns());
  }
  publish_status(t, out);
}

void TrackerNode::publish_status(double t, const TrackerOutput& out) {
  namespace C = aeroact_msgs::msg::TrackerStatus_Constants;
  aeroact_msgs::msg::TrackerStatus s;
  s.header().stamp(time::from_ns(time::from_seconds(t)));
  s.vehicle_id(vehicle_id_);
  s.controller(out.fallback || tracker_.settings().controller == TrackerSettings::Controller::Se3
                   ? C::CONTROLLER_SE3
                   : C::CONTROLLER_OM_MPC);
  switch (out.reference_state) {
    case ReferenceState::Idle:
      s.state(C::STATE_IDLE);
      break;
    case ReferenceState::Blending:
    case ReferenceState::Tracking:
      s.state(C::STATE_TRACKING);
      break;
    case ReferenceState::Decelerating:
      s.state(C::STATE_DECELERATING);
      break;
    case ReferenceState::Hover:
      s.state(C::STATE_HOVER);
      break;
  }
  s.solver_converged(out.converged);
  s.solver_iterations(out.iterations);
  s.solve_time_s(out.solve_time_s);
  s.active_chunk_sequence(tracker_.manager().sequence_at(t));
  s.reference_age_s(tracker_.manager().sequence_at(t) ? tracker_.manager().reference_age(t) : 0.0);
  s.position_error(msg::to_vector3(out.position_error));
  s.velocity_error(msg::to_vector3(out.velocity_error));
  s.attitude_error_rad(out.attitude_error_rad);
  s.chunks_accepted(accepted_);
  s.chunks_refused(refused_);
  s.last_refusal(last_refusal_);
  status_pub_->publish(s);
  // The reference over the next second, at 10 Hz of samples, for monitoring and recording.
  if (sequence_ % 10 == 0) {
    aeroact_msgs::msg::TrajectoryReference r;
    r.header().stamp(s.header().stamp());
    r.header().frame_id("world");
    r.vehicle_id(vehicle_id_);
    r.chunk_sequence(tracker_.manager().sequence_at(t));
    for (int k = 0; k < 20; ++k) {
      const double tk = t + 0.05 * k;
      const auto f = tracker_.manager().sample(tk);
      aeroact_msgs::msg::ReferenceSample sample;
      sample.stamp(time::from_ns(time::from_seconds(tk)));
      sample.position().x(f.p.x()), sample.position().y(f.p.y()), sample.position().z(f.p.z());
      sample.velocity(msg::to_vector3(f.v));
      sample.acceleration(msg::to_vector3(f.a));
      sample.jerk(msg::to_vector3(f.j));
      sample.yaw(f.yaw);
      sample.yaw_rate(f.yaw_rate);
      r.samples().push_back(sample);
    }
    reference_pub_->publish(r);
  }
}

}  // namespace aeroact::tracker
