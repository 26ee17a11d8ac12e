#include "aeroact/trajectory/execution.hpp"

#include <algorithm>
#include <cmath>

namespace aeroact::trajectory {

ChunkReference decode_sent(const SentChunk& c, const ChunkSpec& spec, const YawRule& yaw) {
  return ChunkReference::chained(actions_from_rows(c.rows), c.start, spec, yaw);
}

PlannedStart plan_start(int64_t t_obs_ns, const Anchor& observed, double expected_latency_s,
                        const std::optional<SentChunk>& previous, const ChunkSpec& spec, const YawRule& yaw) {
  PlannedStart out;
  out.t_exec_ns = t_obs_ns + static_cast<int64_t>(std::llround(std::max(0.0, expected_latency_s) * 1e9));
  const double horizon = static_cast<double>(spec.num_actions) * spec.t_data;
  // Never back in time: a chunk starts at least t_data after the previous one (when the expected
  // latency drops, the lead shrinks over a few chunks instead of overtaking a scheduled chunk).
  if (previous && previous->t_exec_ns > 0)
    out.t_exec_ns =
        std::max(out.t_exec_ns, previous->t_exec_ns + static_cast<int64_t>(std::llround(spec.t_data * 1e9)));
  if (previous && previous->t_exec_ns > 0) {
    const double into = static_cast<double>(out.t_exec_ns - previous->t_exec_ns) * 1e-9;
    if (into >= 0 && into < horizon) {
      const auto at = decode_sent(*previous, spec, yaw).sample(into);
      out.start = Anchor{0, at.kin.p, at.kin.v, at.kin.a, at.yaw};
      out.shift = static_cast<int>(std::floor(into / spec.t_data + 1e-6));
      return out;
    }
  }
  // No previous plan to continue (the first chunk, or the last one has run out by then): the
  // tracker is holding or braking, so no acceleration is carried over the lead (an estimate's
  // noisy acceleration over a second's lead would move the start by decimetres): the observed
  // position carried at the observed velocity. The tracker blends from its hold into this start.
  const double lead = static_cast<double>(out.t_exec_ns - t_obs_ns) * 1e-9;
  out.start = observed;
  out.start.p = observed.p + observed.v * lead;
  out.start.a.setZero();
  out.start.t = 0;
  return out;
}

double chunk_consistency_rms(const SentChunk& previous, const SentChunk& next, const ChunkSpec& spec,
                             const YawRule& yaw) {
  const double horizon = static_cast<double>(spec.num_actions) * spec.t_data;
  const double shift = static_cast<double>(next.t_exec_ns - previous.t_exec_ns) * 1e-9;
  if (shift < 0 || shift >= horizon) return -1;
  const auto a = decode_sent(previous, spec, yaw), b = decode_sent(next, spec, yaw);
  double sum = 0;
  int n = 0;
  for (double t = 0; shift + t < horizon - 1e-9; t += spec.t_data, ++n)
    sum += (b.sample(t).kin.p - a.sample(shift + t).kin.p).squaredNorm();
  return n ? std::sqrt(sum / n) : -1;
}

}  // namespace aeroact::trajectory
