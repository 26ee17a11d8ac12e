#include "aeroact/tracker/delivery.hpp"

#include <algorithm>

namespace aeroact::tracker {

void DelayedDelivery::deliver(double now, TrajectoryManager& manager, bool compensate) {
  while (!in_flight_.empty() && in_flight_.front().arrival <= now + 1e-9) {
    auto c = std::move(in_flight_.front().chunk);
    in_flight_.pop_front();
    if (!compensate) c.t_obs = now;  // executed from arrival, as if it were fresh
    const auto before = manager.sample(now);
    const auto v = manager.accept(now, c);
    if (v.accepted) {
      ++accepted;
      const auto after = manager.sample(now);
      peak_accel_jump = std::max(peak_accel_jump, (after.a - before.a).norm());
      peak_jerk_jump = std::max(peak_jerk_jump, (after.j - before.j).norm());
    } else {
      ++refused;
      if (first_refusal.empty()) first_refusal = v.reason;
    }
  }
}

}  // namespace aeroact::tracker
