#include "aeroact/faults/runner.hpp"

#include <signal.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "aeroact/config/config.hpp"
#include "aeroact/faults/hostile.hpp"
#include "aeroact/host/cpu_starve.hpp"
#include "aeroact/host/cpu_witness.hpp"
#include "aeroact/launch/launcher.hpp"
#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/nav_msgs.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/topics/topics.hpp"
#include "aeroact/trajectory/settings.hpp"
#include "aeroact/transport/node.hpp"

namespace aeroact::faults {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
namespace OC = aeroact_msgs::msg::OperatorCommand_Constants;

const char* mode_name(uint8_t m) {
  static const char* names[] = {"disarmed", "armed", "takeoff", "hover", "policy", "hold", "land", "killed"};
  return m < 8 ? names[m] : "?";
}

const char* fc_name(uint8_t s) {
  namespace C = aeroact_msgs::msg::SimStatus_Constants;
  return s == C::FC_DISARMED ? "disarmed" : s == C::FC_ARMED ? "armed" : s == C::FC_FAILSAFE ? "failsafe" : "?";
}

// The SITL world's fence (deploy/config/sitl_world.yaml): the flight must stay inside it.
bool outside_world(const trajectory::Vec3& p) {
  return std::abs(p.x()) > 45 || std::abs(p.y()) > 45 || p.z() > 4;
}

// Per process, by name: pid, state and restarts from the launcher's status.txt.
std::map<std::string, launch::ProcessStatus> launched(const fs::path& file) {
  std::map<std::string, launch::ProcessStatus> out;
  for (auto& p : launch::read_status(file.string())) out[p.name] = std::move(p);
  return out;
}

// The pid of `name`'s restart number `restart` from the launcher's log, or -1 while there is none.
int restarted_pid(const fs::path& log, const std::string& name, int restart) {
  std::ifstream in(log);
  const std::string start = " launch: started " + name + " [";
  const std::string tag = "(restart " + std::to_string(restart) + ")";
  for (std::string line; std::getline(in, line);) {
    const size_t at = line.find(start);
    if (at == std::string::npos || line.find(tag) == std::string::npos) continue;
    const size_t pid = line.find("] pid ", at);
    if (pid != std::string::npos) return std::atoi(line.c_str() + pid + 6);
  }
  return -1;
}

// Everything the runner hears on the domain, with the steady-clock time it arrived.
class Observer {
 public:
  Observer(uint32_t domain, const std::string& keystore, bool hostile) : cfg_(config::Config::defaults()) {
    cfg_.set("transport.network=loopback");
    cfg_.set("transport.domain_id=" + std::to_string(domain));
    cfg_.set("transport.implementation=fastdds");
    if (!keystore.empty()) cfg_.set("transport.security.keystore=" + keystore);  // enclave aeroact_faults
    auto options = transport::NodeOptions::from_config(cfg_, "aeroact_faults", transport::process_environment());
    options.domain_id = domain;
    node_ = std::make_unique<transport::Node>(options);
    using transport::SampleInfo;
    mode_sub_ = node_->create_subscription(
        topics::kFlightMode, [this](const aeroact_msgs::msg::FlightMode& m, const SampleInfo&) {
          std::lock_guard lock(mutex_);
          modes_.push_back({Clock::now(), mode_name(m.mode()), mode_name(m.previous_mode()), m.reason()});
        });
    ack_sub_ = node_->create_subscription(topics::kOperatorAck.with_depth(50),
                                          [this](const aeroact_msgs::msg::OperatorAck& m, const SampleInfo&) {
                                            std::lock_guard lock(mutex_);
                                            acks_[m.sequence_number()] = m;
                                          });
    status_sub_ = node_->create_subscription(topics::kSimStatus,
                                             [this](const aeroact_msgs::msg::SimStatus& m, const SampleInfo&) {
                                               std::lock_guard lock(mutex_);
                                               sim_ = m;
                                             });
    truth_sub_ = node_->create_subscription(
        topics::kGroundTruth.best_effort(), [this](const nav_msgs::msg::Odometry& m, const SampleInfo&) {
          const auto& p = m.pose().pose().position();
          const auto& q = m.pose().pose().orientation();
          const auto& v = m.twist().twist().linear();
          std::lock_guard lock(mutex_);
          const Eigen::Quaterniond quat(q.w(), q.x(), q.y(), q.z());
          truth_.p = trajectory::Vec3(p.x(), p.y(), p.z());
          truth_.v = quat * trajectory::Vec3(v.x(), v.y(), v.z());  // twist in base_link
          truth_.yaw = std::atan2(2 * (q.w() * q.z() + q.x() * q.y()), 1 - 2 * (q.y() * q.y() + q.z() * q.z()));
          if (!start_) start_ = truth_.p;
          left_fence_ = left_fence_ || outside_world(truth_.p);
          max_distance_ = std::max(max_distance_, (truth_.p - *start_).head<2>().norm());
          have_truth_ = true;
        });
    report_sub_ = node_->create_subscription(
        topics::kLatencyReport.with_depth(50), [this](const aeroact_msgs::msg::LatencyReport& m, const SampleInfo&) {
          std::lock_guard lock(mutex_);
          reports_.push_back({Clock::now(), m.chunk_sequence(), m.accepted(), m.refusal()});
        });
    chunk_sub_ = node_->create_subscription(topics::kActionChunk,
                                            [this](const aeroact_msgs::msg::ActionChunk& m, const SampleInfo&) {
                                              if (m.model_id() == "hostile") return;
                                              std::lock_guard lock(mutex_);
                                              overheard_ = m;
                                              overheard_at_ = Clock::now();
                                            });
    op_pub_ = node_->create_publisher(topics::kOperatorCommand);
    if (hostile) {  // (a secured runner may not write chunks: its identity is an operator's)
      chunk_pub_ = node_->create_publisher(topics::kActionChunk);
      replay_pub_ = node_->create_publisher(topics::kActionChunk);
    }
  }
  ~Observer() {
    mode_sub_.reset(), ack_sub_.reset(), status_sub_.reset(), truth_sub_.reset(), report_sub_.reset();
    chunk_sub_.reset();
  }

