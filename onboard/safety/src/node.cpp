#include "aeroact/safety/node.hpp"

#include <sstream>
#include <thread>

#include "aeroact/config/config.hpp"
#include "aeroact/log/log.hpp"
#include "aeroact/topics/topics.hpp"

namespace aeroact::safety {
namespace {

constexpr const char* kLog = "safety";
constexpr std::chrono::milliseconds kWitnessPeriod{5};  // each CPU witness wakes this often
namespace OC = aeroact_msgs::msg::OperatorCommand_Constants;

bool request_of(uint8_t code, OperatorRequest& out) {
  switch (code) {
    case OC::ARM:
      out = OperatorRequest::Arm;
      return true;
    case OC::DISARM:
      out = OperatorRequest::Disarm;
      return true;
    case OC::TAKEOFF:
      out = OperatorRequest::Takeoff;
      return true;
    case OC::START_MISSION:
      out = OperatorRequest::StartMission;
      return true;
    case OC::HOLD:
      out = OperatorRequest::Hold;
      return true;
    case OC::LAND:
      out = OperatorRequest::Land;
      return true;
    case OC::KILL:
      out = OperatorRequest::Kill;
      return true;
    case OC::RESET:
      out = OperatorRequest::Reset;
      return true;
    default:
      return false;
  }
}

uint8_t action_code(Action a) {
  namespace C = aeroact_msgs::msg::SafetyStatus_Constants;
  switch (a) {
    case Action::Hold:
      return C::ACTION_HOLD;
    case Action::Land:
      return C::ACTION_LAND;
    case Action::FcFailsafe:
      return C::ACTION_FC_FAILSAFE;
    case Action::Kill:
      return C::ACTION_KILL;
    case Action::None:
      break;
  }
  return C::ACTION_NONE;
}

}  // namespace

SafetyNode::SafetyNode(SafetySettings settings, transport::Node& node)
    : monitor_(settings), settings_(std::move(settings)), vehicle_id_(node.vehicle_id()), clock_(node.clock()) {
  using transport::SampleInfo;
  fc_pub_ = node.create_publisher(topics::kFcCommand);
  // Real time: tracker commands go out on receipt. Lockstep: from the step of each tick (the
  // simulator waits for the command stamped with its tick; nothing waits on a loop's phase).
  monitor_.set_forward_on_receipt(!clock_.simulated());
  mode_pub_ = node.create_publisher(topics::kFlightMode);
  status_pub_ = node.create_publisher(topics::kSafetyStatus);
  instruction_pub_ = node.create_publisher(topics::kInstruction);
  ack_pub_ = node.create_publisher(topics::kOperatorAck);
  operator_sub_ = node.create_subscription(
      topics::kOperatorCommand.with_depth(50),
      [this](const aeroact_msgs::msg::OperatorCommand& m, const SampleInfo&) { on_operator(m); });
  mocap_sub_ = node.create_subscription(
      topics::kMocapPose.with_depth(10), [this](const geometry_msgs::msg::PoseStamped& m, const SampleInfo&) {
        const auto& p = m.pose().position();
        const auto& q = m.pose().orientation();
        std::lock_guard lock(mutex_);
        last_pose_arrival_ = std::chrono::steady_clock::now();
        monitor_.on_mocap({time::to_seconds(m.header().stamp()), Vec3(p.x(), p.y(), p.z()),
                           Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z())});
      });
  estimator_sub_ = node.create_subscription(
      topics::kEstimatorStatus, [this](const aeroact_msgs::msg::EstimatorStatus& m, const SampleInfo&) {
        std::lock_guard lock(mutex_);
        monitor_.on_estimator_status(now(),
                                     m.health() != aeroact_msgs::msg::EstimatorStatus_Constants::HEALTH_OK &&
                                         m.health() != aeroact_msgs::msg::EstimatorStatus_Constants::HEALTH_DEGRADED);
      });
  state_sub_ =
      node.create_subscription(topics::kState, [this](const aeroact_msgs::msg::StateSnapshot& m, const SampleInfo&) {
        const auto& q = m.orientation();
        std::lock_guard lock(mutex_);
        monitor_.on_estimator_state(time::to_seconds(m.stamp()), Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()));
      });
  imu_sub_ =
      node.create_subscription(topics::kImu.with_depth(20), [this](const sensor_msgs::msg::Imu& m, const SampleInfo&) {
        const auto& w = m.angular_velocity();
        const auto& a = m.linear_acceleration();
        std::lock_guard lock(mutex_);
        monitor_.on_imu(time::to_seconds(m.header().stamp()), Vec3(w.x(), w.y(), w.z()), Vec3(a.x(), a.y(), a.z()));
      });
  tracker_cmd_sub_ = node.create_subscription(
      topics::kTrackerCommand, [this](const aeroact_msgs::msg::ControlCommand& m, const SampleInfo&) {
        std::lock_guard lock(mutex_);
        const auto& w = m.body_rates();
        monitor_.on_tracker_command(now(), {m.collective_thrust_n(), Vec3(w.x(), w.y(), w.z())});
        if (const auto c = monitor_.command_to_forward()) publish_fc(time::to_seconds(m.header().stamp()), *c);
      });
  tracker_status_sub_ = node.create_subscription(topics::kTrackerStatus,
                                                 [this](const aeroact_msgs::msg::TrackerStatus& m, const SampleInfo&) {
                                                   std::lock_guard lock(mutex_);
                                                   monitor_.on_tracker_status(now(), m.reference_age_s());
                                                 });
  heartbeat_sub_ = node.create_subscription(topics::kOffboardHeartbeat,
                                            [this](const aeroact_msgs::msg::Heartbeat& m, const SampleInfo&) {
                                              if (m.health() == aeroact_msgs::msg::Heartbeat_Constants::HEALTH_ERROR)
                                                return;  // alive but not serving
                                              std::lock_guard lock(mutex_);
                                              monitor_.on_offboard_heartbeat(now());
                                            });
}

