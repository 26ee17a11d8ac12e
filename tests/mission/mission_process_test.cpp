// The whole stack in SITL as separate processes over real DDS (deploy/fly_mission.sh: simulator,
// estimator, safety monitor, tracker, inference service with the expert; the operator CLI flies
// the mission): the vehicle reaches the named object without a collision, then lands. The flight
// is recorded (aeroact-record): the official MCAP reader reads it, and every chunk's stage stamps
// (the tracker's LatencyReports in it) are in order within the chunk and increase chunk by chunk.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "aeroact/launch/launcher.hpp"
#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/eigen.hpp"
#include "aeroact/msg/geometry_msgs.hpp"
#include "aeroact/msg/nav_msgs.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/recording/mcap.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/topics/topics.hpp"
#include "support/dds.hpp"
#include "support/netns.hpp"
#include "support/official_mcap.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;

TEST(MissionProcess, DistributedStackReachesTheNamedObjectWithoutCollision) {
  const fs::path dir = test::temp_dir("mission");
  process::ChildProcess mission(
      {"/bin/bash", AEROACT_SOURCE_DIR "/deploy/fly_mission.sh",
       AEROACT_SOURCE_DIR "/deploy/scenarios/search_yellow_mat.yaml", "3", "20", "2", dir.string()},
      {{"ROS_DOMAIN_ID", std::to_string(test::kMissionProcess)}, {"AEROACT_BUILD_DIR", AEROACT_BUILD_DIR}},
      (dir / "mission.log").string());
  const auto code = mission.wait(std::chrono::seconds(150));
  ASSERT_TRUE(code.has_value()) << test::read_file(dir / "mission.log");
  ASSERT_EQ(*code, 0) << test::read_file(dir / "mission.log") << test::read_file(dir / "launch.log");
  const std::string results = test::read_file(dir / "result.json");
  EXPECT_NE(results.find("\"success\": true"), std::string::npos) << results;
  EXPECT_NE(results.find("\"collided\": false"), std::string::npos) << results;
  const std::string safety = test::read_file(dir / "safety.log");
  EXPECT_NE(safety.find("hover -> policy"), std::string::npos) << safety;
  EXPECT_EQ(safety.find("policy -> hold"), std::string::npos) << "a failsafe interrupted the mission:\n" << safety;
  EXPECT_NE(safety.find("land -> disarmed"), std::string::npos) << safety;
  const std::string inference = test::read_file(dir / "inference.log");
  EXPECT_NE(inference.find("0 failures"), std::string::npos) << inference;

  // The recording: our reader and the official one agree on every topic's count.
  const auto file = recording::read_mcap((dir / "flight.mcap").string());
  EXPECT_FALSE(file.truncated) << file.truncation;
  const auto official = test::read_with_official_reader((dir / "flight.mcap").string());
  ASSERT_EQ(official.exit_code, 0) << official.output;
  std::map<std::string, uint64_t> ours;
  for (const auto& m : file.messages) ++ours[file.channels.at(m.channel_id).topic];
  for (const auto& [topic, n] : ours)
    EXPECT_EQ(official.counts.count(topic) ? official.counts.at(topic) : 0, n) << topic;
  EXPECT_EQ(official.decoded, file.messages.size());
  EXPECT_GT(ours["/drone0/camera/image/compressed"], 100u);

  // Stage stamps: capture <= sent <= received offboard <= inference start <= end <= received
  // onboard <= first command within each accepted chunk (offboard stamps may be off by the clock
  // offset's uncertainty: both clocks are this host's), and every stage later chunk by chunk.
  std::vector<std::array<int64_t, 7>> accepted;
  std::vector<int64_t> end_to_end;
  for (const auto& m : file.messages) {
    if (file.channels.at(m.channel_id).topic != "/drone0/latency/report") continue;
    aeroact_msgs::msg::LatencyReport r;
    ASSERT_EQ(transport::deserialize(m.data, r), "");
    if (!r.accepted()) continue;
    accepted.push_back({time::to_ns(r.capture()), time::to_ns(r.sent_onboard()), time::to_ns(r.received_offboard()),
                        time::to_ns(r.inference_start()), time::to_ns(r.inference_end()),
                        time::to_ns(r.received_onboard()), time::to_ns(r.first_action_applied())});
    const int64_t slack = r.clock_offset_uncertainty_s() >= 0 ? time::from_seconds(r.clock_offset_uncertainty_s()) : 0;
    const auto& s = accepted.back();
    for (int k = 0; k + 1 < 7; ++k) {
      EXPECT_GT(s[k], 0) << "chunk " << r.chunk_sequence() << " stamp " << k;
      EXPECT_GE(s[k + 1] + slack, s[k]) << "chunk " << r.chunk_sequence() << " stage " << k;
    }
    // Planned from where the vehicle will be: the first command from a chunk is computed at its
    // t_exec (within a control tick and the hand-off's late tolerance), so end to end is the
    // expected latency it was planned for: 1 s before any report (latency_initial_s), then the
    // measured one's high percentile plus a margin.
    const int64_t t_exec = time::to_ns(r.t_exec());
    ASSERT_GT(t_exec, s[0]) << "chunk " << r.chunk_sequence();
    EXPECT_GE(s[6], t_exec - time::from_seconds(0.011)) << "chunk " << r.chunk_sequence() << " applied before t_exec";
    EXPECT_LT(s[6] - t_exec, time::from_seconds(0.03)) << "chunk " << r.chunk_sequence() << " applied late";
    end_to_end.push_back(s[6] - s[0]);
  }
  ASSERT_FALSE(end_to_end.empty());
  std::nth_element(end_to_end.begin(), end_to_end.begin() + end_to_end.size() / 2, end_to_end.end());
  EXPECT_LT(end_to_end[end_to_end.size() / 2], time::from_seconds(0.3)) << "median end to end on one host";
  EXPECT_GE(accepted.size(), 20u);  // 2 Hz over a 20 s episode
  for (size_t i = 1; i < accepted.size(); ++i)
    for (int k = 0; k < 7; ++k) EXPECT_GT(accepted[i][k], accepted[i - 1][k]) << "report " << i << " stamp " << k;
  EXPECT_NE(test::read_file(dir / "latency" / "latency.md").find("end to end"), std::string::npos);
}

