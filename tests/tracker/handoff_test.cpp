// The chunk hand-off: executed against time (never against arrival), stale and partially stale
// chunks, continuity at switches and at run-out, refusals with reasons, clock offset, anchors.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "aeroact/config/config.hpp"
#include "aeroact/tracker/handoff.hpp"
#include "aeroact/tracker/sequence_guard.hpp"
#include "aeroact/trajectory/execution.hpp"

namespace {

using namespace aeroact;
using tracker::ChunkInput;
using tracker::ReferenceState;
using tracker::TrajectoryManager;
using trajectory::Vec3;

// A level circle of radius 3 m at 1 m/s, 1.5 m up, starting at the origin heading +x.
trajectory::TrajectoryPoint circle(double t) {
  const double r = 3, w = 1.0 / 3;
  trajectory::TrajectoryPoint q;
  q.p = Vec3(r * std::sin(w * t), r * (1 - std::cos(w * t)), 1.5);
  q.v = Vec3(r * w * std::cos(w * t), r * w * std::sin(w * t), 0);
  q.a = Vec3(-r * w * w * std::sin(w * t), r * w * w * std::cos(w * t), 0);
  q.yaw = w * t;
  return q;
}

tracker::HandoffSettings settings() {
  auto s = tracker::HandoffSettings::from_config(config::Config::defaults());
  s.yaw.mode = trajectory::YawRule::Mode::Velocity;
  return s;
}

// The chunk a policy observing the circle at t_obs (our clock) would send.
ChunkInput chunk_at(double t_obs, uint64_t seq, const tracker::HandoffSettings& s) {
  ChunkInput c;
  c.sequence = seq;
  c.t_obs = t_obs;
  c.rows =
      trajectory::actions_to_rows(trajectory::encode_chunk([&](double t) { return circle(t_obs + t); }, s.spec, s.yaw));
  const auto q = circle(t_obs);
  c.observed.p = q.p, c.observed.v = q.v, c.observed.a = q.a, c.observed.yaw = q.yaw;
  return c;
}

// A manager already flying the circle (a first chunk taken at t = 9 s).
TrajectoryManager flying(const tracker::HandoffSettings& s) {
  TrajectoryManager m(s);
  m.hold(9.0, circle(9.0).p, 0, circle(9.0).v);
  auto first = chunk_at(9.0, 1, s);
  first.t_obs += s.clock_offset_s;
  EXPECT_TRUE(m.accept(9.0, first).accepted);
  return m;
}

TEST(Handoff, ExecutesAgainstTimeSkippingWhatHasPassed) {
  {
    auto s = settings();
    s.anchor = tracker::HandoffSettings::Anchor::Estimated;
    TrajectoryManager m = flying(s);
    // Computed from the observation at t = 10 s, arriving 0.75 s later.
    const auto v = m.accept(10.75, chunk_at(10.0, 2, s));
    ASSERT_TRUE(v.accepted) << v.reason;
    EXPECT_EQ(v.skipped_actions, 7);
    // After the blend the reference is the circle at absolute time (not restarted at arrival).
    for (double t : {11.0, 11.5, 12.0, 12.35}) {
      const auto f = m.sample(t);
      EXPECT_LT((f.p - circle(t).p).norm(), 2e-3) << t;  // labels approximate the circle to mm
      EXPECT_LT((f.v - circle(t).v).norm(), 5e-3) << t;
    }
    EXPECT_EQ(m.state(10.8), ReferenceState::Blending);
    EXPECT_EQ(m.state(11.5), ReferenceState::Tracking);
    EXPECT_NEAR(m.reference_age(11.5), 1.5, 1e-12);
  }
}

TEST(Handoff, RefusesStaleAndImplausibleChunksKeepingTheReference) {
  const auto s = settings();
  TrajectoryManager m(s);
  m.hold(0, Vec3(0, 0, 1.5), 0);
  auto v = m.accept(12.5, chunk_at(10.0, 1, s));
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("stale"), std::string::npos) << v.reason;
  v = m.accept(10.0, chunk_at(11.0, 2, s));
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("future"), std::string::npos) << v.reason;
  auto bad = chunk_at(10.0, 3, s);
  bad.rows[4 * 9 + 5] = std::nanf("");
  v = m.accept(10.1, bad);
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("action 4"), std::string::npos) << v.reason;
  auto fast = chunk_at(10.0, 4, s);
  fast.rows[2 * 9 + 3] = 40;
  v = m.accept(10.1, fast);
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("invalid"), std::string::npos) << v.reason;
  // Nothing was taken: still hovering where it was.
  EXPECT_EQ(m.state(10.2), ReferenceState::Hover);
  EXPECT_EQ(m.sample(10.2).p, Vec3(0, 0, 1.5));
  TrajectoryManager idle(s);
  v = idle.accept(10.1, chunk_at(10.0, 5, s));
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("not tracking"), std::string::npos);
}

