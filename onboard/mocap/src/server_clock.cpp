#include "aeroact/mocap/server_clock.hpp"

#include <algorithm>

namespace aeroact::mocap {

ServerClock::ServerClock(uint64_t frequency_hz, size_t window, int64_t max_rtt_ns)
    : frequency_(frequency_hz), window_(std::max<size_t>(window, 1)), max_rtt_ns_(max_rtt_ns) {}

void ServerClock::set_frequency(uint64_t hz) {
  if (hz != frequency_) reset();
  frequency_ = hz;
}

int64_t ServerClock::ticks_to_ns(uint64_t ticks) const {
  if (frequency_ == 0) return 0;
  // Split so that ticks * 1e9 cannot overflow (a day of a 10 MHz clock is 8.6e11 ticks).
  const uint64_t whole = ticks / frequency_, rest = ticks % frequency_;
  return static_cast<int64_t>(whole * 1'000'000'000ULL + rest * 1'000'000'000ULL / frequency_);
}

bool ServerClock::add_exchange(int64_t sent_ns, int64_t received_ns, uint64_t server_ticks) {
  const int64_t rtt = received_ns - sent_ns;
  if (frequency_ == 0 || rtt < 0 || rtt > max_rtt_ns_) return false;
  const int64_t midpoint = sent_ns + rtt / 2;
  recent_.push_back({midpoint - ticks_to_ns(server_ticks), rtt});
  while (recent_.size() > window_) recent_.pop_front();
  best_ = *std::min_element(recent_.begin(), recent_.end(),
                            [](const Exchange& a, const Exchange& b) { return a.rtt_ns < b.rtt_ns; });
  return true;
}

std::optional<int64_t> ServerClock::to_local_ns(uint64_t ticks) const {
  if (!best_) return std::nullopt;
  return ticks_to_ns(ticks) + best_->offset_ns;
}

std::optional<int64_t> ServerClock::offset_ns() const {
  if (!best_) return std::nullopt;
  return best_->offset_ns;
}

std::optional<int64_t> ServerClock::round_trip_ns() const {
  if (!best_) return std::nullopt;
  return best_->rtt_ns;
}

void ServerClock::reset() {
  recent_.clear();
  best_.reset();
}

}  // namespace aeroact::mocap
