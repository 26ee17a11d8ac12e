// The onboard processes together over DDS, against the simulator in real time: the operator
// CLI flies the safety monitor through arm and take-off (its refusals exit 1 with the reason),
// and when the estimator process is killed mid-air the monitor, on its own mocap view, lands
// and disarms; asked to stop in the air, it lands first.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <map>
#include <memory>
#include <thread>

#include "aeroact/process/child_process.hpp"
#include "support/dds.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;

struct Cli {
  int code;
  std::string output;
};

// The simulator (on the ground, no camera) and the estimator on a test's own domain, and the
// operator CLI against them; the test starts the monitor.
struct Bench {
  fs::path dir;
  std::vector<std::string> dds;
  int operator_runs = 0;
  std::unique_ptr<process::ChildProcess> sim, estimator;

  Bench(const std::string& name, uint32_t domain, int sim_duration_s)
      : dir(test::temp_dir(name)), dds{"--network", "loopback", "--domain", std::to_string(domain)} {
    sim = std::make_unique<process::ChildProcess>(
        with_dds({AEROACT_SIM_BIN, "--on-ground", "--no-camera", "--duration", std::to_string(sim_duration_s)}),
        std::map<std::string, std::string>{}, (dir / "sim.log").string());
    estimator =
        std::make_unique<process::ChildProcess>(with_dds({AEROACT_ESTIMATOR_BIN, "--implementation", "cyclonedds"}),
                                                std::map<std::string, std::string>{}, (dir / "estimator.log").string());
  }
  std::vector<std::string> with_dds(std::vector<std::string> args) const {
    args.insert(args.end(), dds.begin(), dds.end());
    return args;
  }
  Cli operator_cli(std::vector<std::string> args) {
    args.insert(args.begin(), AEROACT_OPERATOR_BIN);
    const fs::path log = dir / ("operator" + std::to_string(operator_runs++) + ".log");
    process::ChildProcess cli(with_dds(args), {}, log.string());
    const auto code = cli.wait(std::chrono::seconds(30));
    return Cli{code.value_or(-1), test::read_file(log)};
  }
  // Arming, retried every 0.5 s for 15 s as deploy/operator_mission.sh does: it is refused until
  // the monitor has heard the estimator's status and an IMU sample, which under a loaded ctest
  // -j2 can take longer than a fixed wait. Returns the last answer.
  Cli arm() {
    Cli r{};
    for (int i = 0; i < 30; ++i) {
      r = operator_cli({"arm"});
      if (r.code == 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    return r;
  }
};

TEST(SafetyProcess, OperatorFliesItAndTheMonitorLandsWhenTheEstimatorDies) {
  Bench bench("safety", test::kSafetyProcess, 60);
  const fs::path& dir = bench.dir;
  auto operator_cli = [&](std::vector<std::string> args) { return bench.operator_cli(std::move(args)); };
  process::ChildProcess monitor(bench.with_dds({AEROACT_SAFETY_BIN}), {}, (dir / "safety.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "safety.log").string(), "ready", std::chrono::seconds(10)));
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // the view and estimator settle

  Cli r = operator_cli({"takeoff"});
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("take-off needs armed"), std::string::npos) << r.output;
  r = bench.arm();
  ASSERT_EQ(r.code, 0) << r.output << test::read_file(dir / "safety.log");
  r = operator_cli({"takeoff"});
  ASSERT_EQ(r.code, 0) << r.output;
  r = operator_cli({"wait", "hover", "--timeout", "20"});
  ASSERT_EQ(r.code, 0) << r.output << test::read_file(dir / "safety.log");

  ::kill(bench.estimator->pid(), SIGKILL);  // the estimator crashes
  r = operator_cli({"wait", "disarmed", "--timeout", "30"});
  EXPECT_EQ(r.code, 0) << r.output << test::read_file(dir / "safety.log");
  const std::string log = test::read_file(dir / "safety.log");
  EXPECT_NE(log.find("hover -> land: estimator: silent"), std::string::npos) << log;
  EXPECT_NE(log.find("land -> disarmed: landed"), std::string::npos) << log;
  r = operator_cli({"status"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.output.find("mode disarmed"), std::string::npos) << r.output;
  EXPECT_EQ(monitor.stop(), 0);
  bench.sim->stop();
  const std::string sim_log = test::read_file(dir / "sim.log");
  EXPECT_EQ(sim_log.find("collision"), std::string::npos) << sim_log;
}

// Stopping the monitor (SIGTERM: the launcher stopping everything) while airborne lands and
// disarms first, then exits 0; a second signal exits at once, leaving the FC to its failsafe.
TEST(SafetyProcess, AskedToStopInTheAirItLandsFirst) {
  Bench bench("safety-stop", test::kSafetyStop, 90);
  const fs::path& dir = bench.dir;
  auto operator_cli = [&](std::vector<std::string> args) { return bench.operator_cli(std::move(args)); };
  auto fly_to_hover = [&](const fs::path& log) {
    auto monitor = std::make_unique<process::ChildProcess>(bench.with_dds({AEROACT_SAFETY_BIN}),
                                                           std::map<std::string, std::string>{}, log.string());
    EXPECT_TRUE(process::wait_for_text(log.string(), "ready", std::chrono::seconds(10)));
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // the view and estimator settle
    Cli r = bench.arm();
    EXPECT_EQ(r.code, 0) << r.output << test::read_file(log);
    r = operator_cli({"takeoff"});
    EXPECT_EQ(r.code, 0) << r.output;
    r = operator_cli({"wait", "hover", "--timeout", "20"});
    EXPECT_EQ(r.code, 0) << r.output << test::read_file(log);
    return monitor;
  };

  const fs::path first = dir / "safety.log";
  auto monitor = fly_to_hover(first);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const auto asked = std::chrono::steady_clock::now();
  ::kill(monitor->pid(), SIGTERM);
  const auto code = monitor->wait(std::chrono::seconds(35));
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - asked).count();
  ASSERT_TRUE(code.has_value()) << "still running 35 s after SIGTERM\n" << test::read_file(first);
  EXPECT_EQ(*code, 0);
  std::string log = test::read_file(first);
  EXPECT_NE(log.find("hover -> land: asked to stop while airborne: landing first"), std::string::npos) << log;
  EXPECT_NE(log.find("land -> disarmed: landed"), std::string::npos) << log;
  EXPECT_NE(log.find("landed and disarmed: exiting"), std::string::npos) << log;
  EXPECT_GT(took, 2.0) << "exited before a landing could have happened";  // 1.2 m at 0.4 m/s

  // On the ground again: a new monitor flies it up; two signals and it goes at once.
  const fs::path second = dir / "safety2.log";
  monitor = fly_to_hover(second);
  ASSERT_FALSE(::testing::Test::HasFailure());
  ::kill(monitor->pid(), SIGTERM);
  ASSERT_TRUE(process::wait_for_text(second.string(), "landing and disarming first", std::chrono::seconds(2)));
  const auto again = std::chrono::steady_clock::now();
  ::kill(monitor->pid(), SIGTERM);
  const auto code2 = monitor->wait(std::chrono::seconds(5));
  ASSERT_TRUE(code2.has_value());
  EXPECT_EQ(*code2, 0);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - again).count(), 1.0);
  log = test::read_file(second);
  EXPECT_NE(log.find("a second signal: exiting now, in mode land"), std::string::npos) << log;
  EXPECT_EQ(log.find("land -> disarmed"), std::string::npos) << log;
  bench.estimator->stop();
  bench.sim->stop();
}

TEST(SafetyProcess, OperatorCliUsageErrors) {
  auto run = [](std::vector<std::string> args) {
    args.insert(args.begin(), AEROACT_OPERATOR_BIN);
    process::ChildProcess cli(args, {}, "/dev/null");
    return cli.wait(std::chrono::seconds(10)).value_or(-1);
  };
  EXPECT_EQ(run({"--help"}), 0);
  EXPECT_EQ(run({}), 2);
  EXPECT_EQ(run({"fly"}), 2);
  EXPECT_EQ(run({"mission"}), 2);  // needs an instruction
  EXPECT_EQ(run({"mission", "go", "--task", "dance"}), 2);
  // Nobody answers on this domain: no answer in time.
  EXPECT_EQ(
      run({"arm", "--timeout", "1", "--network", "loopback", "--domain", std::to_string(test::kOperatorNoAnswer)}), 3);
}

}  // namespace
