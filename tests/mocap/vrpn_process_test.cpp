// aeroact-mocap-vrpn as a process against the fake VRPN server (aeroact-vrpn-server) over
// loopback TCP: only the configured tracker is streamed (the server sends what the client
// announced back), poses at the server's rate carry the capture time through a server clock
// 1000 s off ours, malformed reports are refused and counted, and a restarted server is
// connected to again.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <mutex>

#include "aeroact/mocap_sim/natnet_server.hpp"
#include "aeroact/msg/geometry_msgs.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/time/time.hpp"
#include "support/dds.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;

TEST(VrpnProcess, StreamsTheAnnouncedTrackerWithCaptureStampsAndReconnects) {
  const fs::path dir = test::temp_dir("vrpn");
  const uint32_t domain = test::kVrpnProcess;
  auto opts = test::loopback_options("observer", transport::Implementation::FastDds, domain);
  opts.ns = "drone0";
  transport::Node node(opts);
  std::mutex mutex;
  std::vector<std::pair<int64_t, geometry_msgs::msg::Pose>> poses;
  auto sub = node.create_subscription<geometry_msgs::msg::PoseStamped>(
      "mocap/pose", transport::Qos::sensor(500),
      [&](const geometry_msgs::msg::PoseStamped& m, const transport::SampleInfo&) {
        std::lock_guard lock(mutex);
        poses.push_back({time::to_ns(m.header().stamp()), m.pose()});
      });
  auto count = [&] {
    std::lock_guard lock(mutex);
    return poses.size();
  };
  const std::vector<std::string> server_args = {
      AEROACT_VRPN_SERVER_BIN, "--tracker", "RaceQuad",      "--tracker", "Wand", "--port", "46884",
      "--clock-offset",        "1000",      "--fault-every", "25"};
  process::ChildProcess client({AEROACT_VRPN_CLIENT_BIN, "--network", "loopback", "--domain", std::to_string(domain),
                                "--set", "mocap.vrpn.port=46884", "--set", "mocap.vrpn.reconnect_interval_s=0.2",
                                "--set", "mocap.rigid_bodies=[{name: RaceQuad, namespace: drone0}]"},
                               {}, (dir / "client.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "client.log").string(), "ready", std::chrono::seconds(10)));
  size_t before_restart = 0;
  {
    process::ChildProcess server(server_args, {}, (dir / "server1.log").string());
    ASSERT_TRUE(test::eventually([&] { return count() >= 200; }, std::chrono::seconds(15)))
        << test::read_file(dir / "client.log");
    EXPECT_EQ(server.stop(), 0);
    before_restart = count();
  }
  process::ChildProcess server(server_args, {}, (dir / "server2.log").string());
  ASSERT_TRUE(test::eventually([&] { return count() >= before_restart + 100; }, std::chrono::seconds(15)))
      << test::read_file(dir / "client.log");
  EXPECT_EQ(client.stop(), 0);
  EXPECT_EQ(server.stop(), 0);
  const std::string log = test::read_file(dir / "client.log");
  const std::string server_log = test::read_file(dir / "server1.log");

  // Only RaceQuad was asked for: the server streamed one tracker (Wand never announced back).
  const uint64_t served = test::number_in(server_log, R"((\d+) reports)");
  const uint64_t faults = test::number_in(server_log, R"(\((\d+) malformed\))");
  EXPECT_GT(faults, 0u);
  EXPECT_EQ(test::number_in(log, R"(over (\d+) connections)"), 2u) << log;
  EXPECT_GE(test::number_in(log, R"(refused (\d+))"), faults) << log;

  std::lock_guard lock(mutex);
  std::vector<std::pair<int64_t, geometry_msgs::msg::Pose>> first(poses.begin(), poses.begin() + 200);
  EXPECT_LE(first.size(), served);
  const double span = time::to_seconds(first.back().first - first.front().first);
  EXPECT_NEAR((first.size() - 1) / span, 100.0 * 24 / 25, 6.0) << "poses per second (1 in 25 refused)";
  double worst = 0;
  for (const auto& [stamp, p] : poses) {
    const auto s = mocap_sim::synthetic_pose_z_up(0, stamp);
    worst = std::max(worst, std::hypot(p.position().x() - s.position[0], p.position().y() - s.position[1],
                                       p.position().z() - s.position[2]));
  }
  // The server stamps on sending: the offset mapping leaves the smallest transit (~0.1 ms here).
  EXPECT_LT(worst, 0.0015) << "m between a pose and the circle at its stamp\n" << log;
}

}  // namespace