  struct Mode {
    Clock::time_point at;
    std::string mode, previous, reason;
  };
  struct Report {
    Clock::time_point at;
    uint64_t sequence;
    bool accepted;
    std::string refusal;
  };

  const config::Config& config() const { return cfg_; }
  std::vector<Mode> modes() const {
    std::lock_guard lock(mutex_);
    return modes_;
  }
  std::string mode() const {
    std::lock_guard lock(mutex_);
    return modes_.empty() ? "" : modes_.back().mode;
  }
  std::optional<aeroact_msgs::msg::SimStatus> sim() const {
    std::lock_guard lock(mutex_);
    return sim_;
  }
  std::optional<VehicleView> truth() const {
    std::lock_guard lock(mutex_);
    return have_truth_ ? std::optional<VehicleView>(truth_) : std::nullopt;
  }
  bool left_fence() const {
    std::lock_guard lock(mutex_);
    return left_fence_;
  }
  double max_distance() const {
    std::lock_guard lock(mutex_);
    return max_distance_;
  }
  std::optional<std::pair<aeroact_msgs::msg::ActionChunk, Clock::time_point>> overheard() const {
    std::lock_guard lock(mutex_);
    if (!overheard_) return std::nullopt;
    return std::make_pair(*overheard_, overheard_at_);
  }
  // The first report for `sequence` that arrived after `since`.
  std::optional<Report> report(uint64_t sequence, Clock::time_point since) const {
    std::lock_guard lock(mutex_);
    for (const auto& r : reports_)
      if (r.sequence == sequence && r.at >= since) return r;
    return std::nullopt;
  }
  void publish_chunk(const aeroact_msgs::msg::ActionChunk& c) { chunk_pub_->publish(c); }
  // From a writer of its own: a replayer that never numbered anything (the sequence guard is
  // per writer; what refuses this one is the hand-off's order and lateness rules).
  void replay_chunk(const aeroact_msgs::msg::ActionChunk& c) { replay_pub_->publish(c); }

