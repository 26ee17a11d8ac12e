// The privileged expert: the object the instruction names, candidate chunks that pass the
// validity checks and keep clear of the obstacles, more than one way around an obstacle, and a
// sampled chunk (through the service's sampler) that is one of the candidates.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "aeroact/config/config.hpp"
#include "aeroact/expert/expert.hpp"
#include "aeroact/trajectory/chunk.hpp"
#include "aeroact/trajectory/validity.hpp"
#include "aeroact/world/scenario.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;

expert::ExpertSettings settings_for(const std::string& scenario) {
  auto cfg = config::Config::defaults();
  cfg.set("expert.scenario=" + scenario);
  return expert::ExpertSettings::from_config(cfg);
}

// An observation at episode time t, with the simulator's status for it fed to the expert (as
// its own sim/status subscription does).
observation::Observation observe(expert::ExpertModel& expert, const world::Episode& ep, const Eigen::Vector3d& p,
                                 double yaw, double t = 0) {
  observation::Observation o;
  o.t_obs_ns = static_cast<int64_t>(t * 1e9);
  o.state.stamp_ns = o.t_obs_ns;
  o.state.position = p;
  o.state.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  o.instruction = ep.instruction;
  expert.on_truth(o.vehicle_id, o.t_obs_ns, expert::EpisodeTruth{ep.scenario, ep.seed, t});
  return o;
}

TEST(Expert, PicksTheObjectTheInstructionNames) {
  const auto ep = world::Scenario::load(AEROACT_SCENARIOS "/search_yellow_mat.yaml").make_episode(1);
  auto name = [&](const std::string& text) {
    const auto* o = expert::pick_target(text, ep.scene);
    return o ? o->name : std::string("(none)");
  };
  EXPECT_EQ(name("fly to the yellow foam mat"), "yellow foam mat");
  EXPECT_EQ(name("Go to the BLUE BARREL please"), "blue barrel");
  EXPECT_EQ(name("land next to the purple mat"), "purple foam mat");  // colour + category
  EXPECT_EQ(name("fly to the mat"), "(none)");                        // two mats: ambiguous
  EXPECT_EQ(name("fly to the moon"), "(none)");
}

TEST(Expert, SearchCandidatesAreValidClearAndHeadForTheStandoff) {
  const std::string file = AEROACT_SCENARIOS "/search_yellow_mat.yaml";
  const auto ep = world::Scenario::load(file).make_episode(1);
  auto settings = settings_for(file);
  expert::ExpertModel expert(settings);
  const auto obs = observe(expert, ep, ep.start_position, ep.start_yaw);
  const auto candidates = expert.candidates(obs);
  ASSERT_FALSE(candidates.empty());
  const Eigen::Vector3d target = ep.scene.find("yellow foam mat")->shape.centre;
  for (const auto& c : candidates) {
    // Valid onboard, from the observed state.
    std::vector<float> rows(c.chunk.data(), c.chunk.data() + c.chunk.size());
    for (Eigen::Index r = 0; r < c.chunk.rows(); ++r)
      for (Eigen::Index k = 0; k < 9; ++k) rows[static_cast<size_t>(r * 9 + k)] = static_cast<float>(c.chunk(r, k));
    trajectory::Anchor anchor{0, obs.state.position, obs.state.velocity, obs.state.acceleration, ep.start_yaw};
    const auto verdict = trajectory::validate_chunk(rows, anchor, settings.spec, settings.yaw, settings.limits);
    EXPECT_TRUE(verdict.ok) << verdict.field << ": " << verdict.reason;
    // The path ends at the standoff beside the target, and every leg keeps clear of obstacles.
    const Eigen::Vector3d end = c.path.back();
    EXPECT_NEAR(std::hypot(end.x() - target.x(), end.y() - target.y()), settings.search_standoff, 1e-6);
    world::Scene others = ep.scene;
    std::erase_if(others.objects, [](const world::SceneObject& o) { return o.name == "yellow foam mat"; });
    for (size_t i = 1; i < c.path.size(); ++i)
      EXPECT_FALSE(others.swept(c.path[i - 1], c.path[i], 0.5 * settings.clearance).touching);
    // The chunk's reference moves toward the target.
    const auto ref =
        trajectory::ChunkReference::chained(trajectory::actions_from_rows(rows), anchor, settings.spec, settings.yaw);
    const auto last = ref.sample(ref.horizon());
    EXPECT_LT((last.kin.p - target).norm(), (obs.state.position - target).norm() - 1.0);
  }
}

