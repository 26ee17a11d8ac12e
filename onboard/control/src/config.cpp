#include "aeroact/control/config.hpp"

#include "aeroact/config/params.hpp"

namespace aeroact::control {

GeometricGains geometric_gains_from_config(const config::Config& cfg) {
  GeometricGains out;
  const std::string prefix = "control.geometric.";
#define AEROACT_PARAM(...) AEROACT_PARAM_READ(__VA_ARGS__)
#include "aeroact/control/geometric.params"
#undef AEROACT_PARAM
  return out;
}

OmMpcSettings mpc_settings_from_config(const config::Config& cfg, double mass, double max_total_thrust) {
  OmMpcSettings out;
  const std::string prefix = "tracker.mpc.";
#define AEROACT_PARAM(...) AEROACT_PARAM_READ(__VA_ARGS__)
#include "aeroact/control/ommpc.params"
#undef AEROACT_PARAM
  if (out.min_thrust_ratio >= out.max_thrust_ratio)
    throw config::ConfigError("config keys 'tracker.mpc.min_thrust_ratio' / 'max_thrust_ratio': need min < max");
  out.min_collective_accel = out.min_thrust_ratio * max_total_thrust / mass;
  out.max_collective_accel = out.max_thrust_ratio * max_total_thrust / mass;
  return out;
}

}  // namespace aeroact::control
