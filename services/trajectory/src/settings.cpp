#include "aeroact/trajectory/settings.hpp"

#include "aeroact/config/checked.hpp"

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
  s.limits.max_r = cfg.get<double>("trajectory.limits.max_r");
  s.limits.max_v_end = cfg.get<double>("trajectory.limits.max_v_end");
  s.limits.max_a_end = cfg.get<double>("trajectory.limits.max_a_end");
  s.limits.max_speed = cfg.get<double>("trajectory.limits.max_speed");
  s.limits.max_accel = cfg.get<double>("trajectory.limits.max_accel");
  s.limits.max_jerk = cfg.get<double>("trajectory.limits.max_jerk");
  s.limits.samples_per_segment = cfg.get<int>("trajectory.limits.samples_per_segment");
  if (s.limits.samples_per_segment < 2) {
    throw ConfigError("config key 'trajectory.limits.samples_per_segment' must be at least 2");
  }
  return s;
}

}  // namespace aeroact::trajectory
