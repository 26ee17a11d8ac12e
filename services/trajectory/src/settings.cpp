#include "aeroact/trajectory/settings.hpp"

#include "aeroact/config/params.hpp"

namespace aeroact::trajectory {

TrajectorySettings TrajectorySettings::from_config(const config::Config& cfg) {
  using config::ConfigError;
  TrajectorySettings s;
  const int n = cfg.get<int>("trajectory.num_actions");
  if (n <= 0) throw ConfigError("config key 'trajectory.num_actions' must be positive");
  s.spec.num_actions = static_cast<size_t>(n);
  s.spec.t_data = cfg.get<double>("trajectory.t_data");
  s.spec.segment_duration = cfg.get<double>("trajectory.segment_duration");
  if (!(s.spec.t_data > 0) || s.spec.segment_duration < s.spec.t_data) {
    throw ConfigError(
        "config keys 'trajectory.t_data' / 'trajectory.segment_duration': need 0 < t_data <= segment_duration");
  }
  const auto rule = cfg.get<std::string>("trajectory.yaw_rule");
  if (!YawRule::parse_mode(rule, s.yaw.mode)) {
    throw ConfigError("config key 'trajectory.yaw_rule': '" + rule + "' is not hold, velocity or endpoint");
  }
  s.yaw.max_rate = cfg.get<double>("trajectory.yaw_rate_limit");
  s.yaw.min_speed = cfg.get<double>("trajectory.yaw_min_speed");
  s.yaw.min_distance = cfg.get<double>("trajectory.yaw_min_distance");
  s.gravity = config::get_number(cfg, "vehicle.gravity", config::Bound::Positive);
  {
    auto& out = s.limits;
    const std::string prefix = "trajectory.limits.";
#define AEROACT_PARAM(...) AEROACT_PARAM_READ(__VA_ARGS__)
#include "aeroact/trajectory/limits.params"
#undef AEROACT_PARAM
  }
  return s;
}

}  // namespace aeroact::trajectory