  // One operator command, repeated until answered (discovery may be one-sided for a moment).
  std::optional<aeroact_msgs::msg::OperatorAck> command(uint8_t code, const std::string& instruction, uint8_t task,
                                                        double timeout_s) {
    aeroact_msgs::msg::OperatorCommand msg;
    msg.header().stamp(time::from_ns(time::SystemClock().now_ns()));
    msg.vehicle_id(0);
    msg.sequence_number((static_cast<uint64_t>(getpid()) << 32) + ++commands_);
    msg.command(code);
    msg.instruction(instruction);
    msg.task_kind(task);
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    auto next = Clock::now();
    while (Clock::now() < deadline) {
      if (Clock::now() >= next) {
        op_pub_->publish(msg);
        next += std::chrono::milliseconds(300);
      }
      {
        std::lock_guard lock(mutex_);
        if (auto it = acks_.find(msg.sequence_number()); it != acks_.end()) return it->second;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return std::nullopt;
  }

 private:
  config::Config cfg_;
  std::unique_ptr<transport::Node> node_;
  mutable std::mutex mutex_;
  std::vector<Mode> modes_;
  std::map<uint64_t, aeroact_msgs::msg::OperatorAck> acks_;
  std::optional<aeroact_msgs::msg::SimStatus> sim_;
  VehicleView truth_;
  std::optional<trajectory::Vec3> start_;
  bool have_truth_ = false, left_fence_ = false;
  double max_distance_ = 0;
  std::vector<Report> reports_;
  std::optional<aeroact_msgs::msg::ActionChunk> overheard_;
  Clock::time_point overheard_at_;
  uint64_t commands_ = 0;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::FlightMode>> mode_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::OperatorAck>> ack_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::SimStatus>> status_sub_;
  std::shared_ptr<transport::Subscription<nav_msgs::msg::Odometry>> truth_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::LatencyReport>> report_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::ActionChunk>> chunk_sub_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::OperatorCommand>> op_pub_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::ActionChunk>> chunk_pub_, replay_pub_;
};

double since(Clock::time_point t0, Clock::time_point t) {
  return std::chrono::duration<double>(t - t0).count();
}

void sleep_s(double s) {
  std::this_thread::sleep_for(std::chrono::duration<double>(s));
}

// Operator commands that must be refused in the state the flight is in now.
struct Misuse {
  const char* command_name;
  uint8_t code;
  std::string instruction;
  std::string expect;
};

}  // namespace

FlightRecord run_case(const Case& c, const RunnerOptions& o) {
  FlightRecord rec;
  auto say = [&](const std::string& line) {
    if (o.progress) o.progress(c.name + ": " + line);
  };
  const fs::path out = fs::path(o.out_dir) / c.name;
  std::error_code ec;
  fs::remove_all(out, ec);
  fs::create_directories(out);

  std::string sim_args;
  if (c.fault.kind == FaultKind::MocapDropout) {
    std::ostringstream a;
    a << "--mocap-dropout " << c.fault.at_s << ":" << (c.fault.length_s > 0 ? std::to_string(c.fault.length_s) : "inf");
    sim_args = a.str();
  }
  std::vector<std::string> argv = {(fs::path(o.build_dir) / "tools/launch/aeroact-launch").string(),
                                   "deploy/launch/sitl_faults.yaml",
                                   "--var",
                                   "scenario=" + c.scenario,
                                   "--var",
                                   "seed=" + std::to_string(c.seed),
                                   "--var",
                                   "duration=" + std::to_string(c.duration_s),
                                   "--var",
                                   "out=" + out.string(),
                                   "--var",
                                   "sim_args=" + sim_args};
  for (const auto& [k, v] : c.launch_vars) argv.insert(argv.end(), {"--var", k + "=" + v});
  std::map<std::string, std::string> env = {{"ROS_DOMAIN_ID", std::to_string(o.domain_id)}};
  if (!o.keystore.empty()) {
    // Secured: every process on Fast DDS (the launch file's Cyclone processes included), each
    // with the enclave of its node name.
    env["ROS_SECURITY_KEYSTORE"] = fs::absolute(o.keystore).string();
    env["AEROACT_DDS_IMPLEMENTATION"] = "fastdds";
  }
  process::ChildProcess launch(argv, env, (out / "launch.log").string());
  Observer obs(o.domain_id, o.keystore.empty() ? "" : fs::absolute(o.keystore).string(),
               c.fault.kind == FaultKind::HostileChunks);
  const auto instruction = YAML::LoadFile(c.scenario)["instruction"].as<std::string>();
  const auto task = YAML::LoadFile(c.scenario)["task"].as<std::string>("search") == "track"
                        ? aeroact_msgs::msg::Instruction_Constants::TASK_TRACK
                        : aeroact_msgs::msg::Instruction_Constants::TASK_SEARCH;

  auto finish = [&](const std::string& error) {
    rec.error = error;
    const auto status = launched(out / "status.txt");
    for (const auto& [name, l] : status) rec.restarts[name] = l.restarts;
    if (const auto s = obs.sim()) {
      rec.on_ground = s->on_ground();
      rec.fc_state = fc_name(s->fc_state());
      rec.collided = s->collided();
      rec.collision_with = s->collision_with();
    }
    rec.left_fence = obs.left_fence();
    rec.max_distance_m = obs.max_distance();
    rec.final_mode = obs.mode();
    launch.stop(std::chrono::milliseconds(10000));
    // The simulator's own account (a collision after its last status, too).
    auto text_of = [](const fs::path& file) {
      std::stringstream text;
      text << std::ifstream(file).rdbuf();
      return text.str();
    };
    if (text_of(out / "result.json").find("\"collided\": true") != std::string::npos) rec.collided = true;
    rec.safety_log = text_of(out / "safety.log");
    return rec;
  };
  auto deadline_after = [](double s) { return Clock::now() + std::chrono::duration<double>(s); };
  auto wait_mode = [&](const std::string& mode, double timeout_s) {
    const auto end = deadline_after(timeout_s);
    while (Clock::now() < end && obs.mode() != mode) sleep_s(0.02);
    return obs.mode() == mode;
  };
  auto op = [&](uint8_t code, const std::string& text = "") { return obs.command(code, text, task, 10); };
  auto misuse = [&](const std::vector<Misuse>& list, const std::string& state) {
    if (c.fault.kind != FaultKind::OperatorMisuse) return;
    for (const auto& m : list) {
      Refusal r;
      r.what = std::string(m.command_name) + " in " + state;
      r.expect = m.expect;
      if (const auto ack = op(m.code, m.instruction)) {
        r.answered = true, r.accepted = ack->accepted(), r.reason = ack->reason();
      }
      say(r.what + ": " + (r.accepted ? "ACCEPTED " : "refused ") + r.reason);
      rec.refusals.push_back(r);
    }
  };

  // Start-up: the monitor's latched mode, then arming (refused until every input is fresh).
  say("starting the stack (logs in " + out.string() + ")");
  const auto startup_end = deadline_after(60);
  while (Clock::now() < startup_end && obs.mode().empty() && launch.running()) sleep_s(0.05);
  if (obs.mode().empty()) return finish("no flight mode heard from aeroact-safety (see " + out.string() + ")");
  misuse({{"takeoff", OC::TAKEOFF, "", "take-off needs armed"},
          {"mission", OC::START_MISSION, instruction, "a mission starts from hover or hold"},
          {"land", OC::LAND, "", "land needs the vehicle in the air"},
          {"hold", OC::HOLD, "", "hold needs the vehicle in the air"},
          {"reset", OC::RESET, "", "reset leaves killed"}},
         "disarmed");
  bool armed = false;
  for (int i = 0; i < 40 && !armed && launch.running(); ++i) {
    const auto ack = op(OC::ARM);
    armed = ack && ack->accepted();
    if (!armed) sleep_s(0.5);
  }
  if (!armed) return finish("arming was never accepted");
  misuse({{"arm", OC::ARM, "", "arming needs disarmed"},
          {"mission", OC::START_MISSION, instruction, "a mission starts from hover or hold"},
          {"land", OC::LAND, "", "land needs the vehicle in the air"}},
         "armed");
  const auto takeoff = op(OC::TAKEOFF);
  if (!takeoff || !takeoff->accepted())
    return finish("take-off refused: " + (takeoff ? takeoff->reason() : "no answer"));
  if (!wait_mode("hover", 30)) return finish("hover not reached after take-off (mode " + obs.mode() + ")");
  misuse({{"disarm", OC::DISARM, "", "airborne, land first"},
          {"takeoff", OC::TAKEOFF, "", "take-off needs armed"},
          {"mission without an instruction", OC::START_MISSION, "", "no instruction"},
          {"reset", OC::RESET, "", "reset leaves killed"}},
         "hover");
  const auto mission = op(OC::START_MISSION, instruction);
  if (!mission || !mission->accepted())
    return finish("mission refused: " + (mission ? mission->reason() : "no answer"));
  if (!wait_mode("policy", 5)) return finish("policy mode not announced");
  rec.started = true;
  Clock::time_point t0 = Clock::now();
  for (const auto& m : obs.modes())
    if (m.mode == "policy") t0 = m.at;
  say("mission started: \"" + instruction + "\"");

  // The flight: the fault at its time, the operator's landing when the episode is over (or 2 s
  // into a hold: the operator would not wait), until the vehicle is down.
  bool injected = false, continued = false, landing = false;
  std::vector<int> stopped_pids;
  std::future<std::string> spin;               // CpuFreeze: the real-time spin
  std::vector<host::ThreadAffinity> repinned;  // CpuFreeze: the threads moved, to move back
  int frozen_cpu = -1;
  size_t hostile_next = 0;
  Clock::time_point next_hostile = t0, hold_since{}, down_since{};
  std::vector<std::pair<HostileKind, uint64_t>> sent;
  std::vector<Clock::time_point> sent_at;
  const auto kinds = all_hostile_kinds();
  const auto traj = trajectory::TrajectorySettings::from_config(obs.config());
  std::optional<uint64_t> flipped_of;
  std::optional<std::pair<aeroact_msgs::msg::ActionChunk, Clock::time_point>> replay_of;
  const auto flight_end = deadline_after(c.duration_s + 60);
  while (Clock::now() < flight_end) {
    const auto now = Clock::now();
    const double t = since(t0, now);
    const auto sim = obs.sim();
    const std::string mode = obs.mode();
    if (!injected && t >= c.fault.at_s) {
      injected = true;
      rec.fault_t = t;
      if (c.fault.kind == FaultKind::Kill || c.fault.kind == FaultKind::Stop ||
          c.fault.kind == FaultKind::KillRepeatedly) {
        const auto status = launched(out / "status.txt");
        const auto it = status.find(c.fault.process);
        if (it == status.end() || it->second.pid <= 0) return finish("no pid for " + c.fault.process);
        const int sig = c.fault.kind == FaultKind::Stop ? SIGSTOP : SIGKILL;
        ::kill(it->second.pid, sig);
        stopped_pids = {it->second.pid};
        say(std::string(c.fault.kind == FaultKind::Stop ? "SIGSTOP " : "SIGKILL ") + c.fault.process + " (pid " +
            std::to_string(it->second.pid) + ")");
      } else if (c.fault.kind == FaultKind::HostFreeze) {
        // The one continued first goes first in the list.
        const auto status = launched(out / "status.txt");
        const auto first = status.find(c.fault.process);
        if (first == status.end() || first->second.pid <= 0) return finish("no pid for " + c.fault.process);
        stopped_pids = {first->second.pid};
        for (const auto& [name, p] : status)
          if (name != c.fault.process && p.pid > 0) stopped_pids.push_back(p.pid);
        for (const int pid : stopped_pids) ::kill(pid, SIGSTOP);
        say("SIGSTOP all " + std::to_string(stopped_pids.size()) + " processes");
      } else if (c.fault.kind == FaultKind::CpuFreeze) {
        const auto status = launched(out / "status.txt");
        const auto victim = status.find(c.fault.process), monitor = status.find("safety");
        if (victim == status.end() || victim->second.pid <= 0 || monitor == status.end() || monitor->second.pid <= 0)
          return finish("no pid for " + c.fault.process + " or safety");
        std::vector<int> others = host::allowed_cpus();
        if (others.size() < 2) return finish("a cpu freeze needs two CPUs");
        frozen_cpu = others.back();
        others.pop_back();
        std::string error;
        repinned = host::pin_threads(victim->second.pid, {frozen_cpu}, "", &error);
        // The monitor's own threads off it; its CPU witnesses stay where they watch.
        const auto moved = host::pin_threads(monitor->second.pid, others, "cpu-witness", &error);
        repinned.insert(repinned.end(), moved.begin(), moved.end());
        if (!error.empty()) {
          host::restore_affinity(repinned);
          return finish("cpu freeze: " + error);
        }
        const auto length =
            std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(c.fault.length_s));
        spin = std::async(std::launch::async, [cpu = frozen_cpu, length] { return host::starve_cpu(cpu, length); });
        say(c.fault.process + " pinned to cpu " + std::to_string(frozen_cpu) +
            ", the monitor off it; nothing else runs there for " + std::to_string(c.fault.length_s).substr(0, 4) +
            " s");
      } else if (c.fault.kind != FaultKind::None) {
        say(std::string("fault: ") + to_string(c.fault.kind));
      }
      if (c.fault.kind == FaultKind::OperatorMisuse && mode == "policy")
        misuse({{"arm", OC::ARM, "", "arming needs disarmed"},
                {"takeoff", OC::TAKEOFF, "", "take-off needs armed"},
                {"disarm", OC::DISARM, "", "airborne, land first"},
                {"reset", OC::RESET, "", "reset leaves killed"},
                {"mission again", OC::START_MISSION, instruction, "a mission starts from hover or hold"}},
               "policy");
    }
    // Again at each restart: the launcher says "started NAME [GROUP] pid N (restart K)".
    if (c.fault.kind == FaultKind::KillRepeatedly && injected &&
        static_cast<int>(stopped_pids.size()) < c.fault.count) {
      const int pid = restarted_pid(out / "launch.log", c.fault.process, static_cast<int>(stopped_pids.size()));
      if (pid > 0) {
        ::kill(pid, SIGKILL);
        stopped_pids.push_back(pid);
        say("SIGKILL " + c.fault.process + " again (pid " + std::to_string(pid) + ", kill " +
            std::to_string(stopped_pids.size()) + " of " + std::to_string(c.fault.count) + ")");
      }
    }
    if (c.fault.kind == FaultKind::Stop && injected && !continued && t >= c.fault.at_s + c.fault.length_s) {
      ::kill(stopped_pids.front(), SIGCONT);
      continued = true;
      say("SIGCONT " + c.fault.process);
    }
    if (c.fault.kind == FaultKind::HostFreeze && injected && !continued && t >= rec.fault_t + c.fault.length_s) {
      ::kill(stopped_pids.front(), SIGCONT);
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
      for (size_t i = 1; i < stopped_pids.size(); ++i) ::kill(stopped_pids[i], SIGCONT);
      continued = true;
      say("SIGCONT " + c.fault.process + ", 30 ms later the other " + std::to_string(stopped_pids.size() - 1));
    }
    if (spin.valid() && spin.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
      const std::string error = spin.get();
      host::restore_affinity(repinned);
      if (!error.empty()) return finish("cpu freeze: " + error);
      say("cpu " + std::to_string(frozen_cpu) + " runs everything again; the threads moved are back");
    }
    // Hostile chunks, one every 0.3 s, each kind once; overheard ones from the newest real chunk.
    if (c.fault.kind == FaultKind::HostileChunks && injected && hostile_next < kinds.size() && now >= next_hostile &&
        mode == "policy") {
      const HostileKind kind = kinds[hostile_next];
      auto heard = obs.overheard();
      const auto truth = obs.truth();
      bool ready = truth.has_value();
      if (kind == HostileKind::FlippedFrame) {
        // The newest plan, right away (its next action is still ahead).
        ready = ready && heard && since(heard->second, now) < 0.05 && heard->first.sequence_number() != flipped_of;
      } else if (kind == HostileKind::Replay) {
        // A chunk overheard now, sent again once its execution time has passed (its own report is out).
        if (!replay_of && heard) replay_of = heard;
        heard = replay_of;
        ready = ready && replay_of && since(replay_of->second, now) > 0.5;
      }
      if (ready) {
        const auto chunk = hostile_chunk(kind, *truth, time::SystemClock().now_ns(), 1000000 + hostile_next, traj.spec,
                                         traj.yaw, heard ? std::optional(heard->first) : std::nullopt);
        if (kind == HostileKind::FlippedFrame) flipped_of = heard->first.sequence_number();
        sent.emplace_back(kind, chunk.sequence_number());
        sent_at.push_back(Clock::now());
        if (kind == HostileKind::Replay)
          obs.replay_chunk(chunk);
        else
          obs.publish_chunk(chunk);
        ++hostile_next;
        next_hostile = now + std::chrono::milliseconds(300);
      }
    }
    if (sim && rec.episode_end_t < 0 && sim->episode_time_s() >= c.duration_s - 0.02) {
      rec.episode_end_t = t;
      say("episode over");
    }
    if (mode == "hold") {
      if (hold_since == Clock::time_point{}) hold_since = now;
    } else {
      hold_since = {};
    }
    const bool episode_over = rec.episode_end_t >= 0;
    if (!landing && (mode == "policy" || mode == "hover" || mode == "hold") &&
        (episode_over || (hold_since != Clock::time_point{} && since(hold_since, now) > 2.0))) {
      landing = true;
      const auto ack = op(OC::LAND);
      say(std::string("land: ") + (ack ? ack->reason() : "no answer"));
    }
    // Down: the monitor disarmed it (or killed it), or, without a monitor, resting in the FC's
    // failsafe.
    const bool at_rest = sim && sim->on_ground();
    if (at_rest) {
      if (down_since == Clock::time_point{}) down_since = now;
    } else {
      down_since = {};
    }
    const bool monitor_gone = c.fault.kind == FaultKind::Kill && c.fault.process == "safety";
    if (at_rest && (mode == "disarmed" || mode == "killed" || monitor_gone) && since(down_since, now) > 1.0 &&
        (episode_over || mode != "policy"))
      break;
    if (!launch.running()) {
      // The simulator ends the launch once the vehicle is disarmed after the episode.
      if (mode == "disarmed" || mode == "killed") break;
      return finish("the launch ended early (see " + (out / "launch.log").string() + ")");
    }
    sleep_s(0.02);
  }
  if (Clock::now() >= flight_end) rec.error = "the flight did not end in time";
  // What the tracker said about each hostile chunk.
  for (size_t i = 0; i < sent.size(); ++i) {
    Refusal r;
    r.what = std::string("chunk: ") + to_string(sent[i].first);
    r.expect = expected_refusal(sent[i].first);
    if (const auto rep = obs.report(sent[i].second, sent_at[i])) {
      r.answered = true, r.accepted = rep->accepted, r.reason = rep->refusal;
    }
    rec.refusals.push_back(r);
  }
  if (c.fault.kind == FaultKind::HostileChunks && sent.size() < kinds.size())
    rec.error = "only " + std::to_string(sent.size()) + " of " + std::to_string(kinds.size()) + " hostile chunks sent";
  for (const auto& m : obs.modes())
    if (m.at >= t0) rec.modes.push_back({since(t0, m.at), m.mode, m.previous, m.reason});
  const std::string error = rec.error;
  return finish(error);
}

}  // namespace aeroact::faults
