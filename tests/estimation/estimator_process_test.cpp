// aeroact-estimator as a process on the simulator's DDS streams: Odometry at its configured
// rate that matches ground truth, a healthy status while mocap flows, and a status that goes
// to LOST by itself when the sensors stop.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/geometry_msgs.hpp"
#include "aeroact/msg/nav_msgs.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/time/time.hpp"
#include "support/dds.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;

TEST(EstimatorProcess, TracksGroundTruthOverDdsAndReportsLossOfMocap) {
  const fs::path dir = test::temp_dir("est");
  const uint32_t domain = test::kEstimatorProcess;
  auto opts = test::loopback_options("observer", transport::Implementation::FastDds, domain);
  opts.ns = "drone0";
  transport::Node node(opts);
  std::mutex mutex;
  std::map<int64_t, nav_msgs::msg::Odometry> truth, estimate;
  std::vector<aeroact_msgs::msg::EstimatorStatus> statuses;
  using transport::Qos;
  auto s1 = node.create_subscription<nav_msgs::msg::Odometry>(
      "sim/ground_truth", Qos::control(100), [&](const nav_msgs::msg::Odometry& m, const transport::SampleInfo&) {
        std::lock_guard lock(mutex);
        truth[time::to_ns(m.header().stamp())] = m;
      });
  auto s2 = node.create_subscription<nav_msgs::msg::Odometry>(
      "estimator/odometry", Qos::control(100), [&](const nav_msgs::msg::Odometry& m, const transport::SampleInfo&) {
        std::lock_guard lock(mutex);
        estimate[time::to_ns(m.header().stamp())] = m;
      });
  auto s3 = node.create_subscription<aeroact_msgs::msg::EstimatorStatus>(
      "estimator/status", Qos::control(100),
      [&](const aeroact_msgs::msg::EstimatorStatus& m, const transport::SampleInfo&) {
        std::lock_guard lock(mutex);
        statuses.push_back(m);
      });
  const std::vector<std::string> dds = {"--network", "loopback", "--domain", std::to_string(domain)};
  std::vector<std::string> est_args = {AEROACT_ESTIMATOR_BIN, "--implementation", "cyclonedds"};
  est_args.insert(est_args.end(), dds.begin(), dds.end());
  process::ChildProcess estimator(est_args, {}, (dir / "estimator.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "estimator.log").string(), "ready", std::chrono::seconds(10)));
  // Nobody flies it: the FC's failsafe levels the vehicle; at hover thrust it drifts, level.
  std::vector<std::string> sim_args = {
      AEROACT_SIM_BIN, "--mode",           "realtime", "--duration", "4",
      "--no-camera",   "--implementation", "fastdds",  "--set",      "sim.fc.failsafe_thrust_ratio=1.0"};
  sim_args.insert(sim_args.end(), dds.begin(), dds.end());
  process::ChildProcess sim(sim_args, {}, (dir / "sim.log").string());
  ASSERT_TRUE(sim.wait(std::chrono::seconds(30)).has_value());
  // After the simulator stops, the estimator's own watchdog reports the mocap age growing.
  ASSERT_TRUE(test::eventually(
      [&] {
        std::lock_guard lock(mutex);
        return !statuses.empty() &&
               statuses.back().health() == aeroact_msgs::msg::EstimatorStatus_Constants::HEALTH_LOST;
      },
      std::chrono::milliseconds(5000)))
      << test::read_file(dir / "estimator.log");
  EXPECT_EQ(estimator.stop(), 0);

  std::lock_guard lock(mutex);
  ASSERT_GT(estimate.size(), 300u) << test::read_file(dir / "estimator.log");
  const double span = time::to_seconds(estimate.rbegin()->first - estimate.begin()->first);
  EXPECT_GT((estimate.size() - 1) / span, 150.0) << "Odometry rate";
  // Compare with ground truth (100 Hz) interpolated to each estimate's stamp (200 Hz, on IMU
  // sample times).
  int matched = 0;
  double worst = 0;
  for (const auto& [stamp, est] : estimate) {
    auto after = truth.lower_bound(stamp);
    if (after == truth.end() || after == truth.begin() || time::to_seconds(stamp) < 0.5) continue;
    auto before = std::prev(after);
    const double f = static_cast<double>(stamp - before->first) / static_cast<double>(after->first - before->first);
    const auto& a = est.pose().pose().position();
    const auto& b0 = before->second.pose().pose().position();
    const auto& b1 = after->second.pose().pose().position();
    const double dx = a.x() - (b0.x() + f * (b1.x() - b0.x()));
    const double dy = a.y() - (b0.y() + f * (b1.y() - b0.y()));
    const double dz = a.z() - (b0.z() + f * (b1.z() - b0.z()));
    const double err = std::sqrt(dx * dx + dy * dy + dz * dz);
    worst = std::max(worst, err);
    ++matched;
  }
  EXPECT_GT(matched, 100);
  EXPECT_LT(worst, 0.01) << "worst position error against ground truth";
  int ok = 0;
  for (const auto& s : statuses) ok += s.health() == aeroact_msgs::msg::EstimatorStatus_Constants::HEALTH_OK;
  EXPECT_GT(ok, 300);
}

// imu_mocap with poses and no IMU (a mocap client up, no FC bridge): instead of publishing
// nothing, the estimator says why, in its status and its log.
TEST(EstimatorProcess, SaysSoWhenPosesArriveWithoutAnImu) {
  const fs::path dir = test::temp_dir("est-noimu");
  const uint32_t domain = test::kEstimatorNoImu;
  auto opts = test::loopback_options("mocap", transport::Implementation::CycloneDds, domain);
  opts.ns = "drone0";
  transport::Node node(opts);
  std::mutex mutex;
  std::vector<aeroact_msgs::msg::EstimatorStatus> statuses;
  auto sub = node.create_subscription<aeroact_msgs::msg::EstimatorStatus>(
      "estimator/status", transport::Qos::control(100),
      [&](const aeroact_msgs::msg::EstimatorStatus& m, const transport::SampleInfo&) {
        std::lock_guard lock(mutex);
        statuses.push_back(m);
      });
  auto poses = node.create_publisher<geometry_msgs::msg::PoseStamped>("mocap/pose", transport::Qos::sensor(5));
  process::ChildProcess estimator({AEROACT_ESTIMATOR_BIN, "--network", "loopback", "--domain", std::to_string(domain)},
                                  {}, (dir / "estimator.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "estimator.log").string(), "ready", std::chrono::seconds(10)));
  auto said_so = [&] {
    std::lock_guard lock(mutex);
    for (const auto& st : statuses)
      if (st.health() == aeroact_msgs::msg::EstimatorStatus_Constants::HEALTH_LOST &&
          st.detail().find("no IMU on imu/data: use estimator.mode=mocap_only") != std::string::npos)
        return true;
    return false;
  };
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!said_so() && std::chrono::steady_clock::now() < until) {
    geometry_msgs::msg::PoseStamped p;
    p.header().stamp(time::from_ns(time::SystemClock().now_ns()));
    p.header().frame_id("world");
    p.pose().position().z(1.0);
    p.pose().orientation().w(1.0);
    poses->publish(p);
    std::this_thread::sleep_for(std::chrono::milliseconds(8));
  }
  EXPECT_TRUE(said_so()) << test::read_file(dir / "estimator.log");
  EXPECT_EQ(estimator.stop(), 0);
  EXPECT_NE(test::read_file(dir / "estimator.log").find("no IMU on imu/data"), std::string::npos);
}

}  // namespace
