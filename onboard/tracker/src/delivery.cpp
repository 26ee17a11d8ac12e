#include "aeroact/tracker/delivery.hpp"

#include <algorithm>

namespace aeroact::tracker {

void DelayedDelivery::deliver(double now, TrajectoryManager& manager, bool compensate) {
  while (!in_flight_.empty() && in_flight_.front().arrival <= now + 1e-9) {
    auto c = std::move(in_flight_.front().chunk);
    in_flight_.pop_front();
    if (!compensate) c.t_obs = now, c.t_exec = 0;  // executed from arrival, as if it were fresh
    const auto v = manager.accept(now, c);
    if (v.accepted) {
      ++accepted;
      const auto& g = v.gap;
      peak = {std::max(peak.p, g.p), std::max(peak.v, g.v), std::max(peak.a, g.a), std::max(peak.j, g.j),
              std::max(peak.yaw, g.yaw)};
      sum = {sum.p + g.p, sum.v + g.v, sum.a + g.a, sum.j + g.j, sum.yaw + g.yaw};
    } else {
      ++refused;
      last_refused_sequence = c.sequence;
      late += v.late;
      if (first_refusal.empty()) first_refusal = v.reason;
    }
  }
}

SwitchGap DelayedDelivery::mean() const {
  const double n = std::max(1, accepted);
  return {sum.p / n, sum.v / n, sum.a / n, sum.j / n, sum.yaw / n};
}

}  // namespace aeroact::tracker
