// Actions, chunk references and labels: endpoint geometry by hand, state continuity at every
// action switch, absolute-time indexing, and action -> trajectory -> action round trips.
#include <gtest/gtest.h>

#include <random>

#include "aeroact/trajectory/chunk.hpp"

namespace aeroact::trajectory {
namespace {

TEST(Action, EndpointByHand) {
  Action a;
  a.r = 2;
  a.psi = M_PI_2;
  EXPECT_LT((a.endpoint() - Vec3(0, 2, 0)).norm(), 1e-12);
  a.psi = 0;
  a.theta = M_PI / 6;  // theta > 0 points below the horizon: p_z = -r sin(theta)
  EXPECT_LT((a.endpoint() - Vec3(std::sqrt(3), 0, -1)).norm(), 1e-12);
}

TEST(Action, EndpointInverseRoundTrips) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 500; ++i) {
    Action a;
    a.r = 5 * std::abs(u(rng)) + 1e-3;
    a.theta = 1.5 * u(rng);
    a.psi = 3.1 * u(rng);
    a.v_end = Vec3(u(rng), u(rng), u(rng));
    a.a_end = Vec3(u(rng), u(rng), u(rng));
    const Action b = Action::from_endpoint(a.endpoint(), a.v_end, a.a_end);
    EXPECT_LT((a.to_vector() - b.to_vector()).norm(), 1e-9);
  }
  const Action zero = Action::from_endpoint(Vec3::Zero(), Vec3::Zero(), Vec3::Zero());
  EXPECT_EQ(zero.r, 0);
  EXPECT_EQ(zero.theta, 0);
  EXPECT_EQ(zero.psi, 0);
}

TEST(Action, SegmentStartsAtAnchorAndEndsAtEndpointInLocalFrame) {
  const Anchor anchor{0, Vec3(1, 2, 3), Vec3(1, 0, 0), Vec3(0, 0.5, 0), M_PI_2};
  Action a;
  a.r = 3;
  a.psi = 0.3;
  a.v_end = Vec3(1, 0, 0);
  a.a_end = Vec3(0, 0, -0.2);
  const Quintic3D seg = local_segment(anchor, a, 2.0);
  const auto s0 = seg.sample(0), s1 = seg.sample(2.0);
  EXPECT_LT(s0.p.norm(), 1e-12);
  EXPECT_LT((s0.v - Vec3(0, -1, 0)).norm(), 1e-12) << "world +x is local -y at yaw 90 deg";
  EXPECT_LT((s0.a - Vec3(0.5, 0, 0)).norm(), 1e-12);
  EXPECT_LT((s1.p - a.endpoint()).norm(), 1e-9);
  EXPECT_LT((s1.v - a.v_end).norm(), 1e-9);
  EXPECT_LT((s1.a - a.a_end).norm(), 1e-9);
}

std::vector<Action> random_chunk(std::mt19937& rng, size_t n) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Action> out;
  for (size_t k = 0; k < n; ++k) {
    Action a;
    a.r = 1 + std::abs(u(rng));
    a.theta = 0.3 * u(rng);
    a.psi = 0.8 * u(rng);
    a.v_end = Vec3(u(rng), u(rng), 0.3 * u(rng));
    a.a_end = Vec3(0.5 * u(rng), 0.5 * u(rng), 0.2 * u(rng));
    out.push_back(a);
  }
  return out;
}

TEST(ChunkReference, ChainedReferenceIsContinuousAtEverySwitch) {
  std::mt19937 rng(4);
  const ChunkSpec spec;
  const Anchor start{0, Vec3(0, 0, 1), Vec3(0.5, 0, 0), Vec3(0, 0, 0), 0.2};
  const auto ref = ChunkReference::chained(random_chunk(rng, spec.num_actions), start, spec, YawRule{});
  ASSERT_EQ(ref.segments().size(), 24u);
  for (size_t k = 1; k < ref.segments().size(); ++k) {
    const auto before = ref.segments()[k - 1].world(spec.t_data);
    const auto after = ref.segments()[k].world(0);
    EXPECT_LT((before.p - after.p).norm(), 1e-9) << k;
    EXPECT_LT((before.v - after.v).norm(), 1e-9) << k;
    EXPECT_LT((before.a - after.a).norm(), 1e-9) << k;
    const double yaw_before = ref.segments()[k - 1].anchor.yaw + ref.segments()[k - 1].yaw_rate * spec.t_data;
    EXPECT_NEAR(yaw_before, ref.segments()[k].anchor.yaw, 1e-12) << k;
  }
  const auto s0 = ref.sample(0);
  EXPECT_LT((s0.kin.p - start.p).norm(), 1e-12);
  EXPECT_LT((s0.kin.v - start.v).norm(), 1e-12);
}

TEST(ChunkReference, IsIndexedByAbsoluteTime) {
  std::mt19937 rng(5);
  const ChunkSpec spec;
  auto ref = ChunkReference::chained(random_chunk(rng, spec.num_actions), Anchor{}, spec, YawRule{});
  ref.t_obs_ns = 1'700'000'000'123'000'000;
  for (size_t k = 0; k < 24; ++k) {
    const int64_t t = ref.t_obs_ns + static_cast<int64_t>(k) * 100'000'000 + 50'000'000;
    const auto s = ref.sample_at(t);
    EXPECT_EQ(s.segment, k);
    EXPECT_LT((s.kin.p - ref.segments()[k].world(0.05).p).norm(), 1e-9);
  }
  EXPECT_TRUE(ref.sample_at(ref.t_obs_ns - 1'000'000).extrapolated);
  EXPECT_FALSE(ref.sample(2.5).extrapolated) << "the last segment runs on to its own T (2.3 + 2.0 s)";
  EXPECT_TRUE(ref.sample(4.4).extrapolated);
}

