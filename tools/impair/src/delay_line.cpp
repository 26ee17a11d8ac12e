#include "aeroact/impair/delay_line.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace aeroact::impair {

DelayLine::DelayLine(double delay_s, double jitter, uint64_t seed) : delay_s_(delay_s), jitter_(jitter), rng_(seed) {
  if (!(delay_s >= 0) || !std::isfinite(delay_s)) throw std::invalid_argument("delay must be finite and >= 0");
  if (!(jitter >= 0 && jitter <= 1)) throw std::invalid_argument("jitter must be within [0, 1]");
}

void DelayLine::push(uint32_t id, int64_t arrival_ns) {
  const double hold = delay_s_ * (1.0 + jitter_ * uniform_(rng_));
  queue_.push({arrival_ns + static_cast<int64_t>(std::llround(hold * 1e9)), arrival_ns, order_++, id});
}

int64_t DelayLine::next_release_ns() const {
  return queue_.empty() ? -1 : queue_.top().release_ns;
}

std::vector<uint32_t> DelayLine::pop_due(int64_t now_ns) {
  std::vector<uint32_t> due;
  while (!queue_.empty() && queue_.top().release_ns <= now_ns) {
    holds_.push_back(static_cast<double>(now_ns - queue_.top().arrival_ns) * 1e-9);
    due.push_back(queue_.top().id);
    queue_.pop();
  }
  sorted_ = sorted_ && due.empty();
  return due;
}

std::vector<uint32_t> DelayLine::pop_all() {
  std::vector<uint32_t> all;
  while (!queue_.empty()) {
    all.push_back(queue_.top().id);
    queue_.pop();
  }
  // Not counted as holds: they were cut short.
  return all;
}

double DelayLine::hold_quantile(double q) const {
  if (holds_.empty()) return 0;
  if (!sorted_) {
    std::sort(holds_.begin(), holds_.end());
    sorted_ = true;
  }
  const auto i = static_cast<size_t>(std::llround(std::clamp(q, 0.0, 1.0) * static_cast<double>(holds_.size() - 1)));
  return holds_[i];
}

double DelayLine::hold_mean() const {
  return holds_.empty() ? 0 : std::accumulate(holds_.begin(), holds_.end(), 0.0) / static_cast<double>(holds_.size());
}

}  // namespace aeroact::impair
