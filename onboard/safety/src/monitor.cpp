#include "aeroact/safety/monitor.hpp"
#include "aeroact/control/config.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <sstream>

#include "aeroact/config/checked.hpp"
#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/trajectory/frames.hpp"
#include "aeroact/trajectory/so3.hpp"

namespace aeroact::safety {
namespace {

int severity(Action a) {
  return static_cast<int>(a);
}

double tilt_deg(const Eigen::Quaterniond& q) {
  return trajectory::so3::tilt(q.toRotationMatrix()) * 180 / M_PI;
}

double yaw_of(const Eigen::Quaterniond& q) {
  return trajectory::heading_of(q.toRotationMatrix());
}

std::string vec(const Vec3& v) {
  std::ostringstream s;
  s.precision(3);
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

}  // namespace

const char* to_string(Mode m) {
  static const char* names[] = {"disarmed", "armed", "takeoff", "hover", "policy", "hold", "land", "killed"};
  return names[static_cast<int>(m)];
}

uint8_t to_wire(Mode m) {
  namespace C = aeroact_msgs::msg::FlightMode_Constants;
  static const uint8_t codes[] = {C::DISARMED, C::ARMED, C::TAKEOFF, C::HOVER, C::POLICY, C::HOLD, C::LAND, C::KILLED};
  return codes[static_cast<int>(m)];
}

const char* to_string(Action a) {
  static const char* names[] = {"none", "hold", "land", "fc_failsafe", "kill"};
  return names[static_cast<int>(a)];
}

bool parse_action(const std::string& text, Action& out) {
  for (Action a : {Action::None, Action::Hold, Action::Land, Action::FcFailsafe, Action::Kill})
    if (text == to_string(a)) {
      out = a;
      return true;
    }
  return false;
}

const char* to_string(Trigger t) {
  static const char* names[] = {"geofence",  "attitude", "body_rate",       "estimator", "mocap",
                                "reference", "offboard", "tracker_command", "floor"};
  return names[static_cast<int>(t)];
}

const char* to_string(OperatorRequest r) {
  static const char* names[] = {"arm", "disarm", "takeoff", "start_mission", "hold", "land", "kill", "reset"};
  return names[static_cast<int>(r)];
}

SafetySettings SafetySettings::from_config(const config::Config& cfg) {
  SafetySettings s;
  auto positive = [&](const std::string& key) { return config::get_number(cfg, key, config::Bound::Positive); };
  s.rate_hz = positive("safety.rate_hz");
  s.stop_land_timeout_s = positive("safety.stop_land_timeout_s");
  s.stall_after_s = positive("safety.stall_after_s");
  s.cpu_witness = cfg.get<bool>("safety.cpu_witness");
  if (s.stall_after_s < 1.0 / s.rate_hz)
    throw config::ConfigError("config key 'safety.stall_after_s': " + std::to_string(s.stall_after_s) +
                              " s is shorter than one step at safety.rate_hz");
  const auto initial = cfg.get<std::string>("safety.initial_mode");
  if (initial == "disarmed")
    s.initial_mode = Mode::Disarmed;
  else if (initial == "hover")
    s.initial_mode = Mode::Hover;
  else
    throw config::ConfigError("config key 'safety.initial_mode': '" + initial + "' is not disarmed | hover");
  s.takeoff_altitude = positive("safety.takeoff_altitude");
  s.climb_rate = positive("safety.climb_rate");
  s.land_descent_rate = positive("safety.land_descent_rate");
  s.hold_brake_time_s = positive("safety.hold_brake_time_s");
  s.landed_height = positive("safety.landed_height");
  s.landed_time_s = positive("safety.landed_time_s");
  s.arm_max_height = positive("safety.arm_max_height");
  s.arm_max_tilt_deg = positive("safety.arm_max_tilt_deg");
  s.max_thrust_ratio = positive("safety.max_thrust_ratio");
  s.max_body_rate = positive("safety.max_body_rate");
  const std::string base = "safety.triggers.";
  for (int i = 0; i < static_cast<int>(Trigger::Count); ++i) {
    const std::string key = base + to_string(static_cast<Trigger>(i));
    auto& t = s.triggers[i];
    t.enabled = cfg.get<bool>(key + ".enabled");
    const auto action = cfg.get<std::string>(key + ".action");
    if (!parse_action(action, t.action) || t.action == Action::None)
      throw config::ConfigError("config key '" + key + ".action': '" + action +
                                "' is not hold | land | fc_failsafe | kill");
    if (cfg.has(key + ".timeout_s")) t.timeout_s = positive(key + ".timeout_s");
    if (cfg.has(key + ".max_tilt_deg")) t.limit = positive(key + ".max_tilt_deg");
    if (cfg.has(key + ".max_rate")) t.limit = positive(key + ".max_rate");
    if (cfg.has(key + ".max_age_s")) t.limit = positive(key + ".max_age_s");
  }
  s.min_height = config::get_number(cfg, base + "geofence.min_height", config::Bound::NonNegative);
  s.measurement_max_age_s = positive("safety.measurement_max_age_s");
  s.floor_brake_accel = positive("safety.floor_brake_accel");
  s.imu_required = cfg.get<bool>("safety.imu_required");
  s.touchdown_impact_accel = positive("safety.touchdown.impact_accel");
  s.touchdown_rest_accel = positive("safety.touchdown.rest_accel");
  s.touchdown_rest_rate = positive("safety.touchdown.rest_rate");
  s.geofence_min = config::get_vec3(cfg, base + "geofence.min");
  s.geofence_max = config::get_vec3(cfg, base + "geofence.max");
  if (!(s.geofence_min.array() < s.geofence_max.array()).all())
    throw config::ConfigError("config keys 'safety.triggers.geofence.min/max': min must be below max");
  s.mass = positive("vehicle.mass");
  s.gravity = positive("vehicle.gravity");
  s.max_total_thrust = 4 * positive("vehicle.max_motor_thrust");
  s.gains = control::geometric_gains_from_config(cfg);
  s.mocap_filter.mocap_position_std = positive("estimator.mocap_position_std");
  s.mocap_filter.reset_after_rejections = cfg.get<int>("safety.mocap_reset_after_rejections");
  if (s.mocap_filter.reset_after_rejections < 1)
    throw config::ConfigError("config key 'safety.mocap_reset_after_rejections': must be >= 1");
  return s;
}

SafetyMonitor::SafetyMonitor(SafetySettings settings)
    : settings_(std::move(settings)),
      controller_(settings_.gains, settings_.mass, settings_.gravity),
      view_(settings_.mocap_filter),
      mode_(settings_.initial_mode),
      previous_mode_(settings_.initial_mode) {
  reason_ = std::string("initial mode ") + to_string(mode_);
  ground_known_ = mode_ != Mode::Disarmed;  // an airborne start (hover) is configured as one
}

bool SafetyMonitor::land_before_stopping(double t) {
  if (mode_ == Mode::Land) return true;
  if (!airborne()) return false;
  transition(t, Mode::Land, "asked to stop while airborne: landing first");
  return true;
}

bool SafetyMonitor::airborne() const {
  return mode_ == Mode::Takeoff || mode_ == Mode::Hover || mode_ == Mode::Policy || mode_ == Mode::Hold ||
         mode_ == Mode::Land;
}

void SafetyMonitor::add_frozen(double from, double to) {
  if (!(to > from)) return;
  // Kept sorted and disjoint: silence() sums the overlaps, so overlapping stretches (a stall of
  // our own during a CPU freeze) would count twice.
  auto at = stalls_.begin();
  while (at != stalls_.end() && at->first < from) ++at;
  at = stalls_.insert(at, {from, to});
  if (at != stalls_.begin() && std::prev(at)->second >= at->first) {
    std::prev(at)->second = std::max(std::prev(at)->second, at->second);
    at = std::prev(stalls_.erase(at));
  }
  while (std::next(at) != stalls_.end() && std::next(at)->first <= at->second) {
    at->second = std::max(at->second, std::next(at)->second);
    stalls_.erase(std::next(at));
  }
}

void SafetyMonitor::on_cpu_freeze(double from, double to) {
  // The same freeze again (its start as before, within a step's jitter) or a new one.
  if (std::abs(from - cpu_freeze_from_) > 1.0 / settings_.rate_hz) ++cpu_freezes_;
  cpu_freeze_from_ = from;
  add_frozen(from, to);
}

double SafetyMonitor::silence(double t, double last_heard, double timeout) const {
  double frozen = 0;
  for (const auto& [from, to] : stalls_) frozen += std::max(0.0, std::min(to, t) - std::max(from, last_heard));
  return t - last_heard - std::min(frozen, 2 * timeout);
}

bool SafetyMonitor::estimator_healthy(double t) const {
  return !estimator_lost_ && t - last_estimator_t_ <= settings_.trigger(Trigger::Estimator).timeout_s;
}

void SafetyMonitor::on_mocap(const estimation::PoseMeasurement& pose) {
  const auto verdict = view_.add_pose(pose);
  if (verdict == estimation::PoseVerdict::Accepted || verdict == estimation::PoseVerdict::Initialized ||
      verdict == estimation::PoseVerdict::Reset)
    last_mocap_t_ = std::max(last_mocap_t_, pose.t);
}

void SafetyMonitor::on_estimator_status(double t, bool lost) {
  last_estimator_t_ = t;
  estimator_heard_t_ = t;
  estimator_lost_ = lost;
}

void SafetyMonitor::on_estimator_state(double t, const Eigen::Quaterniond& q) {
  if (!(std::abs(q.norm() - 1) < 0.1) || t < last_state_t_) return;
  last_state_t_ = t;
  estimator_q_ = q.normalized();
}

void SafetyMonitor::on_imu(double t, const Vec3& gyro, const Vec3& specific_force) {
  if (!gyro.allFinite() || !specific_force.allFinite() || t < last_imu_t_) return;
  last_imu_t_ = t;
  gyro_ = gyro;
  const double f = specific_force.norm();
  if (f > settings_.gravity + settings_.touchdown_impact_accel) impact_t_ = t;
  const bool rest =
      std::abs(f - settings_.gravity) < settings_.touchdown_rest_accel && gyro.norm() < settings_.touchdown_rest_rate;
  if (!rest)
    rest_since_ = -1;
  else if (rest_since_ < 0)
    rest_since_ = t;
}

std::optional<SafetyMonitor::Measured> SafetyMonitor::measured_tilt(double t) const {
  const double max_age = settings_.measurement_max_age_s;
  if (view_.initialized() && t - view_.estimate(t).last_mocap_t <= max_age) {
    // The last pose itself (at its capture time), not its extrapolation to now.
    const auto pose = view_.estimate(view_.estimate(t).last_mocap_t);
    return Measured{tilt_deg(pose.q), "mocap"};
  }
  if (t - last_state_t_ <= max_age && estimator_healthy(t)) return Measured{tilt_deg(estimator_q_), "estimator"};
  return std::nullopt;
}

std::optional<SafetyMonitor::Measured> SafetyMonitor::measured_rate(double t) const {
  const double max_age = settings_.measurement_max_age_s;
  if (t - last_imu_t_ <= max_age) return Measured{gyro_.norm(), "imu"};
  if (view_.initialized() && t - view_.estimate(t).last_mocap_t <= max_age)
    return Measured{view_.estimate(t).w.norm(), "mocap"};
  return std::nullopt;
}

bool SafetyMonitor::touched_down(double t) const {
  // An impact after the blind descent began, then at rest long enough.
  return impact_t_ >= land_t0_ && rest_since_ >= impact_t_ && t - rest_since_ >= settings_.landed_time_s &&
         t - last_imu_t_ <= settings_.measurement_max_age_s;
}

void SafetyMonitor::on_tracker_command(double t, const TrackerCommandInput& cmd) {
  const bool finite = std::isfinite(cmd.collective_thrust_n) && cmd.body_rates.allFinite();
  const bool bounded = finite && cmd.collective_thrust_n >= 0 &&
                       cmd.collective_thrust_n <= settings_.max_thrust_ratio * settings_.max_total_thrust &&
                       cmd.body_rates.cwiseAbs().maxCoeff() <= settings_.max_body_rate;
  if (!bounded) {
    ++invalid_commands_;
    tracker_command_invalid_ = true;
    return;
  }
  tracker_command_ = cmd;
  tracker_command_invalid_ = false;
  last_tracker_command_t_ = t;
}

std::optional<FcCommand> SafetyMonitor::tracker_fc_command() const {
  if (mode_ != Mode::Policy || !tracker_command_ || tracker_command_invalid_) return std::nullopt;
  return FcCommand{tracker_command_->collective_thrust_n, tracker_command_->body_rates, true, true};
}

std::optional<FcCommand> SafetyMonitor::command_to_forward() const {
  return forward_on_receipt_ ? tracker_fc_command() : std::nullopt;
}

void SafetyMonitor::on_tracker_status(double t, double reference_age_s) {
  last_tracker_status_t_ = t;
  reference_age_ = reference_age_s;
}

void SafetyMonitor::on_offboard_heartbeat(double t) {
  last_heartbeat_t_ = std::max(last_heartbeat_t_, t);
}

void SafetyMonitor::transition(double t, Mode to, const std::string& why) {
  if (to == mode_) return;
  previous_mode_ = mode_;
  mode_ = to;
  reason_ = why;
  const auto s = view_.estimate(t);
  if (to == Mode::Hover || to == Mode::Hold) plan_hold(t, s);
  if (to == Mode::Land) {
    land_xy_ = s.p;
    land_z0_ = s.p.z();
    land_t0_ = t;
    landed_since_ = -1;
    yaw_ = yaw_of(s.q);
  }
  if (to == Mode::Takeoff) {
    const Vec3 goal = Vec3(s.p.x(), s.p.y(), s.p.z() + settings_.takeoff_altitude);
    segment_duration_ = 1.875 * settings_.takeoff_altitude / settings_.climb_rate;  // peak climb = climb_rate
    segment_ = trajectory::Quintic3D::from_boundary(s.p, Vec3::Zero(), Vec3::Zero(), goal, Vec3::Zero(), Vec3::Zero(),
                                                    segment_duration_);
    segment_t0_ = t;
    yaw_ = yaw_of(s.q);
    hold_planned_ = true;
  }
  if (to == Mode::Policy) policy_since_ = t;
  if (to != Mode::Land) fc_failsafe_ = false;
}

void SafetyMonitor::plan_hold(double t, const estimation::Estimate& s) {
  double T = settings_.hold_brake_time_s;
  // Never brake below the floor clearance: descending, the brake is shortened to stop above it
  // (a hold out of a dive that is already below climbs back to it).
  if (s.v.z() < 0) {
    const double room = s.p.z() - settings_.min_height;
    if (room < 0.5 * T * -s.v.z()) T = std::max(0.2, 2 * std::max(room, 0.0) / -s.v.z());
  }
  // A quintic from the current state to rest: it stops v T / 2 ahead.
  Vec3 stop = s.p + 0.5 * T * s.v;
  stop.z() = std::max(stop.z(), settings_.min_height);
  segment_ = trajectory::Quintic3D::from_boundary(s.p, s.v, Vec3::Zero(), stop, Vec3::Zero(), Vec3::Zero(), T);
  segment_t0_ = t;
  segment_duration_ = T;
  yaw_ = yaw_of(s.q);
  hold_planned_ = true;
}

void SafetyMonitor::take_action(double t, Action a, const std::string& why) {
  if (a == Action::None) return;
  if (!airborne() && mode_ == Mode::Armed) {
    transition(t, Mode::Disarmed, "failsafe on the ground: " + why);
    last_action_ = a;
    return;
  }
  if (!airborne()) return;
  // Never step down: an action milder than the one in force is ignored.
  const Action in_force = mode_ == Mode::Hold   ? Action::Hold
                          : mode_ == Mode::Land ? (fc_failsafe_ ? Action::FcFailsafe : Action::Land)
                                                : Action::None;
  if (severity(a) <= severity(in_force)) return;
  last_action_ = a;
  switch (a) {
    case Action::Hold:
      transition(t, Mode::Hold, why);
      break;
    case Action::Land:
      transition(t, Mode::Land, why);
      break;
    case Action::FcFailsafe:
      transition(t, Mode::Land, why);
      fc_failsafe_ = true;
      reason_ = why;
      break;
    case Action::Kill:
      transition(t, Mode::Killed, why);
      break;
    case Action::None:
      break;
  }
}

void SafetyMonitor::check_triggers(double t, const estimation::Estimate& s) {
  active_ = 0;
  struct Fired {
    Trigger trigger;
    std::string why;
  };
  std::vector<Fired> fired;
  auto on = [&](Trigger trig) { return settings_.trigger(trig).enabled; };
  const bool armed = mode_ != Mode::Disarmed && mode_ != Mode::Killed;
  if (!armed) return;
  const double mocap_timeout = settings_.trigger(Trigger::Mocap).timeout_s;
  const bool stale = silence(t, last_mocap_t_, mocap_timeout) > mocap_timeout;
  const bool fresh = view_.initialized() && !stale;
  if (on(Trigger::Mocap) && stale)
    fired.push_back({Trigger::Mocap, "mocap: no pose for " + std::to_string(mocap_age(t)) + " s"});
  if (fresh && airborne()) {
    if (on(Trigger::Geofence) &&
        ((s.p.array() < settings_.geofence_min.array()).any() || (s.p.array() > settings_.geofence_max.array()).any()))
      fired.push_back({Trigger::Geofence, "geofence: position " + vec(s.p) + " outside " + vec(settings_.geofence_min) +
                                              " .. " + vec(settings_.geofence_max)});
    // Where braking at floor_brake_accel would stop it: held before it is too late to stop.
    const double stopping_z = s.p.z() - (s.v.z() < 0 ? s.v.z() * s.v.z() / (2 * settings_.floor_brake_accel) : 0.0);
    if (on(Trigger::Floor) && mode_ == Mode::Policy && stopping_z < settings_.min_height)
      fired.push_back({Trigger::Floor, "floor: height " + std::to_string(s.p.z()) + " m at " + std::to_string(s.v.z()) +
                                           " m/s would stop below the clearance " +
                                           std::to_string(settings_.min_height) + " m"});
  }
  // Attitude and body rate from measurements only: a kill is never decided on an extrapolation
  // of the last body rate over a mocap gap.
  if (airborne()) {
    const auto tilt = measured_tilt(t);
    if (on(Trigger::Attitude) && tilt && tilt->value > settings_.trigger(Trigger::Attitude).limit)
      fired.push_back(
          {Trigger::Attitude, "attitude: tilt " + std::to_string(tilt->value) + " deg (" + tilt->source + ")"});
    const auto rate = measured_rate(t);
    if (on(Trigger::BodyRate) && rate && rate->value > settings_.trigger(Trigger::BodyRate).limit)
      fired.push_back(
          {Trigger::BodyRate, "body rate: " + std::to_string(rate->value) + " rad/s (" + rate->source + ")"});
  }
  const double estimator_timeout = settings_.trigger(Trigger::Estimator).timeout_s;
  if (on(Trigger::Estimator) &&
      (estimator_lost_ || silence(t, last_estimator_t_, estimator_timeout) > estimator_timeout))
    fired.push_back(
        {Trigger::Estimator, estimator_lost_ && t - last_estimator_t_ <= settings_.trigger(Trigger::Estimator).timeout_s
                                 ? "estimator: health lost"
                                 : "estimator: silent for " + std::to_string(t - last_estimator_t_) + " s"});
  if (mode_ == Mode::Policy) {
    const auto& ref = settings_.trigger(Trigger::Reference);
    if (on(Trigger::Reference) &&
        (reference_age_ > ref.limit ||
         silence(t, std::max(last_tracker_status_t_, policy_since_), ref.timeout_s) > ref.timeout_s))
      fired.push_back({Trigger::Reference, reference_age_ > ref.limit ? "reference: executing a chunk " +
                                                                            std::to_string(reference_age_) + " s old"
                                                                      : "reference: tracker status silent"});
    const double offboard_timeout = settings_.trigger(Trigger::Offboard).timeout_s;
    if (on(Trigger::Offboard) && silence(t, last_heartbeat_t_, offboard_timeout) > offboard_timeout)
      fired.push_back({Trigger::Offboard, "offboard: no heartbeat for " + std::to_string(heartbeat_age(t)) + " s"});
    const auto& tc = settings_.trigger(Trigger::TrackerCommand);
    if (on(Trigger::TrackerCommand) &&
        (tracker_command_invalid_ ||
         silence(t, std::max(last_tracker_command_t_, policy_since_), tc.timeout_s) > tc.timeout_s))
      fired.push_back(
          {Trigger::TrackerCommand,
           tracker_command_invalid_ ? "tracker command: invalid (non-finite or out of bounds)"
           : last_tracker_command_t_ < policy_since_
               ? "tracker command: none since the policy started " + std::to_string(t - policy_since_) + " s ago"
               : "tracker command: none for " + std::to_string(t - last_tracker_command_t_) + " s"});
  }
  // The most severe action wins; every firing trigger is reported.
  const Fired* worst = nullptr;
  for (const auto& f : fired) {
    active_ |= 1u << static_cast<int>(f.trigger);
    if (!worst || severity(settings_.trigger(f.trigger).action) > severity(settings_.trigger(worst->trigger).action))
      worst = &f;
  }
  if (worst) take_action(t, settings_.trigger(worst->trigger).action, worst->why);
}

FcCommand SafetyMonitor::guard(double, const estimation::Estimate& s, const trajectory::FlatOutput& ref) const {
  control::MeasuredState state{s.p, s.v, s.q.toRotationMatrix(), s.w};
  const auto sp = controller_.compute(ref, state);
  FcCommand c;
  c.collective_thrust_n = sp.collective_thrust_n;
  c.body_rates = sp.body_rates;
  c.arm = true;
  return c;
}

OperatorResult SafetyMonitor::on_operator(double t, OperatorRequest request, const std::string& instruction) {
  const auto s = view_.estimate(t);
  const bool fresh = view_.initialized() && mocap_age(t) <= settings_.trigger(Trigger::Mocap).timeout_s;
  auto refuse = [&](const std::string& why) {
    return OperatorResult{false, std::string(to_string(request)) + " refused: " + why};
  };
  auto accept = [&](Mode to, const std::string& why) {
    transition(t, to, std::string("operator ") + to_string(request) + (why.empty() ? "" : ": " + why));
    return OperatorResult{true, reason_};
  };
  const std::string in = std::string("in mode ") + to_string(mode_);
  switch (request) {
    case OperatorRequest::Arm:
      if (mode_ != Mode::Disarmed) return refuse(in + " (arming needs disarmed)");
      if (!fresh) return refuse("no fresh mocap pose");
      if (s.p.z() > settings_.arm_max_height)
        return refuse("not on the ground (height " + std::to_string(s.p.z()) + " m)");
      if (tilt_deg(s.q) > settings_.arm_max_tilt_deg) return refuse("tilted " + std::to_string(tilt_deg(s.q)) + " deg");
      if (settings_.trigger(Trigger::Estimator).enabled) {
        // Heard for real: the start-up grace (step's first call) is not a status.
        if (t - estimator_heard_t_ > settings_.trigger(Trigger::Estimator).timeout_s)
          return refuse("no estimator status heard (is aeroact-estimator running?)");
        if (!estimator_healthy(t)) return refuse("estimator not healthy");
      }
      if (settings_.imu_required && t - last_imu_t_ > settings_.measurement_max_age_s)
        return refuse("no fresh IMU sample on imu/data");
      if (!(s.p.array() >= settings_.geofence_min.array()).all() ||
          !(s.p.array() <= settings_.geofence_max.array()).all())
        return refuse("outside the geofence");
      return accept(Mode::Armed, "");
    case OperatorRequest::Disarm:
      if (mode_ == Mode::Disarmed) return {true, "already disarmed"};
      if (mode_ != Mode::Armed && mode_ != Mode::Killed) return refuse(in + ": airborne, land first (or kill)");
      return accept(Mode::Disarmed, "");
    case OperatorRequest::Takeoff:
      if (mode_ != Mode::Armed) return refuse(in + " (take-off needs armed)");
      if (!fresh) return refuse("no fresh mocap pose");
      return accept(Mode::Takeoff, "");
    case OperatorRequest::StartMission:
      if (mode_ != Mode::Hover && mode_ != Mode::Hold) return refuse(in + " (a mission starts from hover or hold)");
      if (instruction.empty()) return refuse("no instruction");
      if (settings_.trigger(Trigger::Offboard).enabled &&
          heartbeat_age(t) > settings_.trigger(Trigger::Offboard).timeout_s)
        return refuse("no heartbeat from the offboard inference service");
      if (active_ != 0) return refuse("a failsafe trigger is active");
      instruction_ = instruction;
      tracker_command_invalid_ = false;
      return accept(Mode::Policy, "\"" + instruction + "\"");
    case OperatorRequest::Hold:
      if (mode_ == Mode::Hold) return {true, "already holding"};
      if (mode_ != Mode::Takeoff && mode_ != Mode::Hover && mode_ != Mode::Policy && mode_ != Mode::Land)
        return refuse(in + " (hold needs the vehicle in the air)");
      return accept(Mode::Hold, "");
    case OperatorRequest::Land:
      if (mode_ == Mode::Land) return {true, "already landing"};
      if (!airborne()) return refuse(in + " (land needs the vehicle in the air)");
      return accept(Mode::Land, "");
    case OperatorRequest::Kill:
      last_action_ = Action::Kill;
      return accept(Mode::Killed, "");
    case OperatorRequest::Reset:
      if (mode_ != Mode::Killed) return refuse(in + " (reset leaves killed)");
      if (fresh && s.p.z() > settings_.arm_max_height) return refuse("not on the ground yet");
      return accept(Mode::Disarmed, "");
  }
  return refuse("unknown request");
}

StepResult SafetyMonitor::step(double t) {
  StepResult out;
  if (!started_) {
    // Inputs get one timeout from the first step to arrive (an airborne start has no history).
    started_ = true;
    last_mocap_t_ = std::max(last_mocap_t_, t);
    last_estimator_t_ = std::max(last_estimator_t_, t);
    last_heartbeat_t_ = std::max(last_heartbeat_t_, t);
    estimator_lost_ = false;
  }
  if (t - last_step_t_ > settings_.stall_after_s && last_step_t_ > -1e8) {
    // Frozen from one step after the last to now: nothing could be heard in between.
    add_frozen(last_step_t_ + 1.0 / settings_.rate_hz, t);
    ++stalls_count_;
    last_stall_s_ = t - last_step_t_;
  }
  while (!stalls_.empty() && stalls_.front().second < t - 10) stalls_.pop_front();
  last_step_t_ = std::max(last_step_t_, t);
  const Mode before = mode_;
  const auto s = view_.estimate(t);
  // Mode decisions (take-off altitude reached, landed) judge the last measured state: the view
  // extrapolated over late poses (a SITL simulator behind real time, a slow mocap link) has a
  // velocity too noisy to ever look still. The guard flies on the extrapolation.
  const auto measured = s.initialized ? view_.estimate(s.last_mocap_t) : s;
  check_triggers(t, s);
  trajectory::FlatOutput ref;
  ref.yaw = yaw_;
  if (mode_ == Mode::Disarmed && !ground_known_) {
    // A monitor that starts disarmed (a restart: systemd, the launcher) does not know that the
    // vehicle is on the ground: a disarm sent to one in the air (in the FC's failsafe after the
    // monitor it replaces died) drops it. Nothing is sent until a pose says where it is; one above
    // the arming height holds there instead.
    if (!s.initialized) {
      out.mode_changed = mode_ != before;
      return out;
    }
    ground_known_ = true;
    if (measured.p.z() > settings_.arm_max_height) {
      std::ostringstream why;
      why.precision(3);
      why << "started with the vehicle airborne (z " << measured.p.z() << " m, " << measured.v.norm()
          << " m/s; a restart in flight): holding where it is";
      transition(t, Mode::Hold, why.str());
    }
  }
  switch (mode_) {
    case Mode::Disarmed:
    case Mode::Killed:
      out.command = FcCommand{};  // arm = false: motors stop
      break;
    case Mode::Armed:
      out.command = FcCommand{0, Vec3::Zero(), true, false};
      break;
    case Mode::Takeoff:
    case Mode::Hover:
    case Mode::Hold: {
      if (!hold_planned_) {
        // Started in hover (an airborne SITL episode): hold where the first pose says we are;
        // until then, level at hover thrust.
        if (!view_.initialized()) {
          out.command = FcCommand{settings_.mass * settings_.gravity, Vec3::Zero(), true, false};
          break;
        }
        plan_hold(t, s);
      }
      const double tau = std::min(t - segment_t0_, segment_duration_);
      const auto k = segment_.sample(std::max(tau, 0.0));
      ref.p = k.p, ref.v = k.v, ref.a = k.a, ref.j = k.j;
      out.command = guard(t, s, ref);
      if (mode_ == Mode::Takeoff && t - segment_t0_ >= segment_duration_ &&
          std::abs(measured.p.z() - segment_.sample(segment_duration_).p.z()) < 0.1 && measured.v.norm() < 0.3)
        transition(t, Mode::Hover, "take-off altitude reached");
      break;
    }
    case Mode::Land: {
      if (fc_failsafe_) {
        // Commands stop; the flight controller's own failsafe flies. Once mocap is back the
        // guard lands normally.
        if (view_.initialized() && mocap_age(t) <= settings_.trigger(Trigger::Mocap).timeout_s) {
          fc_failsafe_ = false;
          land_xy_ = s.p;
          land_z0_ = s.p.z();
          land_t0_ = t;
        } else {
          if (touched_down(t)) {
            // Blind, but down: the FC's failsafe would keep the motors spinning forever.
            transition(t, Mode::Disarmed,
                       "touchdown detected by the IMU with mocap lost (impact, then at rest " +
                           std::to_string(t - rest_since_) + " s)");
            out.command = FcCommand{};
          }
          break;
        }
      }
      const double z = land_z0_ - settings_.land_descent_rate * (t - land_t0_);
      ref.p = Vec3(land_xy_.x(), land_xy_.y(), std::max(z, -0.3));
      ref.v = Vec3(0, 0, z > -0.3 ? -settings_.land_descent_rate : 0);
      out.command = guard(t, s, ref);
      if (measured.p.z() < settings_.landed_height && std::abs(measured.v.z()) < 0.15) {
        if (landed_since_ < 0) landed_since_ = t;
        if (t - landed_since_ >= settings_.landed_time_s) {
          transition(t, Mode::Disarmed, "landed");
          out.command = FcCommand{};
        }
      } else {
        landed_since_ = -1;
      }
      break;
    }
    case Mode::Policy:
      if (tracker_command_ && !tracker_command_invalid_) {
        // Forwarded on receipt already: nothing of ours to add.
        if (!forward_on_receipt_) out.command = tracker_fc_command();
      } else {
        // The tracker has not spoken yet: hold where we are until it does (or the trigger fires).
        out.command = guard(t, s, [&] {
          trajectory::FlatOutput hold = ref;
          hold.p = segment_.sample(std::min(t - segment_t0_, segment_duration_)).p;
          return hold;
        }());
      }
      break;
  }
  out.mode_changed = mode_ != before;
  return out;
}

}  // namespace aeroact::safety