void expect_continuous(const TrajectoryManager& before, const TrajectoryManager& after, double t) {
  const auto a = before.sample(t), b = after.sample(t);
  EXPECT_LT((a.p - b.p).norm(), 1e-9) << t;
  EXPECT_LT((a.v - b.v).norm(), 1e-9) << t;
  EXPECT_LT((a.a - b.a).norm(), 1e-9) << t;
}

TEST(Handoff, SwitchesAreContinuousInPositionVelocityAcceleration) {
  for (auto anchor : {tracker::HandoffSettings::Anchor::Committed, tracker::HandoffSettings::Anchor::Estimated}) {
    auto s = settings();
    s.anchor = anchor;
    TrajectoryManager m(s);
    m.hold(10.0, circle(10.0).p, 0, circle(10.0).v);
    ASSERT_TRUE(m.accept(10.0, chunk_at(10.0, 1, s)).accepted);
    for (int n = 1; n <= 5; ++n) {
      // The next chunk, observed 0.4 s after the last, arriving 0.3 s later; with the estimated
      // anchor the observed state is off the committed reference by 5 cm (estimation error).
      auto c = chunk_at(10.0 + 0.4 * n, n + 1, s);
      c.observed.p += Vec3(0.05, -0.03, 0.02);
      const double now = c.t_obs + 0.3;
      const TrajectoryManager before = m;
      ASSERT_TRUE(m.accept(now, c).accepted);
      expect_continuous(before, m, now);
      // Through the end of the blend too (the quintic meets the chunk in p, v, a).
      const double end = now + s.blend_time_s, e = 1e-7;
      EXPECT_LT((m.sample(end - e).p - m.sample(end + e).p).norm(), 1e-6);
      EXPECT_LT((m.sample(end - e).v - m.sample(end + e).v).norm(), 1e-5);
      EXPECT_LT((m.sample(end - e).a - m.sample(end + e).a).norm(), 1e-4);
    }
  }
}

TEST(Handoff, RunsOutIntoAStopAndHover) {
  const auto s = settings();
  TrajectoryManager m(s);
  m.hold(10.0, circle(10.0).p, 0, circle(10.0).v);
  ASSERT_TRUE(m.accept(10.0, chunk_at(10.0, 1, s)).accepted);
  const double end = 10.0 + 2.4, e = 1e-7;
  EXPECT_EQ(m.state(end - 0.01), ReferenceState::Tracking);
  EXPECT_EQ(m.state(end + 0.01), ReferenceState::Decelerating);
  EXPECT_LT((m.sample(end - e).p - m.sample(end + e).p).norm(), 1e-6);
  EXPECT_LT((m.sample(end - e).v - m.sample(end + e).v).norm(), 1e-5);
  EXPECT_LT((m.sample(end - e).a - m.sample(end + e).a).norm(), 1e-3);
  const double rest = end + s.stop_time_s;
  EXPECT_EQ(m.state(rest + 0.01), ReferenceState::Hover);
  EXPECT_LT(m.sample(rest).v.norm(), 1e-9);
  EXPECT_LT(m.sample(rest).a.norm(), 1e-9);
  EXPECT_LT((m.sample(rest + 5).p - m.sample(rest).p).norm(), 1e-12);
  // Braking never exceeds what the chunk's limits allow.
  for (double t = end; t < rest; t += 0.01) EXPECT_LT(m.sample(t).a.norm(), s.limits.max_accel);
}

