#include "aeroact/tracker/handoff.hpp"

#include <cmath>
#include <sstream>

#include "aeroact/config/checked.hpp"
#include "aeroact/config/config.hpp"
#include "aeroact/trajectory/settings.hpp"

namespace aeroact::tracker {

const char* to_string(ReferenceState s) {
  static const char* names[] = {"idle", "blending", "tracking", "decelerating", "hover"};
  return names[static_cast<int>(s)];
}

namespace {
std::string text(double x) {
  std::ostringstream s;
  s.precision(3);
  s << x;
  return s.str();
}
}  // namespace

Fence Fence::from_config(const config::Config& cfg) {
  Fence f;
  const std::string base = "safety.triggers.geofence.";
  f.min = config::get_vec3(cfg, base + "min");
  f.max = config::get_vec3(cfg, base + "max");
  if (!(f.min.array() < f.max.array()).all())
    throw config::ConfigError("config keys '" + base + "min/max': min must be below max");
  f.min_height = config::get_number(cfg, base + "min_height", config::Bound::NonNegative);
  if (!(f.min_height < f.max.z()))
    throw config::ConfigError("config key '" + base + "min_height': must be below the fence's top");
  return f;
}

std::string Fence::violation(const Vec3& p) const {
  if (!p.allFinite()) return "not finite";
  if (p.z() < min_height) return "z " + text(p.z()) + " m is below the floor clearance " + text(min_height) + " m";
  for (int i = 0; i < 3; ++i)
    if (p[i] < min[i] || p[i] > max[i])
      return std::string(1, "xyz"[i]) + " " + text(p[i]) + " m is outside the fence " + text(min[i]) + " .. " +
             text(max[i]) + " m";
  return "";
}

HandoffSettings HandoffSettings::from_config(const config::Config& cfg) {
  HandoffSettings s;
  const auto traj = trajectory::TrajectorySettings::from_config(cfg);
  s.spec = traj.spec;
  s.yaw = traj.yaw;
  s.limits = traj.limits;
  const auto anchor = cfg.get<std::string>("tracker.handoff.anchor");
  if (anchor == "committed")
    s.anchor = Anchor::Committed;
  else if (anchor == "estimated")
    s.anchor = Anchor::Estimated;
  else
    throw config::ConfigError("config key 'tracker.handoff.anchor': '" + anchor + "' is not committed | estimated");
  s.blend_time_s = cfg.get<double>("tracker.handoff.blend_time_s");
  s.stop_time_s = cfg.get<double>("tracker.handoff.stop_time_s");
  s.late_tolerance_s = cfg.get<double>("tracker.handoff.late_tolerance_s");
  if (!(s.late_tolerance_s >= 0))
    throw config::ConfigError("config key 'tracker.handoff.late_tolerance_s': must be >= 0");
  s.clock_offset_s = cfg.get<double>("tracker.handoff.clock_offset_s");
  s.use_clock_offset_estimate = cfg.get<bool>("tracker.handoff.use_clock_offset_estimate");
  if (!(s.blend_time_s > 0) || !(s.stop_time_s > 0))
    throw config::ConfigError("config keys 'tracker.handoff.blend_time_s/stop_time_s': must be positive");
  auto positive = [&](const char* key) {
    return config::get_number(cfg, std::string("tracker.handoff.") + key, config::Bound::Positive);
  };
  s.max_observation_age_s = positive("max_observation_age_s");
  s.min_useful_horizon_s = positive("min_useful_horizon_s");
  s.max_plan_start_yaw_rad = positive("max_plan_start_yaw_rad");
  s.plan_start_tolerance_m = positive("plan_start_tolerance_m");
  s.reanchor_distance_m = positive("reanchor_distance_m");
  const double horizon = static_cast<double>(s.spec.num_actions) * s.spec.t_data;
  if (s.min_useful_horizon_s > horizon)
    throw config::ConfigError("config key 'tracker.handoff.min_useful_horizon_s': above the chunk's horizon " +
                              text(horizon) + " s");
  s.fence = Fence::from_config(cfg);
  return s;
}

TrajectoryManager::TrajectoryManager(HandoffSettings settings) : settings_(std::move(settings)) {}

bool TrajectoryManager::reanchor_if_far(double now, const Vec3& vehicle_p, double vehicle_yaw) {
  if (!holding_ && !active_) return false;
  if ((sample(now).p - vehicle_p).norm() <= settings_.reanchor_distance_m) return false;
  hold(now, vehicle_p, vehicle_yaw);
  return true;
}

void TrajectoryManager::hold(double, const Vec3& p, double yaw) {
  active_.reset();
  history_.clear();
  hover_p_ = p;
  hover_yaw_ = yaw;
  holding_ = true;
}

trajectory::FlatOutput TrajectoryManager::sample_active(const Active& a, double t) const {
  trajectory::FlatOutput f;
  if (t < a.blend_end) {
    const auto k = a.blend.sample(std::max(0.0, t - a.switch_t));
    const double s = std::clamp((t - a.switch_t) / (a.blend_end - a.switch_t), 0.0, 1.0);
    f.p = k.p, f.v = k.v, f.a = k.a, f.j = k.j;
    f.yaw = a.blend_yaw0 + s * trajectory::wrap_angle(a.blend_yaw1 - a.blend_yaw0);
    f.yaw_rate = trajectory::wrap_angle(a.blend_yaw1 - a.blend_yaw0) / (a.blend_end - a.switch_t);
    return f;
  }
  if (t < a.chunk_end) {
    const auto r = a.reference.sample(t - a.origin);
    f.p = r.kin.p, f.v = r.kin.v, f.a = r.kin.a, f.j = r.kin.j;
    f.yaw = r.yaw, f.yaw_rate = r.yaw_rate;
    return f;
  }
  const auto k = a.stop.sample(std::clamp(t - a.chunk_end, 0.0, a.stop_end - a.chunk_end));
  f.p = k.p, f.v = k.v, f.a = k.a;
  f.j = t < a.stop_end ? k.j : Vec3::Zero();
  f.yaw = a.stop_yaw;
  return f;
}

const TrajectoryManager::Active* TrajectoryManager::active_at(double t) const {
  if (!active_) return nullptr;
  if (t >= active_->switch_t) return &*active_;
  for (auto it = history_.rbegin(); it != history_.rend(); ++it)
    if (t >= it->switch_t) return &*it;
  return nullptr;  // before the first chunk: the hold
}

trajectory::FlatOutput TrajectoryManager::sample(double t) const {
  if (const Active* a = active_at(t)) {
    auto f = sample_active(*a, t);
    // Jerk becomes body-rate feedforward: a blend that closes a gap quickly can ask for more than
    // the vehicle may do, so within a blend it is limited to the configured peak jerk. A chunk's
    // own reference is never clipped: its p, v, a need the jerk it has.
    const double j = f.j.norm();
    if (t < a->blend_end && j > settings_.limits.max_jerk) f.j *= settings_.limits.max_jerk / j;
    return f;
  }
  trajectory::FlatOutput f;
  f.p = hover_p_;
  f.yaw = hover_yaw_;
  return f;
}

ReferenceState TrajectoryManager::state(double t) const {
  const Active* a = active_at(t);
  if (!a) return holding_ || active_ ? ReferenceState::Hover : ReferenceState::Idle;
  if (t < a->blend_end) return ReferenceState::Blending;
  if (t < a->chunk_end) return ReferenceState::Tracking;
  if (t < a->stop_end) return ReferenceState::Decelerating;
  return ReferenceState::Hover;
}

double TrajectoryManager::reference_age(double now) const {
  const Active* a = active_at(now);
  return a ? now - a->t_obs : 0.0;
}

uint64_t TrajectoryManager::sequence_at(double t) const {
  const Active* a = active_at(t);
  return a ? a->sequence : 0;
}

namespace {
SwitchGap gap_between(const trajectory::FlatOutput& before, const trajectory::FlatOutput& after) {
  return {(after.p - before.p).norm(), (after.v - before.v).norm(), (after.a - before.a).norm(),
          (after.j - before.j).norm(), std::abs(trajectory::wrap_angle(after.yaw - before.yaw))};
}

std::string invalid_reason(const trajectory::Verdict& verdict) {
  return "invalid: " + (verdict.action >= 0 ? "action " + std::to_string(verdict.action) + " " : std::string()) +
         verdict.field + ": " + verdict.reason;
}
}  // namespace

HandoffVerdict TrajectoryManager::accept_planned(double now, const ChunkInput& chunk, double t_obs) {
  HandoffVerdict v;
  const auto& spec = settings_.spec;
  const double horizon = static_cast<double>(spec.num_actions) * spec.t_data;
  const double t_exec = chunk.t_exec - settings_.clock_offset_s;
  if (!(t_exec >= t_obs - 1e-6) || t_exec > t_obs + horizon) {
    v.reason = "t_exec is " + std::to_string(t_exec - t_obs) + " s after t_obs (must be within 0 .. " +
               std::to_string(horizon) + " s)";
    return v;
  }
  if (now > t_exec + settings_.late_tolerance_s) {
    v.late = true;
    v.reason = "late: arrived " + std::to_string(now - t_exec) +
               " s after its execution time (planned for a latency it exceeded)";
    return v;
  }
  if (active_ && t_exec <= active_->switch_t + 1e-6) {
    v.reason = "out of order: it starts at or before chunk " + std::to_string(active_->sequence) + "'s execution time";
    return v;
  }
  // Decoded from the plan start the sender used: the world-frame plan it meant (actions are
  // relative to their anchor, so decoding them from another state would carry that state's
  // offset along the whole chunk, and into every chunk planned from it). The sender's start is
  // its replay of what this tracker flies at t_exec, so the two agree and the switch is
  // continuous; where they do not (a chunk of ours was refused, the first chunk after a hold,
  // a start without a plan) the switch blends from the reference being flown, as below.
  const double switch_t = std::max(t_exec, now);
  const trajectory::FlatOutput committed = sample(t_exec);
  const trajectory::Anchor ours{0, committed.p, committed.v, committed.a, committed.yaw};
  trajectory::Anchor anchor = chunk.planned ? *chunk.planned : ours;
  anchor.t = 0;
  if (!std::isfinite(anchor.yaw) || !anchor.p.allFinite() || !anchor.v.allFinite() || !anchor.a.allFinite()) {
    v.reason = "invalid: the plan start (anchor) is not finite";
    return v;
  }
  const double yaw_off = std::abs(trajectory::wrap_angle(anchor.yaw - committed.yaw));
  if (yaw_off > settings_.max_plan_start_yaw_rad) {
    v.reason = "plan start: its yaw is " + text(yaw_off) + " rad from the committed reference's (max " +
               text(settings_.max_plan_start_yaw_rad) + " rad: the actions would fly in another frame)";
    return v;
  }
  v.plan_mismatch_m = (anchor.p - committed.p).norm();
  if (v.plan_mismatch_m > settings_.plan_start_tolerance_m) {
    // The sender's replay of our reference has gone wrong (a refused chunk it chained onto, a
    // re-anchor of ours): its actions are relative, so decode them from where we really are.
    anchor = ours;
    v.reanchored = true;
  }
  const auto verdict = trajectory::validate_chunk(chunk.rows, anchor, spec, settings_.yaw, settings_.limits);
  if (!verdict.ok) {
    v.reason = invalid_reason(verdict);
    return v;
  }
  Active a = decoded(chunk, anchor, t_obs, t_exec);
  const bool agrees = v.plan_mismatch_m < 1e-4 && (anchor.v - committed.v).norm() < 1e-3 &&
                      (anchor.a - committed.a).norm() < 1e-2 &&
                      std::abs(trajectory::wrap_angle(anchor.yaw - committed.yaw)) < 1e-3;
  if (agrees) {
    a.switch_t = switch_t;
    a.blend_end = switch_t;  // no blend: the reference is continuous at t_exec
  } else {
    blend_into(a, switch_t);
  }
  if (v.reason = refusal(a); !v.reason.empty()) return v;
  return install(std::move(a), v);
}

TrajectoryManager::Active TrajectoryManager::decoded(const ChunkInput& chunk, const trajectory::Anchor& anchor,
                                                     double t_obs, double origin) const {
  Active a;
  a.sequence = chunk.sequence;
  a.t_obs = t_obs;
  a.origin = origin;
  a.reference = trajectory::ChunkReference::chained(trajectory::actions_from_rows(chunk.rows), anchor, settings_.spec,
                                                    settings_.yaw);
  a.reference.t_obs_ns = static_cast<int64_t>(std::llround(origin * 1e9));
  a.chunk_end = origin + static_cast<double>(settings_.spec.num_actions) * settings_.spec.t_data;
  // The brake to rest after the last action window.
  const auto end = a.reference.sample(a.chunk_end - origin - 1e-9);
  const double T = settings_.stop_time_s;
  a.stop = trajectory::Quintic3D::from_boundary(end.kin.p, end.kin.v, end.kin.a, end.kin.p + 0.5 * T * end.kin.v,
                                                Vec3::Zero(), Vec3::Zero(), T);
  a.stop_end = a.chunk_end + T;
  a.stop_yaw = end.yaw;
  return a;
}

std::string TrajectoryManager::refusal(const Active& a) const {
  const double age = a.switch_t - a.t_obs;
  if (age > settings_.max_observation_age_s)
    return "stale: it would start " + text(age) + " s after its observation (max " +
           text(settings_.max_observation_age_s) + " s)";
  const double left = a.chunk_end - a.switch_t;
  if (left < settings_.min_useful_horizon_s)
    return "stale: " + text(left) + " s of its horizon would be left to fly (min " +
           text(settings_.min_useful_horizon_s) + " s)";
  // The predictive fence check, over what would be flown: blend, actions and the brake to rest.
  for (double t = a.switch_t;; t = std::min(t + 0.02, a.stop_end)) {
    const auto why = settings_.fence.violation(sample_active(a, t).p);
    if (!why.empty()) {
      const double k = std::floor((t - a.origin) / settings_.spec.t_data);
      return "leaves the fence: its reference at " + text(t - a.origin) + " s (" +
             (t < a.chunk_end ? "action " + std::to_string(static_cast<int>(k)) : std::string("the brake after it")) +
             "): " + why;
    }
    if (t >= a.stop_end) break;
  }
  return "";
}

void TrajectoryManager::blend_into(Active& a, double t0) const {
  // Blend from the reference being flown at t0 to the new one at the end of the blend. A large
  // gap (a late chunk whose plan has moved on, an estimate far from the reference) gets a longer
  // blend, so that the blend itself stays within the vehicle's acceleration limit.
  const auto from = sample(t0);
  a.switch_t = t0;
  const double longest = a.chunk_end - t0;
  for (double T = std::min(settings_.blend_time_s, longest);; T = std::min(1.5 * T, longest)) {
    a.blend_end = t0 + T;
    const auto to = a.reference.sample(a.blend_end - a.origin);
    a.blend = trajectory::Quintic3D::from_boundary(from.p, from.v, from.a, to.kin.p, to.kin.v, to.kin.a, T);
    a.blend_yaw0 = from.yaw;
    a.blend_yaw1 = to.yaw;
    double peak = 0;
    for (int i = 0; i <= 16; ++i) peak = std::max(peak, a.blend.sample(T * i / 16.0).a.norm());
    if (peak <= settings_.limits.max_accel || T >= longest) break;
  }
}

HandoffVerdict TrajectoryManager::install(Active a, HandoffVerdict v) {
  v.switch_t = a.switch_t;
  v.gap = gap_between(sample(a.switch_t), sample_active(a, a.switch_t));
  v.accepted = true;
  v.reason = "accepted";
  if (active_) {
    history_.push_back(std::move(*active_));
    if (history_.size() > 16) history_.erase(history_.begin());
  }
  active_ = std::move(a);
  return v;
}

HandoffVerdict TrajectoryManager::accept(double now, const ChunkInput& chunk) {
  HandoffVerdict v;
  const auto& spec = settings_.spec;
  if (!std::isfinite(chunk.t_obs)) {
    v.reason = "t_obs is not finite";
    return v;
  }
  const double t_obs = chunk.t_obs - settings_.clock_offset_s;
  const double horizon = static_cast<double>(spec.num_actions) * spec.t_data;
  if (t_obs > now + 0.5) {
    v.reason = "t_obs is " + std::to_string(t_obs - now) + " s in the future (clock offset wrong?)";
    return v;
  }
  if (now >= t_obs + horizon) {
    v.reason = "stale: its last action window ended " + std::to_string(now - (t_obs + horizon)) + " s ago";
    return v;
  }
  if (!holding_ && !active_) {
    v.reason = "not tracking (no hold point yet: the tracker is not in control)";
    return v;
  }
  if (now - t_obs > settings_.max_observation_age_s) {
    v.reason = "stale: observed " + text(now - t_obs) + " s ago (max " + text(settings_.max_observation_age_s) + " s)";
    return v;
  }
  if (active_ && t_obs <= active_->t_obs - 1e-9 && chunk.t_exec == 0) {
    v.reason = "replay: observed at or before chunk " + std::to_string(active_->sequence) + "'s observation";
    return v;
  }
  if (chunk.t_exec != 0) return accept_planned(now, chunk, t_obs);
  // Anchor: the committed plan at t_obs, or the state the policy saw. The committed plan is the
  // newest accepted chunk's own reference (a chunk observed before that chunk was switched to
  // still continues that plan, not the older one that was being flown), else what was flown.
  // (A hold is not a plan anyone committed to: the first chunk after one anchors on the estimate.)
  trajectory::Anchor anchor = chunk.observed;
  if (settings_.anchor == HandoffSettings::Anchor::Committed && active_) {
    trajectory::Vec3 p, vel, acc;
    if (t_obs >= active_->origin) {
      const auto r = active_->reference.sample(t_obs - active_->origin);
      p = r.kin.p, vel = r.kin.v, acc = r.kin.a;
    } else {
      const auto f = sample(t_obs);
      p = f.p, vel = f.v, acc = f.a;
    }
    // Position, velocity and acceleration from the plan; the frame's yaw stays the observed
    // one: the actions are expressed in the yaw-aligned frame of the observed body.
    anchor.p = p, anchor.v = vel, anchor.a = acc;
  }
  anchor.t = 0;
  const auto verdict = trajectory::validate_chunk(chunk.rows, anchor, spec, settings_.yaw, settings_.limits);
  if (!verdict.ok) {
    v.reason = invalid_reason(verdict);
    return v;
  }
  Active a = decoded(chunk, anchor, t_obs, t_obs);
  v.skipped_actions = static_cast<int>(std::floor((now - t_obs) / spec.t_data));
  v.skipped_actions = std::clamp(v.skipped_actions, 0, static_cast<int>(spec.num_actions));
  blend_into(a, now);
  if (v.reason = refusal(a); !v.reason.empty()) return v;
  return install(std::move(a), v);
}

}  // namespace aeroact::tracker
