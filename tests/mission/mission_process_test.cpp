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
#include <iostream>
#include <map>
#include <memory>
#include <optional>

#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/geometry_msgs.hpp"
#include "aeroact/msg/nav_msgs.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/recording/mcap.hpp"
#include "aeroact/time/time.hpp"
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
void fly_split_mission(const fs::path& dir, uint32_t domain, const std::string& vehicle_ns,
                       const std::string& vehicle_address, const std::string& ground_ns,
                       const std::string& ground_address) {
  const std::string peers =
      "[" + vehicle_address + (ground_address != vehicle_address ? "," + ground_address : "") + "]";
  auto launcher = [&](const std::string& host, const std::string& ns, const std::string& address,
                      const std::vector<std::string>& groups) {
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
        "dds_args=--set transport.interface=" + address + " --set transport.peers=" + peers};
    argv.insert(argv.end(), launch.begin(), launch.end());
    for (const auto& g : groups) argv.insert(argv.end(), {"--group", g});
    return std::make_unique<process::ChildProcess>(
        argv,
        std::map<std::string, std::string>{{"ROS_DOMAIN_ID", std::to_string(domain)},
                                           {"AEROACT_BUILD_DIR", AEROACT_BUILD_DIR}},
        (dir / (host + ".log")).string());
  };
  auto ground = launcher("ground", ground_ns, ground_address, {"offboard", "tools"});
  auto vehicle = launcher("vehicle", vehicle_ns, vehicle_address, {"sim", "onboard"});
  // The vehicle's launch ends with its simulator (after the landing); the ground's never would.
  const auto code = vehicle->wait(std::chrono::seconds(150));
  ground->stop(std::chrono::seconds(10));
  ASSERT_TRUE(code.has_value()) << test::read_file(dir / "vehicle.log");
  EXPECT_EQ(*code, 0) << test::read_file(dir / "vehicle.log");
  const std::string results = test::read_file(dir / "vehicle" / "result.json");
  EXPECT_NE(results.find("\"success\": true"), std::string::npos) << results << test::read_file(dir / "ground.log");
  EXPECT_NE(results.find("\"collided\": false"), std::string::npos) << results;
  const std::string safety = test::read_file(dir / "vehicle" / "safety.log");
  EXPECT_NE(safety.find("hover -> policy"), std::string::npos) << safety;
  EXPECT_EQ(safety.find("policy -> hold"), std::string::npos) << "a failsafe interrupted the mission:\n" << safety;
  EXPECT_NE(safety.find("land -> disarmed"), std::string::npos) << safety;
  // Each launcher started only its groups.
  const std::string vehicle_log = test::read_file(dir / "vehicle.log"),
                    ground_log = test::read_file(dir / "ground.log");
  EXPECT_EQ(vehicle_log.find("started inference"), std::string::npos) << vehicle_log;
  EXPECT_EQ(ground_log.find("started sim"), std::string::npos) << ground_log;
  EXPECT_NE(test::read_file(dir / "ground" / "inference.log").find("0 failures"), std::string::npos);
  const auto file = recording::read_mcap((dir / "ground" / "flight.mcap").string());
  uint64_t reports = 0;
  for (const auto& m : file.messages) reports += file.channels.at(m.channel_id).topic == "/drone0/latency/report";
  EXPECT_GE(reports, 20u);  // 2 Hz over the 20 s episode, from the vehicle's tracker to the ground's recorder
}

TEST(MissionProcess, TwoLaunchersByHostGroupOverUnicastDiscovery) {
  fly_split_mission(test::temp_dir("mission-split"), test::kMissionSplit, "", "127.0.0.1", "", "127.0.0.1");
}

// The two shares in two network namespaces joined by a veth pair with multicast off (two hosts
// on a WiFi-like link, no impairment yet): the only way between them is that link.
TEST(MissionProcess, TwoLaunchersInTwoNetworkNamespaces) {
  test::NamespacePair hosts;
  if (!hosts.ok()) GTEST_SKIP() << "cannot make network namespaces here (needs root and netns support)";
  fly_split_mission(test::temp_dir("mission-netns"), test::kMissionNetns, hosts.a().ns, hosts.a().address, hosts.b().ns,
                    hosts.b().address);
  // It went over the link: the camera's frames (10 Hz JPEG) to the ground, chunks back.
  EXPECT_GT(hosts.received_bytes(hosts.b()), 1'000'000u);
  EXPECT_GT(hosts.received_bytes(hosts.a()), 100'000u);
  std::cout << "link bytes: to the ground " << hosts.received_bytes(hosts.b()) << ", to the vehicle "
            << hosts.received_bytes(hosts.a()) << "\n";
}

}  // namespace