TEST(Handoff, CommittedAnchorKeepsEstimationErrorOutOfTheReference) {
  // A chunk that re-states the plan being flown (labelled from the reference itself), observed
  // at 9.6 s with a 5 cm estimation error. Anchored on the committed reference it changes the
  // plan only by what re-labelling changes (the segments between action times differ); anchored
  // on the estimate the 5 cm error enters the reference.
  double worst[2] = {0, 0};
  int i = 0;
  for (auto anchor : {tracker::HandoffSettings::Anchor::Committed, tracker::HandoffSettings::Anchor::Estimated}) {
    auto s = settings();
    s.anchor = anchor;
    TrajectoryManager m(s);
    m.hold(9.0, circle(9.0).p, circle(9.0).yaw, circle(9.0).v);
    auto first = chunk_at(9.0, 1, s);
    ASSERT_TRUE(m.accept(9.0, first).accepted);
    const TrajectoryManager before = m;
    ChunkInput c;
    c.sequence = 2;
    c.t_obs = 9.6;
    c.rows = trajectory::actions_to_rows(trajectory::encode_chunk(
        [&](double t) {
          const auto f = before.sample(9.6 + t);
          return trajectory::TrajectoryPoint{f.p, f.v, f.a, f.yaw};
        },
        s.spec, s.yaw));
    const auto f0 = before.sample(9.6);
    c.observed.p = f0.p + Vec3(0.05, 0, 0), c.observed.v = f0.v, c.observed.a = f0.a, c.observed.yaw = f0.yaw;
    ASSERT_TRUE(m.accept(9.9, c).accepted);
    for (double t = 10.1; t < 10.8; t += 0.05)
      worst[i] = std::max(worst[i], (m.sample(t).p - before.sample(t).p).norm());
    ++i;
  }
  EXPECT_LT(worst[0], 0.02) << "committed";
  EXPECT_GT(worst[1], worst[0] + 0.03) << "estimated";
}

TEST(Handoff, ClockOffsetConvertsThePublishersTime) {
  auto s = settings();
  s.anchor = tracker::HandoffSettings::Anchor::Estimated;
  s.clock_offset_s = 5.0;  // the offboard clock runs 5 s ahead of ours
  TrajectoryManager m = flying(s);
  auto c = chunk_at(10.0, 2, s);
  c.t_obs += 5.0;  // stamped on the offboard clock
  ASSERT_TRUE(m.accept(10.75, c).accepted);
  EXPECT_LT((m.sample(11.5).p - circle(11.5).p).norm(), 2e-3);
  EXPECT_NEAR(m.reference_age(11.5), 1.5, 1e-9);
}

TEST(Handoff, AClockOffsetEstimateSetWhileFlyingAppliesToLaterChunks) {
  auto s = settings();
  s.anchor = tracker::HandoffSettings::Anchor::Estimated;
  TrajectoryManager m = flying(s);
  auto c = chunk_at(10.0, 2, s);
  c.t_obs += 5.0;  // stamped on an offboard clock 5 s ahead
  const auto refused = m.accept(10.75, c);
  EXPECT_FALSE(refused.accepted);  // without the offset it looks 4.25 s in the future
  EXPECT_NE(refused.reason.find("future"), std::string::npos) << refused.reason;
  m.set_clock_offset(5.0);  // what aeroact-clocksync estimates
  ASSERT_TRUE(m.accept(10.75, c).accepted);
  EXPECT_LT((m.sample(11.5).p - circle(11.5).p).norm(), 2e-3);
  EXPECT_NEAR(m.reference_age(11.5), 1.5, 1e-9);
}

}  // namespace

namespace {

// A planned chunk the way the service sends it: t_exec = t_obs + lead, from where the previous
// sent chunk (or, first, the observed circle) puts the reference at t_exec, encoded towards the
// circle's states k t_data + T after t_exec.
struct Sender {
  const tracker::HandoffSettings& s;
  std::optional<trajectory::SentChunk> last;
  ChunkInput next(double t_obs, double lead, uint64_t seq) {
    const auto q = circle(t_obs);
    const trajectory::Anchor observed{0, q.p, q.v, q.a, q.yaw};
    const auto planned =
        trajectory::plan_start(static_cast<int64_t>(std::llround(t_obs * 1e9)), observed, lead, last, s.spec, s.yaw);
    const double t_exec = static_cast<double>(planned.t_exec_ns) * 1e-9;
    ChunkInput c;
    c.sequence = seq;
    c.t_obs = t_obs;
    c.t_exec = t_exec;
    c.planned = planned.start;
    c.observed = observed;
    c.rows = trajectory::actions_to_rows(
        trajectory::encode_chunk([&](double t) { return circle(t_exec + t); }, planned.start, s.spec, s.yaw));
    last = trajectory::SentChunk{c.rows, planned.t_exec_ns, planned.start};
    return c;
  }
};

// `m` flying the circle on `sender`'s first planned chunk (observed at 9 s, planned 0.8 s ahead).
void fly_first_planned_chunk(TrajectoryManager& m, Sender& sender) {
  m.hold(9.0, circle(9.0).p, circle(9.0).yaw, circle(9.0).v);
  ASSERT_TRUE(m.accept(9.3, sender.next(9.0, 0.8, 1)).accepted);
}

}  // namespace

