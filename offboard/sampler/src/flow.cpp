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

SampleResult sample(const FlowField& field, const Chunk& x0, const Guidance& guidance,
                    const SamplerSettings& settings) {
  if (settings.steps < 1) throw SamplerError("sampler steps must be at least 1, got " + std::to_string(settings.steps));
  if (!field.velocity) throw SamplerError("no velocity field");
  const int H = static_cast<int>(x0.rows());
  SampleResult r;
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
  if (mode == GuidanceMode::Rtc && !field.vjp)
    throw SamplerError("guidance rtc needs the model's vector-Jacobian product; use rtc_hard for models without one");
  r.applied = mode;

  const int d = mode == GuidanceMode::None ? 0 : guidance.overlap.prefix;
  const int s = guidance.overlap.executed;
  // Target rows: the previous chunk shifted by the executed actions (rows past its end unused).
  Chunk target = Chunk::Zero(x0.rows(), x0.cols());
  if (mode != GuidanceMode::None)
    for (int i = 0; i + s < H; ++i) target.row(i) = guidance.previous->row(i + s);
  const bool hard_prefix = mode == GuidanceMode::Self || mode == GuidanceMode::RtcHard;
  const Eigen::VectorXd mask =
      (mode == GuidanceMode::Rtc || mode == GuidanceMode::RtcHard) ? rtc_mask(H, guidance.overlap) : Eigen::VectorXd();
  r.guided_prefix = d;

  Chunk x = x0;
  const double step = 1.0 / settings.steps;
  for (int i = 0; i < settings.steps; ++i) {
    const double sigma = i * step;
    Chunk v = field.velocity(x, sigma);
    ++r.field_evaluations;
    check_field_output(v, x, "velocity", sigma);
    if (mode == GuidanceMode::Rtc || mode == GuidanceMode::RtcHard) {
      const Chunk estimate = x + (1 - sigma) * v;  // one-step estimate of the clean chunk
      const Chunk error = mask.asDiagonal() * (target - estimate);
      Chunk g = error;
      if (mode == GuidanceMode::Rtc) {
        const Chunk jt = field.vjp(x, sigma, error);
        ++r.vjp_evaluations;
        check_field_output(jt, x, "vjp", sigma);
        g += (1 - sigma) * jt;
      }
      v += rtc_weight(sigma, settings.rtc_beta) * g;
    }
    if (hard_prefix)
      for (int k = 0; k < d; ++k) v.row(k) = target.row(k) - x0.row(k);  // straight to the previous suffix
    x += step * v;
  }
  if (hard_prefix)
    for (int k = 0; k < d; ++k) x.row(k) = target.row(k);  // exact (Euler on a straight line, up to rounding)
  r.chunk = std::move(x);
  return r;
}

}  // namespace aeroact::sampler
