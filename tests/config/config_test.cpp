#include <gtest/gtest.h>

#include "aeroact/config/config.hpp"
#include "aeroact/control/config.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/transport/options.hpp"

namespace aeroact {
namespace {

using config::Config;
using config::ConfigError;

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsCoverTheTransportSection) {
  auto cfg = Config::defaults();
  EXPECT_EQ(cfg.get<std::string>("transport.implementation"), "fastdds");
  EXPECT_EQ(cfg.get<int>("transport.domain_id"), 0);
  EXPECT_TRUE(cfg.get<std::vector<std::string>>("transport.peers").empty());
}

TEST(Config, UserFileOverridesDefaults) {
  auto cfg = Config::parse("transport:\n  domain_id: 42\n  peers: [10.0.0.2, 10.0.0.3]\n", "user.yaml");
  EXPECT_EQ(cfg.get<int>("transport.domain_id"), 42);
  EXPECT_EQ(cfg.get<std::vector<std::string>>("transport.peers").size(), 2u);
  EXPECT_EQ(cfg.get<std::string>("transport.namespace"), "drone0") << "untouched keys keep their defaults";
}

TEST(Config, UnknownKeyIsRefusedWithItsName) {
  auto what = message_of([] { Config::parse("transport:\n  domian_id: 3\n", "user.yaml"); });
  EXPECT_NE(what.find("unknown key 'transport.domian_id'"), std::string::npos) << what;
  EXPECT_NE(what.find("user.yaml"), std::string::npos) << what;
}

TEST(Config, ShapeMismatchIsRefused) {
  auto what = message_of([] { Config::parse("transport: 5\n", "user.yaml"); });
  EXPECT_NE(what.find("'transport' must be a mapping"), std::string::npos) << what;
}

TEST(Config, MissingKeyAndBadTypeNameTheKey) {
  auto cfg = Config::defaults();
  auto missing = message_of([&] { cfg.get<int>("transport.no_such_key"); });
  EXPECT_NE(missing.find("missing config key 'transport.no_such_key'"), std::string::npos) << missing;
  cfg.set("transport.domain_id=abc");
  auto bad = message_of([&] { cfg.get<int>("transport.domain_id"); });
  EXPECT_NE(bad.find("transport.domain_id"), std::string::npos) << bad;
}

TEST(Config, SetOverridesOneKeyAndChecksIt) {
  auto cfg = Config::defaults();
  cfg.set("transport.network=loopback");
  EXPECT_EQ(cfg.get<std::string>("transport.network"), "loopback");
  EXPECT_THROW(cfg.set("transport.nope=1"), ConfigError);
  EXPECT_THROW(cfg.set("no equals sign"), ConfigError);
}

TEST(TransportOptions, EnvironmentOverridesConfigAsInRos2) {
  auto cfg = Config::parse("transport:\n  implementation: fastdds\n  domain_id: 3\n", "user.yaml");
  auto o = transport::NodeOptions::from_config(
      cfg, "n", {{"AEROACT_DDS_IMPLEMENTATION", "rmw_cyclonedds_cpp"}, {"ROS_DOMAIN_ID", "17"}});
  EXPECT_EQ(o.implementation, transport::Implementation::CycloneDds);
  EXPECT_EQ(o.domain_id, 17u);
  auto plain = transport::NodeOptions::from_config(cfg, "n", {});
  EXPECT_EQ(plain.implementation, transport::Implementation::FastDds);
  EXPECT_EQ(plain.domain_id, 3u);
}

TEST(TransportOptions, BadValuesAreRefusedWithTheirSource) {
  auto cfg = Config::defaults();
  auto impl = message_of([&] {
    transport::NodeOptions::from_config(cfg, "n", {{"AEROACT_DDS_IMPLEMENTATION", "zenoh"}});
  });
  EXPECT_NE(impl.find("AEROACT_DDS_IMPLEMENTATION"), std::string::npos) << impl;
  auto domain = message_of([&] { transport::NodeOptions::from_config(cfg, "n", {{"ROS_DOMAIN_ID", "300"}}); });
  EXPECT_NE(domain.find("0..232"), std::string::npos) << domain;
  cfg.set("transport.network=unicast");
  auto peers = message_of([&] { transport::NodeOptions::from_config(cfg, "n", {}); });
  EXPECT_NE(peers.find("peer"), std::string::npos) << peers;
}

// The injected clock offset (a host whose clock is off): the node's clock reads ahead by it;
// on simulation time it means nothing and is refused.
TEST(TransportOptions, AnInjectedClockOffsetShiftsTheSystemClockAndIsRefusedOnSimTime) {
  auto cfg = Config::defaults();
  cfg.set("transport.inject_clock_offset_s=0.25");
  const auto o = transport::NodeOptions::from_config(cfg, "n", {});
  EXPECT_EQ(o.clock_offset_s, 0.25);
  const time::SystemClock shifted(time::from_seconds(o.clock_offset_s)), plain;
  const int64_t ahead = shifted.now_ns() - plain.now_ns();
  EXPECT_GE(ahead, time::from_seconds(0.25) - time::from_seconds(0.001));
  EXPECT_LE(ahead, time::from_seconds(0.25));
  cfg.set("transport.use_sim_time=true");
  const auto refused = message_of([&] { transport::NodeOptions::from_config(cfg, "n", {}); });
  EXPECT_NE(refused.find("inject_clock_offset_s"), std::string::npos) << refused;
}

// A .params line is the one declaration: the struct's default and the compiled-in key are the
// same value (the build expanded the file into the defaults), and its bound is enforced.
TEST(Params, TheStructDefaultIsTheConfigDefaultAndTheBoundIsEnforced) {
  auto cfg = Config::defaults();
  const control::GeometricGains plain;
  const auto loaded = control::geometric_gains_from_config(cfg);
  EXPECT_EQ(loaded.position_gain, plain.position_gain);
  EXPECT_EQ(loaded.velocity_gain, plain.velocity_gain);
  EXPECT_EQ(loaded.attitude_gain, plain.attitude_gain);
  EXPECT_EQ(loaded.max_tilt_deg, plain.max_tilt_deg);
  EXPECT_EQ(cfg.get<double>("control.geometric.max_tilt_deg"), plain.max_tilt_deg);
  const control::OmMpcSettings mpc_plain;
  const auto mpc = control::mpc_settings_from_config(cfg, 0.6, 24.0);
  EXPECT_EQ(mpc.horizon, mpc_plain.horizon);
  EXPECT_EQ(mpc.dt, mpc_plain.dt);
  EXPECT_EQ(mpc.weight_position, mpc_plain.weight_position);
  EXPECT_EQ(mpc.max_iterations, mpc_plain.max_iterations);
  EXPECT_EQ(mpc.tolerance, mpc_plain.tolerance);
  EXPECT_NEAR(mpc.max_collective_accel, mpc.max_thrust_ratio * 24.0 / 0.6, 1e-12);

  auto bad = cfg;
  bad.set("tracker.mpc.horizon=1");
  auto m = message_of([&] { control::mpc_settings_from_config(bad, 0.6, 24.0); });
  EXPECT_NE(m.find("tracker.mpc.horizon"), std::string::npos) << m;
  EXPECT_NE(m.find("2..200"), std::string::npos) << m;
  bad = cfg;
  bad.set("tracker.mpc.horizon=2.5");
  m = message_of([&] { control::mpc_settings_from_config(bad, 0.6, 24.0); });
  EXPECT_NE(m.find("integer"), std::string::npos) << m;
  bad = cfg;
  bad.set("control.geometric.max_tilt_deg=95");
  m = message_of([&] { control::geometric_gains_from_config(bad); });
  EXPECT_NE(m.find("max_tilt_deg"), std::string::npos) << m;
  // A key the .params file does not declare is unknown, as any key outside the defaults.
  EXPECT_THROW(cfg.set("control.geometric.integral_gain=[1, 1, 1]"), config::ConfigError);
}

}  // namespace
}  // namespace aeroact
