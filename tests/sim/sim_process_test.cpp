// The simulator as processes over real DDS: lockstep distributed flight reproduces the batch
// run exactly; real-time sensor streams have their configured rates, stamps and formats; bad
// commands are refused and the flight controller's failsafe acts when commands stop.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/geometry_msgs.hpp"
#include "aeroact/msg/nav_msgs.hpp"
#include "aeroact/msg/sensor_msgs.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/sim/batch.hpp"
#include "aeroact/sim/renderer.hpp"
#include "aeroact/time/time.hpp"
#include "support/dds.hpp"
#include "support/sim_episodes.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;

double json_number(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\": ([-0-9.eE+]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) return NAN;
  return std::stod(m[1]);
}

std::vector<std::string> dds_args(uint32_t domain, const std::string& impl) {
  return {"--network", "loopback", "--domain", std::to_string(domain), "--implementation", impl};
}

TEST(SimProcess, LockstepDistributedFlightEqualsBatch) {
  const auto dir = test::temp_dir("sim-lockstep");
  const std::string scenario = std::string(AEROACT_SOURCE_DIR) + "/deploy/scenarios/search_yellow_mat.yaml";
  // Simulator on Fast DDS, pilot on Cyclone DDS: the mixed pair is the harder case.
  std::vector<std::string> sim_args = {AEROACT_SIM_BIN,
                                       "--mode",
                                       "lockstep",
                                       "--scenario",
                                       scenario,
                                       "--seed",
                                       "7",
                                       "--duration",
                                       "8",
                                       "--no-camera",
                                       "--results",
                                       (dir / "result.json").string()};
  for (const auto& a : dds_args(test::kSimLockstep, "fastdds")) sim_args.push_back(a);
  std::vector<std::string> pilot_args = {AEROACT_PILOT_BIN, "--replan-hz", "2", "--idle-exit", "2"};
  for (const auto& a : dds_args(test::kSimLockstep, "cyclonedds")) pilot_args.push_back(a);
  process::ChildProcess pilot(pilot_args, {}, (dir / "pilot.log").string());
  process::ChildProcess sim(sim_args, {}, (dir / "sim.log").string());
  const auto code = sim.wait(std::chrono::seconds(90));
  ASSERT_TRUE(code.has_value()) << test::read_file(dir / "sim.log");
  ASSERT_EQ(*code, 0) << test::read_file(dir / "sim.log");
  pilot.stop();
  const std::string log = test::read_file(dir / "sim.log");
  EXPECT_NE(log.find("0 lockstep timeouts"), std::string::npos) << log;
  const std::string json = test::read_file(dir / "result.json");

  const auto settings = sim::simtest::default_settings();
  auto episode = world::Scenario::load(scenario).make_episode(7);
  episode.duration_s = 8;
  sim::PilotSettings pilot_settings;
  pilot_settings.replan_hz = 2;
  const auto batch = sim::run_scripted_episode(settings, episode, pilot_settings, 0.01);
  // Same inputs at the same ticks: the same flight, to the last bit that JSON carries.
  EXPECT_NEAR(json_number(json, "final_distance"), batch.result.final_distance, 1e-8 * batch.result.final_distance);
  EXPECT_NEAR(json_number(json, "min_distance"), batch.result.min_distance, 1e-8 * batch.result.min_distance);
  EXPECT_NEAR(json_number(json, "in_view_rate"), batch.result.in_view_rate, 1e-9);
  EXPECT_EQ(json_number(json, "steps"), batch.result.steps);
  EXPECT_LT(batch.result.final_distance, 8.0);  // and it did fly toward the mat
}

template <class T>
struct Recorder {
  std::mutex mutex;
  std::vector<std::pair<int64_t, T>> samples;  // receive time (system ns), message
  void add(const T& msg) {
    std::lock_guard lock(mutex);
    samples.emplace_back(time::SystemClock().now_ns(), msg);
  }
  size_t size() {
    std::lock_guard lock(mutex);
    return samples.size();
  }
};

