#include "aeroact/model/model.hpp"

namespace aeroact::model {

Chunk ActionModel::vjp(ModelContext&, const Chunk&, double, const Chunk&) {
  throw ModelError("model '" + info().id + "' provides no vector-Jacobian product");
}

sampler::FlowField bind(ActionModel& model, ModelContext& ctx, bool with_vjp) {
  sampler::FlowField f;
  f.velocity = [&model, &ctx](const Chunk& x, double sigma) { return model.velocity(ctx, x, sigma); };
  if (with_vjp)
    f.vjp = [&model, &ctx](const Chunk& x, double sigma, const Chunk& e) { return model.vjp(ctx, x, sigma, e); };
  return f;
}

}  // namespace aeroact::model
