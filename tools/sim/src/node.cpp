#include "aeroact/sim/node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "aeroact/config/config.hpp"
#include "aeroact/log/log.hpp"
#include "aeroact/sim/wire.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/topics/topics.hpp"
#include "aeroact/trajectory/frames.hpp"

namespace aeroact::sim {
namespace {

constexpr const char* kLog = "sim";

}  // namespace

SimNodeSettings SimNodeSettings::from_config(const config::Config& cfg) {
  SimNodeSettings s;
  const auto mode = cfg.get<std::string>("sim.clock.mode");
  if (mode == "realtime")
    s.mode = ClockMode::Realtime;
  else if (mode == "lockstep")
    s.mode = ClockMode::Lockstep;
  else
    throw config::ConfigError("config key 'sim.clock.mode': '" + mode + "' is not realtime | lockstep");
  s.tick_s = cfg.get<double>("sim.clock.tick_s");
  if (!(s.tick_s >= 0.001 && s.tick_s <= 0.1))
    throw config::ConfigError("config key 'sim.clock.tick_s': must be 0.001..0.1 s");
  s.lockstep_timeout_s = cfg.get<double>("sim.clock.lockstep_timeout_s");
  s.other_vehicles = cfg.get<std::vector<std::string>>("sim.fleet.others");
  const auto body = cfg.get<std::vector<double>>("sim.fleet.body_size");
  if (body.size() != 3 || !(body[0] > 0 && body[1] > 0 && body[2] > 0))
    throw config::ConfigError("config key 'sim.fleet.body_size': three positive extents, m");
  s.other_body_size = Vec3(body[0], body[1], body[2]);
  if (!s.other_vehicles.empty() && s.mode == ClockMode::Lockstep)
    throw config::ConfigError(
        "config key 'sim.fleet.others': a fleet runs in real time (sim.clock.mode lockstep: each simulator would "
        "publish its own /clock)");
  return s;
}

std::string command_problem(const aeroact_msgs::msg::ControlCommand& msg, uint32_t vehicle_id) {
  if (msg.vehicle_id() != vehicle_id)
    return "vehicle_id " + std::to_string(msg.vehicle_id()) + " is not this vehicle (" + std::to_string(vehicle_id) +
           ")";
  const auto& w = msg.body_rates();
  if (!std::isfinite(msg.collective_thrust_n()) || !std::isfinite(w.x()) || !std::isfinite(w.y()) ||
      !std::isfinite(w.z()))
    return "non-finite thrust or body rates";
  if (msg.collective_thrust_n() < 0) return "negative collective thrust " + std::to_string(msg.collective_thrust_n());
  return "";
}

SimNode::SimNode(SimNodeSettings settings, transport::Node& node, Simulator& sim, Renderer* renderer)
    : settings_(std::move(settings)), node_(node), vehicle_id_(node.vehicle_id()), sim_(sim), renderer_(renderer) {
  mocap_pub_ = node_.create_publisher(topics::kMocapPose);
  imu_pub_ = node_.create_publisher(topics::kImu);
  truth_pub_ = node_.create_publisher(topics::kGroundTruth);
  status_pub_ = node_.create_publisher(topics::kSimStatus);
  info_pub_ = node_.create_publisher(topics::kCameraInfo);
  instruction_pub_ = node_.create_publisher(topics::kSimInstruction);
  if (renderer_) camera_pub_ = node_.create_publisher(topics::kCameraImage);
  if (settings_.mode == ClockMode::Lockstep) clock_pub_ = node_.create_publisher(topics::kClock);
  command_sub_ = node_.create_subscription(
      topics::kFcCommand,
      [this](const aeroact_msgs::msg::ControlCommand& msg, const transport::SampleInfo&) { on_command(msg); });
  for (const auto& ns : settings_.other_vehicles) {
    if (node_.resolve(topics::kGroundTruth.name, ns) == node_.resolve(topics::kGroundTruth.name))
      throw config::ConfigError("config key 'sim.fleet.others': '" + ns + "' is this simulator's own namespace");
    other_subs_.push_back(node_.create_subscription(
        topics::kGroundTruth.in_namespace(ns),
        [this, ns](const nav_msgs::msg::Odometry& m, const transport::SampleInfo&) {
          const auto& pose = m.pose().pose();
          const Vec3 p(pose.position().x(), pose.position().y(), pose.position().z());
          const Quat q(pose.orientation().w(), pose.orientation().x(), pose.orientation().y(), pose.orientation().z());
          if (!p.allFinite() || !std::isfinite(q.w())) return;
          std::lock_guard lock(mutex_);
          others_[ns] = {p, trajectory::heading_of(q.normalized().toRotationMatrix()), true};
        }));
  }
  if (!settings_.other_vehicles.empty())
    log::info(kLog, "sharing the world with ", settings_.other_vehicles.size(), " other vehicle(s)");
  if (settings_.start_on_mission) {
    sim_.wait_for_mission();
    mission_sub_ = node_.create_subscription(
        topics::kInstruction, [this](const aeroact_msgs::msg::Instruction& m, const transport::SampleInfo&) {
          if (!mission_started_.exchange(true)) log::info(kLog, "mission \"", m.text(), "\": the episode starts now");
        });
  }
}

SimNode::~SimNode() {
  other_subs_.clear();
  command_sub_.reset();
  mission_sub_.reset();
}

void SimNode::on_command(const aeroact_msgs::msg::ControlCommand& msg) {
  const std::string problem = command_problem(msg, vehicle_id_);
  std::lock_guard lock(mutex_);
  if (!problem.empty()) {
    ++stats_.commands_refused;
    log::warn(kLog, "refused ControlCommand seq ", msg.sequence_number(), ": ", problem);
    return;
  }
  const int64_t stamp = time::to_ns(msg.header().stamp());
  if (stamp < newest_command_stamp_) {
    ++stats_.commands_refused;
    log::warn(kLog, "refused ControlCommand seq ", msg.sequence_number(), ": stamp older than the last command");
    return;
  }
  newest_command_stamp_ = stamp;
  pending_ = msg;
  cv_.notify_all();
}

int64_t SimNode::stamp_of(double sim_t) const {
  return (settings_.mode == ClockMode::Lockstep ? 0 : epoch_ns_) + time::from_seconds(sim_t);
}

bool SimNode::command_matched() const {
  return command_sub_->status().matched > 0;
}

void SimNode::publish_sensors() {
  for (const auto& s : sim_.mocap().release(sim_.time()))
    mocap_pub_->publish(mocap_message(s, stamp_of(s.capture_t), sim_.settings().mocap.frame_id));
  for (const auto& s : sim_.imu().release()) imu_pub_->publish(imu_message(s, stamp_of(s.t), sim_.settings().imu));
}

void SimNode::apply_pending_command() {
  std::lock_guard lock(mutex_);
  // The other vehicles of the world where their simulators last put them (a fleet; none else).
  for (auto& [ns, o] : others_)
    if (o.fresh) {
      sim_.place_other_vehicle(ns, o.p, o.yaw, settings_.other_body_size);
      o.fresh = false;
    }
  if (!pending_) return;
  const auto& w = pending_->body_rates();
  sim_.command(pending_->collective_thrust_n(), Vec3(w.x(), w.y(), w.z()), pending_->arm());
  ++stats_.commands;
  pending_.reset();
}

void SimNode::publish_outputs(int64_t stamp_ns) {
  const double t = sim_.time();
  publish_sensors();
  if (t + 1e-9 >= next_truth_t_) {
    next_truth_t_ += 1.0 / sim_.settings().ground_truth_rate_hz;
    status_pub_->publish(status_message(sim_, stamp_ns, vehicle_id_, settings_.episode));
    truth_pub_->publish(ground_truth_message(sim_, stamp_ns));
  }
  if (renderer_ && t + 1e-9 >= next_frame_t_) {
    next_frame_t_ += 1.0 / sim_.settings().camera.rate_hz;
    // Real time: the stamps are the epoch plus simulated time, paced on the steady clock; the
    // system clock may lag them by a fraction of a millisecond (and slews). A camera cannot
    // send a frame before it captured it: wait until the system clock has reached the stamp.
    if (settings_.mode != ClockMode::Lockstep) {
      const int64_t ahead = stamp_ns - time::SystemClock().now_ns();
      if (ahead > 0 && ahead < 50'000'000) std::this_thread::sleep_for(std::chrono::nanoseconds(ahead));
    }
    const auto image = renderer_->render(sim_.scene(), sim_.truth().p, sim_.truth().q);
    sensor_msgs::msg::CompressedImage msg;
    msg.header().stamp(time::from_ns(stamp_ns));
    msg.header().frame_id("camera_optical");
    msg.format("rgb8; jpeg compressed bgr8");
    msg.data(encode_jpeg(image, sim_.settings().camera.jpeg_quality));
    // Lockstep: the frame leaves at its simulation time (the DDS source timestamp carries it, so
    // the latency stages stay on one time base); realtime: the vendor stamps the wall clock.
    camera_pub_->publish(msg, settings_.mode == ClockMode::Lockstep ? std::max<int64_t>(stamp_ns, 1) : 0);
    ++stats_.frames;
  }
}

void SimNode::schedule_dropouts() {
  for (const auto& w : settings_.mocap_dropouts) {
    sim_.mocap().add_dropout({sim_.episode_start() + w.start, w.duration});
    log::info(kLog, "mocap dropout scheduled at ", w.start, " s after the episode start for ", w.duration, " s");
  }
}

SimRunStats SimNode::run(const std::atomic<bool>& stop) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (!sim_.waiting_for_mission()) schedule_dropouts();
  epoch_ns_ = time::SystemClock().now_ns();
  const bool lockstep = settings_.mode == ClockMode::Lockstep;
  info_pub_->publish(camera_info_message(sim_.settings().camera, stamp_of(0)));
  aeroact_msgs::msg::Instruction instruction;
  instruction.header().stamp(time::from_ns(stamp_of(0)));
  instruction.vehicle_id(vehicle_id_);
  instruction.task_kind(sim_.episode().task == world::Task::Search
                            ? aeroact_msgs::msg::Instruction_Constants::TASK_SEARCH
                            : aeroact_msgs::msg::Instruction_Constants::TASK_TRACK);
  instruction.text(sim_.episode().instruction);
  instruction_pub_->publish(instruction);