// The same mission with the mocap through NatNet, as in a room with OptiTrack: the simulator's
// poses go out from aeroact-natnet-server (a mocap PC whose clock is an hour off) and come back
// through aeroact-mocap-natnet. It flies like the direct-DDS flight, and the poses' stamps are
// the capture times: against the recorded ground truth, the time shift that fits them best is
// within 2 ms of zero (a stamp on arrival would be 10 ms late: the simulated mocap latency).
TEST(MissionProcess, MocapThroughNatNetFliesWithCaptureStamps) {
  const fs::path dir = test::temp_dir("mission-natnet");
  process::ChildProcess mission(
      {"/bin/bash", AEROACT_SOURCE_DIR "/deploy/fly_mission.sh",
       AEROACT_SOURCE_DIR "/deploy/scenarios/search_yellow_mat.yaml", "3", "20", "2", dir.string()},
      {{"ROS_DOMAIN_ID", std::to_string(test::kMissionNatNet)},
       {"AEROACT_BUILD_DIR", AEROACT_BUILD_DIR},
       {"AEROACT_SITL_MOCAP", "natnet"},
       {"AEROACT_NATNET_PORT", "44510"}},
      (dir / "mission.log").string());
  const auto code = mission.wait(std::chrono::seconds(150));
  ASSERT_TRUE(code.has_value()) << test::read_file(dir / "mission.log");
  ASSERT_EQ(*code, 0) << test::read_file(dir / "mission.log") << test::read_file(dir / "launch.log");
  const std::string results = test::read_file(dir / "result.json");
  EXPECT_NE(results.find("\"success\": true"), std::string::npos) << results;
  EXPECT_NE(results.find("\"collided\": false"), std::string::npos) << results;
  const std::string client = test::read_file(dir / "natnet-client.log");
  EXPECT_NE(client.find("server clock synced"), std::string::npos) << client;
  EXPECT_NE(client.find("refused 0"), std::string::npos) << client;
  const std::string safety = test::read_file(dir / "safety.log");
  EXPECT_EQ(safety.find("policy -> hold"), std::string::npos) << "a failsafe interrupted the mission:\n" << safety;

  const auto file = recording::read_mcap((dir / "flight.mcap").string());
  std::map<int64_t, Eigen::Vector3d> truth;
  std::vector<std::pair<int64_t, Eigen::Vector3d>> poses;
  for (const auto& m : file.messages) {
    const auto& topic = file.channels.at(m.channel_id).topic;
    if (topic == "/drone0/sim/ground_truth") {
      nav_msgs::msg::Odometry o;
      ASSERT_EQ(transport::deserialize(m.data, o), "");
      const auto& p = o.pose().pose().position();
      truth[time::to_ns(o.header().stamp())] = {p.x(), p.y(), p.z()};
    } else if (topic == "/drone0/mocap/pose") {
      geometry_msgs::msg::PoseStamped ps;
      ASSERT_EQ(transport::deserialize(m.data, ps), "");
      const auto& p = ps.pose().position();
      poses.push_back({time::to_ns(ps.header().stamp()), {p.x(), p.y(), p.z()}});
    }
  }
  ASSERT_GT(poses.size(), 2000u);  // 120 Hz over the flight
  auto truth_at = [&](int64_t t) -> std::optional<Eigen::Vector3d> {
    auto after = truth.lower_bound(t);
    if (after == truth.end() || after == truth.begin()) return std::nullopt;
    auto before = std::prev(after);
    const double a = static_cast<double>(t - before->first) / static_cast<double>(after->first - before->first);
    return before->second + a * (after->second - before->second);
  };
  // Only where the vehicle moves does a stamp error show as a position error.
  auto moving = [&](int64_t t) {
    const auto a = truth_at(t - 50'000'000), b = truth_at(t + 50'000'000);
    return a && b && (*b - *a).norm() / 0.1 > 0.3;
  };
  double best_shift_ms = 0, best_rms = 1e9;
  for (int shift_ms = -20; shift_ms <= 20; ++shift_ms) {
    double sum = 0;
    int n = 0;
    for (const auto& [t, p] : poses) {
      if (!moving(t)) continue;
      const auto g = truth_at(t + int64_t{shift_ms} * 1'000'000);
      if (!g) continue;
      sum += (p - *g).squaredNorm();
      ++n;
    }
    ASSERT_GT(n, 200) << "too little motion to judge the stamps";
    const double rms = std::sqrt(sum / n);
    if (rms < best_rms) best_rms = rms, best_shift_ms = shift_ms;
  }
  std::cout << "NatNet pose stamps: the best-fitting shift against ground truth " << best_shift_ms << " ms, rms "
            << best_rms * 1000 << " mm over the moving poses\n";
  EXPECT_LE(std::abs(best_shift_ms), 2.0) << "pose stamps vs. ground truth (ms); rms " << best_rms;
  EXPECT_LT(best_rms, 0.003) << "m";
}

