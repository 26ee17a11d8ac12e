// The safety monitor flying the simulator: the flight-mode cycle, refused transitions with their
// reasons, and each failsafe trigger firing within its configured time and taking its action.
#include <gtest/gtest.h>

#include <cmath>

#include "aeroact/config/config.hpp"
#include "aeroact/safety/monitor.hpp"
#include "aeroact/sim/simulator.hpp"
#include "aeroact/trajectory/so3.hpp"

namespace {

using namespace aeroact;
using safety::Mode;
using safety::OperatorRequest;

// Simulator and monitor at 100 Hz, in one process, as the processes would run in lockstep.
struct Rig {
  config::Config cfg = config::Config::defaults();
  sim::SimSettings sim_settings;
  std::unique_ptr<sim::Simulator> sim;
  std::unique_ptr<safety::SafetyMonitor> monitor;
  bool feed_mocap = true, feed_estimator = true, feed_heartbeat = true, estimator_lost = false;
  bool feed_imu = true;
  bool feed_estimator_state = false;  // the estimator's attitude (a stand-in: the true one)
  bool tracker = false;               // a stand-in tracker: hover commands on ground truth
  double tracker_thrust_override = -1;
  double reference_age = 0.1;
  double mocap_stamp_lag = 0;  // poses stamped this much earlier (a simulator behind real time)
  long commands_sent = 0, silent_steps = 0;

