#pragma once
// The exact flow-matching velocity field of an isotropic Gaussian mixture over chunks, under the
// sampler's convention (x_sigma = (1 - sigma) x0 + sigma a, x0 ~ N(0, I)): given component k
// (mean mu_k, per-element std s_k, weight w_k), x_sigma ~ N(sigma mu_k, S_k I) with
// S_k = sigma^2 s_k^2 + (1 - sigma)^2, and
//   v_k(x) = E[a - x0 | x, k] = mu_k + c_k (x - sigma mu_k),  c_k = (sigma s_k^2 - (1 - sigma)) / S_k,
//   v(x)   = sum_k r_k(x) v_k(x),  r_k the posterior responsibilities.
// Its vector-Jacobian product is exact too. With one component of std 0 it is the field that
// carries every sample straight to mu (v = (mu - x) / (1 - sigma)). Used by the analytic tests,
// the built-in models, and as the privileged expert's field over candidate chunks.
#include <vector>

#include "aeroact/sampler/flow.hpp"

namespace aeroact::sampler {

struct MixtureComponent {
  Chunk mean;
  double std = 0;     // per element, >= 0
  double weight = 1;  // > 0, normalised by the mixture
};

class MixtureField {
 public:
  explicit MixtureField(std::vector<MixtureComponent> components);  // throws SamplerError on bad input
  Chunk velocity(const Chunk& x, double sigma) const;
  Chunk vjp(const Chunk& x, double sigma, const Chunk& cotangent) const;
  std::vector<double> responsibilities(const Chunk& x, double sigma) const;
  FlowField field() const;  // bound to this object (which must outlive it)
  const std::vector<MixtureComponent>& components() const { return components_; }

 private:
  std::vector<MixtureComponent> components_;
};

}  // namespace aeroact::sampler