TEST(ChunkReference, ActionToTrajectoryToActionRoundTrips) {
  std::mt19937 rng(6);
  const ChunkSpec spec;
  const auto actions = random_chunk(rng, spec.num_actions);
  const auto ref =
      ChunkReference::chained(actions, Anchor{0, Vec3(1, 1, 1), Vec3(0, 1, 0), Vec3::Zero(), 1.0}, spec, YawRule{});
  for (size_t k = 0; k < actions.size(); ++k) {
    const auto& seg = ref.segments()[k];
    const auto end = seg.world(spec.segment_duration);
    const Action again = label_action(seg.anchor, end.p, end.v, end.a);
    EXPECT_LT((again.to_vector() - actions[k].to_vector()).norm(), 1e-9) << k;
  }
}

// A flown trajectory: a climbing circle of radius 3 m at 1 rad/s, yaw along the velocity.
TrajectoryPoint circle(double t) {
  TrajectoryPoint x;
  x.p = Vec3(3 * std::cos(t), 3 * std::sin(t), 1 + 0.2 * t);
  x.v = Vec3(-3 * std::sin(t), 3 * std::cos(t), 0.2);
  x.a = Vec3(-3 * std::cos(t), -3 * std::sin(t), 0);
  x.yaw = t + M_PI_2;
  return x;
}

TEST(Labels, HindsightLabelsReproduceTheFlownTrajectory) {
  const ChunkSpec spec;
  const auto labels = label_chunk(circle, spec);
  ASSERT_EQ(labels.size(), 24u);
  std::vector<Anchor> anchors;
  for (size_t k = 0; k < 24; ++k) {
    const double t = static_cast<double>(k) * spec.t_data;
    const auto s = circle(t);
    anchors.push_back({t, s.p, s.v, s.a, s.yaw});
  }
  const auto ref = ChunkReference::anchored(labels, anchors, spec);
  for (size_t k = 0; k < 24; ++k) {
    const auto end = ref.segments()[k].world(spec.segment_duration);
    const auto truth = circle(anchors[k].t + spec.segment_duration);
    EXPECT_LT((end.p - truth.p).norm(), 1e-9) << k;
    EXPECT_LT((end.v - truth.v).norm(), 1e-9) << k;
    EXPECT_LT((end.a - truth.a).norm(), 1e-9) << k;
    // Labels of the rebuilt segments are the labels we started from.
    const Action again = label_action(anchors[k], end.p, end.v, end.a);
    EXPECT_LT((again.to_vector() - labels[k].to_vector()).norm(), 1e-9) << k;
  }
  // At 1 rad/s over T = 2 s the endpoint is 2 rad around the circle: r = 2 * 3 sin(1) (chord)
  // plus the climb.
  EXPECT_NEAR(labels[0].r, std::hypot(6 * std::sin(1.0), 0.4), 1e-9);
}

TEST(YawRule, VelocityModeTurnsTowardMotionAtTheRateLimit) {
  YawRule rule;
  rule.mode = YawRule::Mode::Velocity;
  rule.max_rate = 1.5;
  double yaw = 0;
  for (int i = 0; i < 5; ++i) {
    double next = rule.next_yaw(yaw, Vec3(0, 2, 0), Vec3::Zero(), Vec3::Zero(), 0.1);
    EXPECT_NEAR(next - yaw, 0.15, 1e-12);
    yaw = next;
  }
  for (int i = 0; i < 20; ++i) yaw = rule.next_yaw(yaw, Vec3(0, 2, 0), Vec3::Zero(), Vec3::Zero(), 0.1);
  EXPECT_NEAR(yaw, M_PI_2, 1e-12);
  EXPECT_NEAR(rule.next_yaw(0.4, Vec3(0.1, 0.1, 0), Vec3::Zero(), Vec3::Zero(), 0.1), 0.4, 1e-12)
      << "held below min_speed";
}

TEST(YawRule, EndpointAndHoldModes) {
  YawRule rule;
  rule.mode = YawRule::Mode::Endpoint;
  rule.max_rate = 100;
  EXPECT_NEAR(rule.next_yaw(0, Vec3(5, 0, 0), Vec3(1, 1, 0), Vec3(1, 3, 0), 0.1), M_PI_2, 1e-12);
  rule.mode = YawRule::Mode::Hold;
  EXPECT_NEAR(rule.next_yaw(0.3, Vec3(5, 5, 0), Vec3(1, 1, 0), Vec3(1, 3, 0), 0.1), 0.3, 1e-12);
  // Crossing +-pi takes the short way and stays continuous.
  rule.mode = YawRule::Mode::Velocity;
  rule.max_rate = 1.0;
  EXPECT_NEAR(rule.next_yaw(3.1, Vec3(-1, -0.1, 0), Vec3::Zero(), Vec3::Zero(), 0.1), 3.2, 1e-12);
}

}  // namespace
}  // namespace aeroact::trajectory
