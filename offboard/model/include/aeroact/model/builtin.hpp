#pragma once
// In-process models that need no GPU or worker.
//   hover   - the chunk that brakes from the observed velocity to a hover (one point target):
//             a safe placeholder policy for bring-up and SITL plumbing;
//   mixture - a fixed mixture over chunks (tests; the privileged expert builds on the same field).
#include <vector>

#include "aeroact/model/model.hpp"
#include "aeroact/sampler/mixture.hpp"
#include "aeroact/trajectory/chunk.hpp"

namespace aeroact::model {

// The state a model plans its chunk from: the observation's plan start when the service gave
// one (the predicted reference at t_exec), else the observed state (t = 0 is t_obs).
trajectory::Anchor planning_start(const observation::Observation& obs);

// The chunk that brakes from the start's velocity and acceleration to rest over brake_time_s
// (a quintic to p + v T / 2), then holds: the safe choice of every model that has no better one.
// Encoded with the decoder's yaw rule (trajectory::encode_chunk).
Chunk brake_to_hover(const trajectory::Anchor& start, const trajectory::ChunkSpec& spec, const trajectory::YawRule& yaw,
                     double brake_time_s = 2.0);

class HoverModel : public ActionModel {
 public:
  HoverModel(trajectory::ChunkSpec spec, trajectory::YawRule yaw, double brake_time_s = 2.0)
      : spec_(spec), yaw_(yaw), brake_time_s_(brake_time_s) {}
  ModelInfo info() override;
  std::unique_ptr<ModelContext> encode(const observation::Observation& obs) override;
  Chunk velocity(ModelContext& ctx, const Chunk& x, double sigma) override;
  Chunk vjp(ModelContext& ctx, const Chunk& x, double sigma, const Chunk& cotangent) override;
  // The chunk every sample lands on for this observation.
  Chunk target(const observation::Observation& obs) const;

 private:
  trajectory::ChunkSpec spec_;
  trajectory::YawRule yaw_;
  double brake_time_s_;
};

class MixtureModel : public ActionModel {
 public:
  MixtureModel(std::string id, std::vector<sampler::MixtureComponent> components)
      : id_(std::move(id)), field_(std::move(components)) {}
  ModelInfo info() override;
  std::unique_ptr<ModelContext> encode(const observation::Observation&) override;
  Chunk velocity(ModelContext&, const Chunk& x, double sigma) override { return field_.velocity(x, sigma); }
  Chunk vjp(ModelContext&, const Chunk& x, double sigma, const Chunk& e) override { return field_.vjp(x, sigma, e); }

 private:
  std::string id_;
  sampler::MixtureField field_;
};

}  // namespace aeroact::model
