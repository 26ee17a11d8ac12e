#pragma once
// Readers for numeric keys with the checks every component needs: finite, within a range (a
// sign bound, or lo..hi), and for vectors exactly three values. Errors name the key. (Eigen is
// header-only; this header is kept out of config.hpp so that most includes of the configuration
// stay light.)
#include <Eigen/Core>
#include <limits>
#include <string>

#include "aeroact/config/config.hpp"

namespace aeroact::config {

enum class Bound { Any, NonNegative, Positive };

// The range a number must lie in: inclusive, except for an open lower end (Positive).
struct Range {
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  std::string describe() const;  // "positive", ">= 0", "2..200", ...
};
Range range_of(Bound bound);

// Throws ConfigError naming `key` when x is not finite or outside `range`.
void check_range(double x, const Range& range, const std::string& key);
inline void check_bound(double x, Bound bound, const std::string& key) {
  check_range(x, range_of(bound), key);
}

double get_number(const Config& cfg, const std::string& key, const Range& range);
inline double get_number(const Config& cfg, const std::string& key, Bound bound = Bound::Any) {
  return get_number(cfg, key, range_of(bound));
}

Eigen::Vector3d get_vec3(const Config& cfg, const std::string& key, const Range& range);
inline Eigen::Vector3d get_vec3(const Config& cfg, const std::string& key, Bound bound = Bound::Any) {
  return get_vec3(cfg, key, range_of(bound));
}

}  // namespace aeroact::config