TEST(Handoff, PlannedChunksSwitchAtTheirExecutionTimeWithZeroGap) {
  const auto s = settings();
  for (double lead : {0.2, 0.8}) {
    TrajectoryManager m(s);
    const auto q0 = circle(9.0);
    m.hold(9.0, q0.p, q0.yaw, q0.v);
    Sender sender{s, {}};
    // The first chunk after a hold starts where the service saw the vehicle: a blend from the
    // hold point (the circle is moving there).
    ASSERT_TRUE(m.accept(9.0 + lead - 0.05, sender.next(9.0, lead, 1)).accepted);
    double last_error = 0;
    for (uint64_t k = 1; k <= 10; ++k) {
      const double t_obs = 9.0 + 0.5 * static_cast<double>(k);
      const auto c = sender.next(t_obs, lead, k + 1);
      const double arrival = c.t_exec - 0.03;  // before its t_exec
      const TrajectoryManager before = m;
      const auto v = m.accept(arrival, c);
      ASSERT_TRUE(v.accepted) << v.reason;
      EXPECT_DOUBLE_EQ(v.switch_t, c.t_exec);
      // Until t_exec nothing changes; from it the new chunk flies.
      EXPECT_EQ(m.sequence_at(c.t_exec - 0.01), k);
      EXPECT_EQ(m.sequence_at(c.t_exec), k + 1);
      for (double t : {arrival, c.t_exec - 0.01}) EXPECT_LT((m.sample(t).p - before.sample(t).p).norm(), 1e-12);
      if (k == 1) continue;  // the hold's blend may still run at the second chunk's t_exec
      // The service's replay is the tracker's reference: joined with no gap in p, v, a and yaw
      // (the jerk may step: a quintic replan resets it - reported, not clipped), and no blend.
      EXPECT_LT(v.plan_mismatch_m, 1e-9) << lead << " chunk " << k + 1;
      EXPECT_LT(v.gap.p, 1e-9);
      EXPECT_LT(v.gap.v, 1e-9);
      EXPECT_LT(v.gap.a, 1e-6);
      EXPECT_LT(v.gap.yaw, 1e-9);
      EXPECT_EQ(m.state(c.t_exec + 0.05), ReferenceState::Tracking) << "no blend";
      last_error = (m.sample(c.t_exec + 0.3).p - circle(c.t_exec + 0.3).p).norm();
    }
    // Each chunk ends its segments on the circle at absolute time: the start-up offset is gone.
    EXPECT_LT(last_error, 0.01) << lead;
  }
}

