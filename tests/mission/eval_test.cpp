// The batch evaluation: a fixed seed reproduces the same per-episode numbers in a fresh process
// (the CLI run twice), the summary's means equal the episodes' own figures, and the libraries
// fly a search episode to the object without collision, also after a model has flown its start
// (DAgger's hand-over).
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "aeroact/config/config.hpp"
#include "aeroact/eval/mission_eval.hpp"
#include "aeroact/inference/engine.hpp"
#include "aeroact/model/builtin.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/world/scenario.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;

TEST(MissionEval, AFixedSeedReproducesTheSameNumbersInAFreshProcess) {
  const fs::path dir = test::temp_dir("mission_eval");
  std::vector<std::string> csv;
  for (int run = 0; run < 2; ++run) {
    const auto out = dir / ("run" + std::to_string(run) + ".csv");
    process::ChildProcess p({AEROACT_EVAL_BIN, "--episodes", "1", "--seed", "4", "--rates", "2", "--guidance", "rtc",
                             "--latency", "0.184", "--compensation", "on", "--csv", out.string()},
                            {}, (dir / ("run" + std::to_string(run) + ".log")).string());
    ASSERT_EQ(p.wait(std::chrono::seconds(60)).value_or(-1), 0) << test::read_file(dir / "run0.log");
    csv.push_back(test::read_file(out));
  }
  EXPECT_EQ(std::count(csv[0].begin(), csv[0].end(), '\n'), 3) << csv[0];  // header + search + track
  EXPECT_EQ(csv[0], csv[1]);
  const auto table = test::read_file(dir / "run0.log");
  EXPECT_NE(table.find("rtc, 0.184 s, comp | 2 Hz | 1 |"), std::string::npos) << table;
}

// --trace writes where the task's target is at each tick: a tracked target along its path (the
// scenario's own, drawn for the seed), seen by the camera while the expert keeps it in view.
TEST(MissionEval, ATrackingTraceFollowsTheTargetAlongItsPath) {
  const fs::path dir = test::temp_dir("mission_eval_trace");
  process::ChildProcess p(
      {AEROACT_EVAL_BIN, "--episodes", "1", "--seed", "4", "--rates", "2", "--guidance", "rtc", "--latency", "0.184",
       "--compensation", "on", "--tasks", "track", "--trace", (dir / "trace").string()},
      {}, (dir / "eval.log").string());
  ASSERT_EQ(p.wait(std::chrono::seconds(60)).value_or(-1), 0) << test::read_file(dir / "eval.log");
  const auto episode = world::Scenario::load(std::string(AEROACT_SCENARIOS) + "/track_corridor.yaml").make_episode(4);
  std::istringstream in(test::read_file(dir / "trace" / "track-2hz-rtc-seed4.csv"));
  std::string line;
  std::getline(in, line);  // the episode's comment
  std::getline(in, line);
  ASSERT_EQ(line, "t,x,y,z,yaw,vx,vy,vz,target_x,target_y,target_z,target_in_view,target_image_x,target_image_y");
  int rows = 0, in_view = 0;
  double moved = 0;
  for (; std::getline(in, line); ++rows) {
    std::vector<double> v;
    std::istringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) v.push_back(std::stod(c));
    ASSERT_EQ(v.size(), 14u) << line;
    const Eigen::Vector3d target(v[8], v[9], v[10]);
    EXPECT_LT((target - episode.target_position(v[0])).norm(), 1e-5) << "t = " << v[0];
    moved = std::max(moved, (target - episode.target_position(0)).norm());
    if (v[11] == 1) {
      ++in_view;
      EXPECT_LE(std::abs(v[12]), 1.0);
      EXPECT_LE(std::abs(v[13]), 1.0);
    }
  }
  EXPECT_GT(rows, 100);
  EXPECT_GT(moved, 2.0);              // the target does move
  EXPECT_GT(in_view, rows * 8 / 10);  // and the expert keeps it in view
}

