#pragma once
// Validity and feasibility of a chunk. A chunk is refused (never partly flown) when any action
// is non-finite or out of bounds, or when any segment's peak speed, acceleration or jerk over
// its whole duration T exceeds the vehicle's limits. Every refusal names the action and field.
#include <string>

#include "aeroact/trajectory/chunk.hpp"

namespace aeroact::trajectory {

// trajectory.limits, declared in limits.params (defaults, bounds, units).
struct VehicleLimits {
#define AEROACT_PARAM(type, name, def, bound, unit, doc) type name = type def;
#include "aeroact/trajectory/limits.params"
#undef AEROACT_PARAM
};

struct Verdict {
  bool ok = true;
  std::string reason;  // empty when ok
  int action = -1;     // index of the offending action, -1 for chunk-level problems
  std::string field;   // "r", "theta", "v_end", "peak_speed", ...
  static Verdict pass() { return {}; }
  static Verdict fail(int action, std::string field, std::string reason) {
    return {false, std::move(reason), action, std::move(field)};
  }
};

// Shape, finiteness and bounds of the raw rows (24 x 9 values), before any segment is built.
Verdict check_rows(std::span<const float> rows, const ChunkSpec& spec, const VehicleLimits& limits);
// Peak speed / acceleration / jerk along every segment of a built reference.
Verdict check_segments(const ChunkReference& reference, const VehicleLimits& limits);
// Both, for a chunk that starts at `start` (the state it was computed from).
Verdict validate_chunk(std::span<const float> rows, const Anchor& start, const ChunkSpec& spec, const YawRule& yaw,
                       const VehicleLimits& limits);

}  // namespace aeroact::trajectory