// The first chunk never arrived; the second, planned on top of it, reaches a tracker holding at
// rest 1.3 m behind its plan start (which moves at 1 m/s). It is joined by a blend whose
// correction stays within blend_max_accel / blend_max_jerk: the 0.2 s blend it once got asked
// for ~190 m/s^3 (MissionProcess.OverA100msLinkWithTenPercentLossTheStackStaysSafe: tilt 70 deg).
TEST(Handoff, AChunkPlannedOnALostOneIsJoinedWithinTheBlendLimits) {
  auto peaks = [](const tracker::HandoffSettings& s, TrajectoryManager* out) {
    TrajectoryManager m(s);
    m.hold(9.0, circle(9.0).p, circle(9.0).yaw);  // hovering where the circle starts
    Sender sender{s, {}};
    (void)sender.next(9.0, 0.8, 1);  // lost on the link
    const auto c = sender.next(9.5, 0.8, 2);
    const auto v = m.accept(9.6, c);
    EXPECT_TRUE(v.accepted) << v.reason;
    EXPECT_FALSE(v.reanchored);
    EXPECT_NEAR(v.plan_mismatch_m, (c.planned->p - circle(9.0).p).norm(), 1e-9);
    EXPECT_GT(v.plan_mismatch_m, 1.0);
    EXPECT_LT(v.gap.p + v.gap.v + v.gap.a, 1e-6) << "continuous at the switch";
    double accel = 0, jerk = 0;
    for (double t = c.t_exec; t < c.t_exec + 2.4; t += 0.005) {
      accel = std::max(accel, m.sample(t).a.norm());
      jerk = std::max(jerk, m.sample(t).j.norm());
    }
    if (out) *out = m;
    return std::make_pair(accel, jerk);
  };
  const auto s = settings();
  TrajectoryManager m(s);
  const auto [accel, jerk] = peaks(s, &m);
  // The circle's own demands are 0.33 m/s^2 and 0.11 m/s^3.
  EXPECT_LT(accel, s.blend_max_accel + 0.34);
  EXPECT_LT(jerk, s.blend_max_jerk + 0.12);
  EXPECT_EQ(m.state(10.3 + 0.5), ReferenceState::Blending) << "a longer blend than blend_time_s";
  // Limited only by the chunk limits, as it was, the same switch asks for far more.
  auto loose = settings();
  loose.blend_max_accel = loose.limits.max_accel;
  loose.blend_max_jerk = 1e9;
  const auto [loose_accel, loose_jerk] = peaks(loose, nullptr);
  EXPECT_GT(loose_accel, 2 * s.blend_max_accel);
  EXPECT_GT(loose_jerk, 3 * s.blend_max_jerk);
}

// A gap no blend within the limits can close before the chunk runs out. An observation-anchored
// chunk is refused, with the numbers; a planned one is decoded from our reference (re-anchored).
TEST(Handoff, AChunkThatCannotBeJoinedWithinTheBlendLimitsIsRefusedOrReanchored) {
  auto s = settings();
  s.anchor = tracker::HandoffSettings::Anchor::Estimated;
  auto observed_at = [&](double speed, double x0) {
    ChunkInput c;
    c.sequence = 1;
    c.t_obs = 9.0;
    c.observed = trajectory::Anchor{0, Vec3(x0, 0, 1.5), Vec3(speed, 0, 0), Vec3::Zero(), 0};
    c.rows = trajectory::actions_to_rows(trajectory::encode_chunk(
        [&](double t) {
          return trajectory::TrajectoryPoint{Vec3(x0 + speed * t, 0, 1.5), Vec3(speed, 0, 0), Vec3::Zero(), 0};
        },
        c.observed, s.spec, s.yaw));
    return c;
  };
  TrajectoryManager m(s);
  m.hold(9.0, Vec3(0, 0, 1.5), 0);
  // Seen 0.5 m away at 3 m/s, arriving 1.3 s later: 1.1 s left to join it in.
  const auto v = m.accept(10.3, observed_at(3.0, 0.5));
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("infeasible switch: closing its gap"), std::string::npos) << v.reason;
  EXPECT_EQ(m.sample(10.5).p, Vec3(0, 0, 1.5)) << "still holding";
  // Seen 0.2 m away at 1 m/s, arriving at once: joined.
  EXPECT_TRUE(m.accept(9.05, observed_at(1.0, 0.2)).accepted);

  // A planned chunk whose start claims 4 m/s where the reference being flown is: re-anchored.
  const auto p = settings();
  TrajectoryManager planned(p);
  Sender sender{p, {}};
  ASSERT_NO_FATAL_FAILURE(fly_first_planned_chunk(planned, sender));
  auto fast = sender.next(9.5, 0.8, 2);
  fast.planned->v += Vec3(4, 0, 0);
  const auto r = planned.accept(10.0, fast);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_TRUE(r.reanchored);
  EXPECT_NE(r.reanchor_reason.find("infeasible switch"), std::string::npos) << r.reanchor_reason;
  EXPECT_LT(r.gap.v, 1e-9);
}

