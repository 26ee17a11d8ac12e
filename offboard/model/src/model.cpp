#include "aeroact/model/model.hpp"

namespace aeroact::model {

Chunk ActionModel::vjp(ModelContext&, const Chunk&, double, const Chunk&) {
  throw ModelError("model '" + info().id + "' provides no vector-Jacobian product");
}

std::vector<std::unique_ptr<ModelContext>> ActionModel::encode_batch(const std::vector<observation::Observation>& obs) {
  std::vector<std::unique_ptr<ModelContext>> out;
  for (const auto& o : obs) out.push_back(encode(o));
  return out;
}

std::vector<Chunk> ActionModel::velocity_batch(const std::vector<ModelContext*>& ctxs, const std::vector<Chunk>& xs,
                                               double sigma) {
  if (ctxs.size() != xs.size()) throw ModelError("velocity_batch: contexts and samples differ in number");
  std::vector<Chunk> out;
  for (size_t i = 0; i < xs.size(); ++i) out.push_back(velocity(*ctxs[i], xs[i], sigma));
  return out;
}

std::vector<Chunk> ActionModel::vjp_batch(const std::vector<ModelContext*>& ctxs, const std::vector<Chunk>& xs,
                                          double sigma, const std::vector<Chunk>& cotangents) {
  if (ctxs.size() != xs.size() || xs.size() != cotangents.size())
    throw ModelError("vjp_batch: contexts, samples and cotangents differ in number");
  std::vector<Chunk> out;
  for (size_t i = 0; i < xs.size(); ++i) out.push_back(vjp(*ctxs[i], xs[i], sigma, cotangents[i]));
  return out;
}

Chunk chunk_from_rows(const std::vector<float>& rows, int action_dim) {
  Chunk c(static_cast<Eigen::Index>(rows.size()) / action_dim, action_dim);
  for (Eigen::Index r = 0; r < c.rows(); ++r)
    for (Eigen::Index k = 0; k < c.cols(); ++k) c(r, k) = rows[static_cast<size_t>(r * c.cols() + k)];
  return c;
}

std::vector<float> rows_of(const Chunk& chunk) {
  std::vector<float> rows(static_cast<size_t>(chunk.size()));
  for (Eigen::Index r = 0; r < chunk.rows(); ++r)
    for (Eigen::Index k = 0; k < chunk.cols(); ++k)
      rows[static_cast<size_t>(r * chunk.cols() + k)] = static_cast<float>(chunk(r, k));
  return rows;
}

sampler::FlowField bind(ActionModel& model, ModelContext& ctx, bool with_vjp) {
  sampler::FlowField f;
  f.velocity = [&model, &ctx](const Chunk& x, double sigma) { return model.velocity(ctx, x, sigma); };
  if (with_vjp)
    f.vjp = [&model, &ctx](const Chunk& x, double sigma, const Chunk& e) { return model.vjp(ctx, x, sigma, e); };
  return f;
}

sampler::BatchFlowField bind_batch(ActionModel& model, std::vector<ModelContext*> ctxs, bool with_vjp) {
  auto pick = [ctxs](const sampler::BatchFlowField::Items& items) {
    std::vector<ModelContext*> out;
    for (size_t i : items) out.push_back(ctxs.at(i));
    return out;
  };
  sampler::BatchFlowField f;
  f.velocity = [&model, pick](const sampler::BatchFlowField::Items& items, const std::vector<Chunk>& xs, double sigma) {
    return model.velocity_batch(pick(items), xs, sigma);
  };
  if (with_vjp)
    f.vjp = [&model, pick](const sampler::BatchFlowField::Items& items, const std::vector<Chunk>& xs, double sigma,
                           const std::vector<Chunk>& es) { return model.vjp_batch(pick(items), xs, sigma, es); };
  return f;
}

}  // namespace aeroact::model
