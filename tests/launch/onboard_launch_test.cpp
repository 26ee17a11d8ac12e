// The real aircraft's launch files (onboard: Betaflight, PX4, in each of their variants, NatNet,
// VRPN, and on unicast discovery; the offboard host's) each parse, and every one of our processes
// accepts its arguments and configuration files (each program runs with them and
// --print-config, which checks every key and flag, and exits). Programs named by an absolute
// path (the model worker's python3) are not ours to check.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "aeroact/launch/launcher.hpp"
#include "aeroact/process/child_process.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;

fs::path find_program(const std::string& name) {
  for (const auto& e : fs::recursive_directory_iterator(AEROACT_BUILD_DIR))
    if (e.is_regular_file() && e.path().filename() == name) return e.path();
  return {};
}

void check_variant(const std::map<std::string, std::string>& vars, const std::string& expect_mocap,
                   const std::string& launch_file = "onboard_betaflight.yaml") {
  const fs::path dir = test::temp_dir("onboard-launch");
  const auto file = launch::LaunchFile::load(AEROACT_SOURCE_DIR "/deploy/launch/" + launch_file, vars);
  bool has_mocap = false;
  for (const auto& p : file.processes) {
    has_mocap |= p.program == expect_mocap;
    if (fs::path(p.program).is_absolute()) continue;
    const fs::path bin = find_program(p.program);
    ASSERT_FALSE(bin.empty()) << p.program << " not built";
    std::vector<std::string> argv = {bin.string()};
    if (!p.implementation.empty()) argv.insert(argv.end(), {"--implementation", p.implementation});
    for (const auto& c : p.configs) argv.insert(argv.end(), {"--config", std::string(AEROACT_SOURCE_DIR "/") + c});
    argv.insert(argv.end(), p.args.begin(), p.args.end());
    argv.push_back("--print-config");
    const fs::path log = dir / (p.name + ".log");
    process::ChildProcess child(argv, {}, log.string());
    const auto code = child.wait(std::chrono::seconds(20));
    ASSERT_TRUE(code.has_value()) << p.name;
    EXPECT_EQ(*code, 0) << p.name << ": " << test::read_file(log);
  }
  if (!expect_mocap.empty()) {
    EXPECT_TRUE(has_mocap) << expect_mocap;
  }
}

const std::map<std::string, std::string> kUnicast = {
    {"network", "unicast"}, {"dds_args", "--set transport.interface=10.0.0.2 --set transport.peers=[10.0.0.3]"}};

TEST(OnboardLaunch, BetaflightWithNatNetAcceptsEveryArgument) {
  check_variant({}, "aeroact-mocap-natnet");
}

TEST(OnboardLaunch, BetaflightWithVrpnAcceptsEveryArgument) {
  check_variant({{"natnet", "false"}, {"vrpn", "true"}}, "aeroact-mocap-vrpn");
}

}  // namespace

TEST(OnboardLaunch, Px4WithNatNetAcceptsEveryArgument) {
  check_variant({}, "aeroact-mocap-natnet", "onboard_px4.yaml");
}

TEST(OnboardLaunch, BothOnUnicastDiscoveryAndTheOffboardHostAcceptEveryArgument) {
  check_variant(kUnicast, "aeroact-mocap-natnet");
  check_variant(kUnicast, "aeroact-mocap-natnet", "onboard_px4.yaml");
  auto offboard = kUnicast;
  offboard["inference_args"] = "--set inference.history.stride=3";
  check_variant(offboard, "", "offboard.yaml");
  check_variant({{"model", "hover"}, {"worker", "false"}}, "", "offboard.yaml");
}

TEST(OnboardLaunch, Px4WithVrpnRelease115InANamespaceAcceptsEveryArgument) {
  check_variant({{"natnet", "false"},
                 {"vrpn", "true"},
                 {"px4_release", "1.15"},
                 {"px4_namespace", "px4_1"},
                 {"thrust_model", "linear"}},
                "aeroact-mocap-vrpn", "onboard_px4.yaml");
}

// deploy/systemd/install.sh writes a unit that runs the onboard group of a launch file and gives
// the launcher (alone: KillMode=mixed) the time its processes' stop timeouts add up to; it checks
// the launch file before writing, and refuses what it cannot use.
TEST(OnboardSystemd, InstallWritesAUnitThatStopsTheLauncherAlone) {
  const fs::path dir = test::temp_dir("systemd");
  const std::map<std::string, std::string> env = {{"AEROACT_BUILD_DIR", AEROACT_BUILD_DIR}};
  auto install = [&](std::vector<std::string> args) {
    args.insert(args.begin(), {"/bin/bash", AEROACT_SOURCE_DIR "/deploy/systemd/install.sh"});
    process::ChildProcess p(args, env, (dir / "install.log").string());
    return p.wait(std::chrono::seconds(30)).value_or(-1);
  };
  ASSERT_EQ(install({"--fc", "px4", "--unit-dir", dir.string(), "--no-enable", "--domain", "42", "--var",
                     "mocap_server=10.0.0.2"}),
            0)
      << test::read_file(dir / "install.log");
  const std::string unit = test::read_file(dir / "aeroact-onboard.service");
  EXPECT_NE(unit.find("/deploy/launch/onboard_px4.yaml\" \"--group\" \"onboard\" \"--var\" \"mocap_server=10.0.0.2\""),
            std::string::npos)
      << unit;
  EXPECT_NE(unit.find("aeroact-launch\""), std::string::npos) << unit;
  EXPECT_NE(unit.find("Environment=ROS_DOMAIN_ID=42"), std::string::npos);
  EXPECT_NE(unit.find("Restart=on-failure"), std::string::npos);
  EXPECT_NE(unit.find("KillMode=mixed"), std::string::npos);
  // The launcher stops its processes one after the other: the unit must wait for all of them.
  const auto file =
      launch::LaunchFile::load(AEROACT_SOURCE_DIR "/deploy/launch/onboard_px4.yaml").only_groups({"onboard"});
  double stop_s = 0;
  for (const auto& p : file.processes) stop_s += p.stop_timeout_s;
  EXPECT_GT(test::number_in(unit, R"(TimeoutStopSec=(\d+))"), static_cast<uint64_t>(stop_s)) << unit;

  if (fs::exists("/usr/bin/systemd-analyze")) {  // systemd's own reading of the unit
    process::ChildProcess verify({"/usr/bin/systemd-analyze", "verify", (dir / "aeroact-onboard.service").string()}, {},
                                 (dir / "verify.log").string());
    EXPECT_EQ(verify.wait(std::chrono::seconds(30)).value_or(-1), 0) << test::read_file(dir / "verify.log");
  }
  EXPECT_EQ(install({"--fc", "inav", "--unit-dir", dir.string(), "--no-enable"}), 2);
  EXPECT_EQ(install({"--unit-dir", dir.string(), "--no-enable", "--var", "no_such_variable=1"}), 3)
      << test::read_file(dir / "install.log");
}
