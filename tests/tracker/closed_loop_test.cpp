// The tracker flying the simulator: OM-MPC and the SE(3) baseline converge from an offset and
// follow references; chunks delivered with latency are followed when compensated.
#include <gtest/gtest.h>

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
  // 0.8 s late (the paper's latency), with a policy that re-states the path: compensation keeps
  // the vehicle on it, executing from arrival does not.
  sim::Delivery late{0.5, 0.8, true};
  late.correct_offset = false;
  const auto late_with = sim::run_tracking(sim_settings, settings, sim::figure8_case(2.0), late);
  late.compensate = false;
  const auto late_without = sim::run_tracking(sim_settings, settings, sim::figure8_case(2.0), late);
  EXPECT_FALSE(late_with.collided);
  EXPECT_LT(late_with.rmse, 1.0);
  EXPECT_GT(late_without.rmse, 4 * late_with.rmse);
}

}  // namespace