TEST(SimProcess, RealtimeStreamsHaveTheirRatesStampsAndFormats) {
  const auto dir = test::temp_dir("sim-realtime");
  const uint32_t domain = test::kSimRealtime;
  transport::Node node(test::loopback_options("observer", transport::Implementation::CycloneDds, domain));
  // The simulator's topics live in the configured namespace (drone0).
  auto opts = test::loopback_options("observer", transport::Implementation::CycloneDds, domain);
  opts.ns = "drone0";
  transport::Node observer(opts);
  using transport::Qos;
  Recorder<geometry_msgs::msg::PoseStamped> mocap;
  Recorder<sensor_msgs::msg::Imu> imu;
  Recorder<sensor_msgs::msg::CompressedImage> camera;
  Recorder<nav_msgs::msg::Odometry> truth;
  Recorder<aeroact_msgs::msg::SimStatus> status;
  auto s1 = observer.create_subscription<geometry_msgs::msg::PoseStamped>(
      "mocap/pose", Qos::sensor(), [&](const auto& m, const auto&) { mocap.add(m); });
  auto s2 = observer.create_subscription<sensor_msgs::msg::Imu>("imu/data", Qos::sensor(50),
                                                                [&](const auto& m, const auto&) { imu.add(m); });
  auto s3 = observer.create_subscription<sensor_msgs::msg::CompressedImage>(
      "camera/image/compressed", Qos::sensor(), [&](const auto& m, const auto&) { camera.add(m); });
  auto s4 = observer.create_subscription<nav_msgs::msg::Odometry>("sim/ground_truth", Qos::control(),
                                                                  [&](const auto& m, const auto&) { truth.add(m); });
  auto s5 = observer.create_subscription<aeroact_msgs::msg::SimStatus>(
      "sim/status", Qos::control(50), [&](const auto& m, const auto&) { status.add(m); });
  std::vector<std::string> args = {AEROACT_SIM_BIN, "--mode", "realtime", "--duration", "3", "--seed", "2"};
  for (const auto& a : dds_args(domain, "fastdds")) args.push_back(a);
  process::ChildProcess sim(args, {}, (dir / "sim.log").string());
  // Late joiners still get the latched camera info and instruction.
  auto info = observer.create_subscription<sensor_msgs::msg::CameraInfo>("camera/camera_info", Qos::latched());
  auto instruction = observer.create_subscription<aeroact_msgs::msg::Instruction>("sim/instruction", Qos::latched());
  const auto code = sim.wait(std::chrono::seconds(30));
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << test::read_file(dir / "sim.log");
  const auto got_info = info->wait_for(std::chrono::seconds(5));
  ASSERT_TRUE(got_info.has_value());
  EXPECT_EQ(got_info->width(), 320u);
  EXPECT_DOUBLE_EQ(got_info->k()[0], 231.0);
  const auto got_instruction = instruction->wait_for(std::chrono::seconds(5));
  ASSERT_TRUE(got_instruction.has_value());
  EXPECT_EQ(got_instruction->text(), "fly to the yellow foam mat");

  // Rates over the part of the 3 s episode we heard (discovery takes some of the start).
  auto rate = [](auto& rec) {
    std::lock_guard lock(rec.mutex);
    if (rec.samples.size() < 2) return 0.0;
    const double span = time::to_seconds(time::to_ns(rec.samples.back().second.header().stamp()) -
                                         time::to_ns(rec.samples.front().second.header().stamp()));
    return (rec.samples.size() - 1) / span;
  };
  EXPECT_NEAR(rate(mocap), 120, 12);
  EXPECT_NEAR(rate(imu), 400, 40);
  EXPECT_NEAR(rate(truth), 100, 10);
  EXPECT_NEAR(rate(camera), 10, 1.5);
  // Mocap stamps are capture times: each arrives at least the configured 10 ms latency later.
  {
    std::lock_guard lock(mocap.mutex);
    ASSERT_GT(mocap.samples.size(), 100u);
    for (const auto& [received, msg] : mocap.samples)
      EXPECT_GE(received - time::to_ns(msg.header().stamp()), 9'000'000) << "mocap sample earlier than its latency";
  }
  // Camera frames are JPEGs of the configured size.
  {
    std::lock_guard lock(camera.mutex);
    ASSERT_FALSE(camera.samples.empty());
    const auto& msg = camera.samples.back().second;
    EXPECT_EQ(msg.format(), "rgb8; jpeg compressed bgr8");
    const auto image = sim::decode_jpeg(msg.data());
    EXPECT_EQ(image.width, 320);
    EXPECT_EQ(image.height, 240);
  }
  // Nobody commanded: the episode started airborne, then the FC's command timeout fired.
  {
    std::lock_guard lock(status.mutex);
    ASSERT_FALSE(status.samples.empty());
    const auto& last = status.samples.back().second;
    EXPECT_EQ(last.fc_state(), aeroact_msgs::msg::SimStatus_Constants::FC_FAILSAFE);
    EXPECT_NE(last.fc_reason().find("command timeout"), std::string::npos) << last.fc_reason();
  }
}

TEST(SimProcess, BadCommandsAreRefusedAndCounted) {
  const auto dir = test::temp_dir("sim-bad");
  const uint32_t domain = test::kSimBadCommands;
  auto opts = test::loopback_options("commander", transport::Implementation::FastDds, domain);
  opts.ns = "drone0";
  transport::Node node(opts);
  auto pub = node.create_publisher<aeroact_msgs::msg::ControlCommand>("fc/command", transport::Qos::control());
  std::vector<std::string> args = {AEROACT_SIM_BIN, "--mode", "realtime", "--duration", "2", "--no-camera"};
  for (const auto& a : dds_args(domain, "cyclonedds")) args.push_back(a);
  process::ChildProcess sim(args, {}, (dir / "sim.log").string());
  ASSERT_TRUE(test::eventually([&] { return pub->status().matched > 0; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  // Discovery is asymmetric for a moment (our writer may see the simulator's reader before the
  // reverse), so the bad commands are sent repeatedly over a second.
  aeroact_msgs::msg::ControlCommand c;
  c.arm(true);
  for (int round = 0; round < 10; ++round) {
    c.vehicle_id(0);
    c.collective_thrust_n(NAN);
    pub->publish(c);  // non-finite
    c.collective_thrust_n(5.0);
    c.vehicle_id(3);
    pub->publish(c);  // another vehicle's
    c.vehicle_id(0);
    c.collective_thrust_n(-1);
    pub->publish(c);  // negative thrust
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const auto code = sim.wait(std::chrono::seconds(30));
  ASSERT_TRUE(code.has_value());
  const std::string log = test::read_file(dir / "sim.log");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m, std::regex("([0-9]+) commands, ([0-9]+) refused"))) << log;
  EXPECT_EQ(std::stoi(m[1]), 0) << "a bad command was applied";
  EXPECT_GE(std::stoi(m[2]), 3) << log;
  EXPECT_NE(log.find("non-finite"), std::string::npos) << log;
  EXPECT_NE(log.find("is not this vehicle"), std::string::npos) << log;
  EXPECT_NE(log.find("negative collective thrust"), std::string::npos) << log;
}

}  // namespace
