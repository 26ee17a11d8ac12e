#include "aeroact/learned/learned_model.hpp"

#include <ATen/Parallel.h>
#include <torch/csrc/autograd/autograd.h>
#include <torch/script.h>

#include <filesystem>
#include <mutex>

namespace aeroact::learned {
namespace {

struct TorchContext : model::ModelContext {
  torch::Tensor context;  // (1, C)
};

torch::Tensor context_of(model::ModelContext& ctx) {
  auto* t = dynamic_cast<TorchContext*>(&ctx);
  if (!t) throw model::ModelError("learned model: a context it did not encode");
  return t->context;
}

torch::Tensor chunk_tensor(const std::vector<model::Chunk>& xs, int rows, int cols) {
  auto t = torch::empty({static_cast<int64_t>(xs.size()), rows, cols}, torch::kFloat32);
  auto a = t.accessor<float, 3>();
  for (size_t b = 0; b < xs.size(); ++b) {
    if (xs[b].rows() != rows || xs[b].cols() != cols)
      throw model::ModelError("learned model: a chunk of " + std::to_string(xs[b].rows()) + "x" +
                              std::to_string(xs[b].cols()) + ", not " + std::to_string(rows) + "x" +
                              std::to_string(cols));
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) a[static_cast<int64_t>(b)][i][j] = static_cast<float>(xs[b](i, j));
  }
  return t;
}

std::vector<model::Chunk> chunks_of(const torch::Tensor& t) {
  const auto c = t.contiguous();
  auto a = c.accessor<float, 3>();
  std::vector<model::Chunk> out;
  for (int64_t b = 0; b < c.size(0); ++b) {
    model::Chunk m(c.size(1), c.size(2));
    for (int64_t i = 0; i < c.size(1); ++i)
      for (int64_t j = 0; j < c.size(2); ++j) {
        const float v = a[b][i][j];
        if (!std::isfinite(v)) throw model::ModelError("learned model: a non-finite velocity");
        m(i, j) = v;
      }
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace

struct LearnedModel::Impl {
  torch::jit::Module module;
  int num_actions = 24, action_dim = 9;
  std::mutex mutex;  // one call at a time (the module's buffers are shared)

  torch::Tensor encode(const std::vector<Inputs>& in, const FeatureSpec& spec) {
    const auto b = static_cast<int64_t>(in.size());
    auto frames = torch::empty({b, spec.history, spec.height, spec.width, 3}, torch::kUInt8);
    auto proprio = torch::empty({b, 9}, torch::kFloat32), plan = torch::empty({b, 11}, torch::kFloat32);
    auto tokens = torch::empty({b, spec.max_tokens}, torch::kInt64);
    for (int64_t i = 0; i < b; ++i) {
      const auto& x = in[static_cast<size_t>(i)];
      std::memcpy(frames[i].data_ptr<uint8_t>(), x.frames.data(), x.frames.size());
      std::memcpy(proprio[i].data_ptr<float>(), x.proprio.data(), sizeof(float) * 9);
      std::memcpy(plan[i].data_ptr<float>(), x.plan.data(), sizeof(float) * 11);
      std::memcpy(tokens[i].data_ptr<int64_t>(), x.tokens.data(), sizeof(int64_t) * x.tokens.size());
    }
    torch::NoGradGuard no_grad;
    return module.get_method("encode")({frames, proprio, plan, tokens}).toTensor();
  }

  torch::Tensor velocity(const torch::Tensor& ctx, const torch::Tensor& x, double sigma) {
    auto s = torch::full({x.size(0)}, static_cast<float>(sigma), torch::kFloat32);
    return module.get_method("velocity")({ctx, x, s}).toTensor();
  }
};

LearnedModel::LearnedModel(const LearnedSettings& settings) : impl_(std::make_unique<Impl>()) {
  const auto& path = settings.checkpoint;
  if (path.empty()) throw model::ModelError("learned model: no checkpoint given (inference.model.learned.checkpoint)");
  if (!std::filesystem::exists(path)) throw model::ModelError("learned model: " + path + " does not exist");
  try {
    impl_->module = torch::jit::load(path, torch::kCPU);
    impl_->module.eval();
    auto& m = impl_->module;
    if (!m.hasattr("format") || m.attr("format").toInt() != 1)
      throw model::ModelError("learned model: " + path + " is not an aeroact-train export (format 1)");
    spec_.history = static_cast<int>(m.attr("history").toInt());
    spec_.stride = static_cast<int>(m.attr("stride").toInt());
    spec_.downsample = static_cast<int>(m.attr("downsample").toInt());
    spec_.max_tokens = static_cast<int>(m.attr("max_tokens").toInt());
    for (const auto& w : m.attr("vocabulary").toListRef()) spec_.vocabulary.push_back(w.toStringRef());
    impl_->num_actions = static_cast<int>(m.attr("num_actions").toInt());
    impl_->action_dim = static_cast<int>(m.attr("action_dim").toInt());
  } catch (const c10::Error& e) {
    throw model::ModelError("learned model: cannot load " + path + ": " + e.what_without_backtrace());
  }
  if (spec_.history > settings.service_frames)
    throw model::ModelError("learned model: " + path + " takes " + std::to_string(spec_.history) +
                            " frames; the service keeps " + std::to_string(settings.service_frames) +
                            " (inference.history.frames)");
  if (spec_.history > 1 && spec_.stride != settings.service_stride)
    throw model::ModelError("learned model: " + path + " was trained with frame stride " +
                            std::to_string(spec_.stride) + "; the service's is " +
                            std::to_string(settings.service_stride) + " (inference.history.stride)");
  at::set_num_threads(std::max(1, settings.threads));
  id_ = "learned:" + std::filesystem::path(path).filename().string() + " (h=" + std::to_string(spec_.history) + ")";
  warm_up();
}

void LearnedModel::warm_up() {
  // TorchScript's profiling executor optimises each method over its first calls: here ~130 ms
  // for the first encode and four velocities, ~20 ms for the second, then 5-7 ms. Made at load
  // on inputs of the served shape (one vehicle), not on the first chunks of a flight.
  Inputs zeros;
  zeros.frames.assign(static_cast<size_t>(spec_.history) * spec_.height * spec_.width * 3, 0);
  zeros.tokens.assign(static_cast<size_t>(spec_.max_tokens), 0);
  const model::Chunk x = model::Chunk::Zero(impl_->num_actions, impl_->action_dim);
  try {
    for (int call = 0; call < 3; ++call) {
      auto ctx = encode_inputs({zeros});
      velocity(*ctx.front(), x, 0.5);
      vjp(*ctx.front(), x, 0.5, x);  // RTC's path through autograd
    }
  } catch (const model::ModelError& e) {
    throw model::ModelError(id_ + " fails on zero inputs at load: " + e.what());
  }
}

LearnedModel::~LearnedModel() = default;

model::ModelInfo LearnedModel::info() {
  model::ModelInfo i;
  i.id = id_;
  i.supports_vjp = true;
  i.num_actions = impl_->num_actions;
  i.action_dim = impl_->action_dim;
  return i;
}

std::unique_ptr<model::ModelContext> LearnedModel::encode(const observation::Observation& obs) {
  auto out = encode_batch({obs});
  return std::move(out.front());
}

std::vector<std::unique_ptr<model::ModelContext>> LearnedModel::encode_batch(
    const std::vector<observation::Observation>& obs) {
  std::vector<Inputs> in;
  for (const auto& o : obs) {
    try {
      in.push_back(inputs_of(o, spec_));
    } catch (const std::invalid_argument& e) {
      throw model::ModelError(std::string("learned model: ") + e.what());
    }
  }
  return encode_inputs(in);
}

std::vector<std::unique_ptr<model::ModelContext>> LearnedModel::encode_inputs(const std::vector<Inputs>& in) {
  for (const auto& x : in)
    if (x.frames.size() != static_cast<size_t>(spec_.history) * spec_.height * spec_.width * 3 ||
        x.tokens.size() != static_cast<size_t>(spec_.max_tokens))
      throw model::ModelError("learned model: inputs of the wrong size");
  std::lock_guard lock(impl_->mutex);
  torch::Tensor ctx;
  try {
    ctx = impl_->encode(in, spec_);
  } catch (const c10::Error& e) {
    throw model::ModelError(std::string("learned model: encode: ") + e.what_without_backtrace());
  }
  std::vector<std::unique_ptr<model::ModelContext>> out;
  for (int64_t i = 0; i < ctx.size(0); ++i) {
    auto c = std::make_unique<TorchContext>();
    c->context = ctx.slice(0, i, i + 1).clone();
    out.push_back(std::move(c));
  }
  return out;
}

model::Chunk LearnedModel::velocity(model::ModelContext& ctx, const model::Chunk& x, double sigma) {
  return velocity_batch({&ctx}, {x}, sigma).front();
}

model::Chunk LearnedModel::vjp(model::ModelContext& ctx, const model::Chunk& x, double sigma, const model::Chunk& e) {
  return vjp_batch({&ctx}, {x}, sigma, {e}).front();
}

std::vector<model::Chunk> LearnedModel::velocity_batch(const std::vector<model::ModelContext*>& ctxs,
                                                       const std::vector<model::Chunk>& xs, double sigma) {
  std::vector<torch::Tensor> c;
  for (auto* ctx : ctxs) c.push_back(context_of(*ctx));
  const auto x = chunk_tensor(xs, impl_->num_actions, impl_->action_dim);
  std::lock_guard lock(impl_->mutex);
  try {
    torch::NoGradGuard no_grad;
    return chunks_of(impl_->velocity(torch::cat(c, 0), x, sigma));
  } catch (const c10::Error& e) {
    throw model::ModelError(std::string("learned model: velocity: ") + e.what_without_backtrace());
  }
}

std::vector<model::Chunk> LearnedModel::vjp_batch(const std::vector<model::ModelContext*>& ctxs,
                                                  const std::vector<model::Chunk>& xs, double sigma,
                                                  const std::vector<model::Chunk>& cotangents) {
  std::vector<torch::Tensor> c;
  for (auto* ctx : ctxs) c.push_back(context_of(*ctx));
  auto x = chunk_tensor(xs, impl_->num_actions, impl_->action_dim).requires_grad_(true);
  const auto e = chunk_tensor(cotangents, impl_->num_actions, impl_->action_dim);
  std::lock_guard lock(impl_->mutex);
  try {
    // The items are independent, so one backward pass of sum_b <v_b, e_b> gives each item's
    // (dv_b/dx_b)^T e_b.
    const auto v = impl_->velocity(torch::cat(c, 0), x, sigma);
    const auto g = torch::autograd::grad({v}, {x}, {e});
    return chunks_of(g.front());
  } catch (const c10::Error& err) {
    throw model::ModelError(std::string("learned model: vjp: ") + err.what_without_backtrace());
  }
}

}  // namespace aeroact::learned
