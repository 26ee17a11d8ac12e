#pragma once
// Parameters declared once. A package lists a section's parameters in a .params file, one line
// each:
//   AEROACT_PARAM(type, name, (default), bound, "unit", "meaning")
// type: int | uint64_t | double | bool | std::string | Vec3; bound: Any | NonNegative | Positive |
// Within(lo, hi) (inclusive; numbers only).
// From that one line come
//  - the struct field with its default, in the package's plain struct (no config dependency,
//    so math libraries stay free of it):
//      struct Gains {
//      #define AEROACT_PARAM(type, name, def, bound, unit, doc) type name = type def;
//      #include "aeroact/control/geometric.params"
//      #undef AEROACT_PARAM
//      };
//  - the loader's read with its bound check, in the package's config adapter:
//      #define AEROACT_PARAM(...) AEROACT_PARAM_READ(__VA_ARGS__)  (with `out`, `cfg`, `prefix`)
//  - the key with its default, unit and bound in the compiled-in defaults: defaults.yaml names
//    the file (`section: !params path/to/file.params`), expanded at build time by
//    services/config/embed_defaults.cmake, so overrides are checked against it as any key.
// Adding a parameter is that one line.
#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "aeroact/config/checked.hpp"

namespace aeroact::config {

// The bound column of a .params line (checked.hpp's ranges).
namespace param_bound {
inline const Range Any = range_of(Bound::Any);
inline const Range NonNegative = range_of(Bound::NonNegative);
inline const Range Positive = range_of(Bound::Positive);
inline Range Within(double lo, double hi) {
  return {lo, hi, false};
}
}  // namespace param_bound

template <class T>
T get_param(const Config& cfg, const std::string& key, const Range& range);
template <>
double get_param<double>(const Config& cfg, const std::string& key, const Range& range);
template <>
int get_param<int>(const Config& cfg, const std::string& key, const Range& range);
template <>
uint64_t get_param<uint64_t>(const Config& cfg, const std::string& key, const Range& range);
template <>
bool get_param<bool>(const Config& cfg, const std::string& key, const Range& range);
template <>
std::string get_param<std::string>(const Config& cfg, const std::string& key, const Range& range);
template <>
Eigen::Vector3d get_param<Eigen::Vector3d>(const Config& cfg, const std::string& key, const Range& range);

}  // namespace aeroact::config

// Reads every parameter of `out` from section `prefix` ("control.geometric.") of `cfg`.
#define AEROACT_PARAM_READ(type, name, def, bound, unit, doc) \
  out.name = ::aeroact::config::get_param<type>(cfg, prefix + #name, ::aeroact::config::param_bound::bound);
