// aeroact-fc-px4 as a process against the fake PX4 (tests/fc/fake_px4.hpp), the two on
// different DDS vendors, both releases: the bridge streams the heartbeat and FRD rate setpoints
// from fc/command, waits the offboard warm-up, enters offboard and arms; mocap/pose reaches PX4
// as NED visual odometry at <= 50 Hz; PX4's status, odometry and IMU come back converted; when
// fc/command stops, the heartbeat stops within two command periods and PX4's offboard-loss
// failsafe follows; a disarm after the safety monitor's kill is forced.
#include <gtest/gtest.h>

#include <cmath>
#include <mutex>

#include <Eigen/Geometry>

#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/eigen.hpp"
#include "aeroact/msg/geometry_msgs.hpp"
#include "aeroact/msg/nav_msgs.hpp"
#include "aeroact/msg/sensor_msgs.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/time/time.hpp"
#include "fc/fake_px4.hpp"
#include "support/dds.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
using Clock = std::chrono::steady_clock;
namespace px4 = px4_msgs::msg;
constexpr double kHoverN = 0.60 * 9.81;  // vehicle.mass * vehicle.gravity of the defaults
constexpr double kHoverThrottle = 0.35;  // fc.thrust.hover_throttle of the defaults

// The stack's side: fc/command and mocap/pose as the safety monitor and the mocap client send
// them; fc/status, fc/odometry and imu/data as the bridge publishes them.
class Stack {
 public:
  Stack(uint32_t domain, transport::Implementation impl) {
    auto opts = test::loopback_options("stack", impl, domain);
    opts.ns = "drone0";
    node_ = std::make_unique<transport::Node>(opts);
    command_ = node_->create_publisher<aeroact_msgs::msg::ControlCommand>("fc/command", transport::Qos::control(10));
    safety_ = node_->create_publisher<aeroact_msgs::msg::SafetyStatus>("safety/status", transport::Qos::control(10));
    pose_ = node_->create_publisher<geometry_msgs::msg::PoseStamped>("mocap/pose", transport::Qos::sensor(5));
    status_ = node_->create_subscription<aeroact_msgs::msg::FcStatus>(
        "fc/status", transport::Qos::control(10),
        [this](const aeroact_msgs::msg::FcStatus& m, const transport::SampleInfo&) {
          std::lock_guard lock(mutex_);
          last_status_ = m;
        });
    odometry_ = node_->create_subscription<nav_msgs::msg::Odometry>(
        "fc/odometry", transport::Qos::sensor(5),
        [this](const nav_msgs::msg::Odometry& m, const transport::SampleInfo&) {
          std::lock_guard lock(mutex_);
          last_odometry_ = m;
        });
    imu_ = node_->create_subscription<sensor_msgs::msg::Imu>(
        "imu/data", transport::Qos::sensor(20), [this](const sensor_msgs::msg::Imu& m, const transport::SampleInfo&) {
          std::lock_guard lock(mutex_);
          last_imu_ = m;
        });
  }
  void command(uint64_t seq, bool arm) {
    aeroact_msgs::msg::ControlCommand c;
    c.header().stamp(time::from_ns(time::system_now_ns()));
    c.sequence_number(seq);
    c.collective_thrust_n(kHoverN);
    c.body_rates().x(0.1), c.body_rates().y(0.2), c.body_rates().z(0.3);
    c.arm(arm);
    command_->publish(c);
  }
  void pose(double x, double y, double z) {
    geometry_msgs::msg::PoseStamped p;
    p.header().stamp(time::from_ns(time::system_now_ns()));
    p.pose().position().x(x), p.pose().position().y(y), p.pose().position().z(z);
    p.pose().orientation().w(1.0);  // level, nose east
    pose_->publish(p);
  }
  void say_kill() {
    aeroact_msgs::msg::SafetyStatus st;
    st.header().stamp(time::from_ns(time::system_now_ns()));
    st.action(aeroact_msgs::msg::SafetyStatus_Constants::ACTION_KILL);
    safety_->publish(st);
  }
  bool matched() { return command_->status().matched > 0 && pose_->status().matched > 0; }
  std::optional<aeroact_msgs::msg::FcStatus> status() {
    std::lock_guard lock(mutex_);
    return last_status_;
  }
  std::optional<nav_msgs::msg::Odometry> odometry() {
    std::lock_guard lock(mutex_);
    return last_odometry_;
  }
  std::optional<sensor_msgs::msg::Imu> imu() {
    std::lock_guard lock(mutex_);
    return last_imu_;
  }