  explicit Rig(const std::vector<std::string>& sets = {}, bool airborne = false) {
    for (const auto& s : sets) cfg.set(s);
    sim_settings = sim::SimSettings::from_config(cfg);
    world::Episode e;
    e.scenario = "safety";
    e.duration_s = 1e9;
    e.airborne = airborne;
    e.start_position = Eigen::Vector3d(0, 0, airborne ? 1.2 : 0);
    world::SceneObject far;
    far.name = "far";
    far.shape.centre = Eigen::Vector3d(100, 0, 0.5);
    e.scene.objects.push_back(far);
    e.target = "far";
    sim = std::make_unique<sim::Simulator>(sim_settings, e);
    monitor = std::make_unique<safety::SafetyMonitor>(safety::SafetySettings::from_config(cfg));
  }
  double t() const { return sim->time(); }
  void run(double seconds) {
    const double end = t() + seconds;
    while (t() < end - 1e-9) tick();
  }
  // Runs until the predicate holds (or the time is up); returns the time it took.
  double until(const std::function<bool()>& done, double limit) {
    const double start = t();
    while (!done() && t() - start < limit) tick();
    return t() - start;
  }
  void tick() {
    const double now = t();
    for (const auto& m : sim->mocap().release(now))
      if (feed_mocap) monitor->on_mocap({m.capture_t - mocap_stamp_lag, m.position, m.orientation});
    for (const auto& m : sim->imu().release())
      if (feed_imu) monitor->on_imu(m.t, m.angular_velocity, m.specific_force);
    if (feed_estimator) monitor->on_estimator_status(now, estimator_lost);
    if (feed_estimator_state) monitor->on_estimator_state(now, sim->truth().q);
    if (feed_heartbeat) monitor->on_offboard_heartbeat(now);
    if (tracker) {
      monitor->on_tracker_status(now, reference_age);
      const double hover = sim_settings.vehicle.mass * sim_settings.gravity;
      // Level hover with a little damping of vertical speed (the tracker's job, roughly).
      safety::TrackerCommandInput c{hover - 0.3 * sim->truth().v.z(), -2.0 * sim->truth().w};
      if (tracker_thrust_override >= 0 || std::isnan(tracker_thrust_override))
        c.collective_thrust_n = tracker_thrust_override;
      monitor->on_tracker_command(now, c);
    }
    const auto out = monitor->step(now);
    if (out.command) {
      sim->command(out.command->collective_thrust_n, out.command->body_rates, out.command->arm);
      ++commands_sent;
    } else {
      ++silent_steps;
    }
    sim->advance_to(now + 0.01);
  }
  safety::OperatorResult op(OperatorRequest r, const std::string& text = "") {
    return monitor->on_operator(t(), r, text);
  }
  void fly_to_hover() {
    run(0.3);  // mocap view settles
    const auto armed = op(OperatorRequest::Arm);
    ASSERT_TRUE(armed.accepted) << armed.reason;
    run(0.2);
    ASSERT_TRUE(op(OperatorRequest::Takeoff).accepted);
    until([&] { return monitor->mode() == Mode::Hover; }, 10);
    ASSERT_EQ(monitor->mode(), Mode::Hover);
  }
  // With the stand-in tracker, into the policy for 1 s.
  void fly_to_policy() {
    tracker = true;
    ASSERT_NO_FATAL_FAILURE(fly_to_hover());
    ASSERT_TRUE(op(OperatorRequest::StartMission, "fly to the yellow foam mat").accepted);
    run(1.0);
    ASSERT_EQ(monitor->mode(), Mode::Policy) << monitor->reason();
  }
};

TEST(Safety, FullFlightCycleTakeoffHoverHoldLand) {
  Rig rig;
  rig.fly_to_hover();
  EXPECT_NEAR(rig.sim->truth().p.z(), 1.2 + rig.sim_settings.vehicle.ground_clearance, 0.1);
  rig.run(2.0);
  EXPECT_NEAR(rig.sim->truth().p.z(), 1.2 + rig.sim_settings.vehicle.ground_clearance, 0.05);
  EXPECT_LT(std::hypot(rig.sim->truth().p.x(), rig.sim->truth().p.y()), 0.05);
  EXPECT_TRUE(rig.op(OperatorRequest::Hold).accepted);
  EXPECT_EQ(rig.monitor->mode(), Mode::Hold);
  rig.run(1.0);
  EXPECT_TRUE(rig.op(OperatorRequest::Land).accepted);
  rig.run(1.0);
  EXPECT_NEAR(rig.sim->truth().v.z(), -0.4, 0.08) << "descent rate";
  rig.until([&] { return rig.monitor->mode() == Mode::Disarmed; }, 10);
  EXPECT_EQ(rig.monitor->mode(), Mode::Disarmed);
  EXPECT_EQ(rig.monitor->reason(), "landed");
  EXPECT_FALSE(rig.sim->events().collided);
  rig.run(0.1);
  EXPECT_EQ(rig.sim->fc().state(), sim::FlightController::State::Disarmed);
}

// Poses that reach the monitor 0.2 s after their stamps (a SITL simulator behind real time under
// load; a slow mocap link) must still let it see the touchdown: the landed check judges the last
// measured state, not one extrapolated 0.2 s (whose velocity noise never stays under 0.15 m/s).
TEST(Safety, LandsAndDisarmsOnPosesTwoTenthsOfASecondOld) {
  Rig rig;
  rig.fly_to_hover();
  // The lag grows as a simulator falling behind does (5 % here, so the stamps still advance).
  while (rig.mocap_stamp_lag < 0.2) {
    rig.mocap_stamp_lag += 0.05 * 0.01;
    rig.tick();
  }
  EXPECT_EQ(rig.monitor->mode(), Mode::Hover);
  EXPECT_TRUE(rig.op(OperatorRequest::Land).accepted);
  const double took = rig.until([&] { return rig.monitor->mode() == Mode::Disarmed; }, 15);
  EXPECT_EQ(rig.monitor->mode(), Mode::Disarmed) << rig.monitor->reason();
  EXPECT_EQ(rig.monitor->reason(), "landed");
  EXPECT_LT(took, 6.0);  // 1.2 m at 0.4 m/s, then landed_time_s
  EXPECT_FALSE(rig.sim->events().collided);
}

TEST(Safety, IllegalTransitionsAreRefusedWithAReason) {
  Rig rig;
  rig.run(0.3);
  auto r = rig.op(OperatorRequest::Takeoff);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("take-off needs armed"), std::string::npos) << r.reason;
  r = rig.op(OperatorRequest::StartMission, "fly to the yellow foam mat");
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("from hover or hold"), std::string::npos) << r.reason;
  EXPECT_FALSE(rig.op(OperatorRequest::Land).accepted);
  EXPECT_FALSE(rig.op(OperatorRequest::Reset).accepted);
  rig.estimator_lost = true;
  rig.run(0.05);
  r = rig.op(OperatorRequest::Arm);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("estimator"), std::string::npos) << r.reason;
  rig.estimator_lost = false;
  rig.run(0.05);
  rig.fly_to_hover();
  r = rig.op(OperatorRequest::Disarm);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("airborne"), std::string::npos) << r.reason;
  EXPECT_FALSE(rig.op(OperatorRequest::Arm).accepted);
  r = rig.op(OperatorRequest::StartMission, "");
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("no instruction"), std::string::npos);
  rig.feed_heartbeat = false;
  rig.run(1.2);
  r = rig.op(OperatorRequest::StartMission, "fly to the yellow foam mat");
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("heartbeat"), std::string::npos) << r.reason;
  EXPECT_EQ(rig.monitor->mode(), Mode::Hover);  // refusals change nothing
}

