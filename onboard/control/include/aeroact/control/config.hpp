#pragma once
// The control library's parameters from the configuration (the library itself takes plain
// structs and does not link the configuration): `control.geometric`, `tracker.mpc`.
#include "aeroact/control/geometric.hpp"
#include "aeroact/control/ommpc.hpp"

namespace aeroact::config {
class Config;
}

namespace aeroact::control {

GeometricGains geometric_gains_from_config(const config::Config& cfg);
// With the collective acceleration box of a vehicle of `mass` and `max_total_thrust` (N).
OmMpcSettings mpc_settings_from_config(const config::Config& cfg, double mass, double max_total_thrust);

}  // namespace aeroact::control
