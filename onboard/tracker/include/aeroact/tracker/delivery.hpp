#pragma once
// Chunks in flight to the hand-off, for benchmarks and batch evaluation (no transport): each
// arrives a latency after it was computed and is handed to the trajectory manager then. With
// compensation off it is executed as if it had been observed on arrival (its t_obs replaced by
// the arrival time, t_exec cleared) - the baseline latency compensation is measured against.
// Records what the manager accepted or refused (late ones counted apart) and the reference's
// jumps at the switches (peak and mean of |after - before| in p, v, a, j).
#include <deque>
#include <string>

#include "aeroact/tracker/handoff.hpp"

namespace aeroact::tracker {

class DelayedDelivery {
 public:
  void send(double arrival, ChunkInput chunk) { in_flight_.push_back({arrival, std::move(chunk)}); }
  // Hands over every chunk that has arrived by `now`.
  void deliver(double now, TrajectoryManager& manager, bool compensate);
  size_t in_flight() const { return in_flight_.size(); }

  int accepted = 0, refused = 0, late = 0;
  std::string first_refusal;
  uint64_t last_refused_sequence = 0;  // the newest refused chunk (what its LatencyReport says)
  SwitchGap peak, sum;  // of the reference at the accepted switches
  SwitchGap mean() const;

 private:
  struct Pending {
    double arrival;
    ChunkInput chunk;
  };
  std::deque<Pending> in_flight_;
};

}  // namespace aeroact::tracker
