#include "aeroact/fc/thrust_map.hpp"

#include <algorithm>
#include <cmath>

#include "aeroact/config/params.hpp"

namespace aeroact::fc {

ThrustMapSettings ThrustMapSettings::from_config(const config::Config& cfg) {
  ThrustMapSettings out;
  const std::string prefix = "fc.thrust.";
#define AEROACT_PARAM(...) AEROACT_PARAM_READ(__VA_ARGS__)
#include "aeroact/fc/thrust_map.params"
#undef AEROACT_PARAM
  if (out.model != "quadratic" && out.model != "linear")
    throw config::ConfigError("config key 'fc.thrust.model': '" + out.model + "', expected quadratic or linear");
  return out;
}

ThrustMap::ThrustMap(ThrustMapSettings settings, double hover_thrust_n)
    : s_(settings),
      linear_(settings.model == "linear"),
      k_(hover_thrust_n / (linear_ ? settings.hover_throttle : settings.hover_throttle * settings.hover_throttle)) {}

double ThrustMap::voltage_factor(double battery_v) const {
  if (!s_.voltage_compensation || !(battery_v > 0)) return 1.0;
  const double v = std::max(battery_v, s_.min_voltage_v);
  return (v / s_.reference_voltage_v) * (v / s_.reference_voltage_v);
}

double ThrustMap::throttle(double thrust_n, double battery_v) const {
  if (!(thrust_n > 0)) return 0.0;  // NaN too: no thrust
  const double ratio = thrust_n / (k_ * voltage_factor(battery_v));
  const double u = linear_ ? ratio : std::sqrt(ratio);
  return std::min(u, s_.max_throttle);
}

double ThrustMap::thrust(double throttle, double battery_v) const {
  return k_ * voltage_factor(battery_v) * (linear_ ? throttle : throttle * throttle);
}

}  // namespace aeroact::fc
