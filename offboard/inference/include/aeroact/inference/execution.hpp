#pragma once
// The expected end-to-end latency L a chunk is planned for (trajectory/execution.hpp: it starts at
// t_exec = t_obs + L): measured capture -> chunk received onboard latencies (the tracker's
// LatencyReports), a high percentile over a window plus a margin; a fixed value when configured;
// `initial_s` until the first measurement.
#include <cstddef>
#include <deque>

namespace aeroact::inference {

struct LatencySettings {
  double fixed_s = 0;  // > 0: always this
  double percentile = 95;
  double margin_s = 0.01;
  double initial_s = 1.0;
  int window = 50;
};

class LatencyEstimate {
 public:
  explicit LatencyEstimate(LatencySettings s = {}) : s_(s) {}
  void add(double latency_s);  // non-finite or negative values are ignored
  double expected() const;
  size_t count() const { return samples_.size(); }

 private:
  LatencySettings s_;
  std::deque<double> samples_;
};

}  // namespace aeroact::inference
