#pragma once
// The flow-matching sampler the inference service owns (models only provide a velocity field).
//
// Time convention (the one place it is defined): sigma = 0 is noise, sigma = 1 is data, the
// interpolant is x_sigma = (1 - sigma) x0 + sigma a with x0 ~ N(0, I), and the model's velocity
// v(x, sigma) estimates E[a - x0 | x_sigma]. Euler steps on the uniform grid sigma_i = i / steps:
//   x_{i} = x_{i-1} + (sigma_i - sigma_{i-1}) v(x_{i-1}, sigma_{i-1}).
// This is the paper's convention (a^1 is the clean chunk, delta t = sigma_i - sigma_{i-1}); openpi
// uses the opposite one (t = 1 noise), Kinetix RTC this one.
//
// Guidance over overlapping chunks (p x 9, one row per action):
//   none  - every row from the model;
//   self  - the paper's self-guidance: rows 0..d-1 (d = floor(t_infer / t_data)) are driven by the
//           previous chunk's clean rows s..s+d-1 (s = floor(t_interval / t_data)), the rest by the
//           model (which sees the guided prefix). The paper writes the prefix velocity as the clean
//           suffix itself, which reaches it exactly from a zero start; we start the prefix from the
//           sample's noise like every other row, so its velocity is the straight-line one y - x0
//           (equal to (y - x_sigma) / (1 - sigma) on the path): the prefix ends at y exactly and
//           passes through the usual interpolant on the way;
//   rtc   - real-time chunking (Black et al. 2025): soft-masked guided inpainting toward the
//           previous chunk shifted by s, with the model's vector-Jacobian product;
//   rtc_hard - the same without a VJP: rows 0..d-1 as in `self` (hard prefix), the soft-mask rows
//           guided with the identity in place of the model's Jacobian.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace aeroact::sampler {

using Chunk = Eigen::MatrixXd;  // rows: actions, columns: action dimensions

class SamplerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A velocity field bound to one observation's context. vjp (optional) returns (dv/dx)^T e.
struct FlowField {
  std::function<Chunk(const Chunk& x, double sigma)> velocity;
  std::function<Chunk(const Chunk& x, double sigma, const Chunk& cotangent)> vjp;  // empty: none
};

enum class GuidanceMode { None, Self, Rtc, RtcHard };
const char* to_string(GuidanceMode m);
bool parse_guidance(const std::string& text, GuidanceMode& out);

// The overlap between the previous chunk and the new one, in actions.
struct Overlap {
  int prefix = 0;    // d: rows of the new chunk that are guided
  int executed = 0;  // s: rows of the previous chunk already executed at the new chunk's t_obs
};

// The paper's index arithmetic: d = floor(t_infer / t_data), s = floor(t_interval / t_data),
// clipped so that s + d <= p (no guidance once the previous chunk has run out).
Overlap self_guidance_overlap(double t_infer, double t_interval, double t_data, int num_actions);
// RTC's: d = ceil(t_infer / t_data) delayed actions, s = round(t_interval / t_data) executed,
// with d <= s <= p - d (RTC's bound; d is lowered to fit when s is small).
Overlap rtc_overlap(double t_infer, double t_interval, double t_data, int num_actions);
// Planned chunks (the new one starts where the previous plan is at t_exec, execution.hpp):
// s = shift, the whole actions of the previous chunk started by then; d from t_infer as above
// (floor for self, ceil for RTC), at most max_prefix (0: no cap): the latency is absorbed by
// t_exec already, so the guided rows only keep consecutive chunks consistent. RTC keeps
// 1 <= d <= s; s + d <= p always.
Overlap planned_overlap(GuidanceMode mode, double t_infer, int shift, double t_data, int num_actions, int max_prefix);
// RTC soft mask: 1 for i < d; for d <= i < p - s, c = (p - s - i) / (p - s - d + 1) and
// W_i = c (e^c - 1) / (e - 1); 0 for i >= p - s.
Eigen::VectorXd rtc_mask(int num_actions, const Overlap& overlap);
// RTC guidance weight at sigma: min(beta, (1 - sigma) / sigma * (sigma^2 + (1 - sigma)^2) / (1 - sigma)^2).
double rtc_weight(double sigma, double beta);

struct SamplerSettings {
  int steps = 4;
  double rtc_beta = 5.0;
};

struct Guidance {
  GuidanceMode mode = GuidanceMode::None;
  const Chunk* previous = nullptr;  // clean previous chunk (same shape); nullptr: no guidance
  Overlap overlap;
};

struct SampleResult {
  Chunk chunk;
  int guided_prefix = 0;                      // rows fixed by the previous chunk (self / rtc_hard), or RTC's d
  GuidanceMode applied = GuidanceMode::None;  // None when there was nothing to guide with
  int field_evaluations = 0, vjp_evaluations = 0;
};

// Runs the Euler loop from x0 (the initial noise, rows x columns of the chunk). Throws SamplerError
// when the field returns the wrong shape or non-finite values, or RTC is asked without a VJP.
SampleResult sample(const FlowField& field, const Chunk& x0, const Guidance& guidance, const SamplerSettings& settings);

// Several samples in lock step (e.g. one per vehicle whose inference slots coincide): every
// Euler step evaluates all of them with one call of the batched field, so a model that batches
// (a GPU) answers a fleet in about the time of one vehicle. The same arithmetic as `sample`,
// item by item; a failing item (bad guidance input, non-finite or mis-shaped output) is dropped
// with its reason while the others go on. A field that throws fails the whole batch.
// `items` names the samples evaluated (their positions in the batch): those still running, and
// for vjp those guided by RTC.
struct BatchFlowField {
  using Items = std::vector<size_t>;
  std::function<std::vector<Chunk>(const Items& items, const std::vector<Chunk>& xs, double sigma)> velocity;
  std::function<std::vector<Chunk>(const Items& items, const std::vector<Chunk>& xs, double sigma,
                                   const std::vector<Chunk>& cotangents)>
      vjp;  // empty: none
};
struct BatchItem {
  Chunk x0;
  Guidance guidance;
};
struct BatchResult {
  SampleResult result;
  std::string error;  // non-empty: this item failed, with why
};
std::vector<BatchResult> sample_batch(const BatchFlowField& field, const std::vector<BatchItem>& items,
                                      const SamplerSettings& settings);

// Standard normal noise of the given shape.
Chunk gaussian_noise(int rows, int cols, std::mt19937_64& rng);

}  // namespace aeroact::sampler