 private:
  std::unique_ptr<transport::Node> node_;
  std::unique_ptr<transport::Publisher<aeroact_msgs::msg::ControlCommand>> command_;
  std::unique_ptr<transport::Publisher<aeroact_msgs::msg::SafetyStatus>> safety_;
  std::unique_ptr<transport::Publisher<geometry_msgs::msg::PoseStamped>> pose_;
  std::unique_ptr<transport::Subscription<aeroact_msgs::msg::FcStatus>> status_;
  std::unique_ptr<transport::Subscription<nav_msgs::msg::Odometry>> odometry_;
  std::unique_ptr<transport::Subscription<sensor_msgs::msg::Imu>> imu_;
  std::mutex mutex_;
  std::optional<aeroact_msgs::msg::FcStatus> last_status_;
  std::optional<nav_msgs::msg::Odometry> last_odometry_;
  std::optional<sensor_msgs::msg::Imu> last_imu_;
};

// PX4's own estimate in the fake: 1 m north, 2 m east, 3 m up (NED (1, 2, -3)), heading north,
// flying north at 1 m/s; its IMU reads 0.1 rad/s roll rate and gravity.
test::FakePx4Options fake_options(fc::Px4Release release, transport::Implementation impl, uint32_t domain,
                                  const std::string& ns) {
  test::FakePx4Options o;
  o.release = release, o.implementation = impl, o.domain = domain, o.px4_namespace = ns;
  o.odometry.pose_frame(px4::VehicleOdometry_Constants::POSE_FRAME_NED);
  o.odometry.position({1.f, 2.f, -3.f});
  o.odometry.q({1.f, 0.f, 0.f, 0.f});
  o.odometry.velocity_frame(px4::VehicleOdometry_Constants::VELOCITY_FRAME_NED);
  o.odometry.velocity({1.f, 0.f, 0.f});
  o.odometry.angular_velocity({0.f, 0.f, 0.5f});
  o.imu.gyro_rad({0.1f, 0.f, 0.f});
  o.imu.accelerometer_m_s2({0.f, 0.f, -9.8f});
  return o;
}

// Starts the bridge on `bridge_impl` against a fake PX4 on the other vendor, commands it armed
// at 100 Hz with mocap at 120 Hz until it flies offboard, and checks what crossed.
struct Flight {
  test::FakePx4 px4;
  Stack stack;
  std::unique_ptr<process::ChildProcess> bridge;
  std::filesystem::path log;
  uint64_t seq = 0;

