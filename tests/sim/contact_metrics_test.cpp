// Collisions and ground contact; the camera model and the paper's metrics on hand-built cases.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "aeroact/sim/metrics.hpp"
#include "support/sim_episodes.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact::sim;
using namespace aeroact::world;

SceneObject wall(const std::string& name, const Vec3& centre, const Vec3& size) {
  SceneObject o;
  o.name = name;
  o.shape.centre = centre;
  o.shape.size = size;
  return o;
}

TEST(Contacts, ShapeDistancesAreExact) {
  Shape box;
  box.centre = Vec3(1, 0, 1);
  box.size = Vec3(2, 2, 2);
  EXPECT_NEAR(box.distance(Vec3(3, 0, 1)), 1.0, 1e-12);
  EXPECT_NEAR(box.distance(Vec3(1, 0, 1)), -1.0, 1e-12);
  EXPECT_NEAR(box.distance(Vec3(3, 2, 1)), std::sqrt(2.0), 1e-12);
  box.yaw = M_PI / 4;
  EXPECT_NEAR(box.distance(Vec3(1 + 2 * std::cos(M_PI / 4), 2 * std::sin(M_PI / 4), 1)), 1.0, 1e-12);
  Shape cyl;
  cyl.kind = Shape::Kind::Cylinder;
  cyl.centre = Vec3(0, 0, 1);
  cyl.size = Vec3(1, 1, 2);
  EXPECT_NEAR(cyl.distance(Vec3(2, 0, 1)), 1.5, 1e-12);
  EXPECT_NEAR(cyl.distance(Vec3(0, 0, 3)), 1.0, 1e-12);
  EXPECT_NEAR(cyl.distance(Vec3(0, 0, 1)), -0.5, 1e-12);
}

TEST(Contacts, FastFlightIntoAThinWallIsCaughtNotTunnelled) {
  auto settings = simtest::default_settings();
  auto episode = simtest::empty_episode(Vec3(0, 0, 2));
  episode.scene.objects.push_back(wall("thin wall", Vec3(3, 0, 2), Vec3(0.02, 4, 4)));
  Simulator sim(settings, episode);
  sim.mutable_truth().v = Vec3(40, 0, 0);  // 4 cm per step, twice the wall's thickness
  for (int k = 0; k < 200 && !sim.events().collided; ++k) {
    sim.command(settings.vehicle.mass * 9.81, Vec3::Zero(), true);
    sim.step();
  }
  ASSERT_TRUE(sim.events().collided);
  EXPECT_EQ(sim.events().collision_with, "thin wall");
  EXPECT_TRUE(sim.events().terminated);
  EXPECT_LT(sim.truth().p.x(), 3.0);
  EXPECT_NEAR(sim.events().collision_t, (3.0 - 0.01 - settings.vehicle.radius) / 40.0, 2e-3);
}

TEST(Contacts, NonSolidObjectsAreFlownThrough) {
  auto settings = simtest::default_settings();
  auto episode = simtest::empty_episode(Vec3(0, 0, 2));
  auto mat = wall("mat", Vec3(1, 0, 2), Vec3(1, 1, 1));
  mat.solid = false;
  episode.scene.objects.push_back(mat);
  Simulator sim(settings, episode);
  sim.mutable_truth().v = Vec3(5, 0, 0);
  for (int k = 0; k < 600; ++k) {
    if (k % 10 == 0) sim.command(settings.vehicle.mass * settings.gravity, Vec3::Zero(), true);
    sim.step();
  }
  EXPECT_FALSE(sim.events().collided);
}

