#include "aeroact/sim/pilot.hpp"

#include <algorithm>
#include <cmath>

namespace aeroact::sim {

ScriptedPilot::ScriptedPilot(PilotSettings settings, world::Task task, double mass, double gravity)
    : settings_(std::move(settings)), task_(task), controller_(settings_.gains, mass, gravity) {}

void ScriptedPilot::replan(const PilotObservation& obs) {
  // Start from where the current plan is (continuous reference), or from the state.
  Vec3 p0 = obs.p, v0 = obs.v, a0 = Vec3::Zero();
  if (plan_) {
    const auto k = reference(obs.t, obs);
    p0 = k.p, v0 = k.v, a0 = k.a;
  }
  Vec3 goal, goal_v = Vec3::Zero();
  if (task_ == world::Task::Search) {
    Vec3 away = Vec3(obs.p.x() - obs.target.x(), obs.p.y() - obs.target.y(), 0);
    if (away.norm() < 1e-3) away = Vec3(1, 0, 0);
    goal = obs.target + settings_.search_standoff * away.normalized();
    goal.z() = settings_.search_altitude;
  } else {
    Vec3 dir = target_velocity_;
    dir.z() = 0;
    if (dir.norm() < 0.05) dir = Vec3(obs.target.x() - obs.p.x(), obs.target.y() - obs.p.y(), 0);
    if (dir.norm() < 1e-6) dir = Vec3(1, 0, 0);
    goal_v = target_velocity_;
  }
  const double distance = task_ == world::Task::Search ? (goal - p0).norm() : settings_.track_standoff;
  Plan plan;
  plan.t0 = obs.t;
  plan.duration = std::clamp(distance / settings_.cruise_speed, 1.5, 8.0);
  if (task_ == world::Task::Track) {
    // Aim at where the standoff point will be when the segment ends.
    Vec3 dir = target_velocity_;
    dir.z() = 0;
    if (dir.norm() < 0.05) dir = Vec3(obs.target.x() - obs.p.x(), obs.target.y() - obs.p.y(), 0);
    dir = dir.norm() > 1e-6 ? dir.normalized() : Vec3(1, 0, 0);
    goal = obs.target + target_velocity_ * plan.duration - settings_.track_standoff * dir;
    goal.z() = obs.target.z();
  }
  plan.path = trajectory::Quintic3D::from_boundary(p0, v0, a0, goal, goal_v, Vec3::Zero(), plan.duration);
  plan.end_v = goal_v;
  plan_ = plan;
}

trajectory::FlatOutput ScriptedPilot::reference(double t, const PilotObservation& obs) const {
  trajectory::FlatOutput f;
  const double tau = t - plan_->t0;
  if (tau <= plan_->duration) {
    const auto k = plan_->path.sample(std::max(tau, 0.0));
    f.p = k.p, f.v = k.v, f.a = k.a, f.j = k.j;
  } else {
    const auto k = plan_->path.sample(plan_->duration);
    f.p = k.p + plan_->end_v * (tau - plan_->duration);
    f.v = plan_->end_v;
  }
  // Face the target (the camera's job), from where the reference is.
  const Vec3 to_target = obs.target - f.p;
  f.yaw =
      std::hypot(to_target.x(), to_target.y()) > 0.3 ? std::atan2(to_target.y(), to_target.x()) : last_reference_.yaw;
  f.yaw_rate = 0;
  return f;
}

RateCommand ScriptedPilot::control(const PilotObservation& obs) {
  RateCommand cmd;
  cmd.t = obs.t;
  cmd.arm = true;
  if (last_target_t_ >= 0 && obs.t > last_target_t_) {
    const Vec3 v = (obs.target - last_target_) / (obs.t - last_target_t_);
    target_velocity_ = 0.9 * target_velocity_ + 0.1 * v;
  }
  last_target_ = obs.target;
  last_target_t_ = obs.t;
  if (!obs.armed && !armed_since_) {
    // On the ground: arm with the throttle low, as an FC requires, then take off.
    armed_since_ = obs.t;
    cmd.collective_thrust_n = 0;
    return cmd;
  }
  if (!armed_since_) armed_since_ = obs.t - 10;  // started airborne
  if (obs.t - *armed_since_ < 0.5) {
    cmd.collective_thrust_n = 0;
    return cmd;
  }
  if (!plan_ || obs.t + 1e-9 >= next_replan_) {
    replan(obs);
    next_replan_ = obs.t + 1.0 / settings_.replan_hz;
  }
  last_reference_ = reference(obs.t, obs);
  control::MeasuredState state{obs.p, obs.v, obs.q.toRotationMatrix(), obs.w};
  const auto sp = controller_.compute(last_reference_, state);
  cmd.collective_thrust_n = sp.collective_thrust_n;
  cmd.body_rates = sp.body_rates;
  return cmd;
}

}  // namespace aeroact::sim