TEST(Safety, GeofenceBreachLandsWithinOneStep) {
  Rig rig({"safety.triggers.geofence.max=[0.5, 15.0, 4.0]"});
  rig.fly_to_hover();
  rig.sim->set_disturbance(Eigen::Vector3d(3.0, 0, 0), Eigen::Vector3d::Zero());  // wind pushes it out
  const double took = rig.until([&] { return rig.monitor->mode() == Mode::Land; }, 20);
  ASSERT_EQ(rig.monitor->mode(), Mode::Land);
  EXPECT_NE(rig.monitor->reason().find("geofence"), std::string::npos) << rig.monitor->reason();
  // It fired on the first step past the fence (the view lags the truth by the mocap latency).
  EXPECT_LT(rig.sim->truth().p.x() - 0.5, 0.03) << "fired late, after " << took << " s";
  EXPECT_GT(rig.sim->truth().p.x(), 0.49);
}

TEST(Safety, EstimatorSilenceLandsWithinItsTimeout) {
  Rig rig;
  rig.fly_to_hover();
  rig.feed_estimator = false;  // the estimator process died
  const double took = rig.until([&] { return rig.monitor->mode() == Mode::Land; }, 5);
  EXPECT_EQ(rig.monitor->mode(), Mode::Land);
  EXPECT_NEAR(took, 0.5, 0.02);
  EXPECT_NE(rig.monitor->reason().find("estimator: silent"), std::string::npos) << rig.monitor->reason();
  // The guard lands on its own mocap view all the same.
  rig.until([&] { return rig.monitor->mode() == Mode::Disarmed; }, 10);
  EXPECT_EQ(rig.monitor->mode(), Mode::Disarmed);
  EXPECT_FALSE(rig.sim->events().collided);
}

TEST(Safety, MocapLossHandsOverToTheFlightControllersFailsafe) {
  Rig rig;
  rig.fly_to_hover();
  rig.feed_mocap = false;
  const double took = rig.until([&] { return rig.monitor->mode() == Mode::Land; }, 5);
  EXPECT_NEAR(took, 0.3, 0.03);
  EXPECT_EQ(rig.monitor->last_action(), safety::Action::FcFailsafe);
  const long silent_before = rig.silent_steps;
  rig.run(0.5);
  EXPECT_EQ(rig.silent_steps - silent_before, 50) << "no commands while blind";
  EXPECT_EQ(rig.sim->fc().state(), sim::FlightController::State::Failsafe);  // the FC's own failsafe flies
  // Mocap returns: the guard takes over again and lands.
  rig.feed_mocap = true;
  rig.until([&] { return rig.monitor->mode() == Mode::Disarmed; }, 15);
  EXPECT_EQ(rig.monitor->mode(), Mode::Disarmed);
}

