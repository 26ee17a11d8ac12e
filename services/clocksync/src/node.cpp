#include "aeroact/clocksync/node.hpp"

#include <chrono>
#include <thread>

#include "aeroact/config/checked.hpp"
#include "aeroact/config/config.hpp"
#include "aeroact/log/log.hpp"
#include "aeroact/topics/topics.hpp"

namespace aeroact::clocksync {
namespace {
constexpr const char* kLog = "clocksync";
}

ClockSyncSettings ClockSyncSettings::from_config(const config::Config& cfg) {
  using config::Bound;
  ClockSyncSettings s;
  const std::string b = "clocksync.";
  s.rate_hz = config::get_number(cfg, b + "rate_hz", Bound::Positive);
  s.estimator.window_s = config::get_number(cfg, b + "window_s", Bound::Positive);
  s.estimator.bins = static_cast<int>(config::get_number(cfg, b + "bins", Bound::Positive));
  s.estimator.step_threshold_s = config::get_number(cfg, b + "step_threshold_s", Bound::Positive);
  s.estimator.max_drift = 1e-6 * config::get_number(cfg, b + "max_drift_ppm", Bound::Positive);
  s.estimator.step_confirmations = static_cast<int>(config::get_number(cfg, b + "step_confirmations", Bound::Positive));
  s.inject_offset_s = config::get_number(cfg, b + "server.inject_offset_s");
  s.inject_drift_ppm = config::get_number(cfg, b + "server.inject_drift_ppm");
  return s;
}

ShiftedClock::ShiftedClock(const time::Clock& base, double offset_s, double drift_ppm)
    : base_(base), origin_ns_(base.now_ns()), offset_s_(offset_s), drift_(drift_ppm * 1e-6) {}

int64_t ShiftedClock::now_ns() const {
  const int64_t t = base_.now_ns();
  return t + time::from_seconds(offset_s_ + drift_ * static_cast<double>(t - origin_ns_) * 1e-9) + extra_ns_.load();
}

bool ShiftedClock::wait_until(int64_t ns, std::chrono::milliseconds wall_timeout) {
  // Offset and drift are small: poll the shifted time against a wall deadline.
  const auto deadline = std::chrono::steady_clock::now() + wall_timeout;
  while (now_ns() < ns) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

ClockSyncServer::ClockSyncServer(const time::Clock& clock, transport::Node& node,
                                 const std::vector<std::string>& namespaces)
    : clock_(clock) {
  const std::vector<std::string> served = namespaces.empty() ? std::vector<std::string>{""} : namespaces;
  for (const auto& ns : served) {
    // "": the node's namespace. The ping's callback owns its pong publisher.
    std::shared_ptr<transport::Publisher<aeroact_msgs::msg::ClockSync>> pong =
        node.create_publisher(topics::kClockPong.in_namespace(ns));
    auto on_ping = [this, pong](const aeroact_msgs::msg::ClockSync& m, const transport::SampleInfo&) {
      auto reply = m;
      reply.t2(time::from_ns(clock_.now_ns()));  // receipt, as early as the callback allows
      reply.header().stamp(reply.t2());
      reply.t3(time::from_ns(clock_.now_ns()));  // and the reply, as late as possible
      pong->publish(reply);
      ++answered_;
    };
    ping_subs_.push_back(node.create_subscription(topics::kClockPing.with_depth(20).in_namespace(ns), on_ping));
  }
}

ClockSyncServer::~ClockSyncServer() {
  ping_subs_.clear();
}

ClockSyncClient::ClockSyncClient(const ClockSyncSettings& s, const time::Clock& clock, uint32_t vehicle_id,
                                 uint32_t client_id, transport::Node& node)
    : settings_(s), clock_(clock), vehicle_id_(vehicle_id), client_id_(client_id), estimator_(s.estimator) {
  ping_pub_ = node.create_publisher(topics::kClockPing);
  offset_pub_ = node.create_publisher(topics::kClockOffset);
  pong_sub_ = node.create_subscription(
      topics::kClockPong.with_depth(20),
      [this](const aeroact_msgs::msg::ClockSync& m, const transport::SampleInfo&) { on_pong(m); });
  thread_ = std::thread([this] { ping_loop(); });
}

ClockSyncClient::~ClockSyncClient() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  pong_sub_.reset();
}

void ClockSyncClient::ping_loop() {
  const auto period = std::chrono::duration<double>(1.0 / settings_.rate_hz);
  auto next = std::chrono::steady_clock::now();
  while (!stop_) {
    aeroact_msgs::msg::ClockSync ping;
    ping.vehicle_id(vehicle_id_);
    ping.client_id(client_id_);
    {
      std::lock_guard lock(mutex_);
      ping.sequence_number(++sequence_);
    }
    ping.t1(time::from_ns(clock_.now_ns()));
    ping.header().stamp(ping.t1());
    ping_pub_->publish(ping);
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    while (!stop_ && std::chrono::steady_clock::now() < next) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void ClockSyncClient::on_pong(const aeroact_msgs::msg::ClockSync& m) {
  const int64_t t4 = clock_.now_ns();
  if (m.client_id() != client_id_ || m.vehicle_id() != vehicle_id_) return;  // another client's answer
  Exchange e{time::to_ns(m.t1()), time::to_ns(m.t2()), time::to_ns(m.t3()), t4};
  aeroact_msgs::msg::ClockOffset out;
  {
    std::lock_guard lock(mutex_);
    bool accepted = false;
    if (const auto step = estimator_.add(e, &accepted)) {
      last_step_s_ = step->size_s;
      log::warn(kLog, "clock step detected: offboard minus onboard changed by ", step->size_s, " s");
    }
    if (!accepted) {
      log::warn(kLog, "exchange ", m.sequence_number(), " refused: stamps out of order (round trip ", e.delay_s(),
                " s)");
      return;
    }
    const auto est = estimator_.estimate(t4);
    out.valid(est.valid);
    out.offset_s(est.offset_s);
    out.drift_ppm(est.drift * 1e6);
    out.uncertainty_s(est.uncertainty_s);
    out.min_round_trip_s(est.min_delay_s);
    out.samples(static_cast<uint32_t>(est.samples));
    out.steps(static_cast<uint32_t>(estimator_.steps()));
    out.last_step_s(last_step_s_);
  }
  out.header().stamp(time::from_ns(t4));
  out.vehicle_id(vehicle_id_);
  offset_pub_->publish(out);
}

OffsetEstimate ClockSyncClient::estimate() const {
  std::lock_guard lock(mutex_);
  return estimator_.estimate(clock_.now_ns());
}

int ClockSyncClient::steps() const {
  std::lock_guard lock(mutex_);
  return estimator_.steps();
}

}  // namespace aeroact::clocksync