// One host's share each, as two hosts would run it: deploy/launch/sitl_mission.yaml started
// twice, --group sim --group onboard (the vehicle: simulator, estimator, safety, tracker, clock
// client) and --group offboard --group tools (the ground: inference, clock server, recorder,
// latency view, operator), every process on unicast discovery to the peers: the mission flies
// as from one launcher, and the ground's recording holds the vehicle's latency reports.
// `vehicle_ns` / `ground_ns`: the network namespace each runs in ("" for this one).
struct SplitMission {
  fs::path dir;
  uint32_t domain = 0;
  std::string vehicle_ns, vehicle_address = "127.0.0.1", ground_ns, ground_address = "127.0.0.1";
  std::string scenario = "deploy/scenarios/search_yellow_mat.yaml", instruction = "fly to the yellow foam mat";
  // Nominal: success, no failsafe. Otherwise only safe: no collision, landed and disarmed.
  bool nominal = true;
  std::string ground_args;       // more of the ground's dds_args (e.g. its clock's offset)
  std::function<void()> during;  // runs while it flies (both launchers started)
  // Set: the onboard processes run from this build tree (the arm64 one), each as
  // onboard_wrapper PROGRAM (qemu-user), by a third launcher beside the simulator's.
  std::string onboard_programs, onboard_wrapper, onboard_args;
  fs::path onboard_dir() const { return dir / (onboard_programs.empty() ? "vehicle" : "onboard"); }
};

