#pragma once
// Readers for numeric keys with the checks every component needs: finite, a sign bound, and for
// vectors exactly three values. Errors name the key. (Eigen is header-only; this header is kept
// out of config.hpp so that most includes of the configuration stay light.)
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "aeroact/config/config.hpp"

namespace aeroact::config {

enum class Bound { Any, NonNegative, Positive };

inline void check_bound(double x, Bound bound, const std::string& key) {
  if (!std::isfinite(x)) throw ConfigError("config key '" + key + "': must be a finite number");
  if (bound == Bound::Positive && !(x > 0)) throw ConfigError("config key '" + key + "': must be positive");
  if (bound == Bound::NonNegative && !(x >= 0)) throw ConfigError("config key '" + key + "': must be >= 0");
}

inline double get_number(const Config& cfg, const std::string& key, Bound bound = Bound::Any) {
  const double x = cfg.get<double>(key);
  check_bound(x, bound, key);
  return x;
}

inline Eigen::Vector3d get_vec3(const Config& cfg, const std::string& key, Bound bound = Bound::Any) {
  const auto v = cfg.get<std::vector<double>>(key);
  if (v.size() != 3) throw ConfigError("config key '" + key + "': expected 3 numbers");
  for (double x : v) check_bound(x, bound, key);
  return {v[0], v[1], v[2]};
}

}  // namespace aeroact::config
