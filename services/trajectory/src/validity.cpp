#include "aeroact/trajectory/validity.hpp"

#include <cmath>
#include <sstream>

namespace aeroact::trajectory {
namespace {

const char* kFieldNames[9] = {"r", "theta", "psi", "v_end.x", "v_end.y", "v_end.z", "a_end.x", "a_end.y", "a_end.z"};

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

}  // namespace

Verdict check_rows(std::span<const float> rows, const ChunkSpec& spec, const VehicleLimits& limits) {
  if (rows.size() != spec.num_actions * 9) {
    return Verdict::fail(
        -1, "actions",
        "chunk has " + std::to_string(rows.size()) + " values, expected " + std::to_string(spec.num_actions) + " x 9");
  }
  for (size_t k = 0; k < spec.num_actions; ++k) {
    for (size_t i = 0; i < 9; ++i) {
      const float v = rows[k * 9 + i];
      if (!std::isfinite(v)) {
        return Verdict::fail(static_cast<int>(k), kFieldNames[i],
                             "action " + std::to_string(k) + ": " + kFieldNames[i] + " is not finite (" + fmt(v) + ")");
      }
    }
    const Action a = Action::from_vector(Eigen::Map<const Eigen::Matrix<float, 9, 1>>(&rows[k * 9]).cast<double>());
    const int ki = static_cast<int>(k);
    const std::string at = "action " + std::to_string(k) + ": ";
    if (a.r < 0 || a.r > limits.max_r) {
      return Verdict::fail(ki, "r", at + "r = " + fmt(a.r) + " m is outside [0, " + fmt(limits.max_r) + "]");
    }
    if (std::abs(a.theta) > M_PI_2 + 1e-6) {
      return Verdict::fail(ki, "theta", at + "theta = " + fmt(a.theta) + " rad is outside [-pi/2, pi/2]");
    }
    if (std::abs(a.psi) > M_PI + 1e-6) {
      return Verdict::fail(ki, "psi", at + "psi = " + fmt(a.psi) + " rad is outside [-pi, pi]");
    }
    if (a.v_end.norm() > limits.max_v_end) {
      return Verdict::fail(ki, "v_end",
                           at + "|v_end| = " + fmt(a.v_end.norm()) + " m/s exceeds " + fmt(limits.max_v_end));
    }
    if (a.a_end.norm() > limits.max_a_end) {
      return Verdict::fail(ki, "a_end",
                           at + "|a_end| = " + fmt(a.a_end.norm()) + " m/s^2 exceeds " + fmt(limits.max_a_end));
    }
  }
  return Verdict::pass();
}

Verdict check_segments(const ChunkReference& reference, const VehicleLimits& limits) {
  const auto& segs = reference.segments();
  for (size_t k = 0; k < segs.size(); ++k) {
    double speed = 0, accel = 0, jerk = 0;
    const double T = segs[k].local.duration;
    for (int i = 0; i <= limits.samples_per_segment; ++i) {
      const auto s = segs[k].local.sample(T * i / limits.samples_per_segment);  // norms are frame-free
      speed = std::max(speed, s.v.norm());
      accel = std::max(accel, s.a.norm());
      jerk = std::max(jerk, s.j.norm());
    }
    const int ki = static_cast<int>(k);
    const std::string at = "action " + std::to_string(k) + ": segment ";
    if (speed > limits.max_speed) {
      return Verdict::fail(ki, "peak_speed", at + "reaches " + fmt(speed) + " m/s, limit " + fmt(limits.max_speed));
    }
    if (accel > limits.max_accel) {
      return Verdict::fail(ki, "peak_accel", at + "reaches " + fmt(accel) + " m/s^2, limit " + fmt(limits.max_accel));
    }
    if (jerk > limits.max_jerk) {
      return Verdict::fail(ki, "peak_jerk", at + "reaches " + fmt(jerk) + " m/s^3, limit " + fmt(limits.max_jerk));
    }
  }
  return Verdict::pass();
}

Verdict validate_chunk(std::span<const float> rows, const Anchor& start, const ChunkSpec& spec, const YawRule& yaw,
                       const VehicleLimits& limits) {
  for (double x : {start.p.x(), start.p.y(), start.p.z(), start.v.x(), start.v.y(), start.v.z(), start.a.x(),
                   start.a.y(), start.a.z(), start.yaw}) {
    if (!std::isfinite(x)) return Verdict::fail(-1, "state", "the state the chunk starts from is not finite");
  }
  if (Verdict v = check_rows(rows, spec, limits); !v.ok) return v;
  return check_segments(ChunkReference::chained(actions_from_rows(rows), start, spec, yaw), limits);
}

}  // namespace aeroact::trajectory