// The vehicle's latency reports as the ground recorded them.
std::vector<aeroact_msgs::msg::LatencyReport> latency_reports(const fs::path& mcap) {
  const auto file = recording::read_mcap(mcap.string());
  std::vector<aeroact_msgs::msg::LatencyReport> out;
  for (const auto& m : file.messages) {
    if (file.channels.at(m.channel_id).topic != "/drone0/latency/report") continue;
    aeroact_msgs::msg::LatencyReport r;
    if (transport::deserialize(m.data, r).empty()) out.push_back(r);
  }
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

using Reports = std::vector<aeroact_msgs::msg::LatencyReport>;

// `reports`: the vehicle's latency reports as the ground recorded them (read once, for the
// callers' own checks too).
void fly_split_mission(const SplitMission& m, Reports* reports = nullptr) {
  const fs::path& dir = m.dir;
  const std::string peers =
      "[" + m.vehicle_address + (m.ground_address != m.vehicle_address ? "," + m.ground_address : "") + "]";
  auto launcher = [&](const std::string& host, const std::string& ns, const std::string& address,
                      const std::vector<std::string>& groups, const std::string& more_dds_args,
                      const std::vector<std::string>& more_launch_args = {}) {
    // Run from the source tree: the launch file's paths (configs, the operator script) are relative.
    std::vector<std::string> argv;
    if (!ns.empty()) argv = {"/usr/sbin/ip", "netns", "exec", ns};
    const std::vector<std::string> launch = {
        "/bin/bash",
        "-c",
        "cd \"$0\" && exec \"$@\"",
        AEROACT_SOURCE_DIR,
        AEROACT_BUILD_DIR "/tools/launch/aeroact-launch",
        "deploy/launch/sitl_mission.yaml",
        "--var",
        "scenario=" + m.scenario,
        "--var",
        "instruction=" + m.instruction,
        "--var",
        "seed=3",
        "--var",
        "duration=20",
        "--var",
        "out=" + (dir / host).string(),
        "--var",
        "sim_log=" + (dir / "vehicle" / "sim.log").string(),
        "--var",
        "network=unicast",
        "--var",
        "dds_args=--set transport.interface=" + address + " --set transport.peers=" + peers + more_dds_args};
    argv.insert(argv.end(), launch.begin(), launch.end());
    for (const auto& g : groups) argv.insert(argv.end(), {"--group", g});
    argv.insert(argv.end(), more_launch_args.begin(), more_launch_args.end());
    return std::make_unique<process::ChildProcess>(
        argv,
        std::map<std::string, std::string>{{"ROS_DOMAIN_ID", std::to_string(m.domain)},
                                           {"AEROACT_BUILD_DIR", AEROACT_BUILD_DIR}},
        (dir / (host + ".log")).string());
  };
  auto ground = launcher("ground", m.ground_ns, m.ground_address, {"offboard", "tools"}, m.ground_args);
  std::unique_ptr<process::ChildProcess> onboard;
  if (!m.onboard_programs.empty())
    onboard = launcher("onboard", m.vehicle_ns, m.vehicle_address, {"onboard"}, m.onboard_args,
                       {"--programs", m.onboard_programs, "--wrapper", m.onboard_wrapper});
  auto vehicle = launcher("vehicle", m.vehicle_ns, m.vehicle_address,
                          onboard ? std::vector<std::string>{"sim"} : std::vector<std::string>{"sim", "onboard"}, "");
  if (m.during) m.during();
  // The vehicle's launch ends with its simulator (after the landing); the ground's never would.
  const auto code = vehicle->wait(std::chrono::seconds(onboard ? 240 : 150));
  if (onboard) onboard->stop(std::chrono::seconds(45));
  ground->stop(std::chrono::seconds(10));
  ASSERT_TRUE(code.has_value()) << test::read_file(dir / "vehicle.log");
  EXPECT_EQ(*code, 0) << test::read_file(dir / "vehicle.log");
  const std::string results = test::read_file(dir / "vehicle" / "result.json");
  if (m.nominal) {
    EXPECT_NE(results.find("\"success\": true"), std::string::npos) << results << test::read_file(dir / "ground.log");
  }
  EXPECT_NE(results.find("\"collided\": false"), std::string::npos) << results;
  const std::string safety = test::read_file(m.onboard_dir() / "safety.log");
  EXPECT_NE(safety.find("hover -> policy"), std::string::npos) << safety;
  if (m.nominal) {
    EXPECT_EQ(safety.find("policy -> hold"), std::string::npos) << "a failsafe interrupted the mission:\n" << safety;
  }
  EXPECT_NE(safety.find("land -> disarmed"), std::string::npos) << safety;
  EXPECT_EQ(safety.find("-> killed"), std::string::npos) << safety;
  // Each launcher started only its groups, and only the simulator and the operator ended (no
  // process exited on the link's account: a restart would say "exited" too).
  const std::string vehicle_log = test::read_file(dir / "vehicle.log"),
                    ground_log = test::read_file(dir / "ground.log");
  EXPECT_EQ(vehicle_log.find("started inference"), std::string::npos) << vehicle_log;
  EXPECT_EQ(ground_log.find("started sim"), std::string::npos) << ground_log;
  for (const auto* log : {&vehicle_log, &ground_log})
    for (size_t at = log->find(" exited "); at != std::string::npos; at = log->find(" exited ", at + 1)) {
      const size_t line = log->rfind('\n', at) + 1;
      const std::string who = log->substr(line, at - line);
      EXPECT_TRUE(who.find("sim") != std::string::npos || who.find("operator") != std::string::npos)
          << log->substr(line, log->find('\n', at) - line);
    }
  EXPECT_NE(test::read_file(dir / "ground" / "inference.log").find("0 failures"), std::string::npos);
  // 2 Hz over the 20 s episode, from the vehicle's tracker to the ground's recorder.
  Reports recorded = latency_reports(dir / "ground" / "flight.mcap");
  EXPECT_GE(recorded.size(), 20u);
  if (reports) *reports = std::move(recorded);
}

// What the onboard share costs while the policy flies: the estimator's and the tracker's CPU (a
// share of one core, over 8 s from the policy's start, from /proc) and the tracker's MPC solve
// times (its TrackerStatus, as the ground recorded it). Sampled by `during`, printed after.
struct OnboardLoad {
  double estimator_cpu = NAN, tracker_cpu = NAN;
  void sample(const SplitMission& m) {
    const auto safety = m.onboard_dir() / "safety.log";
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(90);
    while (test::read_file(safety).find("-> policy") == std::string::npos) {
      if (std::chrono::steady_clock::now() > give_up) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    std::map<std::string, int> pids;
    for (const auto& p : launch::read_status((m.onboard_dir() / "status.txt").string())) pids[p.name] = p.pid;
    auto ticks = [](int pid) {
      std::istringstream stat(test::read_file("/proc/" + std::to_string(pid) + "/stat"));
      std::string field;
      double sum = 0;
      for (int i = 1; i <= 15 && stat >> field; ++i)
        if (i == 14 || i == 15) sum += std::stod(field);  // utime, stime (after "(comm)": no spaces in ours)
      return sum;
    };
    const double e0 = ticks(pids["estimator"]), t0 = ticks(pids["tracker"]);
    std::this_thread::sleep_for(std::chrono::seconds(8));
    const double hz = static_cast<double>(sysconf(_SC_CLK_TCK));
    estimator_cpu = (ticks(pids["estimator"]) - e0) / hz / 8;
    tracker_cpu = (ticks(pids["tracker"]) - t0) / hz / 8;
  }
  void print(const SplitMission& m, const std::string& label) const {
    std::vector<double> solve;
    const auto file = recording::read_mcap((m.dir / "ground" / "flight.mcap").string());
    for (const auto& msg : file.messages) {
      if (file.channels.at(msg.channel_id).topic != "/drone0/tracker/status") continue;
      aeroact_msgs::msg::TrackerStatus st;
      if (transport::deserialize(msg.data, st).empty() && st.solve_time_s() > 0) solve.push_back(st.solve_time_s());
    }
    std::sort(solve.begin(), solve.end());
    const auto at = [&](double q) {
      return solve.empty() ? NAN : 1e3 * solve[static_cast<size_t>(q * (solve.size() - 1))];
    };
    std::cout << label << ": estimator CPU " << 100 * estimator_cpu << " %, tracker CPU " << 100 * tracker_cpu
              << " % (of one core, 8 s of policy flight); MPC solve p50 " << at(0.5) << " ms, p99 " << at(0.99)
              << " ms over " << solve.size() << " ticks\n";
  }
};

TEST(MissionProcess, TwoLaunchersByHostGroupOverUnicastDiscovery) {
  SplitMission m;
  m.dir = test::temp_dir("mission-split");
  m.domain = test::kMissionSplit;
  OnboardLoad load;
  m.during = [&] { load.sample(m); };
  fly_split_mission(m);
  load.print(m, "native amd64");
}

// The onboard share as the arm64 build (deploy/arm64/build.sh) under qemu-user, the simulator and
// the offboard share native: the search mission flies as it does on one host.
TEST(MissionProcess, OnboardProcessesAsArm64BinariesUnderQemu) {
  const char* env = std::getenv("AEROACT_ARM64_BUILD_DIR");
  const fs::path arm64 = env ? env : AEROACT_SOURCE_DIR "/build-arm64";
  const fs::path tracker = arm64 / "onboard" / "tracker" / "aeroact-tracker";
  if (!fs::exists(tracker)) GTEST_SKIP() << "no arm64 build in " << arm64 << " (deploy/arm64/build.sh)";
  // They are arm64 programs: ELF e_machine 183 (EM_AARCH64).
  const std::string elf = test::read_file(tracker).substr(0, 20);
  ASSERT_EQ(elf.size(), 20u);
  EXPECT_EQ(static_cast<unsigned char>(elf[18]) | static_cast<unsigned char>(elf[19]) << 8, 183);
  SplitMission m;
  m.dir = test::temp_dir("mission-arm64");
  m.domain = test::kMissionArm64;
  m.onboard_programs = arm64.string();
  m.onboard_wrapper = "qemu-aarch64-static -L /";
  // qemu emulates the arm64 floating point in software: the OM-MPC's 20-step solve takes 2.9 ms
  // (aeroact-bench-tracker under qemu; 75 us native) and 16 ms in this loaded mission, over its
  // 10 ms tick on 2 cores. A 10-step horizon at 50 Hz fits; a board runs the defaults natively.
  m.onboard_args = " --set tracker.rate_hz=50 --set tracker.mpc.horizon=10 --set tracker.mpc.max_iterations=30";
  if (const char* extra = std::getenv("AEROACT_ARM64_ONBOARD_ARGS")) m.onboard_args = extra;
  OnboardLoad load;
  m.during = [&] { load.sample(m); };
  fly_split_mission(m);
  load.print(m, "arm64 under qemu-user");
}

SplitMission in_namespaces(const test::NamespacePair& hosts, const std::string& name, uint32_t domain) {
  SplitMission m;
  m.dir = test::temp_dir(name);
  m.domain = domain;
  m.vehicle_ns = hosts.a().ns;
  m.vehicle_address = hosts.a().address;
  m.ground_ns = hosts.b().ns;
  m.ground_address = hosts.b().address;
  return m;
}

// The two shares in two network namespaces joined by a veth pair with multicast off (two hosts
// on a WiFi-like link, no impairment): the only way between them is that link.
TEST(MissionProcess, TwoLaunchersInTwoNetworkNamespaces) {
  test::NamespacePair hosts;
  if (!hosts.ok()) GTEST_SKIP() << "cannot make network namespaces here (needs root and netns support)";
  fly_split_mission(in_namespaces(hosts, "mission-netns", test::kMissionNetns));
  // It went over the link: the camera's frames (10 Hz JPEG) to the ground, chunks back.
  EXPECT_GT(hosts.received_bytes(hosts.b()), 1'000'000u);
  EXPECT_GT(hosts.received_bytes(hosts.a()), 100'000u);
  std::cout << "link bytes: to the ground " << hosts.received_bytes(hosts.b()) << ", to the vehicle "
            << hosts.received_bytes(hosts.a()) << "\n";
}

const std::string kImpairProgram = AEROACT_BUILD_DIR "/tools/impair/aeroact-link-impair";

// The link's delay in the latency reports: the uplink (frame sent onboard -> received offboard)
// and downlink (inference end -> chunk received onboard) stages' medians within 20 % of the
// injected one-way delay (plus the 1 ms the unimpaired stages take here).
void expect_link_delay_in_the_stages(const Reports& reports, double delay_ms) {
  std::vector<double> up, down;
  for (const auto& r : reports) {
    if (time::to_ns(r.received_offboard()) == 0 || time::to_ns(r.received_onboard()) == 0) continue;
    up.push_back(time::to_seconds(r.received_offboard()) - time::to_seconds(r.sent_onboard()));
    down.push_back(time::to_seconds(r.received_onboard()) - time::to_seconds(r.inference_end()));
  }
  ASSERT_GE(up.size(), 10u);
  const double up_ms = median(up) * 1e3, down_ms = median(down) * 1e3;
  std::cout << "injected " << delay_ms << " ms one way: uplink p50 " << up_ms << " ms, downlink p50 " << down_ms
            << " ms over " << up.size() << " chunks\n";
  EXPECT_NEAR(up_ms, delay_ms + 1, 0.2 * delay_ms) << "uplink";
  EXPECT_NEAR(down_ms, delay_ms + 1, 0.2 * delay_ms) << "downlink";
}

// WiFi-like: 30 ms one way +- 30 %, 2 % loss each way. Search and tracking fly as on a clean
// link: success, no failsafe; the delay shows in the uplink and downlink stages. With
// `ground_clock_offset_s`, every ground process's clock reads that much ahead (a ground host
// whose clock is off): aeroact-clocksync measures it across the link, and the stages, converted
// with its estimate, still show only the link's delay.
void fly_impaired(const std::string& name, uint32_t domain, const std::string& scenario, const std::string& instruction,
                  double ground_clock_offset_s = 0) {
  if (!fs::exists(kImpairProgram)) GTEST_SKIP() << "aeroact-link-impair not built (libnetfilter-queue-dev)";
  test::NamespacePair hosts;
  if (!hosts.ok()) GTEST_SKIP() << "cannot make network namespaces here (needs root and netns support)";
  auto m = in_namespaces(hosts, name, domain);
  m.scenario = scenario;
  m.instruction = instruction;
  if (ground_clock_offset_s != 0)
    m.ground_args = " --set transport.inject_clock_offset_s=" + std::to_string(ground_clock_offset_s);
  ASSERT_TRUE(hosts.impair({.delay_ms = 30, .jitter = 0.3, .loss = 0.02}, kImpairProgram, m.dir)) << hosts.error();
  Reports reports;
  fly_split_mission(m, &reports);
  hosts.stop_impairment();
  expect_link_delay_in_the_stages(reports, 30);
  std::vector<double> offsets;
  for (const auto& r : reports)
    if (r.accepted()) offsets.push_back(r.clock_offset_s());
  ASSERT_FALSE(offsets.empty());
  std::cout << "ground clock offset: injected " << ground_clock_offset_s * 1e3 << " ms, the reports used "
            << median(offsets) * 1e3 << " ms (median)\n";
  EXPECT_NEAR(median(offsets), ground_clock_offset_s, 0.005);
}

TEST(MissionProcess, SearchOverA30msLinkWithTwoPercentLossAndTheGroundClock250msAhead) {
  fly_impaired("mission-impaired-search", test::kMissionImpairedSearch, "deploy/scenarios/search_yellow_mat.yaml",
               "fly to the yellow foam mat", /*ground_clock_offset_s=*/0.25);
}

TEST(MissionProcess, TrackingOverA30msLinkWithTwoPercentLoss) {
  fly_impaired("mission-impaired-track", test::kMissionImpairedTrack, "deploy/scenarios/track_corridor.yaml",
               "follow the orange cube");
}

// 100 ms one way +- 30 %, 10 % loss: the mission need not succeed, but the stack stays safe
// (no collision or kill, landed) and every chunk is either executed on time or refused with a
// reason; the reasons are counted.
TEST(MissionProcess, OverA100msLinkWithTenPercentLossTheStackStaysSafe) {
  if (!fs::exists(kImpairProgram)) GTEST_SKIP() << "aeroact-link-impair not built (libnetfilter-queue-dev)";
  test::NamespacePair hosts;
  if (!hosts.ok()) GTEST_SKIP() << "cannot make network namespaces here (needs root and netns support)";
  auto m = in_namespaces(hosts, "mission-impaired-heavy", test::kMissionImpairedHeavy);
  m.nominal = false;
  ASSERT_TRUE(hosts.impair({.delay_ms = 100, .jitter = 0.3, .loss = 0.10}, kImpairProgram, m.dir)) << hosts.error();
  Reports reports;
  fly_split_mission(m, &reports);
  hosts.stop_impairment();
  std::map<std::string, int> refused;
  int executed = 0;
  for (const auto& r : reports) {
    if (!r.accepted()) {
      std::string why = r.refusal();
      if (why.rfind("chunk ", 0) == 0 && why.find(": ") != std::string::npos) why = why.substr(why.find(": ") + 2);
      ++refused[why.substr(0, std::min<size_t>(why.find(':'), 40))];
      continue;
    }
    ++executed;
    const int64_t late = time::to_ns(r.first_action_applied()) - time::to_ns(r.t_exec());
    EXPECT_LT(late, time::from_seconds(0.03)) << "chunk " << r.chunk_sequence() << " applied late";
  }
  std::cout << "100 ms, 10 % loss: " << executed << " chunks executed on time;";
  for (const auto& [why, n] : refused) std::cout << " " << n << " refused (" << why << ")";
  std::cout << "\n";
  EXPECT_GT(executed, 0);
  expect_link_delay_in_the_stages(reports, 100);
}

// The link cut for 3 s mid-mission (iptables DROP on both ends): the offboard heartbeat's
// failsafe holds within 1.1 s; the link back, the operator resumes the mission; no process exits.
TEST(MissionProcess, ALinkCutHoldsAndTheOperatorResumesOnceItIsBack) {
  test::NamespacePair hosts;
  if (!hosts.ok()) GTEST_SKIP() << "cannot make network namespaces here (needs root and netns support)";
  auto m = in_namespaces(hosts, "mission-link-cut", test::kMissionLinkCut);
  m.nominal = false;
  double cut_at = 0;  // s of the UTC day, as the logs stamp their lines
  std::string resume;
  m.during = [&] {
    const auto safety = (m.dir / "vehicle" / "safety.log").string();
    ASSERT_TRUE(process::wait_for_text(safety, "hover -> policy", std::chrono::seconds(60)));
    std::this_thread::sleep_for(std::chrono::seconds(4));
    ASSERT_TRUE(hosts.cut(true)) << hosts.error();
    cut_at = std::fmod(time::to_seconds(time::SystemClock().now_ns()), 86400.0);
    std::this_thread::sleep_for(std::chrono::seconds(3));
    ASSERT_TRUE(hosts.cut(false)) << hosts.error();
    // The operator, on the ground, once the link is back: the heartbeat must be fresh again.
    const std::string dds = "--set transport.interface=" + m.ground_address + " --set transport.peers=[" +
                            m.vehicle_address + "," + m.ground_address + "]";
    for (int i = 0; i < 20; ++i) {
      process::ChildProcess op(
          test::NamespacePair::inside(hosts.b(), {"/bin/bash", "-c",
                                                  AEROACT_BUILD_DIR "/tools/operator/aeroact-operator --network "
                                                                    "unicast " +
                                                      dds + " mission 'fly to the yellow foam mat'"}),
          {{"ROS_DOMAIN_ID", std::to_string(m.domain)}}, (m.dir / "resume.log").string());
      if (op.wait(std::chrono::seconds(20)).value_or(-1) == 0) {
        resume = "accepted";
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
  };
  fly_split_mission(m);
  EXPECT_EQ(resume, "accepted") << test::read_file(m.dir / "resume.log");
  const std::string safety = test::read_file(m.dir / "vehicle" / "safety.log");
  const size_t hold = safety.find("policy -> hold: offboard: no heartbeat");
  ASSERT_NE(hold, std::string::npos) << safety;
  const size_t line = safety.rfind('\n', hold) + 1;
  const double held_at = std::stoi(safety.substr(line, 2)) * 3600.0 + std::stoi(safety.substr(line + 3, 2)) * 60.0 +
                         std::stod(safety.substr(line + 6, 9));
  std::cout << "link cut: hold " << held_at - cut_at << " s after the cut\n";
  EXPECT_GT(held_at - cut_at, 0.75);  // the 1 s timeout, less up to a heartbeat period (0.2 s)
  EXPECT_LT(held_at - cut_at, 1.1);
  EXPECT_NE(safety.find("hold -> policy"), std::string::npos) << safety;
}

// Three vehicles in one SITL world (deploy/fly_fleet.sh: a simulator and an onboard set each,
// one inference service for all three): every vehicle reaches its object without a collision or
// failsafe, the service batched their model calls, and nothing crossed between vehicles: every
// chunk on /droneK/ is vehicle K's and was planned from where K was, every latency report on
// /droneK/ is K's and names one of K's chunks, and a chunk of drone1 republished on drone0's
// topic (a misrouted one) is refused by drone0's tracker with the reason.
TEST(MissionProcess, ThreeVehiclesOneInferenceServiceAndNoCrossTalk) {
  const fs::path dir = test::temp_dir("mission_fleet");
  const uint32_t domain = test::kMissionFleet;
  process::ChildProcess fleet({"/bin/bash", AEROACT_SOURCE_DIR "/deploy/fly_fleet.sh",
                               AEROACT_SOURCE_DIR "/deploy/scenarios/fleet_search.yaml", "1", "20", "2", dir.string()},
                              {{"ROS_DOMAIN_ID", std::to_string(domain)}, {"AEROACT_BUILD_DIR", AEROACT_BUILD_DIR}},
                              (dir / "fleet.log").string());
  // The misrouted chunk: once drone0 flies its policy, one of drone1's chunks goes to drone0.
  {
    transport::Node node(test::loopback_options("misroute", transport::Implementation::CycloneDds, domain));
    auto drone1_chunks = node.create_subscription(topics::kActionChunk.in_namespace("drone1").with_depth(5));
    auto to_drone0 = node.create_publisher(topics::kActionChunk.in_namespace("drone0"));
    ASSERT_TRUE(test::eventually(
        [&] { return test::read_file(dir / "safety-drone0.log").find("hover -> policy") != std::string::npos; },
        std::chrono::seconds(90)))
        << test::read_file(dir / "fleet.log") << test::read_file(dir / "launch.log");
    std::optional<aeroact_msgs::msg::ActionChunk> theirs;
    ASSERT_TRUE(
        test::eventually([&] { return (theirs = drone1_chunks->take()).has_value(); }, std::chrono::seconds(10)));
    ASSERT_TRUE(test::eventually([&] { return to_drone0->status().matched > 0; }, std::chrono::seconds(5)));
    to_drone0->publish(*theirs);
    ASSERT_TRUE(test::eventually(
        [&] {
          return test::read_file(dir / "tracker-drone0.log").find("vehicle_id 1 is not this vehicle") !=
                 std::string::npos;
        },
        std::chrono::seconds(5)))
        << test::read_file(dir / "tracker-drone0.log");
  }
  const auto code = fleet.wait(std::chrono::seconds(150));
  ASSERT_TRUE(code.has_value()) << test::read_file(dir / "fleet.log");
  ASSERT_EQ(*code, 0) << test::read_file(dir / "fleet.log") << test::read_file(dir / "launch.log");
  const std::vector<std::string> vehicles = {"drone0", "drone1", "drone2"};
  for (const auto& ns : vehicles) {
    const std::string results = test::read_file(dir / ("result-" + ns + ".json"));
    EXPECT_NE(results.find("\"success\": true"), std::string::npos) << ns << ": " << results;
    EXPECT_NE(results.find("\"collided\": false"), std::string::npos) << ns << ": " << results;
    const std::string safety = test::read_file(dir / ("safety-" + ns + ".log"));
    EXPECT_NE(safety.find("hover -> policy"), std::string::npos) << ns << ": " << safety;
    EXPECT_EQ(safety.find("policy -> hold"), std::string::npos) << ns << ": a failsafe interrupted it:\n" << safety;
    EXPECT_NE(safety.find("land -> disarmed"), std::string::npos) << ns << ": " << safety;
  }
  // The service batched: most of each vehicle's chunks came from shared model calls.
  const std::string inference = test::read_file(dir / "inference.log");
  for (const auto& ns : vehicles) {
    std::smatch m;
    ASSERT_TRUE(std::regex_search(inference, m, std::regex(ns + R"(: (\d+) chunks \((\d+) batched\), 0 failures)")))
        << inference;
    EXPECT_GE(std::stoi(m[1]), 30) << ns;
    EXPECT_GE(2 * std::stoi(m[2]), std::stoi(m[1])) << ns << ": " << m[0];
  }

  // The recording: who sent what where.
  const auto file = recording::read_mcap((dir / "flight.mcap").string());
  std::map<std::string, std::vector<std::pair<int64_t, Eigen::Vector3d>>> truth;  // ns -> (stamp, position)
  std::map<std::string, std::vector<aeroact_msgs::msg::ActionChunk>> chunks;
  std::map<std::string, std::vector<aeroact_msgs::msg::LatencyReport>> reports;
  for (const auto& msg : file.messages) {
    const std::string& topic = file.channels.at(msg.channel_id).topic;
    for (const auto& ns : vehicles) {
      if (topic == "/" + ns + "/sim/ground_truth") {
        nav_msgs::msg::Odometry o;
        ASSERT_EQ(transport::deserialize(msg.data, o), "");
        const auto& p = o.pose().pose().position();
        truth[ns].emplace_back(time::to_ns(o.header().stamp()), Eigen::Vector3d(p.x(), p.y(), p.z()));
      } else if (topic == "/" + ns + "/policy/action_chunk") {
        aeroact_msgs::msg::ActionChunk c;
        ASSERT_EQ(transport::deserialize(msg.data, c), "");
        chunks[ns].push_back(c);
      } else if (topic == "/" + ns + "/latency/report") {
        aeroact_msgs::msg::LatencyReport r;
        ASSERT_EQ(transport::deserialize(msg.data, r), "");
        reports[ns].push_back(r);
      }
    }
  }
  auto where = [&](const std::string& ns, int64_t t) {
    const auto& v = truth[ns];
    auto it = std::lower_bound(v.begin(), v.end(), t, [](const auto& s, int64_t x) { return s.first < x; });
    return it == v.end() ? v.back().second : it->second;
  };
  for (uint32_t k = 0; k < vehicles.size(); ++k) {
    const std::string& ns = vehicles[k];
    ASSERT_FALSE(truth[ns].empty()) << ns;
    std::set<uint64_t> own;
    int strangers = 0;
    for (const auto& c : chunks[ns]) {
      if (c.vehicle_id() != k) {
        ++strangers;  // the misrouted one only
        EXPECT_EQ(ns, "drone0");
        EXPECT_EQ(c.vehicle_id(), 1u);
        continue;
      }
      own.insert(c.sequence_number());
      // Planned from this vehicle's state: nearest to it of the three at t_obs.
      const Eigen::Vector3d state = msg::from_msg(c.state().position());
      const int64_t t_obs = time::to_ns(c.t_obs());
      for (const auto& other : vehicles)
        if (other != ns) {
          EXPECT_LT((state - where(ns, t_obs)).norm(), (state - where(other, t_obs)).norm())
              << ns << " chunk " << c.sequence_number() << " looks planned from " << other;
        }
      EXPECT_LT((state - where(ns, t_obs)).norm(), 0.3) << ns << " chunk " << c.sequence_number();
    }
    EXPECT_EQ(strangers, ns == "drone0" ? 1 : 0) << ns;
    EXPECT_GE(own.size(), 30u) << ns;
    int accepted = 0, with_offset = 0;
    for (const auto& r : reports[ns]) {
      EXPECT_EQ(r.vehicle_id(), k) << ns;
      with_offset += r.clock_offset_uncertainty_s() >= 0;  // the one clock-sync server answers every vehicle
      if (!r.accepted()) continue;
      ++accepted;
      EXPECT_TRUE(own.count(r.chunk_sequence()))
          << ns << " accepted chunk " << r.chunk_sequence() << ", not one of its own";
    }
    EXPECT_GE(accepted, 25) << ns;
    EXPECT_GE(with_offset, 20) << ns << ": no clock offset from the shared server";
  }
  // Per-vehicle latency in the report.
  const std::string latency = test::read_file(dir / "latency-report.log");
  for (int k = 0; k < 3; ++k)
    EXPECT_NE(latency.find("vehicle " + std::to_string(k) + ":"), std::string::npos) << latency;
}

}  // namespace
