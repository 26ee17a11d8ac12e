#include "aeroact/inference/execution.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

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

}  // namespace aeroact::inference
