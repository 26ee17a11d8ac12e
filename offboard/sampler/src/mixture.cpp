#include "aeroact/sampler/mixture.hpp"

#include <cmath>

namespace aeroact::sampler {

MixtureField::MixtureField(std::vector<MixtureComponent> components) : components_(std::move(components)) {
  if (components_.empty()) throw SamplerError("mixture field without components");
  for (size_t k = 0; k < components_.size(); ++k) {
    const auto& c = components_[k];
    if (c.mean.rows() != components_[0].mean.rows() || c.mean.cols() != components_[0].mean.cols())
      throw SamplerError("mixture component " + std::to_string(k) + " has a different shape");
    if (!c.mean.allFinite() || !(c.std >= 0) || !(c.weight > 0) || !std::isfinite(c.weight))
      throw SamplerError("mixture component " + std::to_string(k) +
                         " has a non-finite mean, negative std or weight <= 0");
  }
}

std::vector<double> MixtureField::responsibilities(const Chunk& x, double sigma) const {
  const double dim = static_cast<double>(x.size());
  std::vector<double> logp(components_.size());
  double best = -INFINITY;
  for (size_t k = 0; k < components_.size(); ++k) {
    const auto& c = components_[k];
    const double S = sigma * sigma * c.std * c.std + (1 - sigma) * (1 - sigma);
    logp[k] = std::log(c.weight) - 0.5 * dim * std::log(S) - (x - sigma * c.mean).squaredNorm() / (2 * S);
    best = std::max(best, logp[k]);
  }
  double total = 0;
  for (auto& l : logp) total += (l = std::exp(l - best));
  for (auto& l : logp) l /= total;
  return logp;
}

Chunk MixtureField::velocity(const Chunk& x, double sigma) const {
  const auto r = responsibilities(x, sigma);
  Chunk v = Chunk::Zero(x.rows(), x.cols());
  for (size_t k = 0; k < components_.size(); ++k) {
    const auto& c = components_[k];
    const double S = sigma * sigma * c.std * c.std + (1 - sigma) * (1 - sigma);
    const double ck = (sigma * c.std * c.std - (1 - sigma)) / S;
    v += r[k] * (c.mean + ck * (x - sigma * c.mean));
  }
  return v;
}

Chunk MixtureField::vjp(const Chunk& x, double sigma, const Chunk& e) const {
  // dv/dx = sum_k r_k c_k I + sum_k v_k (grad r_k)^T, grad r_k = r_k (g_k - sum_j r_j g_j),
  // g_k = -(x - sigma mu_k) / S_k.
  const auto r = responsibilities(x, sigma);
  const size_t K = components_.size();
  std::vector<Chunk> g(K);
  std::vector<double> ve(K), ck(K);
  Chunk g_mean = Chunk::Zero(x.rows(), x.cols());
  for (size_t k = 0; k < K; ++k) {
    const auto& c = components_[k];
    const double S = sigma * sigma * c.std * c.std + (1 - sigma) * (1 - sigma);
    ck[k] = (sigma * c.std * c.std - (1 - sigma)) / S;
    g[k] = -(x - sigma * c.mean) / S;
    g_mean += r[k] * g[k];
    ve[k] = (c.mean + ck[k] * (x - sigma * c.mean)).cwiseProduct(e).sum();
  }
  Chunk out = Chunk::Zero(x.rows(), x.cols());
  for (size_t k = 0; k < K; ++k) out += r[k] * ck[k] * e + r[k] * ve[k] * (g[k] - g_mean);
  return out;
}

FlowField MixtureField::field() const {
  FlowField f;
  f.velocity = [this](const Chunk& x, double sigma) { return velocity(x, sigma); };
  f.vjp = [this](const Chunk& x, double sigma, const Chunk& e) { return vjp(x, sigma, e); };
  return f;
}

}  // namespace aeroact::sampler
