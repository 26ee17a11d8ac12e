// aeroact-mocap-natnet as a process against the fake Motive (aeroact-natnet-server) over
// loopback: PoseStamped on DDS at the server's 120 Hz, each pose the one the server streamed
// for the time in its stamp (so the stamps carry the capture time through a server clock that
// is not ours); malformed frames refused and counted while the poses keep flowing; unicast
// NatNet 4.1 and a server restart (a new clock) followed by a new handshake.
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

struct Received {
  int64_t stamp_ns;
  double p[3], q[4];  // w x y z
};

class PoseObserver {
 public:
  explicit PoseObserver(uint32_t domain) {
    auto opts = test::loopback_options("observer", transport::Implementation::FastDds, domain);
    opts.ns = "drone0";
    node_ = std::make_unique<transport::Node>(opts);
    sub_ = node_->create_subscription<geometry_msgs::msg::PoseStamped>(
        "mocap/pose", transport::Qos::sensor(500),
        [this](const geometry_msgs::msg::PoseStamped& m, const transport::SampleInfo&) {
          const auto& p = m.pose().position();
          const auto& q = m.pose().orientation();
          std::lock_guard lock(mutex_);
          poses_.push_back({time::to_ns(m.header().stamp()), {p.x(), p.y(), p.z()}, {q.w(), q.x(), q.y(), q.z()}});
        });
  }
  std::vector<Received> poses() {
    std::lock_guard lock(mutex_);
    return poses_;
  }
  size_t count() {
    std::lock_guard lock(mutex_);
    return poses_.size();
  }

 private:
  std::unique_ptr<transport::Node> node_;
  std::unique_ptr<transport::Subscription<geometry_msgs::msg::PoseStamped>> sub_;
  std::mutex mutex_;
  std::vector<Received> poses_;
};

// Worst disagreement between each pose and the synthetic circle at its stamp: position (m) and
// rotation angle (rad). The circle moves at 1.57 m/s: 1 ms of stamp error is 1.6 mm.
std::pair<double, double> worst_error(const std::vector<Received>& poses) {
  double dp = 0, dq = 0;
  for (const auto& r : poses) {
    const auto s = mocap_sim::synthetic_pose_z_up(0, r.stamp_ns);
    double e = 0, dot = 0;
    for (int k = 0; k < 3; ++k) e += (r.p[k] - s.position[k]) * (r.p[k] - s.position[k]);
    for (int k = 0; k < 4; ++k) dot += r.q[k] * s.orientation[k];
    dp = std::max(dp, std::sqrt(e));
    dq = std::max(dq, 2 * std::acos(std::min(1.0, std::abs(dot))));
  }
  return {dp, dq};
}

double rate_hz(const std::vector<Received>& poses) {
  if (poses.size() < 2) return 0;
  return static_cast<double>(poses.size() - 1) / time::to_seconds(poses.back().stamp_ns - poses.front().stamp_ns);
}

std::vector<std::string> client_args(uint32_t domain, int port, const std::string& transmission) {
  return {AEROACT_NATNET_CLIENT_BIN,
          "--network",
          "loopback",
          "--domain",
          std::to_string(domain),
          "--set",
          "mocap.natnet.local_address=127.0.0.1",
          "--set",
          "mocap.natnet.command_port=" + std::to_string(port),
          "--set",
          "mocap.natnet.data_port=" + std::to_string(port + 1),
          "--set",
          "mocap.natnet.transmission=" + transmission,
          "--set",
          "mocap.natnet.server_timeout_s=0.5",
          "--set",
          "mocap.rigid_bodies=[{name: RaceQuad, namespace: drone0}]"};
}

