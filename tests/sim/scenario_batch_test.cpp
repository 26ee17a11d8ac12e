// Scenario files: strict parsing with named errors, seeded episodes, open corridors. The batch
// runner: the scripted pilot flies both tasks, deterministically.
#include <gtest/gtest.h>

#include <cmath>

#include "aeroact/sim/batch.hpp"
#include "aeroact/sim/fleet.hpp"
#include "support/sim_episodes.hpp"

namespace {

using namespace aeroact::sim;
using namespace aeroact::world;

std::string scenario_path(const std::string& name) {
  return std::string(AEROACT_SOURCE_DIR) + "/deploy/scenarios/" + name;
}

void expect_error(const std::string& yaml, const std::string& fragment) {
  try {
    Scenario::parse(yaml, "test.yaml");
    FAIL() << "accepted: " << yaml;
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Scenario, RefusesMalformedFilesNamingTheKey) {
  const std::string base = "name: s\ntask: search\ninstruction: go\nduration_s: 5\ntarget: m\n";
  const std::string mat = "objects: [{name: m, colour: yellow, position: [1, 0, 0]}]\n";
  EXPECT_NO_THROW(Scenario::parse(base + mat, "test.yaml"));
  expect_error(base, "'target': 'm' is not one of the objects");
  expect_error(base + mat + "speed: 3\n", "'speed': unknown key");
  expect_error("name: s\ntask: fly\ninstruction: go\nduration_s: 5\n", "'task'");
  expect_error("name: s\ntask: search\nduration_s: 5\n", "'instruction': missing");
  expect_error(base + "objects: [{name: m, colour: mauve, position: [1, 0, 0]}]\n", "'objects[0].colour'");
  expect_error(base + "objects: [{name: m, position: [1, 0]}]\n", "'objects[0].position': expected 3 numbers");
  expect_error(base + mat + "start: {position: [0, 0, x]}\n", "'start.position'");
  expect_error("[1, 2", "not YAML");
  EXPECT_THROW(Scenario::load("/nonexistent.yaml"), ScenarioError);
}

// Fleet files: the shipped one names objects of its scenario's world, its starts apart; bad
// entries are refused naming the key.
TEST(Fleet, TheShippedFleetFliesObjectsOfItsWorldAndBadFilesAreRefused) {
  const auto fleet = Fleet::load(scenario_path("fleet_search.yaml"));
  ASSERT_EQ(fleet.vehicles.size(), 3u);
  const auto episode = Scenario::load(fleet.scenario_file).make_episode(1);
  for (uint32_t k = 0; k < 3; ++k) {
    const auto& v = fleet.vehicles[k];
    EXPECT_EQ(v.id, k);
    EXPECT_EQ(v.ns, "drone" + std::to_string(k));
    EXPECT_NE(episode.scene.find(v.target), nullptr) << v.target;
  }
  EXPECT_EQ(fleet.find("drone1"), &fleet.vehicles[1]);
  EXPECT_EQ(fleet.find("drone9"), nullptr);
  auto refused = [](const std::string& yaml, const std::string& fragment) {
    try {
      Fleet::parse(yaml, "f.yaml", "");
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  const std::string one = "  - {namespace: a, id: 0}\n";
  EXPECT_NO_THROW(Fleet::parse("scenario: s.yaml\nvehicles:\n" + one, "f.yaml", ""));
  refused("vehicles:\n" + one, "'scenario': missing");
  refused("scenario: s.yaml\nvehicles: []\n", "'vehicles': a list of at least one");
  refused("scenario: s.yaml\nvehicles:\n" + one + "  - {namespace: a, id: 1, start_offset: [0, 5, 0]}\n",
          "namespace 'a' / id 1 used twice");
  refused("scenario: s.yaml\nvehicles:\n" + one + "  - {namespace: b, id: 1, start_offset: [0.5, 0, 0]}\n",
          "'vehicles[1].start_offset': less than 1 m from a's start");
  refused("scenario: s.yaml\nvehicles:\n  - {namespace: a, id: 0, start_offset: [1, 2]}\n",
          "'vehicles[0].start_offset': three numbers");
  refused("scenario: s.yaml\nvehicles:\n  - {namespace: a, id: 0, speed: 2}\n", "'vehicles[0].speed': unknown key");
  refused("scenario: s.yaml\nvehicles:\n  - {namespace: a}\n", "needs namespace and id");
}

TEST(Scenario, SearchEpisodesAreSeededAndKeepObjectsApart) {
  const auto s = Scenario::load(scenario_path("search_yellow_mat.yaml"));
  const auto a = s.make_episode(3), b = s.make_episode(3), c = s.make_episode(4);
  EXPECT_EQ(a.target_object().shape.centre, b.target_object().shape.centre);
  EXPECT_EQ(a.start_position, b.start_position);
  EXPECT_NE(a.target_object().shape.centre, c.target_object().shape.centre);
  EXPECT_EQ(a.instruction, "fly to the yellow foam mat");
  std::vector<Vec3> placed;
  for (const auto& o : a.scene.objects)
    if (o.category != "wall") placed.push_back(o.shape.centre);
  for (size_t i = 0; i < placed.size(); ++i)
    for (size_t j = i + 1; j < placed.size(); ++j)
      EXPECT_GE(std::hypot(placed[i].x() - placed[j].x(), placed[i].y() - placed[j].y()), 2.0 - 1e-9);
}

TEST(Scenario, TrackingCorridorIsOpenAlongTheTargetPath) {
  const auto s = Scenario::load(scenario_path("track_corridor.yaml"));
  for (uint64_t seed : {1, 2, 3, 4, 5}) {
    const auto e = s.make_episode(seed);
    ASSERT_GT(e.target_path.t.size(), 100u);
    int walls = 0;
    for (const auto& o : e.scene.objects) {
      if (o.category != "wall") continue;
      ++walls;
      for (size_t k = 0; k < e.target_path.p.size(); k += 5)
        ASSERT_GE(o.shape.distance(e.target_path.p[k]), 0.4 * s.corridor.width) << "seed " << seed << " " << o.name;
      // And the vehicle's start is clear of every wall.
      ASSERT_GT(o.shape.distance(e.start_position), 0.5) << "seed " << seed;
    }
    EXPECT_GT(walls, 20);
    // The target moves at the configured speed.
    const double v = e.target_path.velocity(5.0).norm();
    EXPECT_NEAR(v, s.corridor.speed, 0.05);
  }
}

TEST(Scenario, TargetPathCsvRoundTripsAndRefusesBadRows) {
  const auto e = Scenario::load(scenario_path("track_corridor.yaml")).make_episode(1);
  const auto back = TargetPath::from_csv(e.target_path.to_csv(), "path.csv");
  ASSERT_EQ(back.t.size(), e.target_path.t.size());
  EXPECT_NEAR((back.position(7.3) - e.target_path.position(7.3)).norm(), 0, 1e-8);
  EXPECT_THROW(TargetPath::from_csv("t,x,y,z\n0,0,0,0\n0,1,1,1\n", "p.csv"), ScenarioError);  // time not increasing
  EXPECT_THROW(TargetPath::from_csv("t,x,y,z\n0,0,0\n", "p.csv"), ScenarioError);
}

TEST(Batch, ScriptedPilotReachesTheSearchTargetWithoutCollision) {
  const auto settings = simtest::default_settings();
  const auto scenario = Scenario::load(scenario_path("search_yellow_mat.yaml"));
  PilotSettings pilot;
  pilot.replan_hz = 2;
  int successes = 0;
  for (uint64_t seed : {1, 2, 3}) {
    const auto out = run_scripted_episode(settings, scenario.make_episode(seed), pilot, 0.01);
    successes += out.result.success;
    EXPECT_LT(out.result.min_distance, 2.0) << "seed " << seed;
    EXPECT_NEAR(out.sim_time, scenario.duration_s, 0.02);
  }
  EXPECT_GE(successes, 2);
}

TEST(Batch, ScriptedPilotKeepsTheTrackedTargetInView) {
  const auto settings = simtest::default_settings();
  const auto scenario = Scenario::load(scenario_path("track_corridor.yaml"));
  PilotSettings pilot;
  pilot.replan_hz = 5;
  const auto out = run_scripted_episode(settings, scenario.make_episode(2), pilot, 0.01);
  EXPECT_FALSE(out.result.collided);
  EXPECT_GT(out.result.in_view_rate, 0.8);
  EXPECT_LT(out.result.final_distance, 5.0);
}

TEST(Batch, EpisodesAreDeterministicFromTheSeed) {
  const auto settings = simtest::default_settings();
  const auto scenario = Scenario::load(scenario_path("search_yellow_mat.yaml"));
  PilotSettings pilot;
  const auto a = run_scripted_episode(settings, scenario.make_episode(5), pilot, 0.01);
  const auto b = run_scripted_episode(settings, scenario.make_episode(5), pilot, 0.01);
  EXPECT_EQ(a.final_state.p, b.final_state.p);
  EXPECT_EQ(a.final_state.q.coeffs(), b.final_state.q.coeffs());
  EXPECT_EQ(a.result.final_distance, b.result.final_distance);
}

}  // namespace
