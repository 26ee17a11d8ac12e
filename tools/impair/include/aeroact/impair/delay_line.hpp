#pragma once
// A one-way link delay with jitter, as netem's `delay D J` with a uniform distribution: each
// packet is held delay x (1 + u), u uniform in [-jitter, +jitter], and leaves at its own release
// time (a short hold may overtake a long one, as on netem). The NFQUEUE program
// (aeroact-link-impair) feeds it packet ids and gives each its verdict when it is due.
#include <cstdint>
#include <queue>
#include <random>
#include <vector>

namespace aeroact::impair {

class DelayLine {
 public:
  DelayLine(double delay_s, double jitter, uint64_t seed);

  void push(uint32_t id, int64_t arrival_ns);
  // The earliest release time held, or -1 when empty.
  int64_t next_release_ns() const;
  // Ids due at `now_ns`, in release order; each one's hold is recorded.
  std::vector<uint32_t> pop_due(int64_t now_ns);
  // Every id still held (shutting down: nothing is lost), in release order.
  std::vector<uint32_t> pop_all();
  size_t held() const { return queue_.size(); }

  // The holds given so far (s), sorted on demand.
  size_t released() const { return holds_.size(); }
  double hold_quantile(double q) const;  // 0 <= q <= 1; 0 when nothing was released
  double hold_mean() const;

 private:
  struct Packet {
    int64_t release_ns, arrival_ns;
    uint64_t order;  // ties leave in arrival order
    uint32_t id;
    bool operator>(const Packet& o) const {
      return release_ns != o.release_ns ? release_ns > o.release_ns : order > o.order;
    }
  };
  double delay_s_, jitter_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{-1.0, 1.0};
  std::priority_queue<Packet, std::vector<Packet>, std::greater<Packet>> queue_;
  uint64_t order_ = 0;
  mutable std::vector<double> holds_;
  mutable bool sorted_ = true;
};

}  // namespace aeroact::impair
