#include "aeroact/inference/engine.hpp"

#include "aeroact/log/format.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "aeroact/config/checked.hpp"
#include "aeroact/config/config.hpp"
#include "aeroact/trajectory/action.hpp"
#include "aeroact/trajectory/frames.hpp"
#include "aeroact/trajectory/settings.hpp"

namespace aeroact::inference {
using log::seconds;

InferenceSettings InferenceSettings::from_config(const config::Config& cfg) {
  using config::Bound;
  InferenceSettings s;
  const std::string b = "inference.";
  const YAML::Node vehicles = cfg.get<YAML::Node>(b + "vehicles");
  if (!vehicles.IsSequence() || vehicles.size() == 0)
    throw config::ConfigError("config key 'inference.vehicles': a list of {id, namespace}, at least one");
  for (size_t i = 0; i < vehicles.size(); ++i) {
    const auto v = vehicles[i];
    if (!v.IsMap() || !v["id"] || !v["namespace"])
      throw config::ConfigError("config key 'inference.vehicles[" + std::to_string(i) + "]': needs id and namespace");
    VehicleEntry e{v["id"].as<uint32_t>(), v["namespace"].as<std::string>()};
    for (const auto& other : s.vehicles)
      if (other.id == e.id || other.ns == e.ns)
        throw config::ConfigError("config key 'inference.vehicles': id " + std::to_string(e.id) + " / namespace '" +
                                  e.ns + "' listed twice");
    s.vehicles.push_back(e);
  }
  s.rate_hz = config::get_number(cfg, b + "rate_hz", Bound::NonNegative);
  s.frame_fresh_s = config::get_number(cfg, b + "frame_fresh_s", Bound::NonNegative);
  s.frame_wait_s = config::get_number(cfg, b + "frame_wait_s", Bound::NonNegative);
  s.batch = cfg.get<bool>(b + "batch");
  const auto traj = trajectory::TrajectorySettings::from_config(cfg);
  s.num_actions = static_cast<int>(traj.spec.num_actions);
  s.t_data = traj.spec.t_data;
  s.segment_duration = traj.spec.segment_duration;
  s.history.frames = static_cast<int>(config::get_number(cfg, b + "history.frames", Bound::Positive));
  s.history.stride = static_cast<int>(config::get_number(cfg, b + "history.stride", Bound::Positive));
  s.history.t_data = s.t_data;
  s.history.width = static_cast<int>(config::get_number(cfg, b + "image.width", Bound::Positive));
  s.history.height = static_cast<int>(config::get_number(cfg, b + "image.height", Bound::Positive));
  s.history.max_future_s = config::get_number(cfg, b + "image.max_future_s", Bound::NonNegative);
  s.history.max_age_s = config::get_number(cfg, b + "image.max_age_s", Bound::Positive);
  s.history.camera_rate_hz = config::get_number(cfg, b + "image.rate_hz", Bound::Positive);
  s.state_tolerance_s = config::get_number(cfg, b + "state_tolerance_s", Bound::Positive);
  s.sampler.steps = static_cast<int>(config::get_number(cfg, b + "sampler.steps", Bound::Positive));
  s.sampler.rtc_beta = config::get_number(cfg, b + "sampler.rtc_beta", Bound::Positive);
  s.seed = cfg.get<uint64_t>(b + "sampler.seed");
  const auto mode = cfg.get<std::string>(b + "guidance.mode");
  if (!sampler::parse_guidance(mode, s.guidance))
    throw config::ConfigError("config key 'inference.guidance.mode': '" + mode +
                              "' is not none | self | rtc | rtc_hard");
  s.guidance_latency_s = config::get_number(cfg, b + "guidance.latency_s", Bound::NonNegative);
  s.guidance_max_prefix =
      static_cast<int>(config::get_number(cfg, b + "guidance.max_prefix_actions", Bound::NonNegative));
  s.plan_ahead = cfg.get<bool>(b + "execution.plan_ahead");
  s.hold_chunk_s = config::get_number(cfg, b + "execution.hold_chunk_s", Bound::NonNegative);
  s.latency.fixed_s = config::get_number(cfg, b + "execution.latency_s", Bound::NonNegative);
  s.latency.percentile = config::get_number(cfg, b + "execution.latency_percentile", Bound::NonNegative);
  if (s.latency.percentile > 100)
    throw config::ConfigError("config key 'inference.execution.latency_percentile': must be 0..100");
  s.latency.margin_s = config::get_number(cfg, b + "execution.latency_margin_s", Bound::NonNegative);
  s.latency.initial_s = config::get_number(cfg, b + "execution.latency_initial_s", Bound::NonNegative);
  s.latency.window = static_cast<int>(config::get_number(cfg, b + "execution.latency_window", Bound::Positive));
  s.yaw = traj.yaw;
  s.emulated_latency_s = config::get_number(cfg, b + "model.emulated_latency_s", Bound::NonNegative);
  s.model_kind = cfg.get<std::string>(b + "model.kind");
  s.heartbeat_hz = config::get_number(cfg, b + "heartbeat_hz", Bound::Positive);
  return s;
}

trajectory::ChunkSpec InferenceSettings::spec() const {
  trajectory::ChunkSpec s;
  s.num_actions = static_cast<size_t>(num_actions);
  s.t_data = t_data;
  s.segment_duration = segment_duration;
  return s;
}

VehicleChannel::VehicleChannel(VehicleEntry entry, const InferenceSettings& settings)
    : entry_(std::move(entry)),
      state_tolerance_s_(settings.state_tolerance_s),
      history_(settings.history),
      memory_(settings.latency),
      rng_(settings.seed * 1000003ULL + entry_.id) {
  // At start, not while the history fills with the first frames of a flight.
  history_.reserve_buffers(settings.history.frames_alive());
}

std::string VehicleChannel::on_frame(int64_t stamp_ns, const std::string& format, std::vector<uint8_t> data,
                                     int64_t now_ns) {
  auto reason = history_.push(stamp_ns, format, std::move(data), now_ns);
  if (!reason.empty()) ++frames_refused_;
  return reason;
}

std::string VehicleChannel::on_state(const observation::VehicleState& s) {
  if (s.stamp_ns <= 0) return "state stamp is zero";
  if (!s.position.allFinite() || !s.velocity.allFinite() || !s.acceleration.allFinite() ||
      !s.orientation.coeffs().allFinite())
    return "state is not finite";
  for (double v : s.proprioception)
    if (!std::isfinite(v)) return "proprioception is not finite";
  if (!states_.empty() && s.stamp_ns <= states_.back().stamp_ns) return "state stamp is not increasing";
  states_.push_back(s);
  while (states_.size() > 2 && states_.front().stamp_ns < s.stamp_ns - 5'000'000'000LL) states_.pop_front();
  return "";
}

std::string VehicleChannel::on_instruction(const std::string& text, uint8_t task_kind) {
  if (text.empty()) return "instruction text is empty";
  instruction_ = text;
  task_kind_ = task_kind;
  has_instruction_ = true;
  return "";
}

std::string VehicleChannel::not_ready() const {
  if (history_.empty()) return "no camera frame yet";
  if (states_.empty()) return "no state yet";
  if (!has_instruction_) return "no instruction yet";
  return "";
}

std::variant<observation::Observation, std::string> VehicleChannel::observation() const {
  if (auto r = not_ready(); !r.empty()) return r;
  observation::Observation o;
  o.vehicle_id = entry_.id;
  const auto sel = history_.select();
  o.t_obs_ns = sel.t_newest_ns;
  o.frames = sel.frames;
  o.padded = sel.padded;
  // The state nearest the newest frame's capture time.
  const observation::VehicleState* best = nullptr;
  for (const auto& s : states_)
    if (!best || std::llabs(s.stamp_ns - o.t_obs_ns) < std::llabs(best->stamp_ns - o.t_obs_ns)) best = &s;
  const double dt = static_cast<double>(best->stamp_ns - o.t_obs_ns) * 1e-9;
  if (std::abs(dt) > state_tolerance_s_)
    return "no state within " + seconds(state_tolerance_s_) + " of the newest frame (nearest is " + seconds(dt) +
           " from it)";
  o.state = *best;
  o.instruction = instruction_;
  o.task_kind = task_kind_;
  return o;
}

InferenceEngine::InferenceEngine(InferenceSettings settings, model::ActionModel& model, time::Clock& clock)
    : settings_(std::move(settings)), model_(model), clock_(clock) {}

void InferenceEngine::wait_until(int64_t t_ns) const {
  // Simulation time may stall (the simulator paused): wait in slices until it gets there.
  while (!clock_.wait_until(t_ns, std::chrono::milliseconds(100))) {
  }
}

std::variant<Job, std::string> VehicleChannel::prepare() const {
  auto obs = observation();
  if (auto* why = std::get_if<std::string>(&obs)) return *why;
  Job j;
  j.obs = std::move(std::get<observation::Observation>(obs));
  memory_.fill(j);
  return j;
}

uint64_t VehicleChannel::commit(const ChunkResult& r) {
  ChunkResult numbered = r;  // the memory keys its verdicts by the sequence number sent
  numbered.sequence = ++sequence_;
  memory_.commit(numbered);
  last_t_obs_ns_ = r.t_obs_ns;
  return sequence_;
}

void ChunkMemory::fill(Job& j) const {
  j.previous.reset();
  j.previous_sent.reset();
  if (chained_) {
    j.previous = chained_->actions;
    j.previous_t_obs_ns = chained_->t_obs_ns;  // the guidance interval counts from its observation
    j.previous_sent = chained_->sent;
  }
  j.expected_latency_s = latency_.expected();
}

namespace {

template <class Sent, class Id>
auto find_sent(Sent& recent, const Id& chunk) {
  return std::find_if(recent.begin(), recent.end(), [&](const auto& s) {
    return s.sequence == chunk.sequence && s.t_obs_ns == chunk.t_obs_ns && s.t_exec_ns == chunk.t_exec_ns;
  });
}

}  // namespace

bool ChunkMemory::sent(const ChunkId& chunk) const {
  return find_sent(recent_, chunk) != recent_.end();
}

bool ChunkMemory::on_report(const ChunkId& chunk, bool accepted) {
  auto it = find_sent(recent_, chunk);
  if (it == recent_.end()) return false;
  if (accepted) {
    it->accepted = true;
    it->refused = false;
    if (chained_ && chained_->sequence >= it->sequence) return false;
    chained_ = *it;  // after a refusal that turned out not to be this chunk's verdict
    return true;
  }
  if (it->accepted) return false;  // flown: this refusal is a replay's
  it->refused = true;
  if (!chained_ || chained_->sequence != chunk.sequence) return false;  // not what the next chunk starts from
  chained_.reset();
  for (auto older = recent_.rbegin(); older != recent_.rend(); ++older)
    if (!older->refused && older->sequence < chunk.sequence) {
      chained_ = *older;
      break;
    }
  return true;
}

void ChunkMemory::forget() {
  chained_.reset();
}

void ChunkMemory::commit(const ChunkResult& r) {
  Sent s;
  s.sequence = r.sequence;
  s.actions = r.actions;
  s.t_obs_ns = r.t_obs_ns;
  s.t_exec_ns = r.t_exec_ns;
  if (r.t_exec_ns > 0) s.sent = trajectory::SentChunk{model::rows_of(r.actions), r.t_exec_ns, r.start};
  recent_.push_back(s);
  if (recent_.size() > 16) recent_.pop_front();
  chained_ = std::move(s);
}

std::variant<ChunkResult, std::string> InferenceEngine::infer(VehicleChannel& ch) {
  auto job = ch.prepare();
  if (auto* why = std::get_if<std::string>(&job)) return *why;
  auto out = run(std::get<Job>(job), ch.rng());
  if (auto* r = std::get_if<ChunkResult>(&out)) r->sequence = ch.commit(*r);
  return out;
}

std::variant<ChunkResult, std::string> InferenceEngine::run(const Job& job, std::mt19937_64& rng) {
  return std::move(run_batch({&job}, {&rng}).front());
}

std::vector<std::variant<ChunkResult, std::string>> InferenceEngine::run_batch(
    const std::vector<const Job*>& jobs, const std::vector<std::mt19937_64*>& rngs) {
  const size_t n = jobs.size();
  std::vector<std::variant<ChunkResult, std::string>> out(n);
  std::vector<ChunkResult> results(n);
  std::vector<observation::Observation> observations(n);
  std::vector<sampler::BatchItem> items(n);
  const int64_t start_ns = clock_.now_ns();
  auto fail_all = [&](const std::string& why) {
    for (auto& o : out) o = why;
    return out;
  };
  try {
    const auto info = model_.info();
    if (settings_.guidance == sampler::GuidanceMode::Rtc && !info.supports_vjp)
      return fail_all("guidance rtc needs a VJP and model '" + info.id + "' has none (use rtc_hard)");
    for (size_t i = 0; i < n; ++i) {
      const Job& job = *jobs[i];
      observation::Observation& obs = observations[i] = job.obs;  // frames are shared, the copy is small
      ChunkResult& r = results[i];
      r.start_ns = start_ns;
      r.t_obs_ns = obs.t_obs_ns;
      r.state = obs.state;
      r.padded_frames = obs.padded;
      r.model_id = info.id;
      // Guidance from the previous chunk of this vehicle, by the shared index arithmetic.
      sampler::Guidance& g = items[i].guidance;
      g.mode = settings_.guidance;
      const double t_infer = settings_.guidance_latency_s > 0 ? settings_.guidance_latency_s : job.expected_latency_s;
      const trajectory::Anchor observed{0, obs.state.position, obs.state.velocity, obs.state.acceleration,
                                        trajectory::heading_of(obs.state.orientation.toRotationMatrix())};
      r.start = observed;
      if (settings_.plan_ahead) {
        // Planned from where the vehicle will be at t_exec: the reference the previous chunk sets
        // there, else the observed state carried forward.
        const auto ps = trajectory::plan_start(obs.t_obs_ns, observed, job.expected_latency_s, job.previous_sent,
                                               settings_.spec(), settings_.yaw);
        r.t_exec_ns = ps.t_exec_ns;
        r.start = ps.start;
        obs.plan = {true, ps.t_exec_ns, ps.start.p, ps.start.v, ps.start.a, ps.start.yaw};
        if (ps.shift >= 0 && job.previous && g.mode != sampler::GuidanceMode::None) {
          // Both chunks are expressed from consecutive points of one reference: new action i and
          // previous action shift + i start (within a fraction of t_data) at the same time.
          g.previous = &*job.previous;
          g.overlap = sampler::planned_overlap(g.mode, t_infer, ps.shift, settings_.t_data, settings_.num_actions,
                                               settings_.guidance_max_prefix);
        }
      } else if (job.previous && g.mode != sampler::GuidanceMode::None) {
        const double interval = static_cast<double>(obs.t_obs_ns - job.previous_t_obs_ns) * 1e-9;
        g.previous = &*job.previous;
        g.overlap = g.mode == sampler::GuidanceMode::Self
                        ? sampler::self_guidance_overlap(t_infer, interval, settings_.t_data, settings_.num_actions)
                        : sampler::rtc_overlap(t_infer, interval, settings_.t_data, settings_.num_actions);
      }
      items[i].x0 = sampler::gaussian_noise(settings_.num_actions, settings_.action_dim, *rngs[i]);
    }
    // Model time: what a worker reports computing, or the calls timed here for in-process models
    // (the batch's, shared by its chunks: each waited for all of it).
    const double remote_before = model_.remote_compute_s();
    double local_s = 0;
    auto timed = [&local_s](auto&& call) {
      const auto t0 = std::chrono::steady_clock::now();
      auto result = call();
      local_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return result;
    };
    auto contexts = timed([&] { return model_.encode_batch(observations); });
    if (contexts.size() != n) return fail_all("model error: encode_batch returned a wrong number of contexts");
    std::vector<model::ModelContext*> ctxs;
    for (auto& c : contexts) ctxs.push_back(c.get());
    const auto bound = model::bind_batch(model_, ctxs, settings_.guidance == sampler::GuidanceMode::Rtc);
    sampler::BatchFlowField field;
    field.velocity = [&](const sampler::BatchFlowField::Items& which, const std::vector<sampler::Chunk>& xs,
                         double sigma) { return timed([&] { return bound.velocity(which, xs, sigma); }); };
    if (bound.vjp)
      field.vjp = [&](const sampler::BatchFlowField::Items& which, const std::vector<sampler::Chunk>& xs, double sigma,
                      const std::vector<sampler::Chunk>& es) {
        return timed([&] { return bound.vjp(which, xs, sigma, es); });
      };
    auto samples = sampler::sample_batch(field, items, settings_.sampler);
    const double model_s = remote_before >= 0 ? model_.remote_compute_s() - remote_before : local_s;
    for (size_t i = 0; i < n; ++i) {
      if (!samples[i].error.empty()) {
        out[i] = "sampler refused the model's output: " + samples[i].error;
        continue;
      }
      ChunkResult& r = results[i];
      r.model_s = model_s;
      r.actions = std::move(samples[i].result.chunk);
      // Actions in their canonical ranges (same endpoints): the onboard checks refuse e.g. psi = 3.145.
      for (Eigen::Index k = 0; k < r.actions.rows(); ++k) {
        trajectory::Vec9 a = r.actions.row(k).transpose();
        if (!a.allFinite()) continue;  // left for the onboard check to refuse, with the action named
        r.actions.row(k) = trajectory::Action::from_vector(a).canonical().to_vector().transpose();
      }
      r.guidance = samples[i].result.applied;
      r.guided_prefix = samples[i].result.guided_prefix;
      out[i] = std::move(r);
    }
  } catch (const model::ModelError& e) {
    return fail_all(std::string("model error: ") + e.what());
  } catch (const sampler::SamplerError& e) {
    return fail_all(std::string("sampler refused the model's output: ") + e.what());
  }
  if (settings_.emulated_latency_s > 0) {
    const auto t0 = std::chrono::steady_clock::now();
    wait_until(start_ns + time::from_seconds(settings_.emulated_latency_s));
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (auto& o : out)
      if (auto* r = std::get_if<ChunkResult>(&o)) r->emulated_wait_s = waited;
  }
  const int64_t end_ns = clock_.now_ns();
  for (auto& o : out)
    if (auto* r = std::get_if<ChunkResult>(&o)) r->end_ns = end_ns;
  return out;
}

}  // namespace aeroact::inference
