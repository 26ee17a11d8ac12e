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
  s.blend_max_accel = config::get_number(cfg, "tracker.handoff.blend_max_accel", config::Bound::Positive);
  s.blend_max_jerk = config::get_number(cfg, "tracker.handoff.blend_max_jerk", config::Bound::Positive);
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

bool TrajectoryManager::reanchor_if_far(double now, const Vec3& vehicle_p, double vehicle_yaw, const Vec3& vehicle_v) {
  if (!holding_ && !active_) return false;
  if ((sample(now).p - vehicle_p).norm() <= settings_.reanchor_distance_m) return false;
  hold(now, vehicle_p, vehicle_yaw, vehicle_v);
  return true;
}

void TrajectoryManager::hold(double t, const Vec3& p, double yaw, const Vec3& v) {
  active_.reset();
  history_.clear();
  hover_yaw_ = yaw;
  holding_ = true;
  // A moving vehicle is braked to rest (as a chunk's run-out is): a reference at rest where a
  // vehicle at 2 m/s is would ask for a hard stop, and the next chunk's switch would be judged
  // against a reference the vehicle is not flying.
  hold_t_ = t;
  const double T = v.allFinite() && v.norm() > 1e-3 ? settings_.stop_time_s : 0.0;
  hover_p_ = T > 0 ? Vec3(p + 0.5 * T * v) : p;
  hold_end_ = t + T;
  if (T > 0)
    hold_brake_ = trajectory::Quintic3D::from_boundary(p, v, Vec3::Zero(), hover_p_, Vec3::Zero(), Vec3::Zero(), T);
}