  Flight(const std::filesystem::path& dir, fc::Px4Release release, transport::Implementation bridge_impl,
         uint32_t domain, const std::string& ns)
      : px4(fake_options(release,
                         bridge_impl == transport::Implementation::FastDds ? transport::Implementation::CycloneDds
                                                                           : transport::Implementation::FastDds,
                         domain, ns)),
        stack(domain, bridge_impl),
        log(dir / "bridge.log") {
    bridge = std::make_unique<process::ChildProcess>(
        std::vector<std::string>{
            AEROACT_FC_PX4_BIN, "--network", "loopback", "--domain", std::to_string(domain), "--implementation",
            bridge_impl == transport::Implementation::FastDds ? "fastdds" : "cyclonedds", "--release",
            release == fc::Px4Release::V1_15 ? "1.15" : "1.16", "--px4-namespace", ns},
        std::map<std::string, std::string>{}, log.string());
  }
  // fc/command (and mocap/pose) for `seconds`, stopping early once `done` holds.
  void fly(double seconds, bool arm, const std::function<bool()>& done = {}) {
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    int tick = 0;
    while (Clock::now() < end && !(done && done())) {
      stack.command(++seq, arm);
      stack.pose(2.0, 1.0, 3.0);
      if (++tick % 5 == 0) stack.pose(2.0, 1.0, 3.0);  // mocap at ~120 Hz
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
};

void fly_offboard_then_lose_the_heartbeat(fc::Px4Release release, transport::Implementation bridge_impl,
                                          uint32_t domain) {
  const auto dir = test::temp_dir(std::string("px4-") + test::name_of(bridge_impl));
  Flight f(dir, release, bridge_impl, domain, "");
  ASSERT_TRUE(process::wait_for_text(f.log.string(), "ready", std::chrono::seconds(10))) << test::read_file(f.log);
  ASSERT_TRUE(test::eventually([&] { return f.px4.bridge_matched() && f.stack.matched(); })) << test::read_file(f.log);

  // Armed on the ground first (the safety monitor's take-off): the bridge must wait the warm-up.
  f.fly(6.0, true,
        [&] { return f.px4.armed() && f.px4.nav_state() == px4::VehicleStatus_Constants::NAVIGATION_STATE_OFFBOARD; });
  ASSERT_TRUE(f.px4.armed()) << test::read_file(f.log);
  ASSERT_EQ(f.px4.nav_state(), px4::VehicleStatus_Constants::NAVIGATION_STATE_OFFBOARD);
  f.fly(1.0, true);  // a second of flight: rates, odometry, status

  // Offboard was asked for only after a warm-up of heartbeats, and before arming.
  const auto beats = f.px4.heartbeat_arrivals();
  const auto cmds = f.px4.commands();
  ASSERT_FALSE(beats.empty());
  ASSERT_GE(cmds.size(), 2u);
  const auto first_mode =
      std::find_if(cmds.begin(), cmds.end(), [](const auto& c) { return c.command.command() == 176; });
  const auto first_arm =
      std::find_if(cmds.begin(), cmds.end(), [](const auto& c) { return c.command.command() == 400; });
  ASSERT_NE(first_mode, cmds.end());
  ASSERT_NE(first_arm, cmds.end());
  EXPECT_GE(std::chrono::duration<double>(first_mode->at - beats.front()).count(), 0.95);
  EXPECT_LT(first_mode - cmds.begin(), first_arm - cmds.begin());
  EXPECT_EQ(first_mode->command.param2(), 6.f);
  EXPECT_EQ(first_arm->command.param1(), 1.f);
  EXPECT_EQ(first_arm->command.target_system(), 1);
  EXPECT_TRUE(first_arm->command.from_external());

  // The heartbeat says body rates only; the setpoint is FRD with the normalised hover thrust.
  const auto hb = f.px4.last_heartbeat();
  ASSERT_TRUE(hb);
  EXPECT_TRUE(hb->body_rate());
  EXPECT_FALSE(hb->position() || hb->velocity() || hb->attitude() || hb->thrust_and_torque() || hb->direct_actuator());
  const auto rates = f.px4.last_rates();
  ASSERT_TRUE(rates);
  EXPECT_FLOAT_EQ(rates->roll(), 0.1f);
  EXPECT_FLOAT_EQ(rates->pitch(), -0.2f);
  EXPECT_FLOAT_EQ(rates->yaw(), -0.3f);
  EXPECT_NEAR(rates->thrust_body()[2], -kHoverThrottle, 1e-6);
  EXPECT_EQ(rates->thrust_body()[0], 0.f);
  // Setpoint stamps are microseconds of the host's clock (PX4 converts them with UXRCE_DDS_SYNCT).
  EXPECT_NEAR(static_cast<double>(hb->timestamp()) * 1e-6, time::to_seconds(time::system_now_ns()), 2.0);

  // mocap/pose at ~120 Hz -> visual odometry at <= 50 Hz, NED/FRD.
  const auto odo = f.px4.visual_odometry();
  ASSERT_GE(odo.size(), 20u);
  const double span = std::chrono::duration<double>(odo.back().first - odo.front().first).count();
  const double hz = static_cast<double>(odo.size() - 1) / span;
  EXPECT_GT(hz, 30.0);
  EXPECT_LE(hz, 55.0);
  const auto& v = odo.back().second;
  EXPECT_EQ(v.pose_frame(), px4::VehicleOdometry_Constants::POSE_FRAME_NED);
  EXPECT_FLOAT_EQ(v.position()[0], 1.f);            // north = ENU y
  EXPECT_FLOAT_EQ(v.position()[1], 2.f);            // east = ENU x
  EXPECT_FLOAT_EQ(v.position()[2], -3.f);           // down
  EXPECT_NEAR(v.q()[0], std::cos(M_PI / 4), 1e-6);  // nose east: heading 90 deg
  EXPECT_NEAR(v.q()[3], std::sin(M_PI / 4), 1e-6);
  EXPECT_TRUE(std::isnan(v.velocity()[0]));
  EXPECT_NEAR(static_cast<double>(v.timestamp_sample()) * 1e-6, time::to_seconds(time::system_now_ns()), 2.0);

  // PX4's state back: fc/status, fc/odometry (ENU/FLU), imu/data (FLU).
  ASSERT_TRUE(test::eventually([&] {
    const auto s = f.stack.status();
    return s && s->armed() && s->offboard() && s->link() && s->heartbeat();
  })) << test::read_file(f.log);
  EXPECT_EQ(f.stack.status()->fc_kind(), std::string("px4-") + fc::to_string(release));
  ASSERT_TRUE(test::eventually([&] { return f.stack.odometry() && f.stack.imu(); }));
  const auto o = *f.stack.odometry();
  EXPECT_NEAR(o.pose().pose().position().x(), 2.0, 1e-6);  // east
  EXPECT_NEAR(o.pose().pose().position().y(), 1.0, 1e-6);  // north
  EXPECT_NEAR(o.pose().pose().position().z(), 3.0, 1e-6);  // up
  // Heading north = yaw +90 deg in ENU; flying north = forward in the body.
  const Eigen::Quaterniond q = msg::from_msg(o.pose().pose().orientation());
  EXPECT_LT(q.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()))), 1e-6);
  EXPECT_NEAR(o.twist().twist().linear().x(), 1.0, 1e-6);
  EXPECT_NEAR(o.twist().twist().linear().y(), 0.0, 1e-6);
  EXPECT_NEAR(o.twist().twist().angular().z(), -0.5, 1e-6);  // FRD yaw rate right = FLU negative
  const auto imu = *f.stack.imu();
  EXPECT_NEAR(imu.angular_velocity().x(), 0.1, 1e-6);
  EXPECT_NEAR(imu.linear_acceleration().z(), 9.8, 1e-5);  // FRD -9.8 (specific force up) = FLU +9.8
  EXPECT_NEAR(imu.orientation().w(), q.w(), 1e-6);

  // fc/command stops: the heartbeat stops with it (within two command periods), then PX4's
  // offboard-loss failsafe (COM_OF_LOSS_T 0.5 s in the fake).
  const auto last_command = Clock::now();
  ASSERT_TRUE(test::eventually([&] { return f.px4.failsafes() > 0; }, std::chrono::seconds(3)))
      << test::read_file(f.log);
  const auto after = f.px4.heartbeat_arrivals();
  const double tail_s = std::chrono::duration<double>(after.back() - last_command).count();
  EXPECT_LE(tail_s, 0.020) << "a heartbeat " << tail_s << " s after the last fc/command";
  EXPECT_EQ(f.px4.nav_state(), px4::VehicleStatus_Constants::NAVIGATION_STATE_AUTO_LAND);
  ASSERT_TRUE(test::eventually([&] {
    const auto s = f.stack.status();
    return s && s->failsafe() && !s->heartbeat() && !s->offboard();
  })) << test::read_file(f.log);
  // The bridge never asked for offboard again on its own (PX4's failsafe is in charge).
  const auto final_cmds = f.px4.commands();
  EXPECT_EQ(std::count_if(final_cmds.begin(), final_cmds.end(),
                          [&](const auto& c) { return c.command.command() == 176 && c.at > last_command; }),
            0);

  EXPECT_EQ(f.bridge->stop(), 0);
  const auto text = test::read_file(f.log);
  EXPECT_NE(text.find("fc/command in -> setpoint out: p50"), std::string::npos) << text;
  EXPECT_NE(text.find("mocap/pose in -> odometry out: p50"), std::string::npos) << text;
  EXPECT_GT(test::number_in(text, R"(skipped \(rate\) (\d+))"), 0u) << text;
  std::cout << text.substr(text.find("PX4 " + std::string(fc::to_string(release)) + ":")) << "\n";
}