TEST(Safety, PolicyFailsafesHoldOnOffboardLossStaleReferenceAndBadCommands) {
  struct Case {
    std::string name;
    std::function<void(Rig&)> fault;
    double expected_s;
    std::string reason;
  };
  const std::vector<Case> cases = {
      {"offboard", [](Rig& r) { r.feed_heartbeat = false; }, 1.0, "offboard: no heartbeat"},
      {"reference", [](Rig& r) { r.reference_age = 2.5; }, 0.0, "reference: executing a chunk"},
      {"tracker silent", [](Rig& r) { r.tracker = false; }, 0.1, "tracker command: none"},
      {"tracker NaN", [](Rig& r) { r.tracker_thrust_override = NAN; }, 0.0, "tracker command: invalid"},
      {"tracker thrust", [](Rig& r) { r.tracker_thrust_override = 1000; }, 0.0, "tracker command: invalid"},
  };
  for (const auto& c : cases) {
    Rig rig;
    rig.tracker = true;
    rig.fly_to_hover();
    ASSERT_TRUE(rig.op(OperatorRequest::StartMission, "fly to the yellow foam mat").accepted) << c.name;
    EXPECT_EQ(rig.monitor->instruction(), "fly to the yellow foam mat");
    rig.run(1.0);
    ASSERT_EQ(rig.monitor->mode(), Mode::Policy) << c.name << ": " << rig.monitor->reason();
    c.fault(rig);
    const double took = rig.until([&] { return rig.monitor->mode() != Mode::Policy; }, 5);
    EXPECT_EQ(rig.monitor->mode(), Mode::Hold) << c.name;
    EXPECT_NEAR(took, c.expected_s, 0.025) << c.name;
    EXPECT_NE(rig.monitor->reason().find(c.reason), std::string::npos) << c.name << ": " << rig.monitor->reason();
    // Holding, the guard flies: the vehicle stays up.
    rig.run(2.0);
    EXPECT_GT(rig.sim->truth().p.z(), 0.9) << c.name;
    EXPECT_FALSE(rig.sim->events().collided) << c.name;
  }
}

// The host froze 0.15 s (every process with it: a loaded SITL laptop). Afterwards the monitor's
// step runs before the tracker's next command arrives: that is no tracker silence (the tracker
// could not run either), and the mission goes on. The CI once saw "policy -> hold: tracker
// command: none for 0.105 s" from exactly this.
TEST(Safety, AHostFreezeIsNoSilenceOfItsInputs) {
  Rig rig;
  ASSERT_NO_FATAL_FAILURE(rig.fly_to_policy());
  EXPECT_EQ(rig.monitor->stalls(), 0u);
  rig.sim->advance_to(rig.t() + 0.15);  // frozen: no step, nothing heard (the poses queue up)
  rig.tracker = false;                  // the first step after it comes before the tracker's command
  rig.tick();
  EXPECT_EQ(rig.monitor->mode(), Mode::Policy) << rig.monitor->reason();
  EXPECT_EQ(rig.monitor->stalls(), 1u);
  EXPECT_NEAR(rig.monitor->last_stall_s(), 0.16, 1e-6);
  rig.tracker = true;
  rig.run(1.0);
  EXPECT_EQ(rig.monitor->mode(), Mode::Policy) << rig.monitor->reason();
  // A tracker that is really gone is still caught, after 0.1 s of awake silence.
  rig.sim->advance_to(rig.t() + 0.08);
  rig.tracker = false;
  const double took = rig.until([&] { return rig.monitor->mode() != Mode::Policy; }, 5);
  EXPECT_EQ(rig.monitor->mode(), Mode::Hold);
  EXPECT_NEAR(took, 0.1, 0.025);
  EXPECT_NE(rig.monitor->reason().find("tracker command: none"), std::string::npos) << rig.monitor->reason();
}

// At most two timeouts of frozen time are forgiven: frozen 0.3 s (the tracker command's timeout
// is 0.1 s), the first step after it holds.
TEST(Safety, AFreezeLongerThanTwoTimeoutsIsNotForgiven) {
  Rig rig;
  ASSERT_NO_FATAL_FAILURE(rig.fly_to_policy());
  rig.sim->advance_to(rig.t() + 0.3);
  rig.tracker = false;
  rig.tick();
  EXPECT_EQ(rig.monitor->mode(), Mode::Hold);
  EXPECT_NE(rig.monitor->reason().find("tracker command: none"), std::string::npos) << rig.monitor->reason();
}

