#include "aeroact/inference/execution.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "aeroact/time/time.hpp"
#include "aeroact/trajectory/action.hpp"

namespace aeroact::inference {

void LatencyEstimate::add(double latency_s) {
  if (!std::isfinite(latency_s) || latency_s < 0) return;
  samples_.push_back(latency_s);
  while (static_cast<int>(samples_.size()) > std::max(1, s_.window)) samples_.pop_front();
}

double LatencyEstimate::expected() const {
  if (s_.fixed_s > 0) return s_.fixed_s;
  if (samples_.empty()) return s_.initial_s;
  std::vector<double> v(samples_.begin(), samples_.end());
  std::sort(v.begin(), v.end());
  // Linear interpolation between order statistics (numpy's default rule).
  const double r = std::clamp(s_.percentile, 0.0, 100.0) / 100 * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(r));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (r - static_cast<double>(lo)) * (v[hi] - v[lo]) + s_.margin_s;
}

namespace {
trajectory::ChunkReference decode_sent(const SentChunk& c, const trajectory::ChunkSpec& spec,
                                       const trajectory::YawRule& yaw) {
  // As the tracker decodes it: from its start, on the float rows that travelled.
  std::vector<trajectory::Action> actions;
  for (Eigen::Index r = 0; r < c.actions.rows(); ++r) {
    trajectory::Vec9 a;
    for (int d = 0; d < 9; ++d) a[d] = static_cast<double>(static_cast<float>(c.actions(r, d)));
    actions.push_back(trajectory::Action::from_vector(a));
  }
  return trajectory::ChunkReference::chained(actions, c.start, spec, yaw);
}
}  // namespace

double chunk_consistency_rms(const SentChunk& previous, const SentChunk& next, const trajectory::ChunkSpec& spec,
                             const trajectory::YawRule& yaw) {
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

PlannedStart plan_start(int64_t t_obs_ns, const trajectory::Anchor& observed, double expected_latency_s,
                        const std::optional<SentChunk>& previous, const trajectory::ChunkSpec& spec,
                        const trajectory::YawRule& yaw) {
  PlannedStart out;
  out.t_exec_ns = t_obs_ns + time::from_seconds(std::max(0.0, expected_latency_s));
  const double horizon = static_cast<double>(spec.num_actions) * spec.t_data;
  if (previous && previous->t_exec_ns > 0) {
    const double into = static_cast<double>(out.t_exec_ns - previous->t_exec_ns) * 1e-9;
    if (into >= 0 && into < horizon) {
      const auto at = decode_sent(*previous, spec, yaw).sample(into);
      out.start = trajectory::Anchor{0, at.kin.p, at.kin.v, at.kin.a, at.yaw};
      out.shift = static_cast<int>(std::floor(into / spec.t_data + 1e-6));
      return out;
    }
  }
  // No previous plan to continue (the first chunk, or the last one has run out by then): the
  // observed state carried over the lead at constant acceleration (the tracker decodes from its
  // own committed reference anyway; this keeps the plan close to it).
  const double lead = static_cast<double>(out.t_exec_ns - t_obs_ns) * 1e-9;
  out.start = observed;
  out.start.p = observed.p + observed.v * lead + 0.5 * observed.a * lead * lead;
  out.start.v = observed.v + observed.a * lead;
  out.start.t = 0;
  return out;
}

}  // namespace aeroact::inference