TEST(Expert, AnObstacleInTheWayGivesCandidatesOnBothSides) {
  // A wide box straight between the start and the mat: the straight line is blocked, and
  // independent planner runs go around it on either side (the mixture is multimodal).
  const std::string yaml = R"(
name: detour
task: search
instruction: fly to the yellow foam mat
duration_s: 20
arena: {half_size: 9, wall_height: 3}
start: {position: [-4.0, 0.0, 1.2], yaw: 0.0, airborne: true}
target: yellow foam mat
objects:
  - {name: yellow foam mat, category: mat, colour: yellow, shape: box, size: [1.2, 0.8, 0.05], position: [4, 0, 0.025], solid: false}
  - {name: wall block, category: box, colour: grey, shape: box, size: [0.6, 3.0, 3.0], position: [0, 0, 1.5]}
distractors: {count: 0, randomize_target: false}
)";
  const auto dir = test::temp_dir("expert");
  const auto file = (dir / "detour.yaml").string();
  std::ofstream(file) << yaml;
  const auto ep = world::Scenario::parse(yaml, file).make_episode(1);
  auto settings = settings_for(file);
  settings.candidates = 12;
  expert::ExpertModel expert(settings);
  const auto candidates = expert.candidates(observe(expert, ep, ep.start_position, 0));
  ASSERT_GE(candidates.size(), 2u);
  int left = 0, right = 0;
  for (const auto& c : candidates) {
    // The side a path passes the block on: its y where it crosses x = 0.
    for (size_t i = 1; i < c.path.size(); ++i)
      if (c.path[i - 1].x() < 0 && c.path[i].x() >= 0) {
        const double f = -c.path[i - 1].x() / (c.path[i].x() - c.path[i - 1].x());
        const double y = c.path[i - 1].y() + f * (c.path[i].y() - c.path[i - 1].y());
        (y > 0 ? left : right)++;
        EXPECT_GT(std::abs(y), 1.5) << "passes through the block";
      }
  }
  EXPECT_GE(left, 1);
  EXPECT_GE(right, 1);
  // A chunk sampled from the expert's field lands on one of its candidates.
  auto ctx = expert.encode(observe(expert, ep, ep.start_position, 0));
  std::mt19937_64 rng(4);
  const auto s = sampler::sample(model::bind(expert, *ctx, false), sampler::gaussian_noise(24, 9, rng), {}, {64, 5.0});
  double nearest = INFINITY;
  for (const auto& c : expert.last_candidates())
    nearest = std::min(nearest, (s.chunk - c.chunk).norm() / std::sqrt(216.0));
  EXPECT_LT(nearest, 3 * settings.chunk_std);
  std::filesystem::remove_all(dir);
}

TEST(Expert, RefusesAnEpisodeItWasNotGivenAndAnUnknownObject) {
  const std::string file = AEROACT_SCENARIOS "/search_yellow_mat.yaml";
  const auto ep = world::Scenario::load(file).make_episode(1);
  expert::ExpertModel expert(settings_for(file));
  auto obs = observe(expert, ep, ep.start_position, 0);
  expert.on_truth(obs.vehicle_id, obs.t_obs_ns, expert::EpisodeTruth{"track-corridor", 1, 0});
  try {
    expert.encode(obs);
    FAIL() << "served another scenario's episode";
  } catch (const model::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("track-corridor"), std::string::npos) << e.what();
  }
  obs = observe(expert, ep, ep.start_position, 0);
  obs.instruction = "fly to the golden statue";
  EXPECT_THROW(expert.encode(obs), model::ModelError);
  obs = observe(expert, ep, ep.start_position, 0);
  obs.vehicle_id = 7;  // no status of this vehicle yet
  try {
    expert.encode(obs);
    FAIL() << "planned without the simulator's status";
  } catch (const model::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("vehicle 7"), std::string::npos) << e.what();
  }
}

TEST(Expert, TrackingCandidatesFollowBehindTheTarget) {
  const std::string file = AEROACT_SCENARIOS "/track_corridor.yaml";
  const auto ep = world::Scenario::load(file).make_episode(1);
  auto settings = settings_for(file);
  expert::ExpertModel expert(settings);
  const double t = 5.0;
  const Eigen::Vector3d behind =
      ep.target_path.position(t - settings.track_standoff / ep.target_path.velocity(t).norm());
  const auto candidates = expert.candidates(observe(expert, ep, behind, 0, t));
  ASSERT_FALSE(candidates.empty());
  for (const auto& c : candidates) {
    // 2 s on, the path point is about standoff behind where the target is then.
    const Eigen::Vector3d target_later = ep.target_path.position(t + 2.0);
    EXPECT_NEAR((c.path[4] - target_later).norm(), settings.track_standoff, 0.8);
  }
}

}  // namespace