// Part of the host froze: the tracker's CPU ran nothing for 0.14 s while the monitor stepped on
// (the CI's 0.114 s). The node's CPU witness reports it each step; that is no silence of the
// tracker, and the mission goes on. Without the report the same silence holds at 0.1 s.
TEST(Safety, ACpuFreezeThatStoppedTheTrackerIsNoSilenceOfIt) {
  for (const bool reported : {true, false}) {
    Rig rig;
    ASSERT_NO_FATAL_FAILURE(rig.fly_to_policy());
    rig.tracker = false;
    const double from = rig.t();
    rig.until(
        [&] {
          if (reported) rig.monitor->on_cpu_freeze(from, rig.t());
          return rig.t() - from >= 0.14 - 1e-9 || rig.monitor->mode() != Mode::Policy;
        },
        1);
    rig.tracker = true;
    rig.run(1.0);
    if (reported) {
      EXPECT_EQ(rig.monitor->mode(), Mode::Policy) << rig.monitor->reason();
      EXPECT_EQ(rig.monitor->cpu_freezes(), 1u);
      EXPECT_EQ(rig.monitor->stalls(), 0u);
    } else {
      EXPECT_EQ(rig.monitor->mode(), Mode::Hold);
      EXPECT_NE(rig.monitor->reason().find("tracker command: none"), std::string::npos) << rig.monitor->reason();
    }
  }
}

// A freeze forgives at most two timeouts, as the monitor's own stalls: a tracker that died on a
// CPU that then stays frozen is caught 0.3 s after its last command. And a stall of the monitor's
// own inside a CPU freeze is the same frozen time, not twice it.
TEST(Safety, ACpuFreezeForgivesAtMostTwoTimeoutsAndOverlapsCountOnce) {
  Rig rig;
  ASSERT_NO_FATAL_FAILURE(rig.fly_to_policy());
  rig.tracker = false;
  double from = rig.t();
  double took = rig.until(
      [&] {
        rig.monitor->on_cpu_freeze(from, rig.t());
        return rig.monitor->mode() != Mode::Policy;
      },
      2);
  EXPECT_EQ(rig.monitor->mode(), Mode::Hold);
  EXPECT_NEAR(took, 0.3, 0.025);

  Rig overlap;
  ASSERT_NO_FATAL_FAILURE(overlap.fly_to_policy());
  // Our own step 0.1 s late, inside a CPU freeze of the same 0.1 s: 0.1 s frozen in all.
  from = overlap.t();
  overlap.tracker = false;
  overlap.sim->advance_to(from + 0.1);
  overlap.monitor->on_cpu_freeze(from, overlap.t());
  overlap.tick();
  EXPECT_EQ(overlap.monitor->stalls(), 1u);
  EXPECT_EQ(overlap.monitor->mode(), Mode::Policy) << overlap.monitor->reason();
  // Silent since `from`, 0.1 s of it frozen: held when the awake silence passes 0.1 s, at 0.2 s
  // (counted twice, the frozen 0.2 s would put it at 0.3 s).
  took = overlap.until([&] { return overlap.monitor->mode() != Mode::Policy; }, 2);
  EXPECT_EQ(overlap.monitor->mode(), Mode::Hold);
  EXPECT_NEAR(overlap.t() - from, 0.2, 0.025);
}

// A monitor whose every step is late (a starved loop, 60 ms apart) would never see the tracker's
// silence if all frozen time were left out: at most two timeouts of it are, so a dead tracker is
// caught within three times the timeout.
TEST(Safety, AChronicallyLateMonitorStillCatchesADeadTrackerInThreeTimeouts) {
  EXPECT_THROW(safety::SafetySettings::from_config([] {
                 auto c = config::Config::defaults();
                 c.set("safety.stall_after_s=0.001");
                 return c;
               }()),
               config::ConfigError);
  Rig rig;
  ASSERT_NO_FATAL_FAILURE(rig.fly_to_policy());
  rig.tracker = false;
  const double start = rig.t();
  while (rig.monitor->mode() == Mode::Policy && rig.t() - start < 2) {
    rig.sim->advance_to(rig.t() + 0.05);
    rig.tick();  // + 0.01: a step every 60 ms
  }
  EXPECT_EQ(rig.monitor->mode(), Mode::Hold);
  EXPECT_LE(rig.t() - start, 0.3 + 0.06 + 1e-9);
  EXPECT_GT(rig.t() - start, 0.2);
  EXPECT_GE(rig.monitor->stalls(), 2u);
}

