// The fault matrix's own logic: every hostile chunk it sends is refused by the tracker's
// library for the reason the matrix expects (no processes: the same hand-off the process runs),
// and the judge catches each kind of miss in a flight record.
#include <gtest/gtest.h>

#include "aeroact/config/config.hpp"
#include "aeroact/faults/hostile.hpp"
#include "aeroact/faults/matrix.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/tracker/node.hpp"
#include "aeroact/trajectory/execution.hpp"
#include "aeroact/trajectory/settings.hpp"

namespace {

using namespace aeroact;

TEST(FaultHostile, EveryHostileChunkIsRefusedForTheExpectedReason) {
  const auto cfg = config::Config::defaults();
  const auto traj = trajectory::TrajectorySettings::from_config(cfg);
  const auto settings = tracker::HandoffSettings::from_config(cfg);
  const double now = 100.0;
  const int64_t now_ns = time::from_seconds(now);
  const faults::VehicleView vehicle{trajectory::Vec3(1, 2, 1.2), trajectory::Vec3::Zero(), 0.3};
  // A real planned chunk, as the service sends it: hovering where the vehicle is, executing in
  // 0.1 s from an observation 0.7 s ago.
  aeroact_msgs::msg::ActionChunk real;
  {
    const trajectory::Anchor start{0, vehicle.p, trajectory::Vec3::Zero(), trajectory::Vec3::Zero(), vehicle.yaw};
    const auto rows = trajectory::actions_to_rows(trajectory::encode_chunk(
        [&](double) {
          trajectory::TrajectoryPoint q;
          q.p = vehicle.p;
          q.yaw = vehicle.yaw;
          return q;
        },
        start, traj.spec, traj.yaw));
    std::copy(rows.begin(), rows.end(), real.actions().begin());
    real.sequence_number(7);
    real.t_obs(time::from_ns(now_ns - time::from_seconds(0.7)));
    real.t_exec(time::from_ns(now_ns + time::from_seconds(0.1)));
    real.anchor().position().x(vehicle.p.x()), real.anchor().position().y(vehicle.p.y()),
        real.anchor().position().z(vehicle.p.z());
    real.anchor().yaw(vehicle.yaw);
    real.state().orientation().w(std::cos(vehicle.yaw / 2)), real.state().orientation().z(std::sin(vehicle.yaw / 2));
    real.t_data(0.1f), real.segment_duration(2.0f);
  }
  for (const auto kind : faults::all_hostile_kinds()) {
    tracker::TrajectoryManager m(settings);
    m.hold(now - 1, vehicle.p, vehicle.yaw);
    const auto ok = m.accept(now, tracker::chunk_input(real));
    ASSERT_TRUE(ok.accepted) << ok.reason;
    // The replay arrives after its original's execution time.
    const double at = kind == faults::HostileKind::Replay ? now + 0.3 : now + 0.01;
    const auto chunk = faults::hostile_chunk(kind, vehicle, time::from_seconds(at), 1000 + static_cast<int>(kind),
                                             traj.spec, traj.yaw, real);
    std::string reason = tracker::malformed_chunk(chunk);
    if (reason.empty()) {
      const auto v = m.accept(at, tracker::chunk_input(chunk));
      EXPECT_FALSE(v.accepted) << faults::to_string(kind);
      reason = v.reason;
    }
    EXPECT_TRUE(faults::matches(reason, faults::expected_refusal(kind)))
        << faults::to_string(kind) << ": " << reason << " (expected " << faults::expected_refusal(kind) << ")";
  }
  EXPECT_THROW(
      faults::hostile_chunk(faults::HostileKind::Replay, vehicle, now_ns, 1, traj.spec, traj.yaw, std::nullopt),
      std::invalid_argument);
}

faults::FlightRecord good_flight() {
  faults::FlightRecord r;
  r.started = true;
  r.fault_t = 4.0;
  r.episode_end_t = 12.0;
  r.modes = {{0.0, "policy", "hover", "operator start_mission"},
             {4.9, "hold", "policy", "offboard: no heartbeat for 1.0 s"},
             {7.0, "land", "hold", "operator land"},
             {10.0, "disarmed", "land", "landed"}};
  r.on_ground = true;
  r.fc_state = "disarmed";
  r.final_mode = "disarmed";
  return r;
}

TEST(FaultJudge, PassesTheExpectedFlightAndNamesEachMiss) {
  const auto matrix = faults::default_matrix();
  const auto* c = faults::find_case(matrix, "inference_killed");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(faults::judge(*c, good_flight()).empty());

  auto late = good_flight();
  late.modes[1].t = 5.5;  // 1.5 s after the fault, the limit is 1.15 s
  auto miss = faults::judge(*c, late);
  ASSERT_EQ(miss.size(), 1u);
  EXPECT_NE(miss[0].find("1.50 s after the fault"), std::string::npos) << miss[0];

  auto wrong_reason = good_flight();
  wrong_reason.modes[1].reason = "tracker command: none for 0.1 s";
  miss = faults::judge(*c, wrong_reason);
  ASSERT_EQ(miss.size(), 1u);
  EXPECT_NE(miss[0].find("failsafe reason"), std::string::npos);

  auto no_hold = good_flight();
  no_hold.modes.erase(no_hold.modes.begin() + 1);
  no_hold.modes[1] = {7.0, "land", "policy", "operator land"};
  miss = faults::judge(*c, no_hold);
  EXPECT_GE(miss.size(), 2u);  // the mode sequence and the missing failsafe

  auto crashed = good_flight();
  crashed.collided = true;
  crashed.collision_with = "ground";
  crashed.fc_state = "armed";
  miss = faults::judge(*c, crashed);
  EXPECT_EQ(miss.size(), 2u);  // the collision and the final state

  // A failsafe where none may be; a refusal that was accepted.
  const auto* hostile = faults::find_case(matrix, "hostile_chunks");
  ASSERT_NE(hostile, nullptr);
  auto r = good_flight();
  r.refusals.push_back({"chunk: floor", "below the floor clearance", true, true, "accepted"});
  miss = faults::judge(*hostile, r);
  ASSERT_EQ(miss.size(), 3u);  // the hold mode, the failsafe, the accepted chunk
  EXPECT_NE(miss[2].find("ACCEPTED"), std::string::npos);
  r = faults::FlightRecord{};
  r.error = "arming was never accepted";
  miss = faults::judge(*hostile, r);
  ASSERT_EQ(miss.size(), 1u);
  EXPECT_NE(miss[0].find("arming was never accepted"), std::string::npos);
}

}  // namespace
