#pragma once
// WorkerModel: an ActionModel whose calls go to a model worker process over ZeroMQ (REQ/REP)
// with the Protobuf messages of offboard/worker/proto/aeroact_worker.proto. Every call has a
// timeout; a worker that does not answer, answers garbage, answers another call's id or speaks
// another protocol version raises ModelError naming what happened, and the socket is rebuilt so
// the next call starts clean (the service keeps running and reports it).
#include <chrono>
#include <memory>
#include <span>
#include <string>

#include "aeroact/model/model.hpp"

namespace aeroact::worker {

struct WorkerSettings {
  std::string endpoint = "tcp://127.0.0.1:5555";
  std::chrono::milliseconds call_timeout{1000};    // hello / velocity / vjp
  std::chrono::milliseconds encode_timeout{5000};  // encode may run the heavy encoder
  int num_actions = 24, action_dim = 9;            // what the service expects
};

// A worker's answer to a velocity (or vjp) request `id`, from its bytes: decoded, checked (the
// id, the error field) and taken as a chunk of the configured shape with finite values, as
// WorkerModel takes it; model::ModelError with the reason otherwise. (The fuzz target's entry.)
model::Chunk decode_array_reply(std::span<const uint8_t> bytes, uint64_t id, const WorkerSettings& settings);

class WorkerModel : public model::ActionModel {
 public:
  explicit WorkerModel(WorkerSettings settings);
  ~WorkerModel() override;
  model::ModelInfo info() override;  // handshake on first use (and after every failure)
  std::unique_ptr<model::ModelContext> encode(const observation::Observation& obs) override;
  model::Chunk velocity(model::ModelContext& ctx, const model::Chunk& x, double sigma) override;
  model::Chunk vjp(model::ModelContext& ctx, const model::Chunk& x, double sigma, const model::Chunk& e) override;
  // One Batch request each when the worker's hello says supports_batch (else one call per item).
  std::vector<std::unique_ptr<model::ModelContext>> encode_batch(
      const std::vector<observation::Observation>& obs) override;
  std::vector<model::Chunk> velocity_batch(const std::vector<model::ModelContext*>& ctxs,
                                           const std::vector<model::Chunk>& xs, double sigma) override;
  std::vector<model::Chunk> vjp_batch(const std::vector<model::ModelContext*>& ctxs,
                                      const std::vector<model::Chunk>& xs, double sigma,
                                      const std::vector<model::Chunk>& cotangents) override;
  double remote_compute_s() const override;
  const WorkerSettings& settings() const { return settings_; }
  static uint32_t protocol_version();

 private:
  // One Encode per observation (as_batch: one Batch request for all), frames sent once.
  std::vector<std::unique_ptr<model::ModelContext>> encode_calls(const std::vector<observation::Observation>& obs,
                                                                 bool as_batch);
  // Velocity calls, or VJP calls with `cotangents`, for every x (as_batch: one Batch request).
  std::vector<model::Chunk> field_calls(const std::vector<model::ModelContext*>& ctxs,
                                        const std::vector<model::Chunk>& xs, double sigma,
                                        const std::vector<model::Chunk>* cotangents, bool as_batch);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  WorkerSettings settings_;
};

}  // namespace aeroact::worker