std::vector<std::string> server_args(uint32_t domain, int port, std::vector<std::string> extra) {
  std::vector<std::string> a = {AEROACT_NATNET_SERVER_BIN,
                                "--synthetic",
                                "--body",
                                "RaceQuad:2",
                                "--port",
                                std::to_string(port),
                                "--data-port",
                                std::to_string(port + 1),
                                "--network",
                                "loopback",
                                "--domain",
                                std::to_string(domain)};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

TEST(NatNetProcess, MulticastPosesAt120HzWithCaptureStampsAndMalformedFramesCounted) {
  const fs::path dir = test::temp_dir("natnet-mc");
  const uint32_t domain = test::kNatNetMulticast;
  const int port = 41510;
  PoseObserver observer(domain);
  // The mocap PC's clock is 1000.25 s behind ours; every 10th frame goes out malformed.
  process::ChildProcess server(server_args(domain, port, {"--clock-offset", "-1000.25", "--fault-every", "10"}), {},
                               (dir / "server.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "server.log").string(), "ready", std::chrono::seconds(10)));
  process::ChildProcess client(client_args(domain, port, "multicast"), {}, (dir / "client.log").string());
  ASSERT_TRUE(test::eventually([&] { return observer.count() >= 360; }, std::chrono::seconds(15)))
      << test::read_file(dir / "client.log");
  EXPECT_TRUE(client.running());
  EXPECT_EQ(client.stop(), 0);
  EXPECT_EQ(server.stop(), 0);
  const std::string log = test::read_file(dir / "client.log");

  auto poses = observer.poses();
  // The first poses may precede the first echo exchange (stamped from Motive's own latency):
  // judge the stream once the clock is synced (it syncs on the first echo, within 0.5 s).
  poses.erase(poses.begin(), poses.begin() + 60);
  EXPECT_NEAR(rate_hz(poses), 120.0, 3.0);
  const auto [dp, dq] = worst_error(poses);
  EXPECT_LT(dp, 0.0015) << "position vs. the stamp's pose (m)\n" << log;
  EXPECT_LT(dq, 0.0015) << "rotation vs. the stamp's pose (rad)";

  // Every malformed frame refused, by its reason, and the process kept publishing.
  const uint64_t frames = test::number_in(log, R"(frames (\d+))");
  const uint64_t refused = test::number_in(log, R"(refused (\d+))");
  EXPECT_GE(frames, 360u) << log;
  EXPECT_GE(refused, frames / 10 - 2) << log;
  EXPECT_LE(refused, frames / 9 + 2) << log;
  for (const char* reason : {"truncated", "bad count", "non-finite value"})
    EXPECT_GT(test::number_in(log, std::string(R"(\[)") + reason + R"( (\d+)\])"), 0u) << reason << "\n" << log;
  EXPECT_NE(log.find("server clock synced"), std::string::npos) << log;
}

TEST(NatNetProcess, UnicastNatNet41ReconnectsToARestartedServer) {
  const fs::path dir = test::temp_dir("natnet-uc");
  const uint32_t domain = test::kNatNetUnicast;
  const int port = 42510;
  PoseObserver observer(domain);
  process::ChildProcess client(client_args(domain, port, "unicast"), {}, (dir / "client.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "client.log").string(), "ready", std::chrono::seconds(10)));
  const std::vector<std::string> unicast = {"--unicast", "--natnet-version", "4.1"};
  {
    auto args = unicast;
    args.insert(args.end(), {"--clock-offset", "-20"});
    process::ChildProcess server(server_args(domain, port, args), {}, (dir / "server1.log").string());
    ASSERT_TRUE(test::eventually([&] { return observer.count() >= 120; }, std::chrono::seconds(15)))
        << test::read_file(dir / "client.log");
    EXPECT_EQ(server.stop(), 0);
  }
  const size_t before_restart = observer.count();
  // A restarted Motive: a new clock origin, and the client must hand-shake again to be sent to.
  auto args = unicast;
  args.insert(args.end(), {"--clock-offset", "+35.5"});
  process::ChildProcess server(server_args(domain, port, args), {}, (dir / "server2.log").string());
  ASSERT_TRUE(test::eventually([&] { return observer.count() >= before_restart + 180; }, std::chrono::seconds(15)))
      << test::read_file(dir / "client.log");
  EXPECT_EQ(client.stop(), 0);
  EXPECT_EQ(server.stop(), 0);
  const std::string log = test::read_file(dir / "client.log");
  EXPECT_EQ(test::number_in(log, R"((\d+) handshakes)"), 2u) << log;
  EXPECT_NE(log.find("NatNet 4.1.0.0"), std::string::npos) << log;
  // After the restart, once the new clock is synced, the stamps again carry the capture time.
  auto poses = observer.poses();
  std::vector<Received> after(poses.begin() + static_cast<std::ptrdiff_t>(before_restart) + 60, poses.end());
  const auto [dp, dq] = worst_error(after);
  EXPECT_LT(dp, 0.0015) << log;
  EXPECT_LT(dq, 0.0015);
  EXPECT_NEAR(rate_hz(after), 120.0, 3.0);
}

}  // namespace