TEST(MissionEval, SummaryMeansAreTheEpisodesMeans) {
  eval::Cell cell;
  cell.scenario_file = "x.yaml";
  std::vector<std::pair<eval::Cell, eval::EpisodeOutcome>> outcomes(2, {cell, {}});
  for (int i = 0; i < 2; ++i) {
    auto& r = outcomes[static_cast<size_t>(i)].second.result;
    r.task = world::Task::Track;
    r.frequency_hz = cell.rate_hz;
    r.label = cell.label();
    r.in_view_rate = i == 0 ? 0.9 : 0.5;
    r.centered_rate = i == 0 ? 0.4 : 0.2;
    r.view_success = i == 0;
    r.final_distance = i == 0 ? 2.0 : 3.0;
    outcomes[static_cast<size_t>(i)].second.peak_jerk_jump = i == 0 ? 10 : 30;
    outcomes[static_cast<size_t>(i)].second.chunks_refused = i;
  }
  const auto s = eval::summarise(outcomes);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].row.episodes, 2);
  EXPECT_NEAR(s[0].row.in_view, 70.0, 1e-9);
  EXPECT_NEAR(s[0].row.centered, 30.0, 1e-9);
  EXPECT_NEAR(s[0].row.view_success, 50.0, 1e-9);
  EXPECT_NEAR(s[0].row.final_distance, 2.5, 1e-9);
  EXPECT_NEAR(s[0].peak_jerk_jump, 20.0, 1e-9);
  EXPECT_NEAR(s[0].refused_per_episode, 0.5, 1e-9);
}

TEST(MissionEval, TheLibrariesFlyASearchEpisodeToTheObject) {
  eval::Cell cell;
  cell.scenario_file = AEROACT_SCENARIOS "/search_yellow_mat.yaml";
  cell.rate_hz = 2;
  cell.guidance = sampler::GuidanceMode::Self;
  cell.latency_s = 0.184;
  const auto o = eval::run_episode(config::Config::defaults(), cell, 1);
  EXPECT_TRUE(o.result.success);
  EXPECT_FALSE(o.result.collided);
  EXPECT_LT(o.result.final_distance, 2.0);
  EXPECT_EQ(o.chunks_refused, 0) << o.first_refusal;
  EXPECT_GT(o.chunks_accepted, 40);
}

// DAgger's hand-over: a model that only hovers flies the first 6 s, then the expert takes over
// and still reaches the object; the ticks are flagged until the expert's first chunk is flown.
TEST(MissionEval, TheExpertTakesOverFromAModelAndStillFindsTheObject) {
  eval::Cell cell;
  cell.scenario_file = AEROACT_SCENARIOS "/search_yellow_mat.yaml";
  cell.rate_hz = 2;
  cell.latency_s = 0.184;
  const auto cfg = config::Config::defaults();
  const auto settings = inference::InferenceSettings::from_config(cfg);
  model::HoverModel hover(settings.spec(), settings.yaw);
  eval::FlightOptions options;
  options.model = &hover;
  options.expert_from_s = 6;
  trajectory::Vec3 start = trajectory::Vec3::Constant(std::nan("")), at_hand_over = start;
  double last_flagged = -1, first_unflagged = -1;
  options.on_tick = [&](const eval::TickSample& s) {
    if (std::isnan(start.x())) start = s.truth.position;
    if (s.t <= 6.0) at_hand_over = s.truth.position;
    if (s.perturbed) last_flagged = s.t;
    if (!s.perturbed && first_unflagged < 0) first_unflagged = s.t;
  };
  const auto o = eval::run_episode(cfg, cell, 1, options);
  EXPECT_LT((at_hand_over - start).norm(), 0.3) << "the hover model flew";
  EXPECT_NEAR(last_flagged, 6.0 + 0.5 + 0.184, 0.02);  // a period and the latency after the hand-over
  EXPECT_GT(first_unflagged, last_flagged);
  EXPECT_TRUE(o.result.success) << "final distance " << o.result.final_distance;
  EXPECT_FALSE(o.result.collided);
  EXPECT_EQ(o.chunks_refused, 0) << o.first_refusal;
}

}  // namespace
