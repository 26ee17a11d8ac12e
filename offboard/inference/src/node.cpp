#include "aeroact/inference/node.hpp"

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>

#include "aeroact/config/config.hpp"
#include "aeroact/log/log.hpp"
#include "aeroact/msg/eigen.hpp"
#include "aeroact/topics/topics.hpp"

namespace aeroact::inference {
namespace {

constexpr const char* kLog = "inference";
constexpr uint32_t kHeartbeatNodeId = 1;  // (vehicle_id, node_id) keys the heartbeat instance

}  // namespace

void keep_frame_buffers_in_heap() {
  mallopt(M_MMAP_THRESHOLD, 16 << 20);
  mallopt(M_TRIM_THRESHOLD, 128 << 20);
}

aeroact_msgs::msg::ActionChunk chunk_message(const ChunkResult& r, uint32_t vehicle_id,
                                             const InferenceSettings& settings, int64_t now_ns) {
  aeroact_msgs::msg::ActionChunk c;
  c.header().stamp(time::from_ns(now_ns));
  c.header().frame_id("local");
  c.vehicle_id(vehicle_id);
  c.sequence_number(r.sequence);
  c.model_id(r.model_id);
  c.t_obs(time::from_ns(r.t_obs_ns));
  auto& st = c.state();
  st.stamp(time::from_ns(r.state.stamp_ns));
  st.position(msg::to_point(r.state.position));
  st.orientation(msg::to_quaternion(r.state.orientation));
  st.velocity(msg::to_vector3(r.state.velocity));
  st.acceleration(msg::to_vector3(r.state.acceleration));
  for (size_t i = 0; i < 9; ++i) st.proprioception()[i] = r.state.proprioception[i];
  c.inference_start(time::from_ns(r.start_ns));
  c.inference_end(time::from_ns(r.end_ns));
  c.guidance_mode(static_cast<uint8_t>(r.guidance));
  c.guided_prefix(static_cast<uint16_t>(r.guided_prefix));
  c.t_exec(time::from_ns(r.t_exec_ns));
  c.anchor().position(msg::to_point(r.start.p));
  c.anchor().velocity(msg::to_vector3(r.start.v));
  c.anchor().acceleration(msg::to_vector3(r.start.a));
  c.anchor().yaw(r.start.yaw);
  c.t_data(static_cast<float>(settings.t_data));
  c.segment_duration(static_cast<float>(settings.segment_duration));
  for (int k = 0; k < settings.num_actions; ++k)
    for (int d = 0; d < settings.action_dim; ++d)
      c.actions()[static_cast<size_t>(k * settings.action_dim + d)] = static_cast<float>(r.actions(k, d));
  return c;
}

struct InferenceNode::Vehicle {
  explicit Vehicle(VehicleEntry e, const InferenceSettings& s) : channel(std::move(e), s) {}
  mutable std::mutex mutex;  // guards channel and stats (callbacks vs the scheduler)
  VehicleChannel channel;
  VehicleStats stats;
  std::vector<ChunkTiming> timings;
  // The last frames taken: capture stamp, arrival, in the history (decoded), DDS source
  // timestamp (sender's clock) and our clock at arrival (the chunk's frame_sent / frame_received
  // stages).
  struct Arrival {
    int64_t stamp_ns;
    std::chrono::steady_clock::time_point at, decoded;
    int64_t sent_ns, received_ns;
  };
  std::deque<Arrival> arrivals;
  // Offboard minus onboard clock (aeroact-clocksync's estimate for this vehicle; 0 without one):
  // frame stamps are the onboard clock's, so their age is judged against now - offset.
  int64_t clock_offset_ns = 0;
  // Chunks held back before publishing (inference.execution.hold_chunk_s), oldest first.
  std::deque<std::pair<int64_t, aeroact_msgs::msg::ActionChunk>> held;
  std::string waiting;      // what the vehicle waits for ("" when ready)
  int64_t next_due_ns = 0;  // rate mode
  uint64_t heartbeat_seq = 0;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::ActionChunk>> chunk_pub;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::Heartbeat>> heartbeat_pub;
  std::shared_ptr<transport::Subscription<sensor_msgs::msg::CompressedImage>> camera_sub;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::StateSnapshot>> state_sub;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::Instruction>> instruction_sub;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::ClockOffset>> offset_sub;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::LatencyReport>> latency_sub;
};

InferenceNode::InferenceNode(InferenceSettings settings, transport::Node& node, model::ActionModel& model)
    : settings_(std::move(settings)), clock_(node.clock()) {
  using transport::Qos;
  using transport::SampleInfo;
  engine_ = std::make_unique<InferenceEngine>(settings_, model, clock_);
  for (const auto& entry : settings_.vehicles) {
    auto v = std::make_unique<Vehicle>(entry, settings_);
    Vehicle* vp = v.get();
    v->chunk_pub = node.create_publisher(topics::kActionChunk.in_namespace(entry.ns));
    v->heartbeat_pub = node.create_publisher(topics::kOffboardHeartbeat.in_namespace(entry.ns));
    v->camera_sub = node.create_subscription(
        topics::kCameraImage.with_depth(2).in_namespace(entry.ns),
        [this, vp](const sensor_msgs::msg::CompressedImage& m, const SampleInfo& info) {
          const auto arrival = std::chrono::steady_clock::now();
          const int64_t now = now_ns();
          {
            std::lock_guard lock(vp->mutex);
            const int64_t stamp = time::to_ns(m.header().stamp());
            const auto why = vp->channel.on_frame(stamp, m.format(), m.data(), now - vp->clock_offset_ns);
            if (!why.empty()) {
              log::warn(kLog, vp->channel.entry().ns, ": camera frame refused: ", why);
              return;
            }
            vp->arrivals.push_back({stamp, arrival, std::chrono::steady_clock::now(), info.source_timestamp_ns, now});
            if (vp->arrivals.size() > 64) vp->arrivals.pop_front();
          }
          {
            std::lock_guard wake_lock(wake_mutex_);
            frame_pending_ = true;
          }
          wake_.notify_one();
        });
    v->state_sub = node.create_subscription(topics::kState.in_namespace(entry.ns),
                                            [vp](const aeroact_msgs::msg::StateSnapshot& m, const SampleInfo&) {
                                              observation::VehicleState s;
                                              s.stamp_ns = time::to_ns(m.stamp());
                                              s.position = msg::from_msg(m.position());
                                              s.orientation = msg::from_msg(m.orientation());
                                              s.velocity = msg::from_msg(m.velocity());
                                              s.acceleration = msg::from_msg(m.acceleration());
                                              for (size_t i = 0; i < 9; ++i)
                                                s.proprioception[i] = m.proprioception()[i];
                                              std::lock_guard lock(vp->mutex);
                                              if (const auto why = vp->channel.on_state(s); !why.empty())
                                                log::warn(kLog, vp->channel.entry().ns, ": state refused: ", why);
                                            });
    v->instruction_sub = node.create_subscription(
        topics::kInstruction.in_namespace(entry.ns), [vp](const aeroact_msgs::msg::Instruction& m, const SampleInfo&) {
          std::lock_guard lock(vp->mutex);
          if (const auto why = vp->channel.on_instruction(m.text(), m.task_kind()); !why.empty())
            log::warn(kLog, vp->channel.entry().ns, ": instruction refused: ", why);
          else
            log::info(kLog, vp->channel.entry().ns, ": instruction \"", m.text(), "\"");
        });
    v->offset_sub = node.create_subscription(topics::kClockOffset.in_namespace(entry.ns),
                                             [vp](const aeroact_msgs::msg::ClockOffset& m, const SampleInfo&) {
                                               if (!m.valid() || !std::isfinite(m.offset_s())) return;
                                               std::lock_guard lock(vp->mutex);
                                               vp->clock_offset_ns = time::from_seconds(m.offset_s());
                                             });
    // The expected latency: capture -> chunk received onboard, both on the onboard clock, of
    // every chunk of ours the tracker saw (refused ones too: a late chunk is the measurement that
    // matters; a stranger's chunk, stale or misrouted, says nothing of our latency).
    v->latency_sub = node.create_subscription(
        topics::kLatencyReport.in_namespace(entry.ns),
        [vp](const aeroact_msgs::msg::LatencyReport& m, const SampleInfo&) {
          const int64_t capture = time::to_ns(m.capture()), received = time::to_ns(m.received_onboard());
          if (capture <= 0 || received <= 0 || m.vehicle_id() != vp->channel.entry().id) return;
          const ChunkMemory::ChunkId chunk{m.chunk_sequence(), capture, time::to_ns(m.t_exec())};
          std::lock_guard lock(vp->mutex);
          if (!vp->channel.sent(chunk)) return;
          vp->channel.on_latency(static_cast<double>(received - capture) * 1e-9);
          if (vp->channel.on_report(chunk, m.accepted()) && !m.accepted())
            log::info(kLog, vp->channel.entry().ns, ": chunk ", m.chunk_sequence(), " refused (", m.refusal(),
                      "): the next one is chained onto the last chunk the vehicle flies");
        });
    vehicles_.push_back(std::move(v));
  }
  scheduler_ = std::thread([this] { schedule_loop(); });
  heartbeat_ = std::thread([this] { heartbeat_loop(); });
}

InferenceNode::~InferenceNode() {
  stop_ = true;
  if (scheduler_.joinable()) scheduler_.join();
  if (heartbeat_.joinable()) heartbeat_.join();
  for (auto& v : vehicles_)
    v->camera_sub.reset(), v->state_sub.reset(), v->instruction_sub.reset(), v->offset_sub.reset(),
        v->latency_sub.reset();
}

int64_t InferenceNode::now_ns() const {
  return clock_.now_ns();
}

std::vector<ChunkTiming> InferenceNode::timings(uint32_t vehicle_id) const {
  for (const auto& v : vehicles_)
    if (v->channel.entry().id == vehicle_id) {
      std::lock_guard lock(v->mutex);
      return v->timings;
    }
  return {};
}

VehicleStats InferenceNode::stats(uint32_t vehicle_id) const {
  for (const auto& v : vehicles_)
    if (v->channel.entry().id == vehicle_id) {
      std::lock_guard lock(v->mutex);
      auto s = v->stats;
      s.frames_refused = v->channel.frames_refused();  // the channel counts its refusals
      return s;
    }
  return {};
}

std::optional<Job> InferenceNode::take_job(Vehicle& v) {
  std::lock_guard lock(v.mutex);
  v.waiting = v.channel.not_ready();
  if (!v.waiting.empty() || !v.channel.has_new_frame()) return std::nullopt;
  auto job = v.channel.prepare();
  if (auto* why = std::get_if<std::string>(&job)) {
    v.waiting = *why;  // e.g. no state near the newest frame: waiting, not failing
    return std::nullopt;
  }
  return std::move(std::get<Job>(job));
}

bool InferenceNode::publish_result(Vehicle& v, std::variant<ChunkResult, std::string>& out, const JobTimes& times,
                                   size_t batch_size) {
  std::lock_guard lock(v.mutex);
  if (auto* why = std::get_if<std::string>(&out)) {
    ++v.stats.failures;
    if (v.stats.last_error != *why) log::error(kLog, v.channel.entry().ns, ": no chunk: ", *why);
    v.stats.last_error = *why;
    return false;
  }
  auto& result = std::get<ChunkResult>(out);
  result.sequence = v.channel.commit(result);
  const auto& r = result;
  if (!v.stats.last_error.empty()) log::info(kLog, v.channel.entry().ns, ": model answers again");
  v.stats.last_error.clear();
  auto c = chunk_message(r, v.channel.entry().id, settings_, now_ns());
  const auto arrival = std::find_if(v.arrivals.begin(), v.arrivals.end(),
                                    [&](const Vehicle::Arrival& a) { return a.stamp_ns == r.t_obs_ns; });
  if (arrival != v.arrivals.end())
    c.frame_sent(time::from_ns(arrival->sent_ns)), c.frame_received(time::from_ns(arrival->received_ns));
  if (settings_.hold_chunk_s > 0)
    v.held.emplace_back(now_ns() + time::from_seconds(settings_.hold_chunk_s), std::move(c));
  else
    v.chunk_pub->publish(c);
  ++v.stats.chunks;
  if (batch_size > 1) ++v.stats.batched;
  const auto published = std::chrono::steady_clock::now();
  ChunkTiming timing;
  using Seconds = std::chrono::duration<double>;
  timing.start_to_publish_s = Seconds(published - times.started).count();
  timing.receive_to_publish_s = timing.start_to_publish_s;
  if (arrival != v.arrivals.end()) {
    timing.receive_to_publish_s = Seconds(published - arrival->at).count();
    timing.decode_s = Seconds(arrival->decoded - arrival->at).count();
    timing.queued_s = Seconds(times.taking - arrival->decoded).count();
    timing.prepare_s = Seconds(times.taken - times.taking).count();
  }
  timing.model_s = r.model_s;
  timing.emulated_wait_s = r.emulated_wait_s;
  timing.batch_size = batch_size;
  if (v.timings.size() >= 10000) v.timings.erase(v.timings.begin());
  v.timings.push_back(timing);
  return true;
}

bool InferenceNode::waits_for_fresh_frame(Vehicle& v, int64_t now) const {
  if (now - v.next_due_ns >= time::from_seconds(settings_.frame_wait_s)) return false;  // waited long enough
  // Due: start on a fresh frame (the next one is at most a frame period away) rather than on
  // one that has waited for this slot.
  std::chrono::steady_clock::time_point newest{};
  {
    std::lock_guard lock(v.mutex);
    if (!v.arrivals.empty()) newest = v.arrivals.back().at;
  }
  const double age = std::chrono::duration<double>(std::chrono::steady_clock::now() - newest).count();
  return newest != std::chrono::steady_clock::time_point{} && age > settings_.frame_fresh_s;
}

void InferenceNode::schedule_loop() {
  const int64_t period = settings_.rate_hz > 0 ? time::from_seconds(1.0 / settings_.rate_hz) : 0;
  while (!stop_) {
    bool ran = false;
    int64_t next_release = INT64_MAX;
    for (auto& v : vehicles_) {
      std::lock_guard lock(v->mutex);
      while (!v->held.empty() && v->held.front().first <= now_ns()) {
        v->chunk_pub->publish(v->held.front().second);
        v->held.pop_front();
      }
      if (!v->held.empty()) next_release = std::min(next_release, v->held.front().first);
    }
    const int64_t now = now_ns();
    std::vector<Vehicle*> due;
    for (auto& v : vehicles_)
      if (period == 0 || now >= v->next_due_ns) due.push_back(v.get());
    // A lone vehicle waits for a fresh frame (rate mode, real time); a batch starts on each
    // one's newest (several cameras are not in phase: waiting for all costs as much).
    const bool batched = settings_.batch && due.size() > 1;
    if (period > 0 && !clock_.simulated() && !batched)
      std::erase_if(due, [&](Vehicle* v) { return waits_for_fresh_frame(*v, now); });
    std::vector<Vehicle*> members;
    std::vector<Job> jobs;
    std::vector<JobTimes> times;
    for (Vehicle* v : due) {
      if (stop_) break;
      const auto taking = std::chrono::steady_clock::now();
      if (auto job = take_job(*v))
        members.push_back(v), jobs.push_back(std::move(*job)),
            times.push_back({taking, std::chrono::steady_clock::now(), {}});
    }
    // One model call per step for the batch, or one vehicle after the other.
    const size_t group = settings_.batch ? std::max<size_t>(members.size(), 1) : 1;
    for (size_t first = 0; first < members.size() && !stop_; first += group) {
      const size_t n = std::min(group, members.size() - first);
      std::vector<const Job*> batch_jobs;
      std::vector<std::mt19937_64*> rngs;
      for (size_t i = first; i < first + n; ++i)
        batch_jobs.push_back(&jobs[i]), rngs.push_back(&members[i]->channel.rng());
      const auto started = std::chrono::steady_clock::now();
      for (size_t i = first; i < first + n; ++i) times[i].started = started;
      auto results = engine_->run_batch(batch_jobs, rngs);
      for (size_t i = 0; i < n; ++i) {
        Vehicle& v = *members[first + i];
        const uint64_t failures_before = v.stats.failures;
        if (publish_result(v, results[i], times[first + i], n)) {
          ran = true;
          v.next_due_ns = next_slot(v.next_due_ns, now, period);
        } else if (v.stats.failures != failures_before) {
          v.next_due_ns = now + std::max<int64_t>(period, 100'000'000);  // a failing model is retried calmly
        }
      }
    }
    if (!ran) {
      // Until a frame arrives (back to back) or the next vehicle is due (rate mode; on
      // simulation time the wall wait is short, /clock decides).
      auto wait = std::chrono::milliseconds(clock_.simulated() ? 2 : 20);
      if (period > 0 && !clock_.simulated()) {
        int64_t soonest = INT64_MAX;
        for (const auto& v : vehicles_) soonest = std::min(soonest, v->next_due_ns);
        // Past due: waiting for a fresh frame, whose arrival wakes us.
        const int64_t until = soonest - now_ns();
        if (until > 0) wait = std::min(std::chrono::milliseconds(until / 1'000'000), wait);
      }
      if (next_release != INT64_MAX && !clock_.simulated()) {
        const int64_t until = std::max<int64_t>(0, next_release - now_ns());
        wait = std::min(std::chrono::milliseconds(until / 1'000'000 + 1), wait);
      }
      std::unique_lock lock(wake_mutex_);
      wake_.wait_for(lock, wait, [this] { return frame_pending_ || stop_.load(); });
      frame_pending_ = false;
    }
  }
}

int64_t InferenceNode::next_slot(int64_t due_ns, int64_t pass_ns, int64_t period) const {
  if (period == 0) return 0;
  // A period after this one was due (not after it finished); a late start does not pile up.
  int64_t next = std::max(due_ns + period, now_ns() - period / 2);
  if (!settings_.batch) return next < pass_ns ? pass_ns + period : next;
  // On the shared grid (multiples of the period on the node's clock), so that every vehicle's
  // slots coincide; a first chunk's next slot is the grid point at least half a period away.
  if (next < pass_ns) next = pass_ns + period / 2;
  return (next + period - 1) / period * period;
}

void InferenceNode::heartbeat_loop() {
  const auto period = std::chrono::duration<double>(1.0 / settings_.heartbeat_hz);
  auto next = std::chrono::steady_clock::now();
  while (!stop_) {
    for (auto& v : vehicles_) {
      aeroact_msgs::msg::Heartbeat hb;
      {
        std::lock_guard lock(v->mutex);
        hb.vehicle_id(v->channel.entry().id);
        hb.node_id(kHeartbeatNodeId);
        hb.node_name("aeroact_inference");
        hb.sequence_number(++v->heartbeat_seq);
        namespace C = aeroact_msgs::msg::Heartbeat_Constants;
        if (!v->stats.last_error.empty()) {
          hb.health(C::HEALTH_ERROR);
          hb.detail(v->stats.last_error);
        } else if (!v->waiting.empty()) {
          hb.health(C::HEALTH_DEGRADED);
          hb.detail("waiting: " + v->waiting);
        } else {
          hb.health(C::HEALTH_OK);
          hb.detail(std::to_string(v->stats.chunks) + " chunks");
        }
      }
      hb.header().stamp(time::from_ns(now_ns()));
      v->heartbeat_pub->publish(hb);
    }
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    while (!stop_ && std::chrono::steady_clock::now() < next)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace aeroact::inference
