#pragma once
// Collective thrust (N) to the flight controller's normalised throttle and back, from a hover
// calibration (thrust_map.params says the model).
#include <string>

namespace aeroact::config {
class Config;
}

namespace aeroact::fc {

struct ThrustMapSettings {
#define AEROACT_PARAM(type, name, def, bound, unit, doc) type name = type def;
#include "aeroact/fc/thrust_map.params"
#undef AEROACT_PARAM
  static ThrustMapSettings from_config(const config::Config& cfg);  // fc.thrust
};

class ThrustMap {
 public:
  // `hover_thrust_n`: the vehicle's weight (mass * gravity).
  ThrustMap(ThrustMapSettings settings, double hover_thrust_n);
  // Throttle in [0, max_throttle] for `thrust_n`; battery_v <= 0: unknown (no compensation).
  double throttle(double thrust_n, double battery_v = 0) const;
  // The thrust a throttle gives (the inverse, before clamping).
  double thrust(double throttle, double battery_v = 0) const;
  const ThrustMapSettings& settings() const { return s_; }

 private:
  double voltage_factor(double battery_v) const;  // (V / V_ref)^2, or 1
  ThrustMapSettings s_;
  bool linear_;
  double k_;  // N per throttle^2 (quadratic) or per throttle (linear) at the reference voltage
};

}  // namespace aeroact::fc