  if (lockstep) {
    // Wait for a controller: lockstep without one would only measure the timeout.
    // The controller must also hear tick 0: wait until what it flies on is matched too
    // (reliable volatile samples published before matching are not delivered), then let
    // discovery settle.
    const auto deadline = wall_start + std::chrono::duration<double>(settings_.start_timeout_s);
    auto listened = [&] {
      return (status_pub_->status().matched > 0 && truth_pub_->status().matched > 0) ||
             mocap_pub_->status().matched > 0;
    };
    while (!(command_matched() && listened()) && !stop && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (!command_matched())
      log::warn(kLog, "lockstep: no controller on '", node_.resolve(topics::kFcCommand.name), "'; ticking on");
    else
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  log::info(kLog, "running episode '", sim_.episode().scenario, "' seed ", sim_.episode().seed, " (",
            lockstep ? "lockstep" : "realtime", ", ", sim_.episode().duration_s, " s)");

  long k = 0;
  bool warned_unmatched = false;
  // A mission flies on after its episode, unscored, until the vehicle is disarmed on the floor
  // (the operator lands it) or for at most 60 s.
  double over_at = -1;
  auto done = [&] {
    if (!sim_.finished()) return false;
    if (!settings_.start_on_mission || sim_.events().terminated) return true;
    if (over_at < 0) {
      over_at = sim_.time();
      sim_.stop_scoring();
      log::info(kLog, "episode over (scored); flying on until the vehicle is landed and disarmed");
    }
    return sim_.fc().state() == FlightController::State::Disarmed || sim_.time() - over_at > 60;
  };
  while (!stop && !done()) {
    if (mission_started_ && sim_.waiting_for_mission()) {
      sim_.start_mission();
      schedule_dropouts();
    }
    const int64_t tick_stamp = stamp_of(sim_.time());
    if (lockstep) {
      rosgraph_msgs::msg::Clock clock;
      clock.clock(time::from_ns(tick_stamp));
      clock_pub_->publish(clock);
    }
    publish_outputs(tick_stamp);
    // Lockstep: the command for this tick, stamped with it, before simulating on.
    if (lockstep && command_matched()) {
      // While waiting, the tick's clock, status and ground truth are re-sent every 100 ms: a
      // sample can be lost to a reader that matched a moment too late, and receivers key on the
      // stamp, so a repeat is harmless. (Sensor streams are not repeated.)
      const auto deadline =
          std::chrono::steady_clock::now() + std::chrono::duration<double>(settings_.lockstep_timeout_s);
      std::unique_lock lock(mutex_);
      bool got = false;
      while (!(got = newest_command_stamp_ >= tick_stamp || stop) && std::chrono::steady_clock::now() < deadline) {
        if (cv_.wait_for(lock, std::chrono::milliseconds(100),
                         [&] { return newest_command_stamp_ >= tick_stamp || stop; }))
          continue;
        lock.unlock();
        rosgraph_msgs::msg::Clock clock;
        clock.clock(time::from_ns(tick_stamp));
        clock_pub_->publish(clock);
        status_pub_->publish(status_message(sim_, tick_stamp, vehicle_id_, settings_.episode));
        truth_pub_->publish(ground_truth_message(sim_, tick_stamp));
        lock.lock();
      }
      if (!got) {
        ++stats_.lockstep_timeouts;
        log::warn(kLog, "lockstep: no command for t=", sim_.time(), " within ", settings_.lockstep_timeout_s, " s");
      }
      warned_unmatched = false;
    } else if (lockstep && !warned_unmatched) {
      log::warn(kLog, "lockstep: controller gone at t=", sim_.time(), "; the flight controller's failsafe decides");
      warned_unmatched = true;
    }
    apply_pending_command();
    ++k;
    const double next_t = k * settings_.tick_s;
    if (lockstep) {
      sim_.advance_to(next_t);
    } else {
      // Real time: physics step by step, sensors released as they become due, commands applied
      // as they arrive.
      while (sim_.time() + sim_.dt() / 2 < next_t && !stop) {
        sim_.step();
        publish_sensors();
        std::this_thread::sleep_until(wall_start + std::chrono::duration<double>(sim_.time()));
        apply_pending_command();
      }
      // A saturated CPU makes the world run slow: every stamp is then late by as much, which the
      // onboard processes see as old measurements. Said, not hidden.
      const double behind =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count() - sim_.time();
      if (behind > stats_.max_behind_s) stats_.max_behind_s = behind;
      if (behind > 0.05 && sim_.time() - last_behind_warning_t_ >= 5.0) {
        last_behind_warning_t_ = sim_.time();
        log::warn(kLog, "running ", static_cast<int>(behind * 1000), " ms behind real time at t=", sim_.time(),
                  " s (the CPU cannot keep up): sensor stamps are that late");
      }
    }
    ++stats_.ticks;
  }
  // The final state, so scorers and operators see how it ended (delivered before the process
  // goes: the FC's disarm is often what ended the run).
  status_pub_->publish(status_message(sim_, stamp_of(sim_.time()), vehicle_id_, settings_.episode));
  status_pub_->wait_for_acknowledgments(std::chrono::milliseconds(500));
  stats_.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace aeroact::sim