TEST(Handoff, APlannedChunkArrivingAfterItsExecutionTimeIsRefusedAsLate) {
  const auto s = settings();
  TrajectoryManager m(s);
  m.hold(9.0, circle(9.0).p, circle(9.0).yaw, circle(9.0).v);
  Sender sender{s, {}};
  const auto first = m.accept(9.1, sender.next(9.0, 0.3, 1));
  ASSERT_TRUE(first.accepted) << first.reason;
  const TrajectoryManager before = m;
  const auto late = sender.next(9.5, 0.3, 2);  // t_exec 9.8
  auto v = m.accept(late.t_exec + s.late_tolerance_s + 0.01, late);
  EXPECT_FALSE(v.accepted);
  EXPECT_TRUE(v.late);
  EXPECT_NE(v.reason.find("late: arrived"), std::string::npos) << v.reason;
  for (double t : {9.9, 10.5}) EXPECT_EQ(m.sample(t).p, before.sample(t).p) << "the reference is kept";
  // Within the tolerance it still switches (at arrival: the reference is continuous there too).
  v = m.accept(late.t_exec + 0.5 * s.late_tolerance_s, late);
  ASSERT_TRUE(v.accepted) << v.reason;
  EXPECT_LT(v.gap.p, 1e-3);
  // Out of order (a replay of an older plan, or one starting before the scheduled one): refused.
  auto old = late;
  old.sequence = 3;
  v = m.accept(late.t_exec, old);
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("out of order"), std::string::npos) << v.reason;
  // A t_exec outside [t_obs, t_obs + horizon] is refused with the numbers.
  auto odd = sender.next(9.5, 0.3, 4);
  odd.t_exec = odd.t_obs - 0.5;
  v = m.accept(9.6, odd);
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("t_exec is"), std::string::npos) << v.reason;
}

// Well-formed but wrong chunks (the fault matrix's hostile cases, as a library): each refused
// with the rule it broke, and the reference being flown is kept.
TEST(Handoff, RefusesChunksThatAreTooOldLeaveTooLittleOrReplayAnObservation) {
  auto s = settings();
  s.anchor = tracker::HandoffSettings::Anchor::Estimated;
  TrajectoryManager m = flying(s);
  const TrajectoryManager before = m;
  // Observed 2.3 s ago: 0.1 s of its horizon left (and far too old to start).
  auto v = m.accept(11.3, chunk_at(9.0, 2, s));
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("stale"), std::string::npos) << v.reason;
  // 1.6 s old: inside the horizon, but older than max_observation_age_s (1.5).
  v = m.accept(10.6, chunk_at(9.0, 3, s));
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("stale: observed 1.6 s ago (max 1.5"), std::string::npos) << v.reason;
  // With a looser age limit, the 1.6 s old chunk leaves 0.8 s < min_useful_horizon_s (1.0).
  auto loose = s;
  loose.max_observation_age_s = 2.0;
  TrajectoryManager m2 = flying(loose);
  v = m2.accept(10.6, chunk_at(9.0, 3, loose));
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("of its horizon would be left"), std::string::npos) << v.reason;
  for (double t : {10.0, 11.0}) EXPECT_EQ(m.sample(t).p, before.sample(t).p);
  // A fresh chunk flies; the one observed before it (a replay) is refused afterwards.
  ASSERT_TRUE(m.accept(10.3, chunk_at(10.0, 4, s)).accepted);
  v = m.accept(10.4, chunk_at(9.9, 5, s));
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("replay"), std::string::npos) << v.reason;
}

TEST(Handoff, APlannedChunkThatWouldStartTooLongAfterItsObservationIsRefused) {
  const auto s = settings();
  TrajectoryManager m(s);
  m.hold(9.0, circle(9.0).p, circle(9.0).yaw, circle(9.0).v);
  Sender sender{s, {}};
  // Planned for 1.8 s of latency: fresh on arrival, but it would fly a 1.8 s old observation.
  const auto c = sender.next(9.0, 1.8, 1);
  const auto v = m.accept(9.1, c);
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("stale: it would start 1.8 s after its observation (max 1.5"), std::string::npos) << v.reason;
  Sender fresh{s, {}};
  const auto ok = m.accept(9.1, fresh.next(9.0, 0.8, 2));
  EXPECT_TRUE(ok.accepted) << "at the paper's latency it flies: " << ok.reason;
}