TEST(Safety, SevereAttitudeKillsAndResetNeedsTheGround) {
  Rig rig;
  rig.fly_to_hover();
  rig.sim->mutable_truth().q = Eigen::Quaterniond(Eigen::AngleAxisd(1.4, Eigen::Vector3d::UnitX()));  // 80 deg
  const double took = rig.until([&] { return rig.monitor->mode() == Mode::Killed; }, 2);
  EXPECT_EQ(rig.monitor->mode(), Mode::Killed);
  // The view's gate takes the jump for an outlier for 5 frames, then believes it: ~50 ms.
  EXPECT_LT(took, 0.08);
  EXPECT_NE(rig.monitor->reason().find("attitude"), std::string::npos);
  rig.run(0.05);
  EXPECT_EQ(rig.sim->fc().state(), sim::FlightController::State::Disarmed);
  EXPECT_FALSE(rig.op(OperatorRequest::Reset).accepted);  // still falling
  rig.until([&] { return rig.sim->events().on_ground || rig.sim->events().collided; }, 5);
  rig.run(0.2);
  EXPECT_TRUE(rig.op(OperatorRequest::Reset).accepted);
  EXPECT_EQ(rig.monitor->mode(), Mode::Disarmed);
}

TEST(Safety, TriggersNeverStepDownAnAction) {
  Rig rig;
  rig.tracker = true;
  rig.fly_to_hover();
  ASSERT_TRUE(rig.op(OperatorRequest::Land).accepted);
  rig.feed_heartbeat = false;  // would be a hold in policy; landing must go on
  rig.run(1.5);
  EXPECT_EQ(rig.monitor->mode(), Mode::Land);
}

TEST(Safety, StartsInHoverForAirborneSitlEpisodes) {
  Rig rig({"safety.initial_mode=hover"}, /*airborne=*/true);
  rig.run(0.5);
  EXPECT_EQ(rig.monitor->mode(), Mode::Hover) << rig.monitor->reason();
  rig.run(2.0);
  EXPECT_NEAR(rig.sim->truth().p.z(), 1.2, 0.1);
}

}  // namespace

// A monitor restarted in the air (its process died mid-flight; the launcher or systemd started a
// new one) starts disarmed. It sends nothing until a pose says where the vehicle is - a disarm
// then would drop a vehicle the FC's failsafe is still carrying - and holds where it is.
TEST(Safety, AMonitorRestartedInTheAirHoldsInsteadOfDisarming) {
  Rig rig({}, /*airborne=*/true);
  ASSERT_EQ(rig.monitor->mode(), Mode::Disarmed);
  rig.feed_mocap = false;
  rig.run(0.2);
  EXPECT_EQ(rig.commands_sent, 0) << "nothing before a pose";
  EXPECT_EQ(rig.monitor->mode(), Mode::Disarmed);
  rig.feed_mocap = true;
  rig.run(0.3);
  EXPECT_EQ(rig.monitor->mode(), Mode::Hold) << rig.monitor->reason();
  EXPECT_NE(rig.monitor->reason().find("started with the vehicle airborne"), std::string::npos)
      << rig.monitor->reason();
  rig.run(3.0);
  EXPECT_GT(rig.sim->truth().p.z(), 0.9) << "held in the air";
  EXPECT_FALSE(rig.sim->events().collided);
  // On the ground the same start is an ordinary disarmed one, sending disarms.
  Rig ground;
  ground.run(0.3);
  EXPECT_EQ(ground.monitor->mode(), Mode::Disarmed);
  EXPECT_GT(ground.commands_sent, 20);
  EXPECT_TRUE(ground.op(OperatorRequest::Arm).accepted);
}

