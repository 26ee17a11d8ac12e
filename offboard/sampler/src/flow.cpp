#include "aeroact/sampler/flow.hpp"

#include <algorithm>
#include <cmath>

namespace aeroact::sampler {
namespace {

void check_field_output(const Chunk& out, const Chunk& x, const char* what, double sigma) {
  if (out.rows() != x.rows() || out.cols() != x.cols())
    throw SamplerError(std::string(what) + " at sigma " + std::to_string(sigma) + " has shape " +
                       std::to_string(out.rows()) + "x" + std::to_string(out.cols()) + ", expected " +
                       std::to_string(x.rows()) + "x" + std::to_string(x.cols()));
  if (!out.allFinite()) {
    Eigen::Index r = 0, c = 0;
    for (r = 0; r < out.rows(); ++r) {
      for (c = 0; c < out.cols(); ++c)
        if (!std::isfinite(out(r, c))) break;
      if (c < out.cols()) break;
    }
    throw SamplerError(std::string(what) + " at sigma " + std::to_string(sigma) + " is not finite (action " +
                       std::to_string(r) + ", dimension " + std::to_string(c) + ")");
  }
}

}  // namespace

const char* to_string(GuidanceMode m) {
  switch (m) {
    case GuidanceMode::None:
      return "none";
    case GuidanceMode::Self:
      return "self";
    case GuidanceMode::Rtc:
      return "rtc";
    case GuidanceMode::RtcHard:
      return "rtc_hard";
  }
  return "?";
}

bool parse_guidance(const std::string& text, GuidanceMode& out) {
  for (auto m : {GuidanceMode::None, GuidanceMode::Self, GuidanceMode::Rtc, GuidanceMode::RtcHard})
    if (text == to_string(m)) {
      out = m;
      return true;
    }
  return false;
}

Overlap self_guidance_overlap(double t_infer, double t_interval, double t_data, int num_actions) {
  Overlap o;
  if (!(t_data > 0) || !(t_infer >= 0) || !(t_interval >= 0)) return o;
  // A small epsilon so that 0.3 / 0.1 counts as 3, not 2.9999.
  o.executed = static_cast<int>(std::floor(t_interval / t_data + 1e-9));
  o.prefix = static_cast<int>(std::floor(t_infer / t_data + 1e-9));
  if (o.executed >= num_actions) return {0, o.executed};
  o.prefix = std::clamp(o.prefix, 0, num_actions - o.executed);
  return o;
}

Overlap rtc_overlap(double t_infer, double t_interval, double t_data, int num_actions) {
  Overlap o;
  if (!(t_data > 0) || !(t_infer >= 0) || !(t_interval >= 0)) return o;
  o.executed = static_cast<int>(std::lround(t_interval / t_data));
  o.prefix = static_cast<int>(std::ceil(t_infer / t_data - 1e-9));
  if (o.executed >= num_actions) return {0, o.executed};
  o.prefix = std::clamp(o.prefix, 0, std::min(o.executed, num_actions - o.executed));
  return o;
}

Overlap planned_overlap(GuidanceMode mode, double t_infer, int shift, double t_data, int num_actions, int max_prefix) {
  Overlap o;
  if (mode == GuidanceMode::None || !(t_data > 0) || !(t_infer >= 0) || shift < 0 || shift >= num_actions) return o;
  o.executed = shift;
  const bool rtc = mode == GuidanceMode::Rtc || mode == GuidanceMode::RtcHard;
  o.prefix = rtc ? static_cast<int>(std::ceil(t_infer / t_data - 1e-9))
                 : static_cast<int>(std::floor(t_infer / t_data + 1e-9));
  if (max_prefix > 0) o.prefix = std::min(o.prefix, max_prefix);
  o.prefix = std::clamp(o.prefix, 0, num_actions - shift);
  if (rtc) o.prefix = std::clamp(o.prefix, std::min(1, shift), std::min(shift, num_actions - shift));
  return o;
}

Eigen::VectorXd rtc_mask(int num_actions, const Overlap& overlap) {
  const int H = num_actions, d = overlap.prefix, s = overlap.executed;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(H);
  for (int i = 0; i < H; ++i) {
    if (i < d) {
      w[i] = 1;
    } else if (i < H - s) {
      const double c = static_cast<double>(H - s - i) / static_cast<double>(H - s - d + 1);
      w[i] = c * (std::exp(c) - 1) / (std::exp(1.0) - 1);
    }
  }
  return w;
}

double rtc_weight(double sigma, double beta) {
  if (sigma <= 0) return beta;
  if (sigma >= 1) return 0;
  const double one = 1 - sigma;
  return std::min(beta, one / sigma * (sigma * sigma + one * one) / (one * one));
}

Chunk gaussian_noise(int rows, int cols, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Chunk x(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) x(r, c) = n(rng);
  return x;
}

namespace {

// One sample of a lock-step batch: its guidance resolved once, its state between steps.
struct Lane {
  Chunk x0, x, target;
  GuidanceMode mode = GuidanceMode::None;
  int d = 0;
  Eigen::VectorXd mask;
  SampleResult result;
  bool hard_prefix() const { return mode == GuidanceMode::Self || mode == GuidanceMode::RtcHard; }
  bool rtc() const { return mode == GuidanceMode::Rtc || mode == GuidanceMode::RtcHard; }
};

// The checks of `sample` for one item (throws SamplerError naming the problem).
Lane make_lane(const BatchItem& item, bool has_vjp) {
  const Chunk& x0 = item.x0;
  const Guidance& guidance = item.guidance;
  const int H = static_cast<int>(x0.rows());
  Lane l;
  GuidanceMode mode = guidance.mode;
  if (guidance.previous == nullptr) mode = GuidanceMode::None;
  if (mode != GuidanceMode::None) {
    const Chunk& prev = *guidance.previous;
    if (prev.rows() != x0.rows() || prev.cols() != x0.cols())
      throw SamplerError("previous chunk has shape " + std::to_string(prev.rows()) + "x" + std::to_string(prev.cols()) +
                         ", expected " + std::to_string(x0.rows()) + "x" + std::to_string(x0.cols()));
    if (!prev.allFinite()) throw SamplerError("previous chunk is not finite");
    if (guidance.overlap.executed >= H || guidance.overlap.prefix <= 0) mode = GuidanceMode::None;
  }
  if (mode == GuidanceMode::Rtc && !has_vjp)
    throw SamplerError("guidance rtc needs the model's vector-Jacobian product; use rtc_hard for models without one");
  l.mode = l.result.applied = mode;
  l.d = l.result.guided_prefix = mode == GuidanceMode::None ? 0 : guidance.overlap.prefix;
  const int s = guidance.overlap.executed;
  // Target rows: the previous chunk shifted by the executed actions (rows past its end unused).
  l.target = Chunk::Zero(x0.rows(), x0.cols());
  if (mode != GuidanceMode::None)
    for (int i = 0; i + s < H; ++i) l.target.row(i) = guidance.previous->row(i + s);
  if (l.rtc()) l.mask = rtc_mask(H, guidance.overlap);
  l.x0 = l.x = x0;
  return l;
}

}  // namespace

std::vector<BatchResult> sample_batch(const BatchFlowField& field, const std::vector<BatchItem>& items,
                                      const SamplerSettings& settings) {
  if (settings.steps < 1) throw SamplerError("sampler steps must be at least 1, got " + std::to_string(settings.steps));
  if (!field.velocity) throw SamplerError("no velocity field");
  std::vector<BatchResult> out(items.size());
  std::vector<Lane> lanes(items.size());
  std::vector<size_t> live;  // lanes still sampling (a failed one drops out, the others go on)
  for (size_t i = 0; i < items.size(); ++i) {
    try {
      lanes[i] = make_lane(items[i], static_cast<bool>(field.vjp));
      live.push_back(i);
    } catch (const SamplerError& e) {
      out[i].error = e.what();
    }
  }
  auto fail = [&](size_t lane, const SamplerError& e) {
    out[lane].error = e.what();
    live.erase(std::find(live.begin(), live.end(), lane));
  };
  const double step = 1.0 / settings.steps;
  for (int k = 0; k < settings.steps && !live.empty(); ++k) {
    const double sigma = k * step;
    std::vector<Chunk> xs;
    for (size_t i : live) xs.push_back(lanes[i].x);
    const std::vector<Chunk> vs = field.velocity(live, xs, sigma);  // one call for the whole batch
    if (vs.size() != xs.size())
      throw SamplerError("the batched velocity returned " + std::to_string(vs.size()) + " chunks for " +
                         std::to_string(xs.size()));
    std::vector<Chunk> v(items.size());
    for (size_t j = 0, n = live.size(); j < n; ++j) v[live[j]] = vs[j];
    for (size_t i : std::vector<size_t>(live)) {
      ++lanes[i].result.field_evaluations;
      try {
        check_field_output(v[i], lanes[i].x, "velocity", sigma);
      } catch (const SamplerError& e) {
        fail(i, e);
      }
    }
    // RTC: the guidance error of every lane that needs the model's VJP, in one call too.
    std::vector<Chunk> errors(items.size());
    std::vector<size_t> with_vjp;
    std::vector<Chunk> vjp_x, vjp_e;
    for (size_t i : live) {
      Lane& l = lanes[i];
      if (!l.rtc()) continue;
      const Chunk estimate = l.x + (1 - sigma) * v[i];  // one-step estimate of the clean chunk
      errors[i] = l.mask.asDiagonal() * (l.target - estimate);
      if (l.mode == GuidanceMode::Rtc) with_vjp.push_back(i), vjp_x.push_back(l.x), vjp_e.push_back(errors[i]);
    }
    std::vector<Chunk> jts(items.size());
    if (!with_vjp.empty()) {
      const std::vector<Chunk> j = field.vjp(with_vjp, vjp_x, sigma, vjp_e);
      if (j.size() != with_vjp.size())
        throw SamplerError("the batched vjp returned " + std::to_string(j.size()) + " chunks for " +
                           std::to_string(with_vjp.size()));
      for (size_t n = 0; n < with_vjp.size(); ++n) jts[with_vjp[n]] = j[n];
    }
    for (size_t i : std::vector<size_t>(live)) {
      Lane& l = lanes[i];
      Chunk vi = v[i];
      if (l.rtc()) {
        Chunk g = errors[i];
        if (l.mode == GuidanceMode::Rtc) {
          ++l.result.vjp_evaluations;
          try {
            check_field_output(jts[i], l.x, "vjp", sigma);
          } catch (const SamplerError& e) {
            fail(i, e);
            continue;
          }
          g += (1 - sigma) * jts[i];
        }
        vi += rtc_weight(sigma, settings.rtc_beta) * g;
      }
      if (l.hard_prefix())
        for (int r = 0; r < l.d; ++r) vi.row(r) = l.target.row(r) - l.x0.row(r);  // straight to the previous suffix
      l.x += step * vi;
    }
  }
  for (size_t i : live) {
    Lane& l = lanes[i];
    if (l.hard_prefix())
      for (int r = 0; r < l.d; ++r) l.x.row(r) = l.target.row(r);  // exact (Euler on a straight line, up to rounding)
    l.result.chunk = std::move(l.x);
    out[i].result = std::move(l.result);
  }
  return out;
}

SampleResult sample(const FlowField& field, const Chunk& x0, const Guidance& guidance,
                    const SamplerSettings& settings) {
  if (!field.velocity) throw SamplerError("no velocity field");
  BatchFlowField batch;
  batch.velocity = [&field](const BatchFlowField::Items&, const std::vector<Chunk>& xs, double sigma) {
    std::vector<Chunk> v;
    for (const auto& x : xs) v.push_back(field.velocity(x, sigma));
    return v;
  };
  if (field.vjp)
    batch.vjp = [&field](const BatchFlowField::Items&, const std::vector<Chunk>& xs, double sigma,
                         const std::vector<Chunk>& es) {
      std::vector<Chunk> j;
      for (size_t i = 0; i < xs.size(); ++i) j.push_back(field.vjp(xs[i], sigma, es[i]));
      return j;
    };
  auto r = sample_batch(batch, {BatchItem{x0, guidance}}, settings);
  if (!r[0].error.empty()) throw SamplerError(r[0].error);
  return std::move(r[0].result);
}

}  // namespace aeroact::sampler
