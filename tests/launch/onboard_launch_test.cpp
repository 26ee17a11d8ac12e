// The real aircraft's launch files (Betaflight, PX4) in each of their variants (NatNet, VRPN): each parses, and every
// process accepts its arguments and configuration files (each program runs with them and
// --print-config, which checks every key and flag, and exits).
#include <gtest/gtest.h>

#include <filesystem>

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
  EXPECT_TRUE(has_mocap) << expect_mocap;
}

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

TEST(OnboardLaunch, Px4WithVrpnRelease115InANamespaceAcceptsEveryArgument) {
  check_variant({{"natnet", "false"},
                 {"vrpn", "true"},
                 {"px4_release", "1.15"},
                 {"px4_namespace", "px4_1"},
                 {"thrust_model", "linear"}},
                "aeroact-mocap-vrpn", "onboard_px4.yaml");
}
