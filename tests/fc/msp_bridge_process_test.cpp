// aeroact-fc-msp as a process, over a pseudo-terminal (and over TCP) to the fake Betaflight
// process (and with RC as CRSF on a second pty): fc/command becomes the RC channels of the formulas, armed; when
// fc/command stops, throttle-cut + disarm frames follow within 50 ms; stopping the bridge sends disarm frames; refused
// commands (NaN, replay) are counted and never reach the FC; telemetry comes back as imu/data and battery.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "aeroact/fc/betaflight.hpp"
#include "aeroact/fc/crsf.hpp"
#include "aeroact/fc/thrust_map.hpp"
#include "aeroact/link/stream.hpp"
#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/sensor_msgs.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/time/time.hpp"
#include "support/dds.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;

struct RcLine {
  int64_t t_ns;
  std::vector<uint16_t> ch;
};

std::vector<RcLine> read_rc_log(const fs::path& path) {
  std::vector<RcLine> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::stringstream s(line);
    RcLine r;
    char comma = 0;
    s >> r.t_ns;
    for (int v; s >> comma >> v;) r.ch.push_back(static_cast<uint16_t>(v));
    if (!r.ch.empty()) out.push_back(r);
  }
  return out;
}

class Commander {
 public:
  explicit Commander(uint32_t domain) {
    auto opts = test::loopback_options("safety", transport::Implementation::CycloneDds, domain);
    opts.ns = "drone0";
    node_ = std::make_unique<transport::Node>(opts);
    pub_ = node_->create_publisher<aeroact_msgs::msg::ControlCommand>("fc/command", transport::Qos::control(10));
    safety_ = node_->create_publisher<aeroact_msgs::msg::SafetyStatus>("safety/status", transport::Qos::control(10));
    imu_ = node_->create_subscription<sensor_msgs::msg::Imu>(
        "imu/data", transport::Qos::sensor(50), [this](const sensor_msgs::msg::Imu& m, const transport::SampleInfo&) {
          std::lock_guard lock(mutex_);
          ++imu_count_;
          last_az_ = m.linear_acceleration().z();
        });
    battery_ = node_->create_subscription<sensor_msgs::msg::BatteryState>(
        "battery", transport::Qos::sensor(5),
        [this](const sensor_msgs::msg::BatteryState& m, const transport::SampleInfo&) {
          std::lock_guard lock(mutex_);
          volts_ = m.voltage();
        });
  }
  void send(uint64_t seq, double thrust, double wx, double wy, double wz, bool arm = true) {
    aeroact_msgs::msg::ControlCommand c;
    c.header().stamp(time::from_ns(time::SystemClock().now_ns()));
    c.sequence_number(seq);
    c.collective_thrust_n(thrust);
    c.body_rates().x(wx), c.body_rates().y(wy), c.body_rates().z(wz);
    c.arm(arm);
    pub_->publish(c);
  }
  bool matched() { return pub_->status().matched > 0; }
  void say_fc_failsafe() {
    aeroact_msgs::msg::SafetyStatus st;
    st.header().stamp(time::from_ns(time::SystemClock().now_ns()));
    st.mode(aeroact_msgs::msg::FlightMode_Constants::LAND);
    st.action(aeroact_msgs::msg::SafetyStatus_Constants::ACTION_FC_FAILSAFE);
    safety_->publish(st);
  }
  int imu_count() {
    std::lock_guard lock(mutex_);
    return imu_count_;
  }
  double last_az() {
    std::lock_guard lock(mutex_);
    return last_az_;
  }
  double volts() {
    std::lock_guard lock(mutex_);
    return volts_;
  }

 private:
  std::unique_ptr<transport::Node> node_;
  std::unique_ptr<transport::Publisher<aeroact_msgs::msg::ControlCommand>> pub_;
  std::unique_ptr<transport::Publisher<aeroact_msgs::msg::SafetyStatus>> safety_;
  std::unique_ptr<transport::Subscription<sensor_msgs::msg::Imu>> imu_;
  std::unique_ptr<transport::Subscription<sensor_msgs::msg::BatteryState>> battery_;
  std::mutex mutex_;
  int imu_count_ = 0;
  double last_az_ = 0, volts_ = 0;
};