TEST(Px4BridgeProcess, CycloneBridgeFastDdsPx4Release116) {
  fly_offboard_then_lose_the_heartbeat(fc::Px4Release::V1_16, transport::Implementation::CycloneDds,
                                       test::kPx4BridgeCyclone);
}

TEST(Px4BridgeProcess, FastDdsBridgeCyclonePx4Release115KillIsAForcedDisarm) {
  const auto dir = test::temp_dir("px4-kill");
  Flight f(dir, fc::Px4Release::V1_15, transport::Implementation::FastDds, test::kPx4BridgeFastDds, "px4_1");
  ASSERT_TRUE(process::wait_for_text(f.log.string(), "ready", std::chrono::seconds(10))) << test::read_file(f.log);
  ASSERT_TRUE(test::eventually([&] { return f.px4.bridge_matched() && f.stack.matched(); })) << test::read_file(f.log);
  f.fly(6.0, true, [&] { return f.px4.armed(); });
  ASSERT_TRUE(f.px4.armed()) << test::read_file(f.log);
  f.px4.set_in_air(true);
  // The safety monitor's kill: its status says so, and fc/command says disarm.
  f.stack.say_kill();
  f.fly(2.0, false, [&] { return !f.px4.armed(); });
  ASSERT_FALSE(f.px4.armed()) << test::read_file(f.log);
  const auto cmds = f.px4.commands();
  const auto disarm = std::find_if(
      cmds.begin(), cmds.end(), [](const auto& c) { return c.command.command() == 400 && c.command.param1() == 0.f; });
  ASSERT_NE(disarm, cmds.end());
  EXPECT_EQ(disarm->command.param2(), px4::VehicleCommand_Constants::ARMING_FORCE);
  EXPECT_EQ(disarm->result, px4::VehicleCommandAck_Constants::VEHICLE_CMD_RESULT_ACCEPTED);
  // Without a kill, a disarm is not forced: PX4 refuses it in the air, and the bridge says so.
  f.fly(1.5, true, [&] { return f.px4.armed(); });
  ASSERT_TRUE(f.px4.armed()) << test::read_file(f.log);
  f.fly(0.7, true);  // past fc.px4.force_disarm_window_s since the kill
  ASSERT_TRUE(f.stack.status());
  const uint64_t refused_before = f.stack.status()->commands_refused();
  f.fly(1.5, false, [&] {
    const auto s = f.stack.status();
    return s && s->commands_refused() > refused_before;
  });
  EXPECT_TRUE(f.px4.armed());
  const auto later = f.px4.commands();
  EXPECT_TRUE(std::any_of(later.begin(), later.end(), [](const auto& c) {
    return c.command.command() == 400 && c.command.param1() == 0.f && c.command.param2() == 0.f &&
           c.result == px4::VehicleCommandAck_Constants::VEHICLE_CMD_RESULT_TEMPORARILY_REJECTED;
  }));
  ASSERT_TRUE(f.stack.status());
  EXPECT_NE(f.stack.status()->detail().find("refused arm/disarm"), std::string::npos) << f.stack.status()->detail();
  EXPECT_EQ(f.bridge->stop(), 0);
}

}  // namespace
