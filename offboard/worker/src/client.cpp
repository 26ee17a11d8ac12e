// Generated Protobuf code and zmq.hpp stay in this file.
#include "aeroact/worker/client.hpp"

#include <cmath>
#include <map>
#include <set>
#include <span>
#include <zmq.hpp>

#include "aeroact_worker.pb.h"

namespace aeroact::worker {
namespace pb = aeroact::worker;

struct WorkerModel::Impl {
  zmq::context_t context{1};
  std::unique_ptr<zmq::socket_t> socket;
  bool greeted = false;
  model::ModelInfo info;
  uint64_t next_id = 1;
  double compute_s = 0;  // cumulative, as the worker reports it
  bool batches = false;  // the worker answers Batch requests
  // Frames the worker holds, per vehicle (each frame travels once per connection).
  std::map<uint32_t, std::set<int64_t>> sent_frames;

  void reset() {
    socket.reset();
    greeted = false;
    sent_frames.clear();
  }
  // One request / reply (exchange below) with the next id.
  pb::Reply call(pb::Request& request, const std::string& endpoint, std::chrono::milliseconds timeout);
};

namespace {

// The worker keeps the contexts it handed out for the last few calls (it bounds how many), so
// the service needs no release call.
struct WorkerContext : model::ModelContext {
  explicit WorkerContext(uint64_t i) : id(i) {}
  uint64_t id;
};

const char* call_name(pb::Request::CallCase c) {
  switch (c) {
    case pb::Request::kHello:
      return "hello";
    case pb::Request::kEncode:
      return "encode";
    case pb::Request::kVelocity:
      return "velocity";
    case pb::Request::kVjp:
      return "vjp";
    case pb::Request::kBatch:
      return "batch";
    default:
      return "?";
  }
}

}  // namespace

uint32_t WorkerModel::protocol_version() {
  return pb::PROTOCOL_VERSION;
}

WorkerModel::WorkerModel(WorkerSettings settings) : impl_(std::make_unique<Impl>()), settings_(std::move(settings)) {}
WorkerModel::~WorkerModel() = default;

double WorkerModel::remote_compute_s() const {
  return impl_->compute_s;
}

namespace {

// A reply's bytes as the service takes them: a Reply, for request `id`, no error reported.
pb::Reply parse_reply(std::span<const uint8_t> bytes, uint64_t id, const std::string& what, double& compute_s) {
  pb::Reply reply;
  if (!reply.ParseFromArray(bytes.data(), static_cast<int>(bytes.size())))
    throw model::ModelError(what + ": answered " + std::to_string(bytes.size()) +
                            " bytes that are not an aeroact.worker.Reply");
  if (reply.id() != id)
    throw model::ModelError(what + ": answered id " + std::to_string(reply.id()) + " to request " + std::to_string(id));
  if (std::isfinite(reply.compute_s()) && reply.compute_s() > 0) compute_s += reply.compute_s();
  if (!reply.error().empty()) throw model::ModelError(what + ": the worker reports: " + reply.error());
  return reply;
}

// One request/reply with a timeout; on any failure the socket is dropped (REQ cannot recover from
// a lost reply) and ModelError names the endpoint and the call.
pb::Reply exchange(zmq::context_t& context, std::unique_ptr<zmq::socket_t>& socket, const std::string& endpoint,
                   pb::Request& request, uint64_t id, std::chrono::milliseconds timeout, double& compute_s) {
  const std::string what = std::string("worker at ") + endpoint + ", call " + call_name(request.call_case());
  if (!socket) {
    socket = std::make_unique<zmq::socket_t>(context, zmq::socket_type::req);
    socket->set(zmq::sockopt::linger, 0);
    socket->connect(endpoint);
  }
  request.set_id(id);
  const std::string bytes = request.SerializeAsString();
  auto fail = [&](const std::string& why) -> pb::Reply {
    socket.reset();
    throw model::ModelError(what + ": " + why);
  };
  zmq::pollitem_t out{socket->handle(), 0, ZMQ_POLLOUT, 0};
  if (zmq::poll(&out, 1, timeout) == 0) return fail("cannot send (no worker connected?)");
  socket->send(zmq::buffer(bytes), zmq::send_flags::none);
  zmq::pollitem_t in{socket->handle(), 0, ZMQ_POLLIN, 0};
  if (zmq::poll(&in, 1, timeout) == 0)
    return fail("no answer within " + std::to_string(timeout.count()) + " ms (worker absent, dead or too slow)");
  zmq::message_t msg;
  if (!socket->recv(msg, zmq::recv_flags::none)) return fail("receive failed");
  if (socket->get(zmq::sockopt::rcvmore)) return fail("answered a multi-part message");
  try {
    return parse_reply(std::span(static_cast<const uint8_t*>(msg.data()), msg.size()), id, what, compute_s);
  } catch (const model::ModelError&) {
    socket.reset();
    throw;
  }
}

void put_chunk(google::protobuf::RepeatedField<double>* out, const model::Chunk& x) {
  out->Reserve(static_cast<int>(x.size()));
  for (Eigen::Index r = 0; r < x.rows(); ++r)
    for (Eigen::Index c = 0; c < x.cols(); ++c) out->Add(x(r, c));
}

// A velocity or VJP call's common fields.
template <class Call>
void fill_field_call(Call* call, model::ModelContext& ctx, const model::Chunk& x, double sigma) {
  call->set_context_id(static_cast<WorkerContext&>(ctx).id);
  call->set_sigma(sigma);
  put_chunk(call->mutable_x(), x);
}

}  // namespace

pb::Reply WorkerModel::Impl::call(pb::Request& request, const std::string& endpoint,
                                  std::chrono::milliseconds timeout) {
  return exchange(context, socket, endpoint, request, next_id++, timeout, compute_s);
}

model::ModelInfo WorkerModel::info() {
  if (impl_->greeted) return impl_->info;
  pb::Request req;
  req.mutable_hello()->set_protocol_version(pb::PROTOCOL_VERSION);
  const auto reply = impl_->call(req, settings_.endpoint, settings_.call_timeout);
  if (!reply.has_hello())
    throw model::ModelError("worker at " + settings_.endpoint + ": hello answered without a HelloReply");
  const auto& h = reply.hello();
  if (h.protocol_version() != pb::PROTOCOL_VERSION) {
    impl_->reset();
    throw model::ModelError("worker at " + settings_.endpoint + " speaks protocol " +
                            std::to_string(h.protocol_version()) + ", this service speaks " +
                            std::to_string(static_cast<int>(pb::PROTOCOL_VERSION)));
  }
  if (static_cast<int>(h.num_actions()) != settings_.num_actions ||
      static_cast<int>(h.action_dim()) != settings_.action_dim) {
    impl_->reset();
    throw model::ModelError("worker at " + settings_.endpoint + " model '" + h.model_id() + "' predicts " +
                            std::to_string(h.num_actions()) + "x" + std::to_string(h.action_dim()) +
                            " chunks, the action space is " + std::to_string(settings_.num_actions) + "x" +
                            std::to_string(settings_.action_dim));
  }
  impl_->info.id = h.model_id();
  impl_->info.supports_vjp = h.supports_vjp();
  impl_->batches = h.supports_batch();
  impl_->info.num_actions = settings_.num_actions;
  impl_->info.action_dim = settings_.action_dim;
  impl_->greeted = true;
  return impl_->info;
}

namespace {

// One observation as an Encode, its frames sent only when the worker does not hold them yet.
void fill_encode(pb::Encode* e, const observation::Observation& obs, const std::set<int64_t>& sent) {
  e->set_vehicle_id(obs.vehicle_id);
  e->set_t_obs_ns(obs.t_obs_ns);
  std::set<int64_t> in_request;
  for (const auto& f : obs.frames) {
    e->add_history_ns(f->stamp_ns);
    if (sent.count(f->stamp_ns) || !in_request.insert(f->stamp_ns).second) continue;
    auto* pf = e->add_frames();
    pf->set_stamp_ns(f->stamp_ns);
    pf->set_width(static_cast<uint32_t>(f->width));
    pf->set_height(static_cast<uint32_t>(f->height));
    pf->set_jpeg(f->jpeg.data(), f->jpeg.size());
  }
  e->set_padded(static_cast<uint32_t>(obs.padded));
  for (double v : obs.state.proprioception) e->add_proprioception(v);
  const auto& s = obs.state;
  for (int i = 0; i < 3; ++i) {
    e->add_position(s.position[i]);
    e->add_velocity(s.velocity[i]);
    e->add_acceleration(s.acceleration[i]);
  }
  for (double q : {s.orientation.w(), s.orientation.x(), s.orientation.y(), s.orientation.z()}) e->add_orientation(q);
  e->set_instruction(obs.instruction);
  e->set_task_kind(obs.task_kind);
  if (obs.plan.valid) {
    auto* plan = e->mutable_plan();
    plan->set_t_exec_ns(obs.plan.t_exec_ns);
    for (int i = 0; i < 3; ++i) {
      plan->add_position(obs.plan.position[i]);
      plan->add_velocity(obs.plan.velocity[i]);
      plan->add_acceleration(obs.plan.acceleration[i]);
    }
    plan->set_yaw(obs.plan.yaw);
  }
}

bool lost_frames(const model::ModelError& err) {
  return std::string(err.what()).find("not cached") != std::string::npos;
}

// The items of a batch reply, each checked like a reply of its own.
std::vector<pb::Reply> batch_items(const pb::Reply& reply, size_t n, const std::string& what) {
  if (!reply.has_batch() || static_cast<size_t>(reply.batch().replies_size()) != n)
    throw model::ModelError(what + ": answered a batch of " +
                            std::to_string(reply.has_batch() ? reply.batch().replies_size() : 0) + " for " +
                            std::to_string(n) + " calls");
  std::vector<pb::Reply> out(reply.batch().replies().begin(), reply.batch().replies().end());
  for (size_t i = 0; i < n; ++i)
    if (!out[i].error().empty())
      throw model::ModelError(what + ", item " + std::to_string(i) + ": the worker reports: " + out[i].error());
  return out;
}

}  // namespace

std::unique_ptr<model::ModelContext> WorkerModel::encode(const observation::Observation& obs) {
  return std::move(encode_calls({obs}, false).front());
}

std::vector<std::unique_ptr<model::ModelContext>> WorkerModel::encode_batch(
    const std::vector<observation::Observation>& obs) {
  (void)info();  // the handshake says whether the worker batches
  if (obs.size() < 2 || !impl_->batches) return ActionModel::encode_batch(obs);
  return encode_calls(obs, true);
}

std::vector<std::unique_ptr<model::ModelContext>> WorkerModel::encode_calls(
    const std::vector<observation::Observation>& obs, bool as_batch) {
  (void)info();
  const std::string where = "worker at " + settings_.endpoint;
  for (int attempt = 0;; ++attempt) {
    pb::Request req;
    for (const auto& o : obs)
      fill_encode(as_batch ? req.mutable_batch()->add_encode() : req.mutable_encode(), o,
                  impl_->sent_frames[o.vehicle_id]);
    try {
      const auto reply = impl_->call(req, settings_.endpoint, settings_.encode_timeout);
      const auto items =
          as_batch ? batch_items(reply, obs.size(), where + ", call batch encode") : std::vector<pb::Reply>{reply};
      std::vector<std::unique_ptr<model::ModelContext>> out;
      for (size_t i = 0; i < obs.size(); ++i) {
        if (!items[i].has_encode())
          throw model::ModelError(as_batch ? where + ", call batch encode, item " + std::to_string(i) + ": no context"
                                           : where + ": encode answered without a context");
        // What the worker now holds: the frames of this history (older ones it has dropped).
        auto& sent = impl_->sent_frames[obs[i].vehicle_id];
        sent.clear();
        for (const auto& f : obs[i].frames) sent.insert(f->stamp_ns);
        out.push_back(std::make_unique<WorkerContext>(items[i].encode().context_id()));
      }
      return out;
    } catch (const model::ModelError& err) {
      // A worker that lost its frames (restarted behind the same endpoint): send them all once more.
      for (const auto& o : obs) impl_->sent_frames[o.vehicle_id].clear();
      if (attempt == 0 && lost_frames(err)) continue;
      throw;
    }
  }
}

namespace {

model::Chunk take_array(const pb::Reply& reply, const WorkerSettings& s, const char* call) {
  const std::string where = "worker at " + s.endpoint + ", call " + call;
  if (!reply.has_array()) throw model::ModelError(where + ": answered without an array");
  const auto& v = reply.array().values();
  if (v.size() != s.num_actions * s.action_dim)
    throw model::ModelError(where + ": answered " + std::to_string(v.size()) + " values, expected " +
                            std::to_string(s.num_actions * s.action_dim));
  model::Chunk out(s.num_actions, s.action_dim);
  for (int r = 0; r < s.num_actions; ++r)
    for (int c = 0; c < s.action_dim; ++c) {
      const double x = v[r * s.action_dim + c];
      if (!std::isfinite(x))
        throw model::ModelError(where + ": value for action " + std::to_string(r) + ", dimension " + std::to_string(c) +
                                " is not finite");
      out(r, c) = x;
    }
  return out;
}

}  // namespace

model::Chunk decode_array_reply(std::span<const uint8_t> bytes, uint64_t id, const WorkerSettings& settings) {
  double compute_s = 0;
  return take_array(parse_reply(bytes, id, "worker at " + settings.endpoint + ", call velocity", compute_s), settings,
                    "velocity");
}

model::Chunk WorkerModel::velocity(model::ModelContext& ctx, const model::Chunk& x, double sigma) {
  return field_calls({&ctx}, {x}, sigma, nullptr, false).front();
}

model::Chunk WorkerModel::vjp(model::ModelContext& ctx, const model::Chunk& x, double sigma, const model::Chunk& e) {
  const std::vector<model::Chunk> cotangents{e};
  return field_calls({&ctx}, {x}, sigma, &cotangents, false).front();
}

std::vector<model::Chunk> WorkerModel::velocity_batch(const std::vector<model::ModelContext*>& ctxs,
                                                      const std::vector<model::Chunk>& xs, double sigma) {
  if (xs.size() < 2 || !impl_->batches) return ActionModel::velocity_batch(ctxs, xs, sigma);
  return field_calls(ctxs, xs, sigma, nullptr, true);
}

std::vector<model::Chunk> WorkerModel::vjp_batch(const std::vector<model::ModelContext*>& ctxs,
                                                 const std::vector<model::Chunk>& xs, double sigma,
                                                 const std::vector<model::Chunk>& es) {
  if (xs.size() < 2 || !impl_->batches) return ActionModel::vjp_batch(ctxs, xs, sigma, es);
  return field_calls(ctxs, xs, sigma, &es, true);
}

std::vector<model::Chunk> WorkerModel::field_calls(const std::vector<model::ModelContext*>& ctxs,
                                                   const std::vector<model::Chunk>& xs, double sigma,
                                                   const std::vector<model::Chunk>* cotangents, bool as_batch) {
  const bool vjp = cotangents != nullptr;
  if (vjp && !info().supports_vjp) throw model::ModelError("worker model '" + impl_->info.id + "' provides no VJP");
  pb::Request req;
  for (size_t i = 0; i < xs.size(); ++i) {
    if (vjp) {
      auto* call = as_batch ? req.mutable_batch()->add_vjp() : req.mutable_vjp();
      fill_field_call(call, *ctxs.at(i), xs[i], sigma);
      put_chunk(call->mutable_cotangent(), cotangents->at(i));
    } else {
      fill_field_call(as_batch ? req.mutable_batch()->add_velocity() : req.mutable_velocity(), *ctxs.at(i), xs[i],
                      sigma);
    }
  }
  const auto reply = impl_->call(req, settings_.endpoint, settings_.call_timeout);
  if (!as_batch) return {take_array(reply, settings_, vjp ? "vjp" : "velocity")};
  std::vector<model::Chunk> out;
  for (const auto& r :
       batch_items(reply, xs.size(), "worker at " + settings_.endpoint + ", call batch " + (vjp ? "vjp" : "velocity")))
    out.push_back(take_array(r, settings_, vjp ? "batch vjp" : "batch velocity"));
  return out;
}

}  // namespace aeroact::worker