SafetyNode::~SafetyNode() {
  operator_sub_.reset();
  mocap_sub_.reset();
  estimator_sub_.reset();
  state_sub_.reset();
  imu_sub_.reset();
  tracker_cmd_sub_.reset();
  tracker_status_sub_.reset();
  heartbeat_sub_.reset();
}

double SafetyNode::now() const {
  return clock_.now_s();
}

void SafetyNode::publish_mode(double t) {
  aeroact_msgs::msg::FlightMode m;
  m.header().stamp(time::from_ns(time::from_seconds(t)));
  m.vehicle_id(vehicle_id_);
  m.mode(to_wire(monitor_.mode()));
  m.previous_mode(to_wire(monitor_.previous_mode()));
  m.reason(monitor_.reason());
  mode_pub_->publish(m);
  log::info(kLog, "mode ", to_string(monitor_.previous_mode()), " -> ", to_string(monitor_.mode()), ": ",
            monitor_.reason());
}

void SafetyNode::on_operator(const aeroact_msgs::msg::OperatorCommand& msg) {
  std::lock_guard lock(mutex_);
  if (msg.vehicle_id() != vehicle_id_) return;
  if (auto it = answered_.find(msg.sequence_number()); it != answered_.end()) {
    ack_pub_->publish(it->second);  // a repeat: same answer, no second execution
    return;
  }
  const double t = now();
  aeroact_msgs::msg::OperatorAck ack;
  ack.header().stamp(time::from_ns(time::from_seconds(t)));
  ack.vehicle_id(vehicle_id_);
  ack.sequence_number(msg.sequence_number());
  ack.command(msg.command());
  OperatorRequest request;
  const Mode before = monitor_.mode();
  if (!request_of(msg.command(), request)) {
    ack.accepted(false);
    ack.reason("unknown operator command " + std::to_string(msg.command()));
  } else {
    const auto result = monitor_.on_operator(t, request, msg.instruction());
    ack.accepted(result.accepted);
    ack.reason(result.reason);
    log::info(kLog, "operator ", to_string(request), ": ", result.accepted ? "accepted" : "refused", " (",
              result.reason, ")");
    if (result.accepted && request == OperatorRequest::StartMission) {
      aeroact_msgs::msg::Instruction instruction;
      instruction.header().stamp(time::from_ns(time::from_seconds(t)));
      instruction.vehicle_id(vehicle_id_);
      instruction.task_kind(msg.task_kind());
      instruction.text(msg.instruction());
      instruction_pub_->publish(instruction);
    }
  }
  ack.mode(to_wire(monitor_.mode()));
  ack_pub_->publish(ack);
  answered_[msg.sequence_number()] = ack;
  if (answered_.size() > 256) answered_.erase(answered_.begin());
  if (monitor_.mode() != before) publish_mode(t);
}

void SafetyNode::publish_fc(double stamp_s, const FcCommand& command) {
  aeroact_msgs::msg::ControlCommand c;
  c.header().stamp(time::from_ns(time::from_seconds(stamp_s)));
  c.header().frame_id("base_link");
  c.vehicle_id(vehicle_id_);
  c.sequence_number(++command_sequence_);
  c.collective_thrust_n(command.collective_thrust_n);
  c.body_rates().x(command.body_rates.x());
  c.body_rates().y(command.body_rates.y());
  c.body_rates().z(command.body_rates.z());
  c.source(command.from_tracker ? aeroact_msgs::msg::ControlCommand_Constants::SOURCE_TRACKER
                                : aeroact_msgs::msg::ControlCommand_Constants::SOURCE_SAFETY);
  c.arm(command.arm);
  fc_pub_->publish(c);
}

