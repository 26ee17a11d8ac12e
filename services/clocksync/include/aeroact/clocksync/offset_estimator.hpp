#pragma once
// Clock offset and drift between two hosts from NTP-style exchanges. The client stamps t1 (send,
// its clock), the server t2 (receive) and t3 (reply), both on its clock, the client t4 (receive):
//   offset theta = ((t2 - t1) + (t3 - t4)) / 2   (server clock minus client clock)
//   round trip delta = (t4 - t1) - (t3 - t2)
// theta is exact for symmetric paths and off by at most delta / 2 otherwise, so only the quickest
// exchanges are trusted (min-RTT filtering): the window is cut into bins by time, each bin keeps
// its lowest-delay exchange, and a line offset(t) = offset + drift (t - t_ref) is fitted through
// those. The uncertainty is the larger of half the minimum round trip (the asymmetry bound) and
// the fit's residual. An exchange that disagrees with the fit beyond the step threshold plus
// what its own round trip's excess over the quickest can explain (half of it: the asymmetry it
// may carry), with a quick round trip, `step_confirmations` times in a row is a clock step: the
// window restarts from it and the step is reported. (On a 100 ms link with 30 % jitter every
// exchange is within twice the quickest, and asymmetries of 30 ms once voted for steps that
// never happened.) A drift beyond max_drift is noise of a short window, not a clock: clamped.
#include <cstdint>
#include <deque>
#include <optional>

namespace aeroact::clocksync {

struct Exchange {
  int64_t t1_ns = 0, t2_ns = 0, t3_ns = 0, t4_ns = 0;
  double offset_s() const;  // theta
  double delay_s() const;   // delta
};

struct EstimatorSettings {
  double window_s = 30;  // exchanges older than this (client clock) are dropped
  int bins = 8;
  double step_threshold_s = 0.005;  // deviation from the fit that counts towards a step
  int step_confirmations = 3;
  double max_drift = 500e-6;  // crystal clocks drift tens of ppm; NTP slews at most 500 ppm
  int min_samples = 3;        // before the first estimate
};

struct OffsetEstimate {
  bool valid = false;
  double offset_s = 0;       // server minus client, at the client time it was asked for
  double drift = 0;          // d(offset)/dt, dimensionless (1e-6 = 1 ppm)
  double uncertainty_s = 0;  // one-sided bound
  double min_delay_s = 0;    // quickest round trip in the window
  int samples = 0;           // exchanges in the window
};

struct StepReport {
  int64_t at_client_ns = 0;
  double size_s = 0;  // new offset minus the one predicted
};

class OffsetEstimator {
 public:
  explicit OffsetEstimator(EstimatorSettings settings = {});
  // Adds one exchange; returns a step when this exchange confirmed one. Refuses (returns false
  // through `accepted`) exchanges with negative round trips or unordered stamps.
  std::optional<StepReport> add(const Exchange& e, bool* accepted = nullptr);
  OffsetEstimate estimate(int64_t at_client_ns) const;
  // Server time for a client time, and back (with the current estimate; identity without one).
  int64_t to_server(int64_t client_ns) const;
  int steps() const { return steps_; }

 private:
  void refit();
  EstimatorSettings settings_;
  std::deque<Exchange> window_;
  int pending_step_ = 0;
  double pending_step_size_ = 0;
  int steps_ = 0;
  // The fit: offset_ at t_ref_ (client clock), drift_.
  bool fitted_ = false;
  int64_t t_ref_ = 0;
  double offset_ = 0, drift_ = 0, residual_ = 0, min_delay_ = 0;
};

}  // namespace aeroact::clocksync
