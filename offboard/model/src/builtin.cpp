#include "aeroact/model/builtin.hpp"

#include "aeroact/trajectory/frames.hpp"
#include "aeroact/trajectory/quintic.hpp"

namespace aeroact::model {
namespace {

struct TargetContext : ModelContext {
  explicit TargetContext(Chunk t) : field({{std::move(t), 0.0, 1.0}}) {}
  sampler::MixtureField field;
};

struct EmptyContext : ModelContext {};

}  // namespace

ModelInfo HoverModel::info() {
  ModelInfo i;
  i.id = "hover-builtin";
  i.supports_vjp = true;
  i.num_actions = static_cast<int>(spec_.num_actions);
  return i;
}

trajectory::Anchor planning_start(const observation::Observation& obs) {
  if (obs.plan.valid) return {0, obs.plan.position, obs.plan.velocity, obs.plan.acceleration, obs.plan.yaw};
  const auto& s = obs.state;
  return {0, s.position, s.velocity, s.acceleration, trajectory::heading_of(s.orientation.toRotationMatrix())};
}

Chunk brake_to_hover(const trajectory::Anchor& start, const trajectory::ChunkSpec& spec, const trajectory::YawRule& yaw,
                     double T) {
  const trajectory::Vec3 p0 = start.p, v0 = start.v, a0 = start.a;
  const auto brake = trajectory::Quintic3D::from_boundary(p0, v0, a0, p0 + 0.5 * T * v0, trajectory::Vec3::Zero(),
                                                          trajectory::Vec3::Zero(), T);
  const auto actions = trajectory::encode_chunk(
      [&](double t) {
        trajectory::TrajectoryPoint q;
        const auto k = brake.sample(std::min(t, T));
        q.p = k.p;
        if (t < T) q.v = k.v, q.a = k.a;
        return q;
      },
      start, spec, yaw);
  return chunk_from_rows(trajectory::actions_to_rows(actions));
}

Chunk HoverModel::target(const observation::Observation& obs) const {
  return brake_to_hover(planning_start(obs), spec_, yaw_, brake_time_s_);
}

std::unique_ptr<ModelContext> HoverModel::encode(const observation::Observation& obs) {
  return std::make_unique<TargetContext>(target(obs));
}

Chunk HoverModel::velocity(ModelContext& ctx, const Chunk& x, double sigma) {
  return static_cast<TargetContext&>(ctx).field.velocity(x, sigma);
}

Chunk HoverModel::vjp(ModelContext& ctx, const Chunk& x, double sigma, const Chunk& e) {
  return static_cast<TargetContext&>(ctx).field.vjp(x, sigma, e);
}

ModelInfo MixtureModel::info() {
  ModelInfo i;
  i.id = id_;
  i.supports_vjp = true;
  i.num_actions = static_cast<int>(field_.components().front().mean.rows());
  i.action_dim = static_cast<int>(field_.components().front().mean.cols());
  return i;
}

std::unique_ptr<ModelContext> MixtureModel::encode(const observation::Observation&) {
  return std::make_unique<EmptyContext>();
}

}  // namespace aeroact::model