// Another vehicle of a fleet is a solid box where its simulator last put it: flown past at a
// distance nothing happens, moved into the path it is a collision named after it.
TEST(Contacts, AnotherVehicleIsSolidWhereItWasLastPlaced) {
  auto settings = simtest::default_settings();
  Simulator sim(settings, simtest::empty_episode(Vec3(0, 0, 2)));
  const Vec3 body(0.4, 0.4, 0.15);
  sim.place_other_vehicle("drone1", Vec3(1, 2, 2), 0, body);  // beside the path
  sim.mutable_truth().v = Vec3(2, 0, 0);
  for (int k = 0; k < 300; ++k) {
    sim.command(settings.vehicle.mass * settings.gravity, Vec3::Zero(), true);
    sim.step();
  }
  EXPECT_FALSE(sim.events().collided) << sim.events().collision_with;
  const double x = sim.truth().p.x();
  sim.place_other_vehicle("drone1", Vec3(x + 0.5, 0, sim.truth().p.z()), 0.3, body);  // moved ahead of it
  int count = 0;
  for (const auto& o : sim.scene().objects) count += o.name == "drone1";
  EXPECT_EQ(count, 1) << "placing again moves it";
  for (int k = 0; k < 600 && !sim.events().collided; ++k) {
    sim.command(settings.vehicle.mass * settings.gravity, Vec3::Zero(), true);
    sim.step();
  }
  ASSERT_TRUE(sim.events().collided);
  EXPECT_EQ(sim.events().collision_with, "drone1");
  EXPECT_LT(sim.truth().p.x(), x + 0.5);
}

TEST(Contacts, GentleLandingRestsHardImpactIsACrash) {
  const auto settings = simtest::default_settings();
  {
    Simulator sim(settings, simtest::empty_episode(Vec3(0, 0, 0.3)));
    sim.mutable_truth().v = Vec3(0, 0, -0.5);
    for (int k = 0; k < 100; ++k) {
      sim.command(settings.vehicle.mass * settings.gravity * 0.95, Vec3::Zero(), true);
      sim.advance_to(sim.time() + 0.01);
    }
    EXPECT_TRUE(sim.events().on_ground);
    EXPECT_FALSE(sim.events().collided);
    EXPECT_NEAR(sim.truth().p.z(), settings.vehicle.ground_clearance, 1e-9);
  }
  {
    Simulator sim(settings, simtest::empty_episode(Vec3(0, 0, 3)));
    sim.command(0, Vec3::Zero(), false);  // disarmed in the air: it falls
    sim.advance_to(2.0);
    EXPECT_TRUE(sim.events().collided);
    EXPECT_EQ(sim.events().collision_with, "ground");
    EXPECT_TRUE(sim.events().terminated);
  }
}

TEST(Camera, ProjectsWhereThePinholeModelSays) {
  CameraModel cam;
  cam.position_body = Vec3::Zero();
  // A point 4 m ahead, 1 m left and 0.5 m up of a level vehicle facing +x.
  const auto p = cam.project(Vec3(4, 1, 0.5), Vec3::Zero(), Quat::Identity());
  EXPECT_NEAR(p.depth, 4, 1e-12);
  EXPECT_NEAR(p.u, cam.cx - cam.fx * 1 / 4, 1e-9);
  EXPECT_NEAR(p.v, cam.cy - cam.fy * 0.5 / 4, 1e-9);
  EXPECT_TRUE(p.in_frustum);
  EXPECT_NEAR(p.offset, std::hypot((p.u - cam.cx) / 160, (p.v - cam.cy) / 120), 1e-12);
  EXPECT_FALSE(cam.project(Vec3(-4, 0, 0), Vec3::Zero(), Quat::Identity()).in_frustum);  // behind
  EXPECT_FALSE(cam.project(Vec3(1, 5, 0), Vec3::Zero(), Quat::Identity()).in_frustum);   // beside
  // Yawed 90 degrees left, the camera looks along +y.
  const Quat yaw(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()));
  const auto q = cam.project(Vec3(0, 3, 0), Vec3::Zero(), yaw);
  EXPECT_NEAR(q.u, cam.cx, 1e-9);
  EXPECT_NEAR(q.v, cam.cy, 1e-9);
  EXPECT_TRUE(centered(q, 0.25));
  // Tilted up by 20 degrees, a point straight ahead appears below the centre.
  cam.pitch_deg = 20;
  const auto r = cam.project(Vec3(5, 0, 0), Vec3::Zero(), Quat::Identity());
  EXPECT_NEAR(r.v, cam.cy + cam.fy * std::tan(20 * M_PI / 180), 1e-9);
}

TEST(Metrics, ReplanPeriodFollowsThePaper) {
  EXPECT_EQ(replan_period_steps(1, 0.01), 100);
  EXPECT_EQ(replan_period_steps(2, 0.01), 50);
  EXPECT_EQ(replan_period_steps(5, 0.02), 10);
  EXPECT_EQ(replan_period_steps(3, 0.01), 33);
  EXPECT_EQ(replan_period_steps(200, 0.01), 1);  // max(1, .)
}

