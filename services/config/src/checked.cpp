#include "aeroact/config/checked.hpp"

#include <cmath>
#include <sstream>
#include <vector>

namespace aeroact::config {

Range range_of(Bound bound) {
  const double inf = std::numeric_limits<double>::infinity();
  switch (bound) {
    case Bound::NonNegative:
      return {0, inf, false};
    case Bound::Positive:
      return {0, inf, true};
    case Bound::Any:
      break;
  }
  return {};
}

std::string Range::describe() const {
  std::ostringstream s;
  if (std::isinf(lo) && std::isinf(hi)) return "a finite number";
  if (std::isinf(hi)) {
    if (lo == 0) return lo_open ? "positive" : ">= 0";
    s << (lo_open ? "> " : ">= ") << lo;
    return s.str();
  }
  s << lo << ".." << hi;
  return s.str();
}

void check_range(double x, const Range& range, const std::string& key) {
  if (!std::isfinite(x)) throw ConfigError("config key '" + key + "': must be a finite number");
  const bool below = range.lo_open ? !(x > range.lo) : !(x >= range.lo);
  if (below || x > range.hi) throw ConfigError("config key '" + key + "': must be " + range.describe());
}

double get_number(const Config& cfg, const std::string& key, const Range& range) {
  const double x = cfg.get<double>(key);
  check_range(x, range, key);
  return x;
}

Eigen::Vector3d get_vec3(const Config& cfg, const std::string& key, const Range& range) {
  const auto v = cfg.get<std::vector<double>>(key);
  if (v.size() != 3) throw ConfigError("config key '" + key + "': expected 3 numbers");
  for (double x : v) check_range(x, range, key);
  return {v[0], v[1], v[2]};
}

}  // namespace aeroact::config