TEST(Handoff, PredictiveFenceRefusesAChunkIntoTheFloorOrOutOfTheBox) {
  auto s = settings();
  s.anchor = tracker::HandoffSettings::Anchor::Estimated;
  TrajectoryManager m = flying(s);  // on the circle, 1.5 m up
  const TrajectoryManager before = m;
  // Descending at 0.6 m/s ("into the floor"): well-formed, within every limit.
  auto c = chunk_at(10.0, 2, s);
  c.rows = trajectory::actions_to_rows(trajectory::encode_chunk(
      [&](double t) {
        auto q = circle(10.0 + t);
        q.p.z() -= 0.6 * t;  // descending 0.6 m/s: at z 0.25 after ~2 s
        q.v.z() -= 0.6;
        return q;
      },
      s.spec, s.yaw));
  auto v = m.accept(10.3, c);
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("below the floor clearance 0.25"), std::string::npos) << v.reason;
  for (double t : {10.5, 11.5}) EXPECT_EQ(m.sample(t).p, before.sample(t).p) << "the reference is kept";
  // The same chunk with the clearance lowered to the floor itself flies (the check is the fence's).
  auto low = s;
  low.fence.min_height = -5;
  low.fence.min.z() = -5;
  TrajectoryManager m2 = flying(low);
  v = m2.accept(10.3, c);
  EXPECT_TRUE(v.accepted) << v.reason;
  // Out of the box: the circle's far side (y up to 6 m) with the box's y limit at 4 m.
  auto small = s;
  small.fence.max.y() = 4.0;
  TrajectoryManager m3(small);
  m3.hold(9.0, circle(9.0).p, circle(9.0).yaw, circle(9.0).v);
  v = m3.accept(9.3, chunk_at(9.0, 1, small));  // the circle at t 9..13.4 s: y from 1.5 to 5.6 m
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("y "), std::string::npos) << v.reason;
  EXPECT_NE(v.reason.find("outside the fence"), std::string::npos) << v.reason;
}

TEST(Handoff, AFlippedPlanStartIsRefusedAndOneFarFromOursIsReanchored) {
  const auto s = settings();
  TrajectoryManager m(s);
  Sender sender{s, {}};
  ASSERT_NO_FATAL_FAILURE(fly_first_planned_chunk(m, sender));
  // The plan start's yaw flipped by 180 deg: its actions would fly in the mirrored frame.
  auto flipped = sender.next(9.5, 0.8, 2);
  flipped.planned->yaw += M_PI;
  auto v = m.accept(10.0, flipped);
  EXPECT_FALSE(v.accepted);
  EXPECT_NE(v.reason.find("plan start: its yaw is 3.1"), std::string::npos) << v.reason;
  // A plan start 5 m off (a sender whose replay chained onto something we never flew): decoded
  // from our committed reference, continuous there, no jump of 5 m.
  auto far = sender.next(10.0, 0.8, 3);
  far.planned->p.z() += 5.0;
  v = m.accept(10.5, far);
  ASSERT_TRUE(v.accepted) << v.reason;
  EXPECT_TRUE(v.reanchored);
  EXPECT_NEAR(v.plan_mismatch_m, 5.0, 1e-6);
  EXPECT_LT(v.gap.p, 1e-9);
  EXPECT_LT(std::abs(m.sample(11.5).p.z() - 1.5), 0.05) << "it stays at the circle's height";
}

TEST(Handoff, AVehicleFarFromItsReferenceIsReanchoredWhereItIs) {
  auto s = settings();
  s.anchor = tracker::HandoffSettings::Anchor::Estimated;
  TrajectoryManager m = flying(s);
  const Vec3 on = m.sample(10.0).p;
  EXPECT_FALSE(m.reanchor_if_far(10.0, on + Vec3(0.5, 0, 0), 0.3)) << "within reanchor_distance_m";
  EXPECT_EQ(m.sequence_at(10.0), 1u);
  const Vec3 pushed = on + Vec3(0, 0, -1.4);
  EXPECT_TRUE(m.reanchor_if_far(10.0, pushed, 0.3));
  EXPECT_EQ(m.sequence_at(10.0), 0u) << "the chunk is dropped";
  EXPECT_EQ(m.sample(10.5).p, pushed) << "holding where the vehicle is";
  EXPECT_EQ(m.state(10.5), ReferenceState::Hover);
}

TEST(Handoff, SequenceGuardRefusesReplaysPerWriter) {
  tracker::SequenceGuard guard;
  const tracker::SequenceGuard::WriterId a{1}, b{2};
  EXPECT_EQ(guard.check(a, 5), "");
  guard.record(a, 5);
  EXPECT_NE(guard.check(a, 5).find("replay: sequence 5 is not after 5"), std::string::npos);
  EXPECT_NE(guard.check(a, 3), "");
  EXPECT_EQ(guard.check(a, 6), "");
  EXPECT_EQ(guard.check(b, 1), "") << "another writer (a restarted service) numbers on its own";
}
