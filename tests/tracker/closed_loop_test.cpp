// The tracker flying the simulator: OM-MPC and the SE(3) baseline converge from an offset and
// follow references; chunks delivered with latency are followed when compensated.
#include <gtest/gtest.h>

#include <iostream>

#include "aeroact/config/config.hpp"
#include "aeroact/sim/tracking_run.hpp"

namespace {

using namespace aeroact;

TEST(TrackerClosedLoop, ConvergesFromAnOffsetAndFollowsReferences) {
  const auto cfg = config::Config::defaults();
  const auto sim_settings = sim::SimSettings::from_config(cfg);
  for (auto controller : {tracker::TrackerSettings::Controller::OmMpc, tracker::TrackerSettings::Controller::Se3}) {
    auto settings = tracker::TrackerSettings::from_config(cfg);
    settings.controller = controller;
    const char* name = controller == tracker::TrackerSettings::Controller::OmMpc ? "om_mpc" : "se3";
    for (const auto& path : {sim::hover_case(6), sim::circle_case(2.0), sim::figure8_case(2.0)}) {
      const auto r = sim::run_tracking(sim_settings, settings, path, {0.0, 0.0, true}, Eigen::Vector3d(0.5, -0.4, 0.3));
      EXPECT_FALSE(r.collided) << name << " " << path.name;
      EXPECT_LT(r.rmse, 0.15) << name << " " << path.name;
      if (controller == tracker::TrackerSettings::Controller::OmMpc) {
        EXPECT_LT(r.fallbacks, 20u) << path.name << ": the MPC should converge";
      }
    }
  }
}

TEST(TrackerClosedLoop, FollowsChunksDeliveredLateWhenCompensated) {
  const auto cfg = config::Config::defaults();
  const auto sim_settings = sim::SimSettings::from_config(cfg);
  const auto settings = tracker::TrackerSettings::from_config(cfg);
  const auto with = sim::run_tracking(sim_settings, settings, sim::figure8_case(2.0), {0.5, 0.2, true});
  EXPECT_FALSE(with.collided);
  EXPECT_EQ(with.refused, 0) << with.first_refusal;
  EXPECT_LT(with.rmse, 0.5);
  // Executed from arrival instead of from t_obs, the same chunks put the vehicle far off the path.
  const auto without = sim::run_tracking(sim_settings, settings, sim::figure8_case(2.0), {0.5, 0.2, false});
  EXPECT_GT(without.rmse, 3 * with.rmse);
  // 0.8 s late (the paper's latency), with a policy that re-states the path: planned from where
  // the vehicle will be and switched to at t_exec, the chunks keep the vehicle on it, with
  // switches continuous in p, v and a (the first one, after the hold, blends: excluded by the
  // accel-jump figure, which is the reference's own jump at the switch); executed from arrival
  // they do not.
  sim::Delivery late{0.5, 0.8, true};
  late.correct_offset = false;
  late.plan_ahead = true;
  const auto late_with = sim::run_tracking(sim_settings, settings, sim::figure8_case(2.0), late);
  late.compensate = false;
  const auto late_without = sim::run_tracking(sim_settings, settings, sim::figure8_case(2.0), late);
  EXPECT_FALSE(late_with.collided);
  EXPECT_EQ(late_with.refused, 0) << late_with.first_refusal;
  EXPECT_LT(late_with.rmse, 0.6);
  EXPECT_LT(late_with.peak_accel_jump, 1e-6);
  EXPECT_GT(late_without.rmse, 3 * late_with.rmse);
  // On time (0.2 s) the planned chunks track as well as the observation-anchored ones.
  sim::Delivery planned{0.5, 0.2, true};
  planned.plan_ahead = true;
  const auto on_time = sim::run_tracking(sim_settings, settings, sim::figure8_case(2.0), planned);
  EXPECT_LT(on_time.rmse, 1.5 * with.rmse + 0.02);
}

}  // namespace

namespace {

TEST(TrackerClosedLoop, TheOmMpcStaysStableWith20msOfCommandDelay) {
  const auto cfg = config::Config::defaults();
  const auto sim_settings = sim::SimSettings::from_config(cfg);
  auto settings = tracker::TrackerSettings::from_config(cfg);
  ASSERT_EQ(settings.controller, tracker::TrackerSettings::Controller::OmMpc);
  sim::Delivery direct{0.0, 0.0, true};  // the path itself as the reference: the controller alone
  const auto undelayed = sim::run_tracking(sim_settings, settings, sim::figure8_case(2.0), direct);
  direct.command_delay_s = 0.02;
  const auto delayed = sim::run_tracking(sim_settings, settings, sim::figure8_case(2.0), direct);
  EXPECT_FALSE(delayed.collided);
  EXPECT_LT(delayed.rmse, 0.15);
  // No limit cycle: the tilt stays within 5 degrees of what the reference demands (beyond the
  // undelayed flight's own excess) and the roll/pitch rates stay calm.
  EXPECT_LT(delayed.max_tilt_excess_deg, undelayed.max_tilt_excess_deg + 5) << undelayed.max_tilt_excess_deg;
  EXPECT_LT(delayed.rms_roll_pitch_rate, 2 * undelayed.rms_roll_pitch_rate + 0.1);
  // Without the delay model the same flight falls into the limit cycle (the test can fail).
  settings.delay.command_delay_s = 0;
  const auto unmodelled = sim::run_tracking(sim_settings, settings, sim::figure8_case(2.0), direct);
  EXPECT_GT(unmodelled.max_tilt_excess_deg, 30);
}

// The CI failure of the 100 ms / 10 % loss mission: the first chunk never reached the tracker,
// the second was planned on top of it (0.3 m ahead at 1 m/s) and reached a tracker holding at
// rest. Joined over the 0.2 s blend it asked for 11 m/s^2 and ~190 m/s^3; the vehicle, tilting
// at its rate limit, overshot to 70 degrees and the safety monitor killed it.
TEST(TrackerClosedLoop, AChunkPlannedOnOneThatNeverArrivedIsJoinedWithinTheVehiclesLimits) {
  const auto cfg = config::Config::defaults();
  const auto sim_settings = sim::SimSettings::from_config(cfg);
  auto settings = tracker::TrackerSettings::from_config(cfg);
  sim::Delivery lost{0.5, 0.8, true};
  lost.plan_ahead = true;
  lost.start_at_rest = true;
  lost.lose_first = 1;
  const auto path = sim::line_case(1.2);
  const auto r = sim::run_tracking(sim_settings, settings, path, lost);
  EXPECT_FALSE(r.collided);
  EXPECT_EQ(r.refused, 0) << r.first_refusal;
  EXPECT_LT(r.max_tilt_deg, 30) << "a start from rest to 1.2 m/s";
  EXPECT_LT(r.reference_rmse, 0.15) << "the reference is one the vehicle can follow";
  // With the blend limited only by the chunk limits (12 m/s^2; jerk unlimited), as it was, the
  // same flight tilts far beyond what it needs (the test can fail).
  settings.handoff.blend_max_accel = settings.handoff.limits.max_accel;
  settings.handoff.blend_max_jerk = 1e9;
  const auto unlimited = sim::run_tracking(sim_settings, settings, path, lost);
  EXPECT_GT(unlimited.max_tilt_deg, 45);
  std::cout << "first chunk lost: max tilt " << r.max_tilt_deg << " deg, reference RMSE " << r.reference_rmse
            << " m; with the blend as it was: " << unlimited.max_tilt_deg << " deg, " << unlimited.reference_rmse
            << " m\n";
}

}  // namespace
