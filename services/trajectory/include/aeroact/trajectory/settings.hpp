#pragma once
// The `trajectory` section of the configuration (deploy/config/defaults.yaml), with the
// vehicle's gravity. from_config is in aeroact_trajectory_config (the library does not link the
// configuration).
#include "aeroact/trajectory/chunk.hpp"
#include "aeroact/trajectory/validity.hpp"

namespace aeroact::config {
class Config;
}

namespace aeroact::trajectory {

struct TrajectorySettings {
  ChunkSpec spec;
  YawRule yaw;
  VehicleLimits limits;
  double gravity = 9.81;  // vehicle.gravity

  // Throws config::ConfigError naming the key on a missing or bad value.
  static TrajectorySettings from_config(const config::Config& cfg);
};

}  // namespace aeroact::trajectory
