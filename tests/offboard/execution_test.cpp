// Planning chunks from where the vehicle will be, on the service's side: the expected latency
// from measured ones, t_exec and the plan start from the chunks sent before, and the guided
// prefix from an injected latency - through the inference engine that the service and the batch
// evaluation run.
#include <gtest/gtest.h>

#include <cmath>

#include "aeroact/config/config.hpp"
#include "aeroact/inference/engine.hpp"
#include "aeroact/model/builtin.hpp"
#include "aeroact/trajectory/execution.hpp"

namespace {

using namespace aeroact;
using trajectory::Vec3;

TEST(LatencyEstimate, IsAPercentileOfTheWindowPlusTheMarginOrTheFixedValue) {
  inference::LatencySettings s;
  s.percentile = 95, s.margin_s = 0.01, s.initial_s = 1.0, s.window = 10;
  inference::LatencyEstimate e(s);
  EXPECT_DOUBLE_EQ(e.expected(), 1.0);            // nothing measured yet
  for (int i = 1; i <= 20; ++i) e.add(0.01 * i);  // the window keeps 0.11 ... 0.20
  e.add(std::nan("")), e.add(-1);                 // ignored
  EXPECT_EQ(e.count(), 10u);
  // numpy.percentile([0.11 .. 0.20], 95) = 0.11 + 0.95 * 9 * 0.01 (linear between order stats).
  EXPECT_NEAR(e.expected(), 0.11 + 0.0855 + 0.01, 1e-12);
  s.fixed_s = 0.8;
  inference::LatencyEstimate fixed(s);
  fixed.add(0.1);
  EXPECT_DOUBLE_EQ(fixed.expected(), 0.8);
}

TEST(PlanStart, ContinuesThePreviousChunkAtItsExecutionTimeAndNeverGoesBack) {
  const trajectory::ChunkSpec spec;
  trajectory::YawRule yaw;
  yaw.mode = trajectory::YawRule::Mode::Endpoint;
  const trajectory::Anchor observed{0, Vec3(1, 2, 1.5), Vec3(0.5, 0, 0), Vec3(0.3, 0, 0), 0.2};
  // The first chunk: from the observed position carried at the observed velocity over the lead.
  const auto first = trajectory::plan_start(1'000'000'000, observed, 0.8, std::nullopt, spec, yaw);
  EXPECT_EQ(first.t_exec_ns, 1'800'000'000);
  EXPECT_EQ(first.shift, -1);
  EXPECT_LT((first.start.p - Vec3(1.4, 2, 1.5)).norm(), 1e-12);
  EXPECT_EQ(first.start.a, Vec3::Zero());
  // A chunk sent from there; the next observation 0.5 s later starts on it, 0.5 s in.
  const auto actions = trajectory::encode_chunk(
      [](double t) {
        return trajectory::TrajectoryPoint{Vec3(1.4 + 0.5 * t, 2, 1.5), Vec3(0.5, 0, 0), Vec3::Zero(), 0};
      },
      first.start, spec, yaw);
  const trajectory::SentChunk sent{trajectory::actions_to_rows(actions), first.t_exec_ns, first.start};
  const auto next = trajectory::plan_start(1'500'000'000, observed, 0.8, sent, spec, yaw);
  EXPECT_EQ(next.t_exec_ns, 2'300'000'000);
  EXPECT_EQ(next.shift, 5);
  const auto at = trajectory::decode_sent(sent, spec, yaw).sample(0.5);
  EXPECT_LT((next.start.p - at.kin.p).norm(), 1e-12);
  EXPECT_LT((next.start.v - at.kin.v).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(next.start.yaw, at.yaw);
  // The expected latency dropped: t_exec does not overtake the scheduled chunk (t_data after it).
  const auto sooner = trajectory::plan_start(1'100'000'000, observed, 0.05, sent, spec, yaw);
  EXPECT_EQ(sooner.t_exec_ns, first.t_exec_ns + 100'000'000);
  EXPECT_EQ(sooner.shift, 1);
  // Past the previous chunk's horizon: from the observation again.
  const auto later = trajectory::plan_start(5'000'000'000, observed, 0.8, sent, spec, yaw);
  EXPECT_EQ(later.shift, -1);
}

TEST(PlannedGuidance, ThePrefixFollowsTheInjectedLatencyUpToItsCap) {
  using sampler::GuidanceMode;
  // Self: d = floor(t_infer / t_data), at most the cap; s is the shift it was given.
  EXPECT_EQ(sampler::planned_overlap(GuidanceMode::Self, 0.3, 5, 0.1, 24, 0).prefix, 3);
  EXPECT_EQ(sampler::planned_overlap(GuidanceMode::Self, 0.8, 5, 0.1, 24, 0).prefix, 8);
  EXPECT_EQ(sampler::planned_overlap(GuidanceMode::Self, 0.8, 5, 0.1, 24, 1).prefix, 1);
  EXPECT_EQ(sampler::planned_overlap(GuidanceMode::Self, 0.8, 5, 0.1, 24, 0).executed, 5);
  EXPECT_EQ(sampler::planned_overlap(GuidanceMode::Self, 0.8, 20, 0.1, 24, 0).prefix, 4);  // s + d <= p
  // RTC: d = ceil, 1 <= d <= s.
  EXPECT_EQ(sampler::planned_overlap(GuidanceMode::Rtc, 0.25, 5, 0.1, 24, 0).prefix, 3);
  EXPECT_EQ(sampler::planned_overlap(GuidanceMode::Rtc, 0.8, 2, 0.1, 24, 0).prefix, 2);
  EXPECT_EQ(sampler::planned_overlap(GuidanceMode::Rtc, 0.0, 2, 0.1, 24, 0).prefix, 1);
  EXPECT_EQ(sampler::planned_overlap(GuidanceMode::None, 0.8, 5, 0.1, 24, 0).prefix, 0);
}

TEST(PlannedGuidance, TheEngineGuidesByTheExpectedLatencyAndStartsAtTExec) {
  auto settings = inference::InferenceSettings::from_config(config::Config::defaults());
  settings.guidance = sampler::GuidanceMode::Self;
  settings.guidance_max_prefix = 0;
  settings.plan_ahead = true;
  const auto spec = settings.spec();
  model::HoverModel hover(spec, settings.yaw);
  time::SimClock clock;
  inference::InferenceEngine engine(settings, hover, clock);
  std::mt19937_64 rng(3);
  inference::ChunkMemory memory(settings.latency);
  for (double latency : {0.3, 0.55}) memory.on_latency(latency);  // the reports measured so far
  inference::Job job;
  job.obs.t_obs_ns = 10'000'000'000;
  job.obs.state.position = Vec3(0, 0, 1.5);
  job.obs.state.velocity = Vec3(1, 0, 0);
  memory.fill(job);
  const double expected = memory.expected_latency_s();
  EXPECT_NEAR(expected, 0.3 + 0.95 * 0.25 + settings.latency.margin_s, 1e-12);
  auto r1 = std::get<inference::ChunkResult>(engine.run(job, rng));
  EXPECT_EQ(r1.t_exec_ns, job.obs.t_obs_ns + std::llround(expected * 1e9));
  EXPECT_EQ(r1.guided_prefix, 0);  // nothing before it
  memory.commit(r1);
  // 0.5 s later: guided by the previous chunk over floor(expected / t_data) rows.
  job.obs.t_obs_ns += 500'000'000;
  memory.fill(job);
  auto r2 = std::get<inference::ChunkResult>(engine.run(job, rng));
  EXPECT_EQ(r2.guidance, sampler::GuidanceMode::Self);
  EXPECT_EQ(r2.guided_prefix, static_cast<int>(std::floor(expected / spec.t_data)));
  EXPECT_EQ(r2.t_exec_ns - r1.t_exec_ns, 500'000'000);
  for (int k = 0; k < r2.guided_prefix; ++k)
    EXPECT_LT((r2.actions.row(k) - r1.actions.row(k + 5)).norm(), 1e-9) << "row " << k;
  // And it starts where the first one is then (the tracker's committed reference there).
  const auto at =
      trajectory::decode_sent({model::rows_of(r1.actions), r1.t_exec_ns, r1.start}, spec, settings.yaw).sample(0.5);
  EXPECT_LT((r2.start.p - at.kin.p).norm(), 1e-12);
}

// A chunk the tracker refused is not chained onto (the vehicle never flew it: chaining on it
// started every later chunk away from the vehicle): the next one chains onto the newest earlier
// chunk not refused — what the tracker flies — and with none it starts from the observed state
// carried over the latency, unguided, as a first chunk does.
TEST(PlannedGuidance, AfterARefusalTheNextChunkChainsOntoWhatTheVehicleFlies) {
  auto settings = inference::InferenceSettings::from_config(config::Config::defaults());
  settings.plan_ahead = true;
  settings.latency.fixed_s = 0.3;
  const auto spec = settings.spec();
  model::HoverModel hover(spec, settings.yaw);
  time::SimClock clock;
  inference::InferenceEngine engine(settings, hover, clock);
  std::mt19937_64 rng(4);
  inference::ChunkMemory memory(settings.latency);
  inference::Job job;
  job.obs.t_obs_ns = 20'000'000'000;
  job.obs.state.position = Vec3(0, 0, 1.5);
  job.obs.state.velocity = Vec3(1, 0, 0);
  auto next = [&](uint64_t sequence, Vec3 p, Vec3 v) {
    job.obs.state.position = p, job.obs.state.velocity = v;
    memory.fill(job);
    auto r = std::get<inference::ChunkResult>(engine.run(job, rng));
    r.sequence = sequence;
    memory.commit(r);
    job.obs.t_obs_ns += 500'000'000;
    return r;
  };
  const auto r1 = next(1, Vec3(0, 0, 1.5), Vec3(1, 0, 0));
  const auto r2 = next(2, Vec3(2, 1, 1.5), Vec3(0, 0.5, 0));  // the vehicle elsewhere than r1's plan
  using Id = inference::ChunkMemory::ChunkId;
  auto id = [](const inference::ChunkResult& r) { return Id{r.sequence, r.t_obs_ns, r.t_exec_ns}; };
  auto chained_onto = [&](const inference::ChunkResult& r) {
    memory.fill(job);
    return job.previous_sent.has_value() && job.previous_sent->t_exec_ns == r.t_exec_ns && job.previous &&
           (*job.previous - r.actions).norm() < 1e-12;
  };
  EXPECT_TRUE(chained_onto(r2));
  // Reports of chunks we did not send - a stranger's with our sequence number, another
  // vehicle's misrouted one - are not ours: they change nothing and are no latency measurement.
  EXPECT_FALSE(memory.sent(Id{2, r2.t_obs_ns + 1, r2.t_exec_ns}));
  EXPECT_FALSE(memory.on_report(Id{2, r2.t_obs_ns + 1, r2.t_exec_ns}, false));
  EXPECT_FALSE(memory.on_report(Id{2, r2.t_obs_ns, r2.t_exec_ns + 1}, false));
  EXPECT_FALSE(memory.on_report(Id{99, r2.t_obs_ns, r2.t_exec_ns}, false));
  EXPECT_TRUE(memory.sent(id(r2)));
  EXPECT_TRUE(chained_onto(r2));
  EXPECT_FALSE(memory.on_report(id(r1), true));  // an acceptance of an older chunk changes nothing
  EXPECT_TRUE(chained_onto(r2));
  EXPECT_TRUE(memory.on_report(id(r2), false));  // r2 refused: back onto r1
  EXPECT_TRUE(chained_onto(r1));
  EXPECT_FALSE(memory.on_report(id(r1), false));  // r1 was accepted: this refusal is a replay's
  EXPECT_TRUE(chained_onto(r1));
  EXPECT_TRUE(memory.on_report(id(r2), true));  // r2 flown after all (the refusal was a copy's)
  EXPECT_TRUE(chained_onto(r2));
  const auto r3 = next(3, Vec3(2, 1, 1.5), Vec3(0, 0.5, 0));
  EXPECT_TRUE(memory.on_report(id(r3), false));  // refused, and r2 before it accepted: onto r2
  EXPECT_TRUE(chained_onto(r2));
  EXPECT_FALSE(memory.on_report(id(r2), false));  // a replay of r2 changes nothing
  EXPECT_FALSE(memory.on_report(id(r3), false));  // not what the next one starts from: nothing changes
  EXPECT_TRUE(chained_onto(r2));

  // Nothing the vehicle flies: the next one starts from the observed state, unguided.
  inference::ChunkMemory fresh(settings.latency);
  auto r4 = r3;
  r4.sequence = 4;
  fresh.commit(r4);
  EXPECT_TRUE(fresh.on_report(id(r4), false));
  fresh.fill(job);
  EXPECT_FALSE(job.previous_sent.has_value());
  EXPECT_FALSE(job.previous.has_value());
  job.obs.state.position = Vec3(2, 1, 1.5), job.obs.state.velocity = Vec3(0, 0.5, 0);
  const auto r5 = std::get<inference::ChunkResult>(engine.run(job, rng));
  EXPECT_EQ(r5.guided_prefix, 0);
  EXPECT_EQ(r5.t_exec_ns, job.obs.t_obs_ns + 300'000'000);
  EXPECT_LT((r5.start.p - (Vec3(2, 1, 1.5) + 0.3 * Vec3(0, 0.5, 0))).norm(), 1e-9);
  // The channel numbers what it commits, so its reports match.
  inference::VehicleChannel channel({0, "drone0"}, settings);
  const uint64_t first = channel.commit(r1);
  EXPECT_TRUE(channel.sent(Id{first, r1.t_obs_ns, r1.t_exec_ns}));
  EXPECT_TRUE(channel.on_report(Id{first, r1.t_obs_ns, r1.t_exec_ns}, false));
}

}  // namespace
