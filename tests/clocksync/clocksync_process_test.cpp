// Clock synchronisation over DDS: a server process whose clock is 0.3 s ahead and drifting
// 100 ppm, a client process, the estimate on clock/offset; and in one process a server clock
// that steps by 50 ms, detected and reported by the client.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "aeroact/clocksync/node.hpp"
#include "aeroact/process/child_process.hpp"
#include "support/dds.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;

TEST(ClockSyncProcess, ClientEstimatesAnInjectedOffsetAndDrift) {
  const fs::path dir = test::temp_dir("clocksync");
  const std::vector<std::string> dds = {"--network", "loopback", "--domain", std::to_string(test::kClockSyncProcess)};
  auto args = [&](std::vector<std::string> a) {
    a.insert(a.end(), dds.begin(), dds.end());
    return a;
  };
  const int64_t server_start = time::SystemClock().now_ns();
  process::ChildProcess server(args({AEROACT_CLOCKSYNC_BIN, "--server", "--set", "clocksync.server.inject_offset_s=0.3",
                                     "--set", "clocksync.server.inject_drift_ppm=100"}),
                               {}, (dir / "server.log").string());
  process::ChildProcess client(args({AEROACT_CLOCKSYNC_BIN, "--client"}), {}, (dir / "client.log").string());
  auto opts = test::loopback_options("observer", transport::Implementation::CycloneDds, test::kClockSyncProcess);
  opts.ns = "drone0";  // the processes' default namespace
  transport::Node node(opts);
  auto offsets = node.create_subscription<aeroact_msgs::msg::ClockOffset>("clock/offset", transport::Qos::latched());
  std::optional<aeroact_msgs::msg::ClockOffset> last;
  ASSERT_TRUE(test::eventually(
      [&] {
        while (auto m = offsets->take()) last = m;
        return last && last->valid() && last->samples() >= 40;
      },
      std::chrono::seconds(15)))
      << test::read_file(dir / "client.log");
  const double t = static_cast<double>(time::to_ns(last->header().stamp()) - server_start) * 1e-9;
  const double truth = 0.3 + 100e-6 * t;  // the server's origin is within ~0.5 s of server_start
  EXPECT_NEAR(last->offset_s(), truth, 0.001);
  EXPECT_NEAR(last->drift_ppm(), 100, 40);
  EXPECT_GT(last->uncertainty_s(), 0);
  EXPECT_EQ(last->steps(), 0u);
  EXPECT_EQ(client.stop(), 0);
  EXPECT_EQ(server.stop(), 0);
}

TEST(ClockSyncProcess, AServerClockStepIsDetectedAndReported) {
  auto opts = test::loopback_options("clocks", transport::Implementation::FastDds, test::kClockSyncStep);
  transport::Node node(opts);
  clocksync::ClockSyncSettings s;
  time::SystemClock system;
  clocksync::ShiftedClock server_clock(system, 0.02, 0);
  clocksync::ClockSyncServer server(server_clock, node);
  clocksync::ClockSyncClient client(s, system, 0, 1, node);
  auto offsets = node.create_subscription<aeroact_msgs::msg::ClockOffset>("clock/offset", transport::Qos::latched());
  ASSERT_TRUE(test::eventually([&] { return client.estimate().valid && client.estimate().samples >= 20; },
                               std::chrono::seconds(10)));
  EXPECT_NEAR(client.estimate().offset_s, 0.02, 0.001);
  server_clock.step(0.05);
  ASSERT_TRUE(
      test::eventually([&] { return client.steps() == 1 && client.estimate().valid; }, std::chrono::seconds(5)));
  EXPECT_NEAR(client.estimate().offset_s, 0.07, 0.001);
  std::optional<aeroact_msgs::msg::ClockOffset> last;
  ASSERT_TRUE(test::eventually([&] {
    while (auto m = offsets->take()) last = m;
    return last && last->steps() == 1;
  }));
  EXPECT_NEAR(last->last_step_s(), 0.05, 0.002);
}

}  // namespace
