#include "aeroact/config/params.hpp"

#include <sstream>

namespace aeroact::config {

std::string ParamBound::describe() const {
  std::ostringstream s;
  if (std::isinf(lo) && std::isinf(hi)) return "any finite number";
  if (std::isinf(hi)) {
    s << (lo_open ? "> " : ">= ") << lo;
    return s.str();
  }
  s << lo << ".." << hi;
  return s.str();
}

void check_param(double x, const ParamBound& bound, const std::string& key) {
  if (!std::isfinite(x)) throw ConfigError("config key '" + key + "': must be a finite number");
  const bool below = bound.lo_open ? !(x > bound.lo) : !(x >= bound.lo);
  if (below || x > bound.hi) throw ConfigError("config key '" + key + "': must be " + bound.describe());
}

template <>
double get_param<double>(const Config& cfg, const std::string& key, const ParamBound& bound) {
  const double x = cfg.get<double>(key);
  check_param(x, bound, key);
  return x;
}

template <>
int get_param<int>(const Config& cfg, const std::string& key, const ParamBound& bound) {
  const double x = cfg.get<double>(key);
  if (x != std::floor(x) || std::abs(x) > 1e9) throw ConfigError("config key '" + key + "': must be an integer");
  check_param(x, bound, key);
  return static_cast<int>(x);
}

template <>
uint64_t get_param<uint64_t>(const Config& cfg, const std::string& key, const ParamBound& bound) {
  const double x = cfg.get<double>(key);
  if (!(x >= 0) || x != std::floor(x)) throw ConfigError("config key '" + key + "': must be an integer >= 0");
  check_param(x, bound, key);
  return cfg.get<uint64_t>(key);  // exact, where a double would round above 2^53
}

template <>
bool get_param<bool>(const Config& cfg, const std::string& key, const ParamBound&) {
  return cfg.get<bool>(key);
}

template <>
std::string get_param<std::string>(const Config& cfg, const std::string& key, const ParamBound&) {
  return cfg.get<std::string>(key);
}

template <>
Eigen::Vector3d get_param<Eigen::Vector3d>(const Config& cfg, const std::string& key, const ParamBound& bound) {
  const auto v = cfg.get<std::vector<double>>(key);
  if (v.size() != 3) throw ConfigError("config key '" + key + "': expected 3 numbers");
  for (double x : v) check_param(x, bound, key);
  return {v[0], v[1], v[2]};
}

}  // namespace aeroact::config
