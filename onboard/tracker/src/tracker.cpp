#include "aeroact/tracker/tracker.hpp"
#include "aeroact/control/config.hpp"

#include <algorithm>
#include <cmath>

#include "aeroact/config/checked.hpp"
#include "aeroact/config/config.hpp"
#include "aeroact/trajectory/so3.hpp"

namespace aeroact::tracker {

TrackerSettings TrackerSettings::from_config(const config::Config& cfg) {
  TrackerSettings s;
  const auto controller = cfg.get<std::string>("tracker.controller");
  if (controller == "om_mpc")
    s.controller = Controller::OmMpc;
  else if (controller == "se3")
    s.controller = Controller::Se3;
  else
    throw config::ConfigError("config key 'tracker.controller': '" + controller + "' is not om_mpc | se3");
  s.mass = cfg.get<double>("vehicle.mass");
  s.gravity = config::get_number(cfg, "vehicle.gravity", config::Bound::Positive);
  s.mpc = control::mpc_settings_from_config(cfg, s.mass, 4 * cfg.get<double>("vehicle.max_motor_thrust"));
  s.gains = control::geometric_gains_from_config(cfg);
  s.handoff = HandoffSettings::from_config(cfg);
  s.rate_hz = cfg.get<double>("tracker.rate_hz");
  s.delay.command_delay_s = cfg.get<double>("tracker.delay_model.command_delay_s");
  if (!(s.delay.command_delay_s >= 0 && s.delay.command_delay_s <= 0.2))
    throw config::ConfigError("config key 'tracker.delay_model.command_delay_s': must be 0..0.2 s");
  s.delay.rate_time_constant_s =
      config::get_vec3(cfg, "tracker.delay_model.rate_time_constant_s", config::Bound::Positive);
  if (!(s.rate_hz >= 50 && s.rate_hz <= 1000))
    throw config::ConfigError("config key 'tracker.rate_hz': must be 50..1000");
  return s;
}

Tracker::Tracker(TrackerSettings settings)
    : settings_(std::move(settings)),
      manager_(settings_.handoff),
      mpc_(settings_.mpc, settings_.mass, settings_.gravity),
      se3_(settings_.gains, settings_.mass, settings_.gravity) {}

TrackerOutput Tracker::compute(double t, const control::MeasuredState& state) {
  auto out = compute_on([this](double tau) { return manager_.sample(tau); }, t, state);
  out.reference_state = manager_.state(t);
  return out;
}

control::MeasuredState predict_over_delay(const control::MeasuredState& state, double t,
                                          const std::vector<SentCommand>& sent, const DelayModel& model, double mass,
                                          double gravity) {
  control::MeasuredState x = state;
  const double d = model.command_delay_s;
  if (!(d > 0) || sent.empty()) return x;
  const int steps = std::max(1, static_cast<int>(std::ceil(d / 0.001)));
  const double h = d / steps;
  size_t active = 0;  // the command acting at the FC: the newest sent at or before (s - d)
  for (int i = 0; i < steps; ++i) {
    const double s = t + i * h;
    while (active + 1 < sent.size() && sent[active + 1].t <= s - d + 1e-9) ++active;
    if (sent[active].t > s - d + 1e-9) {
      // Nothing we know of acts yet (the start of the flight): coast.
      x.p += x.v * h;
      continue;
    }
    const auto& u = sent[active].setpoint;
    const Vec3 a = x.R.col(2) * (u.collective_thrust_n / mass) - Vec3(0, 0, gravity);
    x.p += x.v * h + 0.5 * a * h * h;
    x.v += a * h;
    x.w += (u.body_rates - x.w).cwiseQuotient(model.rate_time_constant_s) * h;
    x.R = x.R * trajectory::so3::exp_matrix(x.w * h);
  }
  return x;
}

TrackerOutput Tracker::compute_on(const control::FlatReference& reference, double t,
                                  const control::MeasuredState& measured) {
  TrackerOutput out;
  out.reference = reference(t);
  out.position_error = measured.p - out.reference.p;
  out.velocity_error = measured.v - out.reference.v;
  // The command computed now acts command_delay_s later: control the state predicted for then.
  const double d = settings_.delay.command_delay_s;
  // Nothing of ours sent recently (another controller flew until now): no prediction.
  if (!sent_.empty() && sent_.back().t < t - d - 0.1) sent_.clear();
  const auto state = predict_over_delay(measured, t, sent_, settings_.delay, settings_.mass, settings_.gravity);
  const double t_act = t + (sent_.empty() ? 0.0 : d);
  if (settings_.controller == TrackerSettings::Controller::OmMpc) {
    const auto m = mpc_.compute(reference, t_act, state);
    out.converged = m.converged;
    out.iterations = m.iterations;
    out.solve_time_s = m.solve_time_s;
    if (m.converged && m.setpoint.body_rates.allFinite() && std::isfinite(m.setpoint.collective_thrust_n)) {
      out.setpoint = m.setpoint;
      out.attitude_error_rad = m.setpoint.attitude_error_rad;
      return out;
    }
    ++fallbacks_;
    out.fallback = true;
  }
  out.setpoint = se3_.compute(reference(t_act), state);
  out.attitude_error_rad = out.setpoint.attitude_error_rad;
  // The fallback keeps the MPC's input box: an unbounded command would be refused downstream
  // (the safety monitor holds on it) exactly when the vehicle is hardest to fly.
  const auto& mpc = settings_.mpc;
  out.setpoint.collective_thrust_n =
      std::clamp(out.setpoint.collective_thrust_n, settings_.mass * mpc.min_collective_accel,
                 settings_.mass * mpc.max_collective_accel);
  out.setpoint.body_rates = out.setpoint.body_rates.cwiseMax(-mpc.max_body_rate).cwiseMin(mpc.max_body_rate);
  return out;
}

void Tracker::command_sent(double t, const control::RateSetpoint& setpoint) {
  const double d = settings_.delay.command_delay_s;
  if (!(d > 0)) return;
  sent_.push_back({t, setpoint});
  // Keep what can still act within the next delay, plus the one acting now.
  while (sent_.size() > 2 && sent_[1].t <= t - d) sent_.erase(sent_.begin());
}

}  // namespace aeroact::tracker