MetricSample sample(double d, bool in_view, bool centered, bool collision = false) {
  MetricSample s;
  s.distance = d;
  s.in_view = in_view;
  s.centered = centered;
  s.collision = collision;
  return s;
}

TEST(Metrics, TrackingEpisodeRates) {
  MetricParams params;
  std::vector<MetricSample> s;
  for (int i = 0; i < 10; ++i) s.push_back(sample(3.0 - 0.1 * i, i < 9, i % 2 == 0));
  const auto r = score_episode(s, Task::Track, params);
  EXPECT_EQ(r.steps, 10);
  EXPECT_NEAR(r.in_view_rate, 0.9, 1e-12);
  EXPECT_NEAR(r.centered_rate, 0.5, 1e-12);
  EXPECT_TRUE(r.view_success);  // 0.9 >= 0.8
  EXPECT_NEAR(r.final_distance, 2.1, 1e-12);
  EXPECT_FALSE(r.collided);
  s[3].terminated = true;
  s[1].in_view = false;
  s[2].in_view = false;
  const auto r2 = score_episode(s, Task::Track, params);
  EXPECT_TRUE(r2.collided);
  EXPECT_NEAR(r2.in_view_rate, 0.7, 1e-12);
  EXPECT_FALSE(r2.view_success);
}

TEST(Metrics, SearchSuccessNeedsReachAndNoCollision) {
  MetricParams params;
  std::vector<MetricSample> s = {sample(6, false, false), sample(2.5, true, false), sample(1.9, true, true),
                                 sample(2.4, true, false)};
  auto r = score_episode(s, Task::Search, params);
  EXPECT_TRUE(r.reached);  // 1.9 <= tau_s = 2.0 at some t, though it ends at 2.4
  EXPECT_TRUE(r.success);
  EXPECT_NEAR(r.final_distance, 2.4, 1e-12);
  EXPECT_NEAR(r.min_distance, 1.9, 1e-12);
  s[3].collision = true;
  r = score_episode(s, Task::Search, params);
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(r.collided);
  s = {sample(6, false, false), sample(2.05, true, false)};
  EXPECT_FALSE(score_episode(s, Task::Search, params).reached);
  s[0].env_success = true;  // the environment's own success test counts too
  EXPECT_TRUE(score_episode(s, Task::Search, params).success);
}

TEST(Metrics, TablesAverageOverEpisodesPerFrequency) {
  std::vector<EpisodeResult> results(4);
  for (int i = 0; i < 4; ++i) {
    results[i].task = Task::Search;
    results[i].frequency_hz = i < 2 ? 1 : 5;
    results[i].success = i != 1;
    results[i].collided = i == 1;
    results[i].final_distance = 1.0 + i;
  }
  const auto rows = aggregate(results);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].frequency_hz, 1);
  EXPECT_NEAR(rows[0].success, 50, 1e-12);
  EXPECT_NEAR(rows[0].collision, 50, 1e-12);
  EXPECT_NEAR(rows[0].final_distance, 1.5, 1e-12);
  EXPECT_NEAR(rows[1].success, 100, 1e-12);
  EXPECT_NEAR(rows[1].final_distance, 3.5, 1e-12);
}

}  // namespace

namespace {

// Flies level (thrust = weight) with the given initial velocity until the episode ends.
std::pair<EpisodeResult, SimEvents> fly_into(Episode episode, const Vec3& velocity) {
  const auto settings = simtest::default_settings();
  Simulator sim(settings, std::move(episode));
  sim.mutable_truth().v = velocity;
  while (!sim.finished()) {
    sim.command(settings.vehicle.mass * 9.81, Vec3::Zero(), true);
    sim.step();
  }
  return {sim.result(), sim.events()};
}

}  // namespace