TEST(Safety, ForwardingOnReceiptSendsTheTrackersCommandOnceAndOnlyInPolicy) {
  Rig rig;
  rig.monitor->set_forward_on_receipt(true);
  const safety::TrackerCommandInput cmd{3.0, Eigen::Vector3d(0.1, -0.2, 0.3)};
  // Not in policy: nothing to forward, whatever the tracker says.
  rig.monitor->on_tracker_command(rig.t(), cmd);
  EXPECT_FALSE(rig.monitor->command_to_forward().has_value());
  rig.tracker = true;
  rig.fly_to_hover();
  ASSERT_TRUE(rig.op(OperatorRequest::StartMission, "fly to the yellow foam mat").accepted);
  rig.run(0.5);
  ASSERT_EQ(rig.monitor->mode(), Mode::Policy) << rig.monitor->reason();
  rig.monitor->on_tracker_command(rig.t(), cmd);
  const auto f = rig.monitor->command_to_forward();
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->collective_thrust_n, 3.0);
  EXPECT_EQ(f->body_rates, cmd.body_rates);
  EXPECT_TRUE(f->from_tracker);
  // The loop adds no copy of it (the Rig's tick forwards nothing, so the vehicle gets none: the
  // step is silent while the command is fresh).
  const long silent = rig.silent_steps;
  EXPECT_FALSE(rig.monitor->step(rig.t()).command.has_value());
  EXPECT_EQ(rig.silent_steps, silent);
  // An invalid command is not forwarded (and the trigger holds, as without forwarding).
  rig.monitor->on_tracker_command(rig.t(), {NAN, Eigen::Vector3d::Zero()});
  EXPECT_FALSE(rig.monitor->command_to_forward().has_value());
}

