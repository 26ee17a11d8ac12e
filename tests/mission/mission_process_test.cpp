// The whole stack in SITL as separate processes over real DDS (deploy/fly_mission.sh: simulator,
// estimator, safety monitor, tracker, inference service with the expert; the operator CLI flies
// the mission): the vehicle reaches the named object without a collision, then lands.
#include <gtest/gtest.h>

#include <filesystem>

#include "../support/test_files.hpp"
#include "../transport/test_support.hpp"
#include "aeroact/process/child_process.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;

TEST(MissionProcess, DistributedStackReachesTheNamedObjectWithoutCollision) {
  const fs::path dir = test::temp_dir("mission");
  process::ChildProcess mission(
      {"/bin/bash", AEROACT_SOURCE_DIR "/deploy/fly_mission.sh",
       AEROACT_SOURCE_DIR "/deploy/scenarios/search_yellow_mat.yaml", "3", "20", "2", dir.string()},
      {{"ROS_DOMAIN_ID", std::to_string(test::kMissionProcess)}, {"AEROACT_BUILD_DIR", AEROACT_BUILD_DIR}},
      (dir / "mission.log").string());
  const auto code = mission.wait(std::chrono::seconds(150));
  ASSERT_TRUE(code.has_value()) << test::read_file(dir / "mission.log");
  ASSERT_EQ(*code, 0) << test::read_file(dir / "mission.log") << test::read_file(dir / "launch.log");
  const std::string results = test::read_file(dir / "result.json");
  EXPECT_NE(results.find("\"success\": true"), std::string::npos) << results;
  EXPECT_NE(results.find("\"collided\": false"), std::string::npos) << results;
  const std::string safety = test::read_file(dir / "safety.log");
  EXPECT_NE(safety.find("hover -> policy"), std::string::npos) << safety;
  EXPECT_EQ(safety.find("policy -> hold"), std::string::npos) << "a failsafe interrupted the mission:\n" << safety;
  EXPECT_NE(safety.find("land -> disarmed"), std::string::npos) << safety;
  const std::string inference = test::read_file(dir / "inference.log");
  EXPECT_NE(inference.find("0 failures"), std::string::npos) << inference;
}

}  // namespace
