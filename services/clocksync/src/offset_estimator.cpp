#include "aeroact/clocksync/offset_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace aeroact::clocksync {

double Exchange::offset_s() const {
  return (static_cast<double>(t2_ns - t1_ns) + static_cast<double>(t3_ns - t4_ns)) * 0.5e-9;
}

double Exchange::delay_s() const {
  return (static_cast<double>(t4_ns - t1_ns) - static_cast<double>(t3_ns - t2_ns)) * 1e-9;
}

OffsetEstimator::OffsetEstimator(EstimatorSettings settings) : settings_(settings) {}

std::optional<StepReport> OffsetEstimator::add(const Exchange& e, bool* accepted) {
  const bool ok = e.t4_ns >= e.t1_ns && e.t3_ns >= e.t2_ns && e.delay_s() >= 0;
  if (accepted) *accepted = ok;
  if (!ok) return std::nullopt;
  std::optional<StepReport> step;
  if (fitted_ && static_cast<int>(window_.size()) >= settings_.min_samples) {
    const double predicted = offset_ + drift_ * static_cast<double>(e.t1_ns - t_ref_) * 1e-9;
    const double deviation = e.offset_s() - predicted;
    // Only quick exchanges vote: a slow one is off by its asymmetry, not by a step.
    const bool quick = e.delay_s() <= 2 * min_delay_ + 1e-4;
    const double asymmetry = 0.5 * std::max(0.0, e.delay_s() - min_delay_);
    if (quick && std::abs(deviation) > settings_.step_threshold_s + residual_ + asymmetry) {
      pending_step_size_ = deviation;
      if (++pending_step_ >= settings_.step_confirmations) {
        step = StepReport{e.t4_ns, pending_step_size_};
        ++steps_;
        window_.clear();  // the old exchanges describe the clock before the step
        pending_step_ = 0;
        fitted_ = false;
      } else {
        return std::nullopt;  // held back until confirmed (or contradicted)
      }
    } else if (quick) {
      pending_step_ = 0;
    }
  }
  window_.push_back(e);
  while (!window_.empty() && static_cast<double>(e.t4_ns - window_.front().t4_ns) * 1e-9 > settings_.window_s)
    window_.pop_front();
  refit();
  return step;
}

void OffsetEstimator::refit() {
  if (static_cast<int>(window_.size()) < settings_.min_samples) {
    fitted_ = false;
    return;
  }
  // The lowest-delay exchange of each time bin.
  const int64_t t0 = window_.front().t1_ns, t1 = window_.back().t1_ns;
  const double span = std::max(1.0, static_cast<double>(t1 - t0));
  std::vector<const Exchange*> best(static_cast<size_t>(settings_.bins), nullptr);
  min_delay_ = INFINITY;
  for (const auto& e : window_) {
    const auto b = std::min<size_t>(static_cast<size_t>(settings_.bins) - 1,
                                    static_cast<size_t>(static_cast<double>(e.t1_ns - t0) / span * settings_.bins));
    if (!best[b] || e.delay_s() < best[b]->delay_s()) best[b] = &e;
    min_delay_ = std::min(min_delay_, e.delay_s());
  }
  std::vector<std::pair<double, double>> pts;  // (client time - ref, offset)
  t_ref_ = t1;
  for (const auto* e : best)
    if (e) pts.emplace_back(static_cast<double>(e->t1_ns - t_ref_) * 1e-9, e->offset_s());
  double mx = 0, my = 0;
  for (const auto& [x, y] : pts) mx += x, my += y;
  mx /= static_cast<double>(pts.size()), my /= static_cast<double>(pts.size());
  double sxx = 0, sxy = 0;
  for (const auto& [x, y] : pts) sxx += (x - mx) * (x - mx), sxy += (x - mx) * (y - my);
  // Drift needs a time base: with all points at (nearly) one instant it stays 0.
  drift_ = pts.size() >= 2 && sxx > 1.0 ? std::clamp(sxy / sxx, -settings_.max_drift, settings_.max_drift) : 0.0;
  offset_ = my - drift_ * mx;
  double r2 = 0;
  for (const auto& [x, y] : pts) r2 += std::pow(y - (offset_ + drift_ * x), 2);
  residual_ = pts.size() > 2 ? std::sqrt(r2 / static_cast<double>(pts.size() - 2)) : 0.0;
  fitted_ = true;
}

OffsetEstimate OffsetEstimator::estimate(int64_t at_client_ns) const {
  OffsetEstimate est;
  est.samples = static_cast<int>(window_.size());
  if (!fitted_) return est;
  est.valid = true;
  est.drift = drift_;
  est.offset_s = offset_ + drift_ * static_cast<double>(at_client_ns - t_ref_) * 1e-9;
  est.min_delay_s = min_delay_;
  est.uncertainty_s = std::max(0.5 * min_delay_, 2 * residual_);
  return est;
}

int64_t OffsetEstimator::to_server(int64_t client_ns) const {
  const auto e = estimate(client_ns);
  return e.valid ? client_ns + static_cast<int64_t>(std::llround(e.offset_s * 1e9)) : client_ns;
}

}  // namespace aeroact::clocksync
