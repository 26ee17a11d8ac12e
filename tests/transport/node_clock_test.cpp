// The node owns the clock: on use_sim_time it follows /clock from another participant (what
// the simulator publishes in lockstep), waits on it, and never runs backwards; otherwise it is
// the system clock.
#include <gtest/gtest.h>

#include <thread>

#include "aeroact/msg/rosgraph_msgs.hpp"
#include "aeroact/time/time.hpp"
#include "support/dds.hpp"

namespace aeroact {
namespace {

using transport::Implementation;

TEST(NodeClock, OnSimTimeItFollowsClockFromAnotherParticipant) {
  auto sim_options = test::loopback_options("sim_clock_user", Implementation::FastDds, test::kNodeSimClock);
  sim_options.use_sim_time = true;
  transport::Node user(sim_options);
  transport::Node simulator(
      test::loopback_options("sim_clock_source", Implementation::CycloneDds, test::kNodeSimClock));
  auto clock_pub = simulator.create_publisher<rosgraph_msgs::msg::Clock>("/clock", transport::Qos::sensor(1));

  ASSERT_TRUE(user.clock().simulated());
  EXPECT_EQ(user.clock().now_ns(), 0);  // no /clock yet
  auto publish = [&](int64_t ns) {
    rosgraph_msgs::msg::Clock m;
    m.clock(time::from_ns(ns));
    clock_pub->publish(m);
  };
  // Discovery takes a moment: publish until the user has heard one.
  ASSERT_TRUE(test::eventually([&] {
    publish(5'000'000'000);
    return user.clock().now_ns() == 5'000'000'000;
  }));
  // Simulation time does not pass by itself: waiting for a later tick times out...
  EXPECT_FALSE(user.clock().wait_until(6'000'000'000, std::chrono::milliseconds(200)));
  // ...and returns once the simulator gets there.
  std::thread stepper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    for (int i = 0; i < 50; ++i) {
      publish(6'000'000'000);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  EXPECT_TRUE(user.clock().wait_until(6'000'000'000, std::chrono::seconds(5)));
  stepper.join();
  // A stale tick (reordered or replayed) never takes the clock back.
  publish(1'000'000'000);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(user.clock().now_ns(), 6'000'000'000);
}

TEST(NodeClock, WithoutSimTimeItIsTheSystemClock) {
  transport::Node node(test::loopback_options("system_clock_user", Implementation::FastDds, test::kNodeSimClock));
  EXPECT_FALSE(node.clock().simulated());
  const int64_t before = time::SystemClock().now_ns();
  const int64_t now = node.clock().now_ns();
  EXPECT_GE(now, before);
  EXPECT_LT(now - before, 1'000'000'000);
  // A wall wait: 50 ms ahead is reached, an hour ahead is not within 50 ms.
  EXPECT_TRUE(node.clock().wait_until(node.clock().now_ns() + 50'000'000, std::chrono::milliseconds(500)));
  EXPECT_FALSE(node.clock().wait_until(node.clock().now_ns() + 3'600'000'000'000, std::chrono::milliseconds(50)));
}

}  // namespace
}  // namespace aeroact
