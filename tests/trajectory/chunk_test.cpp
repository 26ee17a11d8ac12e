// Actions, chunk references and labels: endpoint geometry by hand, state continuity at every
// action switch, absolute-time indexing, and action -> trajectory -> action round trips.
#include <gtest/gtest.h>

#include <algorithm>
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

TEST(Labels, EncodedChunksDecodeBackToTheFlownTrajectoryForEveryYawRule) {
  const ChunkSpec spec;
  for (auto mode : {YawRule::Mode::Hold, YawRule::Mode::Velocity, YawRule::Mode::Endpoint}) {
    YawRule rule;
    rule.mode = mode;
    // Start facing away from the motion, so that the rules' frames differ from the circle's own
    // heading (the frame a hindsight label would use) and from each other.
    const auto c0 = circle(0);
    const Anchor start{0, c0.p, c0.v, c0.a, c0.yaw + 1.0};
    const auto labels = encode_chunk(circle, start, spec, rule);
    ASSERT_EQ(labels.size(), 24u);
    const auto ref = ChunkReference::chained(labels, start, spec, rule);
    double worst = 0;
    for (size_t k = 0; k < 24; ++k) {
      const auto& seg = ref.segments()[k];
      const auto end = seg.world(spec.segment_duration);
      const auto truth = circle(static_cast<double>(k) * spec.t_data + spec.segment_duration);
      worst = std::max({worst, (end.p - truth.p).norm(), (end.v - truth.v).norm(), (end.a - truth.a).norm()});
      // The decoder's anchor k is the encoder's: segment k-1 after t_data, the rule's yaw there.
      if (k > 0) {
        const auto& prev = ref.segments()[k - 1];
        const auto reached = prev.world(spec.t_data);
        EXPECT_LT((seg.anchor.p - reached.p).norm(), 1e-12) << k;
        const double expected_yaw =
            rule.next_yaw(prev.anchor.yaw, reached.v, reached.p, prev.endpoint_world(), spec.t_data);
        EXPECT_NEAR(seg.anchor.yaw, expected_yaw, 1e-12) << k;
      }
    }
    EXPECT_LT(worst, 1e-6) << "yaw rule " << static_cast<int>(mode);
    // Labelled in the trajectory's own heading instead (what the expert once did), the same
    // decoding ends elsewhere: the frames disagree.
    std::vector<Action> hindsight;
    for (size_t k = 0; k < 24; ++k) {
      const double t = static_cast<double>(k) * spec.t_data;
      const auto a = circle(t), e = circle(t + spec.segment_duration);
      hindsight.push_back(label_action(Anchor{t, a.p, a.v, a.a, a.yaw}, e.p, e.v, e.a));
    }
    const auto wrong = ChunkReference::chained(hindsight, start, spec, rule);
    EXPECT_GT((wrong.segments()[5].world(spec.segment_duration).p - circle(0.5 + spec.segment_duration).p).norm(), 0.1);
  }
  // At 1 rad/s over T = 2 s the first endpoint is 2 rad around the circle: r = 2 * 3 sin(1)
  // (chord) plus the climb, whatever the frame.
  EXPECT_NEAR(encode_chunk(circle, spec, YawRule{})[0].r, std::hypot(6 * std::sin(1.0), 0.4), 1e-9);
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
