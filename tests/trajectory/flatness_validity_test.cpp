// Flatness against a numerically differentiated attitude; every kind of chunk refusal with its
// reason; the self-guidance index arithmetic of the paper.
#include <gtest/gtest.h>

#include <cmath>

#include "aeroact/config/config.hpp"
#include "aeroact/trajectory/flatness.hpp"
#include "aeroact/trajectory/guidance.hpp"
#include "aeroact/trajectory/settings.hpp"
#include "aeroact/trajectory/validity.hpp"

namespace aeroact::trajectory {
namespace {

FlatOutput flat_at(const ChunkReference& ref, double t) {
  const auto s = ref.sample(t);
  return {s.kin.p, s.kin.v, s.kin.a, s.kin.j, s.yaw, s.yaw_rate};
}

Vec3 vee(const Mat3& m) {
  return Vec3(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1)) / 2;
}

TEST(Flatness, HoverIsLevelWithGravityThrustAndYawRate) {
  FlatOutput f;
  f.yaw = 0.8;
  f.yaw_rate = 0.3;
  const auto s = flat_to_state(f);
  EXPECT_LT((s.R - yaw_rotation(0.8)).norm(), 1e-12);
  EXPECT_NEAR(s.collective_accel, kGravity, 1e-12);
  EXPECT_LT((s.body_rates - Vec3(0, 0, 0.3)).norm(), 1e-12);
}

TEST(Flatness, MatchesNumericallyDifferentiatedAttitude) {
  // A curving, climbing chunk with a turning yaw; inside one action window the reference is
  // smooth, so central differences apply.
  std::vector<Action> actions(24);
  for (size_t k = 0; k < 24; ++k) {
    actions[k].r = 3;
    actions[k].psi = 0.6;
    actions[k].theta = -0.2;
    actions[k].v_end = Vec3(1.5, 0.5, 0.2);
    actions[k].a_end = Vec3(0, 0.8, 0);
  }
  YawRule yaw;
  yaw.mode = YawRule::Mode::Velocity;
  const auto ref =
      ChunkReference::chained(actions, Anchor{0, Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3::Zero(), 0}, ChunkSpec{}, yaw);
  const double h = 1e-5;
  int checked = 0;
  for (double t = 0.03; t < 2.3; t += 0.1) {  // 0.03 s into each window, away from switches
    const auto here = flat_to_state(flat_at(ref, t));
    const auto before = flat_to_state(flat_at(ref, t - h));
    const auto after = flat_to_state(flat_at(ref, t + h));
    const Mat3 R_dot = (after.R - before.R) / (2 * h);
    const Vec3 numeric = vee(here.R.transpose() * R_dot);
    EXPECT_LT((numeric - here.body_rates).norm(), 1e-5) << "t = " << t;
    // The thrust vector reproduces the reference acceleration, and body x keeps the yaw.
    const auto f = flat_at(ref, t);
    EXPECT_LT((here.R.col(2) * here.collective_accel - Vec3(0, 0, kGravity) - f.a).norm(), 1e-9);
    EXPECT_NEAR(wrap_angle(heading_of(here.R) - f.yaw), 0, 1e-9);
    ++checked;
  }
  EXPECT_GE(checked, 20);
}

TEST(Flatness, FreeFallIsReportedSingular) {
  FlatOutput f;
  f.a = Vec3(0, 0, -kGravity);
  EXPECT_TRUE(flat_to_state(f).singular);
}

std::vector<float> hover_rows() {
  return std::vector<float>(24 * 9, 0.0f);
}

Verdict check(std::vector<float> rows, const VehicleLimits& limits = {}) {
  return validate_chunk(rows, Anchor{0, Vec3(0, 0, 1), Vec3::Zero(), Vec3::Zero(), 0}, ChunkSpec{}, YawRule{}, limits);
}

TEST(Validity, HoverChunkPasses) {
  EXPECT_TRUE(check(hover_rows()).ok);
}

TEST(Validity, EveryKindOfBadChunkIsRefusedWithItsReason) {
  struct Case {
    size_t index;
    float value;
    const char* field;
  };
  const Case cases[] = {
      {5 * 9 + 1, std::nanf(""), "theta"},
      {3 * 9 + 4, INFINITY, "v_end.y"},
      {7 * 9 + 0, -0.5f, "r"},
      {7 * 9 + 0, 50.0f, "r"},
      {2 * 9 + 1, 2.0f, "theta"},
      {2 * 9 + 2, 3.5f, "psi"},
      {9 * 9 + 3, 9.0f, "v_end"},
      {11 * 9 + 8, -20.0f, "a_end"},
  };
  for (const auto& c : cases) {
    auto rows = hover_rows();
    rows[c.index] = c.value;
    const Verdict v = check(rows);
    EXPECT_FALSE(v.ok) << c.field;
    EXPECT_EQ(v.field, c.field);
    EXPECT_EQ(v.action, static_cast<int>(c.index / 9));
    EXPECT_NE(v.reason.find("action " + std::to_string(c.index / 9)), std::string::npos) << v.reason;
  }
}

TEST(Validity, WrongShapeAndBadStartStateAreRefused) {
  std::vector<float> short_chunk(23 * 9, 0.0f);
  EXPECT_EQ(check(short_chunk).field, "actions");
  const auto v = validate_chunk(hover_rows(), Anchor{0, Vec3(0, NAN, 1), Vec3::Zero(), Vec3::Zero(), 0}, ChunkSpec{},
                                YawRule{}, VehicleLimits{});
  EXPECT_EQ(v.field, "state");
}

TEST(Validity, PeaksAlongSegmentsAreChecked) {
  // 9 m in 2 s from rest and back to rest: peak speed 1.875 * 9 / 2 = 8.4 m/s > 6.
  auto fast = hover_rows();
  fast[0] = 9.0f;
  const Verdict speed = check(fast);
  EXPECT_EQ(speed.field, "peak_speed") << speed.reason;
  EXPECT_EQ(speed.action, 0);
  // Same move with a higher speed limit: the acceleration peak, 5.77 * 9 / 4 = 13 m/s^2 > 12.
  VehicleLimits limits;
  limits.max_speed = 20;
  EXPECT_EQ(check(fast, limits).field, "peak_accel");
  limits.max_accel = 50;
  limits.max_jerk = 10;  // peak jerk 60 * 9 / 8 = 67.5 m/s^3
  EXPECT_EQ(check(fast, limits).field, "peak_jerk");
  limits.max_jerk = 80;
  EXPECT_TRUE(check(fast, limits).ok);
}

TEST(Guidance, PaperIndexArithmetic) {
  // Real flight: t_infer = 0.8 s, a new chunk every 1 s.
  auto w = self_guidance_window(0.8, 1.0, 0.1, 24);
  EXPECT_EQ(w.prefix_length, 8u);
  EXPECT_EQ(w.source_begin, 10u);
  EXPECT_EQ(w.paper_source_end, 18u);
  // SITL GPU: t_infer = 0.184 s at 5 Hz.
  w = self_guidance_window(0.184, 0.2, 0.1, 24);
  EXPECT_EQ(w.prefix_length, 1u);
  EXPECT_EQ(w.source_begin, 2u);
  // Floors must not lose to rounding: 0.3 / 0.1 is 3.
  w = self_guidance_window(0.3, 0.3, 0.1, 24);
  EXPECT_EQ(w.prefix_length, 3u);
  EXPECT_EQ(w.source_begin, 3u);
}

TEST(Guidance, EdgesOfTheOverlap) {
  auto w = self_guidance_window(0.8, 2.4, 0.1, 24);
  EXPECT_FALSE(w.overlaps()) << "previous chunk already over";
  w = self_guidance_window(0.8, 2.0, 0.1, 24);
  EXPECT_EQ(w.prefix_length, 4u) << "previous chunk has only 4 actions left";
  w = self_guidance_window(0.25, 0.25, 0.1, 24);
  EXPECT_EQ(w.prefix_length, 2u);
  EXPECT_EQ(w.source_begin, 2u);
  EXPECT_EQ(w.paper_source_end, 5u) << "the paper's range would be one longer here";
  EXPECT_FALSE(self_guidance_window(0.05, 0.5, 0.1, 24).overlaps()) << "latency under one action";
}

TEST(Settings, DefaultsLoadAndBadValuesNameTheirKey) {
  auto cfg = config::Config::defaults();
  const auto s = TrajectorySettings::from_config(cfg);
  EXPECT_EQ(s.spec.num_actions, 24u);
  EXPECT_DOUBLE_EQ(s.spec.t_data, 0.1);
  EXPECT_DOUBLE_EQ(s.spec.segment_duration, 2.0);
  EXPECT_EQ(s.yaw.mode, YawRule::Mode::Endpoint);
  cfg.set("trajectory.yaw_rule=spin");
  try {
    TrajectorySettings::from_config(cfg);
    FAIL() << "accepted a bad yaw rule";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("trajectory.yaw_rule"), std::string::npos);
  }
}

}  // namespace
}  // namespace aeroact::trajectory
