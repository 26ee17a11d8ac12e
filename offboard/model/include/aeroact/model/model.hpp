#pragma once
// What a policy model provides to the inference service: a context encoding of one observation
// and a velocity field over the p x 9 chunk (optionally its vector-Jacobian product). The
// sampler, guidance and time convention are the service's (aeroact/sampler/flow.hpp).
// In-process models implement this directly; WorkerModel (aeroact/worker/client.hpp) forwards
// every call to a model worker process over ZeroMQ.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "aeroact/observation/observation.hpp"
#include "aeroact/sampler/flow.hpp"

namespace aeroact::model {

using sampler::Chunk;

// A model that cannot answer (worker absent, timed out, garbage, version mismatch, bad output).
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ModelInfo {
  std::string id;             // e.g. "hover-builtin", "wam-1.3b@worker tcp://gpu:5555"
  bool supports_vjp = false;  // needed by guidance rtc
  int num_actions = 24, action_dim = 9;
};

// One observation's encoding, owned by the service for the duration of one sample.
class ModelContext {
 public:
  virtual ~ModelContext() = default;
};

class ActionModel {
 public:
  virtual ~ActionModel() = default;
  virtual ModelInfo info() = 0;  // may contact a worker (and throw ModelError)
  virtual std::unique_ptr<ModelContext> encode(const observation::Observation& obs) = 0;
  virtual Chunk velocity(ModelContext& ctx, const Chunk& x, double sigma) = 0;
  // (dv/dx)^T cotangent; models without one throw ModelError (info().supports_vjp is false).
  virtual Chunk vjp(ModelContext& ctx, const Chunk& x, double sigma, const Chunk& cotangent);
  // Batched forms: several vehicles' observations, or their samples at one sigma, in one call
  // (the service batches vehicles whose inference slots coincide). The defaults call the single
  // forms in turn; a model that batches for real (a GPU worker) overrides them.
  virtual std::vector<std::unique_ptr<ModelContext>> encode_batch(const std::vector<observation::Observation>& obs);
  virtual std::vector<Chunk> velocity_batch(const std::vector<ModelContext*>& ctxs, const std::vector<Chunk>& xs,
                                            double sigma);
  virtual std::vector<Chunk> vjp_batch(const std::vector<ModelContext*>& ctxs, const std::vector<Chunk>& xs,
                                       double sigma, const std::vector<Chunk>& cotangents);
  // Seconds the model has spent computing in another process so far (cumulative), as that
  // process reports it; negative for in-process models (the service times their calls itself).
  // Lets the service tell its own overhead (transport, serialisation) from model compute.
  virtual double remote_compute_s() const { return -1; }
};

// Chunk <-> the ActionChunk wire layout (row-major floats, one row of action_dim per action).
Chunk chunk_from_rows(const std::vector<float>& rows, int action_dim = 9);
std::vector<float> rows_of(const Chunk& chunk);

// The sampler's view of a model for one context.
sampler::FlowField bind(ActionModel& model, ModelContext& ctx, bool with_vjp);
// The same for a batch of contexts (one per sample of sampler::sample_batch, in order).
sampler::BatchFlowField bind_batch(ActionModel& model, std::vector<ModelContext*> ctxs, bool with_vjp);

}  // namespace aeroact::model