void SafetyNode::step(double t) {
  std::lock_guard lock(mutex_);
  const Mode before = monitor_.mode();
  watch_cpus(t);
  const auto out = monitor_.step(t);
  if (monitor_.stalls() > stalls_logged_) {
    stalls_logged_ = monitor_.stalls();
    if (stalls_logged_ <= 20 || stalls_logged_ % 100 == 0)
      log::warn(kLog, "own step ", monitor_.last_stall_s(), " s after the one before (stall ", stalls_logged_,
                "): the host froze; silence triggers leave the frozen time out");
  }
  if (out.command) publish_fc(t, *out.command);
  if (monitor_.mode() != before) publish_mode(t);
  if (steps_++ % std::max(1, static_cast<int>(settings_.rate_hz / 10)) == 0) {
    aeroact_msgs::msg::SafetyStatus s;
    s.header().stamp(time::from_ns(time::from_seconds(t)));
    s.vehicle_id(vehicle_id_);
    s.mode(to_wire(monitor_.mode()));
    s.active_triggers(monitor_.active_triggers());
    s.action(action_code(monitor_.last_action()));
    s.reason(monitor_.reason());
    s.mocap_age_s(monitor_.mocap_age(t));
    s.heartbeat_age_s(monitor_.heartbeat_age(t));
    s.reference_age_s(monitor_.reference_age());
    s.estimator_healthy(monitor_.estimator_healthy(t));
    status_pub_->publish(s);
  }
}

void SafetyNode::watch_cpus(double t) {
  if (!witness_) return;
  const auto silent = witness_->longest_silence();
  if (silent.seconds > settings_.stall_after_s) {
    // Frozen from the witness's next wake-up after its last: one period after it last ran.
    monitor_.on_cpu_freeze(t - silent.seconds + kWitnessPeriod.count() * 1e-3, t);
    if (freeze_.cpu < 0 || silent.seconds > freeze_.seconds) {
      if (freeze_.cpu >= 0 && freeze_.seconds < 1.0 && silent.seconds >= 1.0)
        log::warn(kLog, "cpu ", silent.cpu, " has run nothing of ours for 1 s (a real-time task hogging it?): ",
                  "silence triggers are slower by up to two timeouts while it lasts");
      freeze_ = silent;
    }
  } else if (freeze_.cpu >= 0) {
    log::warn(kLog, "cpu ", freeze_.cpu, " ran nothing of ours for ", freeze_.seconds,
              " s (a part of the host froze; freeze ", monitor_.cpu_freezes(),
              "): silence triggers left that time out");
    freeze_ = {};
  }
}

std::string SafetyNode::summary() {
  std::lock_guard lock(mutex_);
  std::ostringstream out;
  out << "final mode " << to_string(monitor_.mode()) << ", invalid tracker commands "
      << monitor_.invalid_tracker_commands() << ", own stalls " << monitor_.stalls();
  if (monitor_.stalls() > 0) out << " (last " << monitor_.last_stall_s() << " s)";
  if (witness_) out << ", cpu freezes " << monitor_.cpu_freezes();
  return out.str();
}

bool SafetyNode::may_exit(const std::atomic<bool>* now_flag) {
  const auto wall = std::chrono::steady_clock::now();
  std::lock_guard lock(mutex_);
  if (now_flag && *now_flag) {
    if (stopping_since_) log::warn(kLog, "a second signal: exiting now, in mode ", to_string(monitor_.mode()));
    return true;
  }
  const bool poses = wall - last_pose_arrival_ < std::chrono::seconds(1);
  if (!stopping_since_) {
    // Never leave an airborne vehicle to the FC's failsafe when it can still be landed.
    if (!poses || !monitor_.land_before_stopping(now())) return true;
    stopping_since_ = wall;
    log::warn(kLog, "asked to stop while airborne: landing and disarming first (a second signal exits now)");
    publish_mode(now());
    return false;
  }
  if (monitor_.mode() == Mode::Disarmed || monitor_.mode() == Mode::Killed) {
    log::info(kLog, "landed and ", to_string(monitor_.mode()), ": exiting");
    return true;
  }
  if (!poses) {
    log::warn(kLog, "no mocap pose for 1 s while landing to stop: exiting, the FC's own failsafe flies");
    return true;
  }
  if (wall - *stopping_since_ > std::chrono::duration<double>(settings_.stop_land_timeout_s)) {
    log::warn(kLog, "not landed ", settings_.stop_land_timeout_s, " s after the stop request: exiting in mode ",
              to_string(monitor_.mode()));
    return true;
  }
  return false;
}

void SafetyNode::run(const std::atomic<bool>& stop, const std::atomic<bool>* now_flag) {
  {
    std::lock_guard lock(mutex_);
    publish_mode(now());
  }
  if (clock_.simulated()) {
    int64_t last = -1;
    while (!stop || !may_exit(now_flag)) {
      // One step per simulation tick; the simulator waits for the command stamped with it.
      if (!clock_.wait_until(last + 1, std::chrono::milliseconds(100))) continue;
      const int64_t t = clock_.now_ns();
      if (t <= last) continue;
      last = t;
      step(time::to_seconds(t));
    }
    return;
  }
  if (settings_.cpu_witness) witness_ = std::make_unique<host::CpuWitness>(kWitnessPeriod);
  const auto period = std::chrono::duration<double>(1.0 / settings_.rate_hz);
  auto next = std::chrono::steady_clock::now();
  while (!stop || !may_exit(now_flag)) {
    step(now());
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
}

}  // namespace aeroact::safety