namespace {

// A mocap gap while the vehicle rolls fast: the monitor's own view would extrapolate that rate
// to a tilt it never had (a healthy vehicle was once killed for "tilt 74 deg" at a true 13 deg).
// Judged on measurements only, the gap hands over to the FC's failsafe and nothing is killed.
TEST(Safety, AMocapGapNeverKillsOnAnExtrapolatedAttitude) {
  for (bool estimator_attitude : {false, true}) {
    Rig rig;
    rig.tracker = true;
    rig.feed_estimator_state = estimator_attitude;
    rig.fly_to_hover();
    ASSERT_TRUE(rig.op(OperatorRequest::StartMission, "fly to the yellow foam mat").accepted);
    rig.run(0.5);
    // A fast roll for 60 ms (the view learns the rate from the poses), then mocap goes away.
    for (int i = 0; i < 6; ++i) {
      rig.sim->mutable_truth().w = Eigen::Vector3d(5.0, 0, 0);
      rig.tick();
    }
    rig.feed_mocap = false;
    double worst_true_tilt = 0;
    for (int i = 0; i < 100; ++i) {  // 1 s of gap
      rig.tick();
      worst_true_tilt =
          std::max(worst_true_tilt, trajectory::so3::tilt(rig.sim->truth().q.toRotationMatrix()) * 180 / M_PI);
    }
    EXPECT_LT(worst_true_tilt, 60) << "the vehicle itself stayed upright";
    EXPECT_NE(rig.monitor->mode(), Mode::Killed) << estimator_attitude << ": " << rig.monitor->reason();
    EXPECT_EQ(rig.monitor->last_action(), safety::Action::FcFailsafe) << rig.monitor->reason();
    // Mocap back: a normal landing.
    rig.feed_mocap = true;
    rig.until([&] { return rig.monitor->mode() == Mode::Disarmed; }, 15);
    EXPECT_EQ(rig.monitor->mode(), Mode::Disarmed) << rig.monitor->reason();
  }
  // A real flip during a gap still kills: the estimator's IMU attitude says so.
  Rig rig;
  rig.fly_to_hover();
  rig.feed_mocap = false;
  rig.feed_estimator_state = true;
  rig.run(0.02);
  rig.sim->mutable_truth().q = Eigen::Quaterniond(Eigen::AngleAxisd(1.4, Eigen::Vector3d::UnitX()));
  rig.run(0.05);
  EXPECT_EQ(rig.monitor->mode(), Mode::Killed) << rig.monitor->reason();
  EXPECT_NE(rig.monitor->reason().find("(estimator)"), std::string::npos) << rig.monitor->reason();
}

// Mocap lost for good: the FC's failsafe descends blind; the IMU sees the touchdown and the
// monitor disarms (the FC alone would keep its motors spinning on the floor forever).
TEST(Safety, PermanentMocapLossDisarmsAtTouchdown) {
  Rig rig;
  rig.fly_to_hover();
  rig.feed_mocap = false;
  rig.until([&] { return rig.monitor->mode() == Mode::Land; }, 2);
  ASSERT_EQ(rig.monitor->last_action(), safety::Action::FcFailsafe);
  const double took = rig.until([&] { return rig.monitor->mode() == Mode::Disarmed; }, 20);
  EXPECT_EQ(rig.monitor->mode(), Mode::Disarmed) << rig.monitor->reason();
  EXPECT_NE(rig.monitor->reason().find("touchdown detected by the IMU"), std::string::npos) << rig.monitor->reason();
  EXPECT_TRUE(rig.sim->events().on_ground);
  EXPECT_FALSE(rig.sim->events().collided) << "a touchdown, not a crash";
  rig.run(0.05);
  EXPECT_EQ(rig.sim->fc().state(), sim::FlightController::State::Disarmed);
  EXPECT_LT(took, 15);
  EXPECT_GT(took, 0.5) << "not in the air: the blind descent from 1.2 m takes its time";
}

// Arming needs every health input heard for real: the start-up grace of the estimator's
// timeout once let an arm through 42 ms before the monitor disarmed ("estimator silent").
TEST(Safety, ArmingNeedsTheEstimatorAndTheImuHeard) {
  {
    Rig rig;
    rig.feed_estimator = false;
    rig.run(0.3);
    const auto r = rig.op(OperatorRequest::Arm);
    EXPECT_FALSE(r.accepted);
    EXPECT_NE(r.reason.find("no estimator status heard"), std::string::npos) << r.reason;
    rig.feed_estimator = true;
    rig.run(0.05);
    const auto again = rig.op(OperatorRequest::Arm);
    EXPECT_TRUE(again.accepted) << again.reason;
  }
  {
    Rig rig;
    rig.feed_imu = false;
    rig.run(0.3);
    const auto r = rig.op(OperatorRequest::Arm);
    EXPECT_FALSE(r.accepted);
    EXPECT_NE(r.reason.find("no fresh IMU sample"), std::string::npos) << r.reason;
  }
}

// A policy that sinks towards the floor: held at the clearance before it touches (the box's
// floor, z = -1 m, is below the floor and would never fire).
TEST(Safety, SinkingBelowTheFloorClearanceInPolicyHoldsAndClimbsBack) {
  Rig rig;
  rig.tracker = true;
  rig.fly_to_hover();
  ASSERT_TRUE(rig.op(OperatorRequest::StartMission, "fly to the yellow foam mat").accepted);
  rig.run(0.5);
  rig.tracker_thrust_override = 0.8 * rig.sim_settings.vehicle.mass * rig.sim_settings.gravity;
  rig.until([&] { return rig.monitor->mode() != Mode::Policy; }, 10);
  EXPECT_EQ(rig.monitor->mode(), Mode::Hold);
  EXPECT_NE(rig.monitor->reason().find("floor: height"), std::string::npos) << rig.monitor->reason();
  double lowest = 10;
  for (int i = 0; i < 300; ++i) {
    rig.tick();
    lowest = std::min(lowest, rig.sim->truth().p.z());
  }
  EXPECT_FALSE(rig.sim->events().collided);
  EXPECT_GT(lowest, 0.05) << "it never touched";
  EXPECT_GT(rig.sim->truth().p.z(), 0.2) << "held at the clearance";
}

}  // namespace
