// The onboard stack flying chunks over DDS against the real-time simulator: simulator,
// estimator, safety monitor and tracker as processes; this test plays the offboard policy
// (heartbeat and ActionChunks) and the operator. The vehicle goes where the chunks say; an
// invalid chunk is refused with its reason on the tracker's status; when chunks stop, the
// reference brakes to a hover and the safety monitor holds on the stale reference.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/trajectory/action.hpp"
#include "aeroact/trajectory/chunk.hpp"
#include "support/dds.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;

TEST(TrackerProcess, FliesChunksRefusesBadOnesAndHoldsWhenTheyStop) {
  const fs::path dir = test::temp_dir("tracker");
  const uint32_t domain = test::kTrackerProcess;
  const std::vector<std::string> dds = {"--network", "loopback", "--domain", std::to_string(domain)};
  auto with_dds = [&](std::vector<std::string> args) {
    args.insert(args.end(), dds.begin(), dds.end());
    return args;
  };
  int n = 0;
  auto op = [&](std::vector<std::string> args) {
    args.insert(args.begin(), AEROACT_OPERATOR_BIN);
    const fs::path log = dir / ("operator" + std::to_string(n++) + ".log");
    process::ChildProcess cli(with_dds(args), {}, log.string());
    return std::make_pair(cli.wait(std::chrono::seconds(40)).value_or(-1), test::read_file(log));
  };
  process::ChildProcess sim(with_dds({AEROACT_SIM_BIN, "--on-ground", "--no-camera", "--duration", "90"}), {},
                            (dir / "sim.log").string());
  process::ChildProcess estimator(with_dds({AEROACT_ESTIMATOR_BIN}), {}, (dir / "estimator.log").string());
  process::ChildProcess monitor(with_dds({AEROACT_SAFETY_BIN, "--implementation", "cyclonedds"}), {},
                                (dir / "safety.log").string());
  process::ChildProcess tracker(with_dds({AEROACT_TRACKER_BIN}), {}, (dir / "tracker.log").string());

  // The offboard side: heartbeat, state in, chunks out.
  auto opts = test::loopback_options("policy", transport::Implementation::FastDds, domain);
  opts.ns = "drone0";
  transport::Node node(opts);
  using transport::Qos;
  auto heartbeat = node.create_publisher<aeroact_msgs::msg::Heartbeat>("offboard/heartbeat", Qos::control());
  auto chunks = node.create_publisher<aeroact_msgs::msg::ActionChunk>("policy/action_chunk", Qos::control());
  auto state = node.create_subscription<aeroact_msgs::msg::StateSnapshot>("estimator/state", Qos::control(1));
  auto status = node.create_subscription<aeroact_msgs::msg::TrackerStatus>("tracker/status", Qos::control(1));
  std::atomic<bool> beating{true};
  std::thread beat([&] {
    aeroact_msgs::msg::Heartbeat hb;
    hb.node_name("test-policy");
    while (beating) {
      hb.header().stamp(time::from_ns(time::SystemClock().now_ns()));
      heartbeat->publish(hb);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_EQ(op({"arm"}).first, 0) << test::read_file(dir / "safety.log");
  ASSERT_EQ(op({"takeoff"}).first, 0);
  ASSERT_EQ(op({"wait", "hover", "--timeout", "20"}).first, 0) << test::read_file(dir / "safety.log");
  ASSERT_EQ(op({"mission", "fly to the yellow foam mat"}).first, 0) << test::read_file(dir / "safety.log");

  // The stand-in policy: from the observed state, a quintic to 1.5 m ahead (+x) in 4 s, then
  // rest there; a chunk every 0.5 s, stamped with the observation time.
  const trajectory::ChunkSpec spec;
  std::optional<aeroact_msgs::msg::StateSnapshot> first;
  uint64_t seq = 0;
  auto send_chunk = [&](bool corrupt) {
    std::optional<aeroact_msgs::msg::StateSnapshot> s;
    while (auto m = state->take()) s = m;
    if (!s) s = state->wait_for(std::chrono::seconds(2));
    ASSERT_TRUE(s.has_value());
    if (!first) first = s;
    const trajectory::Vec3 p(s->position().x(), s->position().y(), s->position().z());
    const trajectory::Vec3 v(s->velocity().x(), s->velocity().y(), s->velocity().z());
    const trajectory::Vec3 goal(first->position().x() + 1.5, first->position().y(), first->position().z());
    const double T = std::max(0.5, 4.0 - 0.5 * static_cast<double>(seq));
    const auto path = trajectory::Quintic3D::from_boundary(p, v, trajectory::Vec3::Zero(), goal,
                                                           trajectory::Vec3::Zero(), trajectory::Vec3::Zero(), T);
    const auto labels = trajectory::encode_chunk(
        [&](double tau) {
          const auto k = path.sample(std::min(tau, T));
          return trajectory::TrajectoryPoint{k.p, tau < T ? k.v : trajectory::Vec3::Zero(),
                                             tau < T ? k.a : trajectory::Vec3::Zero(), 0.0};
        },
        spec, trajectory::YawRule{});
    aeroact_msgs::msg::ActionChunk c;
    c.header().stamp(time::from_ns(time::SystemClock().now_ns()));
    c.sequence_number(++seq);
    c.model_id("test-policy");
    c.t_obs(s->stamp());
    c.state(*s);
    c.t_data(0.1f);
    c.segment_duration(2.0f);
    const auto rows = trajectory::actions_to_rows(labels);
    for (size_t i = 0; i < rows.size(); ++i) c.actions()[i] = rows[i];
    if (corrupt) c.actions()[3 * 9 + 4] = std::nanf("");
    chunks->publish(c);
  };
  for (int k = 0; k < 12; ++k) {
    send_chunk(false);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  // Arrived: 1.5 m ahead of where the mission started.
  auto s = state->wait_for(std::chrono::seconds(2));
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->position().x() - first->position().x(), 1.5, 0.2) << test::read_file(dir / "tracker.log");
  EXPECT_NEAR(s->position().z(), first->position().z(), 0.2);

  send_chunk(true);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::optional<aeroact_msgs::msg::TrackerStatus> st;
  ASSERT_TRUE(test::eventually([&] {
    while (auto m = status->take()) st = m;
    return st && st->chunks_refused() >= 1;
  }));
  EXPECT_NE(st->last_refusal().find("action 3"), std::string::npos) << st->last_refusal();
  EXPECT_GE(st->chunks_accepted(), 10u);

  // Chunks stop: the last one runs out, the reference brakes to a hover, and once it is older
  // than safety.triggers.reference.max_age_s (2.4 s) the monitor holds.
  auto w = op({"wait", "hold", "--timeout", "10"});
  EXPECT_EQ(w.first, 0) << w.second << test::read_file(dir / "safety.log");
  EXPECT_NE(test::read_file(dir / "safety.log").find("policy -> hold: reference"), std::string::npos)
      << test::read_file(dir / "safety.log");
  EXPECT_EQ(op({"land"}).first, 0);
  EXPECT_EQ(op({"wait", "disarmed", "--timeout", "20"}).first, 0) << test::read_file(dir / "safety.log");
  beating = false;
  beat.join();
  EXPECT_EQ(tracker.stop(), 0);
  monitor.stop();
  estimator.stop();
  sim.stop();
  EXPECT_EQ(test::read_file(dir / "sim.log").find("collision"), std::string::npos) << test::read_file(dir / "sim.log");
}

}  // namespace
