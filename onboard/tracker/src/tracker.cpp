#include "aeroact/tracker/tracker.hpp"

#include "aeroact/config/config.hpp"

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
  s.gravity = cfg.get<double>("sim.gravity");
  s.mpc = control::OmMpcSettings::from_config(cfg, s.mass, 4 * cfg.get<double>("vehicle.max_motor_thrust"));
  s.gains = control::GeometricGains::from_config(cfg);
  s.handoff = HandoffSettings::from_config(cfg);
  s.rate_hz = cfg.get<double>("tracker.rate_hz");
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

TrackerOutput Tracker::compute_on(const control::FlatReference& reference, double t,
                                  const control::MeasuredState& state) {
  TrackerOutput out;
  out.reference = reference(t);
  out.position_error = state.p - out.reference.p;
  out.velocity_error = state.v - out.reference.v;
  if (settings_.controller == TrackerSettings::Controller::OmMpc) {
    const auto m = mpc_.compute(reference, t, state);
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
  out.setpoint = se3_.compute(out.reference, state);
  out.attitude_error_rad = out.setpoint.attitude_error_rad;
  return out;
}

}  // namespace aeroact::tracker
