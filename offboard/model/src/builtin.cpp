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

Chunk brake_to_hover(const observation::VehicleState& s, const trajectory::ChunkSpec& spec, double T) {
  const trajectory::Vec3 p0 = s.position, v0 = s.velocity, a0 = s.acceleration;
  const auto brake = trajectory::Quintic3D::from_boundary(p0, v0, a0, p0 + 0.5 * T * v0, trajectory::Vec3::Zero(),
                                                          trajectory::Vec3::Zero(), T);
  const double yaw = trajectory::heading_of(s.orientation.toRotationMatrix());
  const auto actions = trajectory::label_chunk(
      [&](double t) {
        trajectory::TrajectoryPoint q;
        const auto k = brake.sample(std::min(t, T));
        q.p = k.p, q.yaw = yaw;
        if (t < T) q.v = k.v, q.a = k.a;
        return q;
      },
      spec);
  return chunk_from_rows(trajectory::actions_to_rows(actions));
}

Chunk HoverModel::target(const observation::Observation& obs) const {
  return brake_to_hover(obs.state, spec_, brake_time_s_);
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