TEST(Scoring, AWallHitBetweenMetricTicksIsACollisionAndTheRestIsOutOfView) {
  const auto settings = simtest::default_settings();
  const double tick = 1.0 / settings.metrics.sample_rate_hz;
  auto episode = simtest::empty_episode(Vec3(0, 0, 2), true, 2.0);
  // The face 0.5 m + a third of a metric tick of flight at 5 m/s ahead of the vehicle's sphere;
  // the far box (the target) stays ahead, in view, until the contact.
  const double face = settings.vehicle.radius + 0.5 + 5.0 * tick / 3;
  episode.scene.objects.push_back(wall("wall", Vec3(face + 0.05, 0, 2), Vec3(0.1, 4, 4)));
  const auto [r, events] = fly_into(episode, Vec3(5, 0, 0));
  ASSERT_TRUE(events.collided);
  const double hit_t = events.collision_t;
  ASSERT_GT(std::fmod(hit_t, tick), 0.1 * tick);  // the contact is off a metric tick
  ASSERT_LT(std::fmod(hit_t, tick), 0.9 * tick);
  EXPECT_TRUE(r.collided);
  EXPECT_TRUE(r.ended_early);
  EXPECT_NEAR(r.end_time_s, hit_t, 1e-9);  // sampled on the physics step of the contact
  // In view on the ticks up to the contact and at the contact; out of view on every tick of the
  // 2 s episode after it.
  const double ticks_before = std::floor(hit_t / tick) + 1, ticks_after = std::floor((2.0 - hit_t) / tick);
  EXPECT_NEAR(r.in_view_rate, (ticks_before + 1) / (ticks_before + 1 + ticks_after), 1e-12);
  EXPECT_LT(r.in_view_rate, 0.1);
}

TEST(Scoring, AHardFloorImpactBetweenTicksIsACollision) {
  const auto settings = simtest::default_settings();
  const double tick = 1.0 / settings.metrics.sample_rate_hz;
  // Falling at about 4 m/s (over the crash speed; drag slows it a little) from a height that
  // reaches the floor between two ticks (checked below).
  const double z0 = settings.vehicle.ground_clearance + 4.0 * (5 * tick + tick / 3);
  const auto [r, events] = fly_into(simtest::empty_episode(Vec3(0, 0, z0), true, 2.0), Vec3(0, 0, -4));
  ASSERT_TRUE(events.collided);
  EXPECT_EQ(events.collision_with, "ground");
  ASSERT_GT(std::fmod(events.collision_t, tick), 0.1 * tick);
  ASSERT_LT(std::fmod(events.collision_t, tick), 0.9 * tick);
  EXPECT_TRUE(r.collided);
  EXPECT_TRUE(r.ended_early);
  EXPECT_FALSE(r.success);
  EXPECT_NEAR(r.end_time_s, events.collision_t, 1e-9);
}

// Every byte of a free-text column survives the JSON results file, read back by Python's json
// (an independent parser): quotes, backslashes, control characters, UTF-8.
TEST(Metrics, TheJsonResultsKeepEveryCharacterOfALabel) {
  std::string label;
  for (int c = 0; c < 0x80; ++c) label += static_cast<char>(c);
  label += "\xc3\xa9 \xe2\x86\x92 end";  // é →
  EpisodeResult e;
  e.scenario = "scenario \"one\"\n";
  e.label = label;
  const auto dir = aeroact::test::temp_dir("metrics-json");
  {
    std::ofstream out(dir / "results.json");
    write_json(out, {e}, aggregate({e}));
  }
  // The label and scenario as Python decodes them, in hex, one per line.
  const std::string script =
      "import json,sys; d=json.load(open(sys.argv[1],encoding='utf-8')); e=d['episodes'][0]; "
      "print(e['label'].encode('utf-8').hex()); print(e['scenario'].encode('utf-8').hex()); "
      "print(d['tables'][0]['label'].encode('utf-8').hex())";
  const auto cmd = std::string(AEROACT_PYTHON_EXE) + " -c \"" + script + "\" " + (dir / "results.json").string() +
                   " > " + (dir / "decoded.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "Python's json refused the file:\n"
                                         << aeroact::test::read_file(dir / "results.json");
  auto hex = [](const std::string& s) {
    std::string h;
    char b[3];
    for (unsigned char c : s) std::snprintf(b, sizeof b, "%02x", c), h += b;
    return h;
  };
  EXPECT_EQ(aeroact::test::read_file(dir / "decoded.txt"),
            hex(label) + "\n" + hex(e.scenario) + "\n" + hex(label) + "\n");
}