// Flies 100 commands at 100 Hz through the bridge on `device`, then stops commanding; the
// fake FC's log says what reached it.
void fly_and_stop(const fs::path& dir, uint32_t domain, const std::string& device, const fs::path& rc_log,
                  process::ChildProcess& fake_fc) {
  Commander commander(domain);
  process::ChildProcess bridge(
      {AEROACT_FC_MSP_BIN, "--network", "loopback", "--domain", std::to_string(domain), "--device", device}, {},
      (dir / "bridge.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "bridge.log").string(), "ready", std::chrono::seconds(10)))
      << test::read_file(dir / "bridge.log");
  ASSERT_TRUE(test::eventually([&] { return commander.matched(); }));
  // The formulas' channels for this command (the defaults: hover throttle 0.35 at 0.6 kg).
  const double thrust = 7.0, wx = 2.0, wy = -1.0, wz = 0.5;
  const fc::BetaflightRc rc{fc::BetaflightRcSettings{}};
  const fc::ThrustMap map(fc::ThrustMapSettings{}, 0.6 * 9.81);
  uint64_t seq = 10;
  commander.send(seq++, NAN, 0, 0, 0);  // refused: non-finite
  for (int i = 0; i < 100; ++i) {
    commander.send(seq++, thrust, wx, wy, wz);
    if (i == 50) commander.send(seq - 3, thrust, 0, 0, 0);  // refused: a replay
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const int64_t last_command_ns = time::SystemClock().now_ns();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(bridge.stop(), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(fake_fc.stop(), 0);

  const std::string log = test::read_file(dir / "bridge.log");
  const std::string fc_log = test::read_file(dir / "fake_fc.log");
  EXPECT_EQ(test::number_in(log, R"(accepted (\d+))"), 100u) << log;
  EXPECT_NE(log.find("non-finite 1"), std::string::npos) << log;
  EXPECT_NE(log.find("sequence not increasing 1"), std::string::npos) << log;
  EXPECT_NE(fc_log.find("1 arms"), std::string::npos) << "Betaflight's arming rule refused\n" << fc_log;
  EXPECT_EQ(fc_log.find("RC lost"), std::string::npos) << "the bridge went silent:\n" << fc_log;
  EXPECT_NE(fc_log.find("armed at exit no"), std::string::npos) << fc_log;
  EXPECT_NE(fc_log.find("bad checksums 0"), std::string::npos) << fc_log;

  const auto lines = read_rc_log(rc_log);
  ASSERT_GT(lines.size(), 100u);
  // Before the FC's battery report the throttle is uncompensated; after it, at 16.0 V against
  // the 16.4 V calibration, (16.4 / 16.0) times higher.
  const auto flying = rc.fly({wx, wy, wz}, map.throttle(thrust, 16.0));
  const auto flying_uncompensated = rc.fly({wx, wy, wz}, map.throttle(thrust));
  const auto arming = rc.fly({0, 0, 0}, 0.0);  // the switch on at minimum throttle: Betaflight arms
  int flown = 0, armed_frames = 0;
  int64_t first_cut_after_last = -1;
  for (const auto& l : lines) {
    flown += l.ch == flying;
    armed_frames += l.ch == arming && flown == 0;
    const bool cut = l.ch == rc.disarmed();
    if (cut && l.t_ns > last_command_ns - 20'000'000 && first_cut_after_last < 0 && flown > 0)
      first_cut_after_last = l.t_ns;
    // Nothing in between: every frame is the command's, the arming's or the failsafe's.
    EXPECT_TRUE(l.ch == flying || l.ch == flying_uncompensated || l.ch == arming || cut)
        << "unexpected channels at " << l.t_ns;
  }
  EXPECT_GE(armed_frames, 5);  // arm_settle_s 0.1 s at 100 Hz, before the first command's frame
  EXPECT_GE(flown, 80);        // 100 commands less the arming and the first ones before the battery
  ASSERT_GT(first_cut_after_last, 0) << "no throttle cut after the commands stopped";
  EXPECT_LT(time::to_seconds(first_cut_after_last - last_command_ns), 0.05) << "throttle cut + disarm later than 50 ms";
  // The log ends in disarm frames: 300 ms of stale ones, then the 20 sent on stopping.
  size_t trailing = 0;
  while (trailing < lines.size() && lines[lines.size() - 1 - trailing].ch == rc.disarmed()) ++trailing;
  EXPECT_GE(trailing, 40u);
  EXPECT_GT(commander.imu_count(), 20) << log;
  EXPECT_NEAR(commander.last_az(), 9.80665, 1e-6);  // the fake FC's 512 units = 1 g
  EXPECT_NEAR(commander.volts(), 16.0, 1e-3);
  // The bridge's added latency is in its summary (the closing note quotes it).
  EXPECT_NE(log.find("fc/command in -> RC frame out"), std::string::npos) << log;
}

TEST(MspBridgeProcess, OverAPtyToTheFakeBetaflight) {
  const fs::path dir = test::temp_dir("msp-pty");
  const fs::path rc_log = dir / "rc.csv", pty_file = dir / "pty.txt";
  process::ChildProcess fake_fc({AEROACT_FAKE_BETAFLIGHT_BIN, "--pty", pty_file.string(), "--log", rc_log.string()}, {},
                                (dir / "fake_fc.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "fake_fc.log").string(), "ready", std::chrono::seconds(10)));
  std::string device = test::read_file(pty_file);
  device.erase(device.find_last_not_of(" \n") + 1);
  fly_and_stop(dir, test::kMspBridgePty, device, rc_log, fake_fc);
}

TEST(MspBridgeProcess, OverTcpAsBetaflightSitl) {
  const fs::path dir = test::temp_dir("msp-tcp");
  const fs::path rc_log = dir / "rc.csv";
  process::ChildProcess fake_fc({AEROACT_FAKE_BETAFLIGHT_BIN, "--tcp", "45761", "--log", rc_log.string()}, {},
                                (dir / "fake_fc.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "fake_fc.log").string(), "ready", std::chrono::seconds(10)));
  fly_and_stop(dir, test::kMspBridgeTcp, "tcp:127.0.0.1:45761", rc_log, fake_fc);
}

// RC as CRSF to the FC's receiver input (a pty standing in for it, 420000 baud set through
// termios2), telemetry still over MSP: the frames carry the formulas' channels, and when
// fc/command stops, throttle-cut + disarm frames follow within 50 ms, in CRSF too.
TEST(MspBridgeProcess, CrsfRcFramesToTheReceiverInput) {
  const fs::path dir = test::temp_dir("msp-crsf");
  const fs::path pty_file = dir / "pty.txt";
  process::ChildProcess fake_fc(
      {AEROACT_FAKE_BETAFLIGHT_BIN, "--pty", pty_file.string(), "--log", (dir / "rc.csv").string()}, {},
      (dir / "fake_fc.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "fake_fc.log").string(), "ready", std::chrono::seconds(10)));
  std::string device = test::read_file(pty_file);
  device.erase(device.find_last_not_of(" \n") + 1);
  auto receiver = link::open_pty();  // the FC's receiver UART
  struct Seen {
    int64_t t_ns;
    std::vector<uint16_t> us;
  };
  std::mutex seen_mutex;
  std::vector<Seen> seen;
  fc::crsf::Parser parser([&](const fc::crsf::Frame& f) {
    const auto ch = fc::crsf::rc_channels(f);
    if (!ch) return;
    Seen s{time::system_now_ns(), {}};
    for (uint16_t t : *ch) s.us.push_back(static_cast<uint16_t>(std::lround(fc::crsf::us_from_ticks(t))));
    std::lock_guard lock(seen_mutex);
    seen.push_back(std::move(s));
  });
  std::atomic<bool> stop_reading{false};
  std::thread reader([&] {
    std::vector<uint8_t> buf(256);
    while (!stop_reading) {
      try {
        const size_t n = receiver.master->read(buf, std::chrono::milliseconds(5));
        if (n > 0) parser.feed(std::span<const uint8_t>(buf.data(), n));
      } catch (const link::LinkError&) {  // EIO while no one has the slave open
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    }
  });
  const uint32_t domain = test::kMspBridgeCrsf;
  Commander commander(domain);
  process::ChildProcess bridge({AEROACT_FC_MSP_BIN, "--network", "loopback", "--domain", std::to_string(domain),
                                "--device", device, "--crsf-device", receiver.slave_path},
                               {}, (dir / "bridge.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "bridge.log").string(), "ready", std::chrono::seconds(10)))
      << test::read_file(dir / "bridge.log");
  ASSERT_TRUE(test::eventually([&] { return commander.matched(); }));
  const double thrust = 7.0, wx = 2.0, wy = -1.0, wz = 0.5;
  for (uint64_t seq = 1; seq <= 60; ++seq) {
    commander.send(seq, thrust, wx, wy, wz);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const int64_t last_command_ns = time::system_now_ns();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(bridge.stop(), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  stop_reading = true;
  reader.join();
  EXPECT_EQ(fake_fc.stop(), 0);

  const fc::BetaflightRc rc{fc::BetaflightRcSettings{}};
  const fc::ThrustMap map(fc::ThrustMapSettings{}, 0.6 * 9.81);
  // Channels past the 8 Betaflight's map sends go at 1500 us.
  const auto padded = [](std::vector<uint16_t> ch) {
    ch.resize(fc::crsf::kChannels, 1500);
    return ch;
  };
  const auto flying = padded(rc.fly({wx, wy, wz}, map.throttle(thrust, 16.0)));
  const auto flying_uncompensated = padded(rc.fly({wx, wy, wz}, map.throttle(thrust)));
  const auto arming = padded(rc.fly({0, 0, 0}, 0.0));
  const auto disarmed = padded(rc.disarmed());
  std::lock_guard lock(seen_mutex);
  ASSERT_GT(seen.size(), 60u) << test::read_file(dir / "bridge.log");
  int flown = 0;
  int64_t first_cut = -1;
  for (const auto& s : seen) {
    flown += s.us == flying || s.us == flying_uncompensated;
    EXPECT_TRUE(s.us == flying || s.us == flying_uncompensated || s.us == arming || s.us == disarmed)
        << "unexpected CRSF channels at " << s.t_ns;
    if (s.us == disarmed && flown > 0 && first_cut < 0) first_cut = s.t_ns;
  }
  EXPECT_GE(flown, 40);
  ASSERT_GT(first_cut, 0) << "no throttle cut after the commands stopped";
  EXPECT_LT(time::to_seconds(first_cut - last_command_ns), 0.05);
  EXPECT_EQ(seen.back().us, disarmed);
  EXPECT_EQ(parser.bad_crc(), 0u);
  const std::string log = test::read_file(dir / "bridge.log");
  EXPECT_NE(log.find("(CRSF)"), std::string::npos) << log;
  EXPECT_GT(commander.imu_count(), 10) << "MSP telemetry stopped: " << log;
}

// The safety monitor's fc_failsafe (mocap lost): commands stop and its status says so. With a
// FAILSAFE switch configured the bridge raises it, still armed, so Betaflight's own failsafe
// procedure flies; once the status stops saying so, throttle cut and disarm.
TEST(MspBridgeProcess, FcFailsafeRaisesBetaflightsFailsafeSwitch) {
  const fs::path dir = test::temp_dir("msp-fs");
  const fs::path rc_log = dir / "rc.csv", pty_file = dir / "pty.txt";
  process::ChildProcess fake_fc(
      {AEROACT_FAKE_BETAFLIGHT_BIN, "--pty", pty_file.string(), "--log", rc_log.string(), "--failsafe-channel", "6"},
      {}, (dir / "fake_fc.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "fake_fc.log").string(), "ready", std::chrono::seconds(10)));
  std::string device = test::read_file(pty_file);
  device.erase(device.find_last_not_of(" \n") + 1);
  const uint32_t domain = test::kMspBridgeFailsafe;
  Commander commander(domain);
  process::ChildProcess bridge({AEROACT_FC_MSP_BIN, "--network", "loopback", "--domain", std::to_string(domain),
                                "--device", device, "--set", "fc.msp.rc.failsafe_channel=6"},
                               {}, (dir / "bridge.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "bridge.log").string(), "ready", std::chrono::seconds(10)));
  ASSERT_TRUE(test::eventually([&] { return commander.matched(); }));
  for (uint64_t seq = 1; seq <= 40; ++seq) {
    commander.send(seq, 6.0, 0, 0, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (int i = 0; i < 5; ++i) {  // 0.5 s of fc_failsafe in the status, no commands
    commander.say_fc_failsafe();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(800));  // the status goes quiet
  EXPECT_EQ(bridge.stop(), 0);
  EXPECT_EQ(fake_fc.stop(), 0);
  const std::string fc_log = test::read_file(dir / "fake_fc.log");
  EXPECT_NE(fc_log.find("FAILSAFE switch on (armed)"), std::string::npos) << fc_log;
  EXPECT_NE(fc_log.find("armed at exit no"), std::string::npos) << fc_log;
  const fc::BetaflightRcSettings s = [] {
    fc::BetaflightRcSettings x;
    x.failsafe_channel = 6;
    return x;
  }();
  const fc::BetaflightRc rc(s);
  int failsafe_frames = 0;
  bool disarmed_after = false;
  for (const auto& l : read_rc_log(rc_log)) {
    if (l.ch == rc.failsafe()) ++failsafe_frames;
    if (failsafe_frames > 0 && l.ch == rc.disarmed()) disarmed_after = true;
  }
  EXPECT_GE(failsafe_frames, 30) << test::read_file(dir / "bridge.log");
  EXPECT_TRUE(disarmed_after);
}

// The flight controller goes away (unplugged, its TCP port closed): the bridge does not linger
// as a process that flies nothing; it exits with 4 and its launcher decides (restart reopens).
TEST(MspBridgeProcess, ExitsWithFourWhenTheFlightControllerGoesAway) {
  const fs::path dir = test::temp_dir("msp-gone");
  process::ChildProcess fake_fc({AEROACT_FAKE_BETAFLIGHT_BIN, "--tcp", "45762", "--log", (dir / "rc.csv").string()}, {},
                                (dir / "fake_fc.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "fake_fc.log").string(), "ready", std::chrono::seconds(10)));
  process::ChildProcess bridge({AEROACT_FC_MSP_BIN, "--network", "loopback", "--domain",
                                std::to_string(test::kMspBridgeGone), "--device", "tcp:127.0.0.1:45762"},
                               {}, (dir / "bridge.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "bridge.log").string(), "ready", std::chrono::seconds(10)));
  ASSERT_TRUE(process::wait_for_text((dir / "fake_fc.log").string(), "client connected", std::chrono::seconds(5)));
  EXPECT_EQ(fake_fc.stop(), 0);
  const auto code = bridge.wait(std::chrono::seconds(10));
  ASSERT_TRUE(code.has_value()) << "still running without its flight controller\n"
                                << test::read_file(dir / "bridge.log");
  EXPECT_EQ(*code, 4) << test::read_file(dir / "bridge.log");
  EXPECT_NE(test::read_file(dir / "bridge.log").find("the flight controller's link is gone"), std::string::npos);
}

}  // namespace
