#include "aeroact/config/params.hpp"

#include <cmath>

namespace aeroact::config {

template <>
double get_param<double>(const Config& cfg, const std::string& key, const Range& range) {
  return get_number(cfg, key, range);
}

template <>
int get_param<int>(const Config& cfg, const std::string& key, const Range& range) {
  const double x = cfg.get<double>(key);
  if (x != std::floor(x) || std::abs(x) > 1e9) throw ConfigError("config key '" + key + "': must be an integer");
  check_range(x, range, key);
  return static_cast<int>(x);
}

template <>
uint64_t get_param<uint64_t>(const Config& cfg, const std::string& key, const Range& range) {
  const double x = cfg.get<double>(key);
  if (!(x >= 0) || x != std::floor(x)) throw ConfigError("config key '" + key + "': must be an integer >= 0");
  check_range(x, range, key);
  return cfg.get<uint64_t>(key);  // exact, where a double would round above 2^53
}

template <>
bool get_param<bool>(const Config& cfg, const std::string& key, const Range&) {
  return cfg.get<bool>(key);
}

template <>
std::string get_param<std::string>(const Config& cfg, const std::string& key, const Range&) {
  return cfg.get<std::string>(key);
}

template <>
Eigen::Vector3d get_param<Eigen::Vector3d>(const Config& cfg, const std::string& key, const Range& range) {
  return get_vec3(cfg, key, range);
}

}  // namespace aeroact::config
