#include "aeroact/model/model.hpp"

namespace aeroact::model {

Chunk ActionModel::vjp(ModelContext&, const Chunk&, double, const Chunk&) {
  throw ModelError("model '" + info().id + "' provides no vector-Jacobian product");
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

}  // namespace aeroact::model
