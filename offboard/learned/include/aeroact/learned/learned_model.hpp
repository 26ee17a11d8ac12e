#pragma once
// The learned policy in process: the TorchScript module aeroact-train exports (encode and
// velocity methods), run with libtorch on the CPU, no Python on the hot path. The vector-Jacobian
// product RTC needs comes from libtorch's autograd through the velocity method. The service's
// vehicles due at once are one batch (one forward pass). libtorch's headers stay in the .cpp.
#include <memory>
#include <string>

#include "aeroact/learned/features.hpp"
#include "aeroact/model/model.hpp"

namespace aeroact::learned {

struct LearnedSettings {
  std::string checkpoint;  // policy.pt (TorchScript)
  int threads = 1;         // libtorch intra-op threads
  // The service's strided history (inference.history): the model's h must fit in it, with its stride.
  int service_frames = 9, service_stride = 3;
};

class LearnedModel : public model::ActionModel {
 public:
  // Loads and checks the module (its format, action shape, history against the service's);
  // throws model::ModelError naming the file and what does not fit.
  explicit LearnedModel(const LearnedSettings& settings);
  ~LearnedModel() override;

  model::ModelInfo info() override;
  std::unique_ptr<model::ModelContext> encode(const observation::Observation& obs) override;
  model::Chunk velocity(model::ModelContext& ctx, const model::Chunk& x, double sigma) override;
  model::Chunk vjp(model::ModelContext& ctx, const model::Chunk& x, double sigma, const model::Chunk& e) override;
  std::vector<std::unique_ptr<model::ModelContext>> encode_batch(
      const std::vector<observation::Observation>& obs) override;
  std::vector<model::Chunk> velocity_batch(const std::vector<model::ModelContext*>& ctxs,
                                           const std::vector<model::Chunk>& xs, double sigma) override;
  std::vector<model::Chunk> vjp_batch(const std::vector<model::ModelContext*>& ctxs,
                                      const std::vector<model::Chunk>& xs, double sigma,
                                      const std::vector<model::Chunk>& cotangents) override;

  const FeatureSpec& features() const { return spec_; }
  // Contexts of already computed inputs (tests: against the Python model on the same inputs).
  std::vector<std::unique_ptr<model::ModelContext>> encode_inputs(const std::vector<Inputs>& inputs);

 private:
  void warm_up();  // the first calls, at load (see the .cpp)

  struct Impl;
  std::unique_ptr<Impl> impl_;
  FeatureSpec spec_;
  std::string id_;
};

}  // namespace aeroact::learned