trajectory::FlatOutput TrajectoryManager::sample_active(const Active& a, double t) const {
  trajectory::FlatOutput f;
  if (t < a.blend_end) {
    // The chunk plus the correction that closes the gap it was switched to with.
    const auto r = a.reference.sample(t - a.origin);
    const auto k = a.correction.sample(std::max(0.0, t - a.switch_t));
    const double T = a.blend_end - a.switch_t, s = std::clamp((t - a.switch_t) / T, 0.0, 1.0);
    f.p = r.kin.p + k.p, f.v = r.kin.v + k.v, f.a = r.kin.a + k.a, f.j = r.kin.j + k.j;
    f.yaw = trajectory::wrap_angle(r.yaw + (1 - s) * a.blend_yaw_offset);
    f.yaw_rate = r.yaw_rate - a.blend_yaw_offset / T;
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
  if (const Active* a = active_at(t)) return sample_active(*a, t);
  trajectory::FlatOutput f;
  if (t < hold_end_) {
    const auto k = hold_brake_.sample(std::max(0.0, t - hold_t_));
    f.p = k.p, f.v = k.v, f.a = k.a, f.j = k.j;
  } else {
    f.p = hover_p_;
  }
  f.yaw = hover_yaw_;
  return f;
}

ReferenceState TrajectoryManager::state(double t) const {
  const Active* a = active_at(t);
  if (!a) {
    if (!holding_ && !active_) return ReferenceState::Idle;
    return holding_ && t < hold_end_ ? ReferenceState::Decelerating : ReferenceState::Hover;
  }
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
    v.reanchor_reason = "plan start " + text(v.plan_mismatch_m) + " m from the committed reference (max " +
                        text(settings_.plan_start_tolerance_m) + " m)";
  }
  // The chunk decoded from `from` and joined to the reference being flown at the switch: with no
  // blend where `from` is our committed reference (the normal case), else (a re-anchored chunk
  // always) by a blend. Empty: done; else why not.
  Active a;
  bool infeasible = false;  // the last join failed on the blend limits (not on the chunk itself)
  const auto join = [&](const trajectory::Anchor& from) -> std::string {
    if (const auto ok = trajectory::validate_chunk(chunk.rows, from, spec, settings_.yaw, settings_.limits); !ok.ok)
      return invalid_reason(ok);
    a = decoded(chunk, from, t_obs, t_exec);
    const bool agrees = !v.reanchored && (from.p - committed.p).norm() < 1e-4 && (from.v - committed.v).norm() < 1e-3 &&
                        (from.a - committed.a).norm() < 1e-2 &&
                        std::abs(trajectory::wrap_angle(from.yaw - committed.yaw)) < 1e-3;
    if (agrees) {
      a.switch_t = switch_t;
      a.blend_end = switch_t;  // no blend: the reference is continuous at t_exec
      return "";
    }
    infeasible = !blend_into(a, switch_t);
    return infeasible ? blend_refusal(a) : "";
  };
  std::string why = join(anchor);
  if (infeasible && !v.reanchored) {
    // A plan start we cannot join within the blend limits before the chunk runs out (a sender
    // that believes we fly 3 m/s where we hover) is not trusted either: decoded from ours.
    v.reanchor_reason = why;
    v.reanchored = true;
    why = join(ours);
  }
  if (!why.empty()) {
    v.reason = why;
    return v;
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

std::string TrajectoryManager::blend_refusal(const Active& a) const {
  const auto gap = a.correction.sample(0);
  return "infeasible switch: closing its gap to the reference being flown (" + text(gap.p.norm()) + " m, " +
         text(gap.v.norm()) + " m/s, " + text(gap.a.norm()) + " m/s^2) adds " + text(a.blend_peak_accel) +
         " m/s^2 and " + text(a.blend_peak_jerk) + " m/s^3 even over " + text(a.blend_end - a.switch_t) +
         " s (limits " + text(settings_.blend_max_accel) + " m/s^2, " + text(settings_.blend_max_jerk) + " m/s^3)";
}

bool TrajectoryManager::blend_into(Active& a, double t0) const {
  // The new chunk is flown from t0 with a correction: a quintic from the gap between the
  // reference being flown and the chunk at t0 (p, v, a) to zero at the end of the blend, so the
  // reference is continuous in p, v and a and is the chunk's own after the blend. A large gap
  // (the first chunk after a hold planned on top of one that never arrived, a late chunk whose
  // plan has moved on, an estimate far from the reference) gets a longer blend, so that the
  // correction stays within what a switch may add to the chunk's own demands: acceleration and
  // jerk (jerk is tilt rate: closing a 1 m/s gap in 0.2 s asks for ~200 m/s^3, which the MPC,
  // tilting at its 8 rad/s rate limit, overshot to a 70 degree tilt).
  const auto from = sample(t0);
  const auto at = a.reference.sample(t0 - a.origin);
  a.switch_t = t0;
  a.blend_yaw_offset = trajectory::wrap_angle(from.yaw - at.yaw);
  const double longest = a.chunk_end - t0;
  for (double T = std::min(settings_.blend_time_s, longest);; T = std::min(1.2 * T, longest)) {
    a.blend_end = t0 + T;
    a.correction = trajectory::Quintic3D::from_boundary(from.p - at.kin.p, from.v - at.kin.v, from.a - at.kin.a,
                                                        Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), T);
    // What closing the gap adds to the chunk's own demands: no more acceleration than the gap
    // itself starts with or the blend limit, no more jerk than the limit.
    a.blend_peak_accel = a.blend_peak_jerk = 0;
    for (int i = 0; i <= 32; ++i) {
      const auto k = a.correction.sample(T * i / 32.0);
      a.blend_peak_accel = std::max(a.blend_peak_accel, k.a.norm());
      a.blend_peak_jerk = std::max(a.blend_peak_jerk, k.j.norm());
    }
    const bool within = a.blend_peak_accel <= std::max(settings_.blend_max_accel, (from.a - at.kin.a).norm()) + 1e-9 &&
                        a.blend_peak_jerk <= settings_.blend_max_jerk;
    if (within) return true;
    if (T >= longest) return false;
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
  if (!blend_into(a, now)) {
    v.reason = blend_refusal(a);
    return v;
  }
  if (v.reason = refusal(a); !v.reason.empty()) return v;
  return install(std::move(a), v);
}

}  // namespace aeroact::tracker
