// DDS Security where a user needs it (Fast DDS builtin plugins, a keystore made by
// deploy/security/make_keystore.sh): a secured safety monitor process answers the operator's
// identity; a participant without credentials hears nothing and moves nothing; an
// authenticated identity without write permission cannot write operator commands at all.
// Cyclone DDS with a keystore is refused with the reason.
#include <gtest/gtest.h>

#include <filesystem>

#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/transport/node.hpp"
#include "support/dds.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;
namespace OC = aeroact_msgs::msg::OperatorCommand_Constants;

transport::NodeOptions secured(const std::string& name, const fs::path& keystore) {
  auto o = test::loopback_options(name, transport::Implementation::FastDds, test::kSecurityProcess);
  o.ns = "drone0";
  o.security.keystore = keystore.string();
  return o;
}

// Sends TAKEOFF until answered or the time is up; the answer, if any.
std::optional<aeroact_msgs::msg::OperatorAck> takeoff(transport::Node& node, std::chrono::milliseconds wait) {
  auto pub = node.create_publisher<aeroact_msgs::msg::OperatorCommand>("operator/command", transport::Qos::control(50));
  auto acks = node.create_subscription<aeroact_msgs::msg::OperatorAck>("operator/ack", transport::Qos::control(50));
  aeroact_msgs::msg::OperatorCommand c;
  c.sequence_number(static_cast<uint64_t>(time::SystemClock().now_ns()));
  c.command(OC::TAKEOFF);
  const auto end = std::chrono::steady_clock::now() + wait;
  while (std::chrono::steady_clock::now() < end) {
    pub->publish(c);
    if (auto ack = acks->wait_for(std::chrono::milliseconds(200)); ack && ack->sequence_number() == c.sequence_number())
      return ack;
  }
  return std::nullopt;
}

TEST(SecurityProcess, OnlyThePermittedIdentityReachesASecuredSafetyMonitor) {
  const fs::path dir = test::temp_dir("security");
  const fs::path keystore = dir / "keystore";
  {
    process::ChildProcess make(
        {"/bin/bash", AEROACT_SOURCE_DIR "/deploy/security/make_keystore.sh", keystore.string(), "aeroact_intruder="},
        {}, (dir / "keystore.log").string());
    ASSERT_EQ(make.wait(std::chrono::seconds(60)), 0) << test::read_file(dir / "keystore.log");
  }
  // Cyclone DDS cannot take part: refused up front, with the reason.
  auto cyclone = secured("aeroact_operator", keystore);
  cyclone.implementation = transport::Implementation::CycloneDds;
  try {
    cyclone.validate();
    ADD_FAILURE() << "a secured Cyclone DDS participant was accepted";
  } catch (const transport::TransportError& e) {
    EXPECT_NE(std::string(e.what()).find("needs Fast DDS"), std::string::npos) << e.what();
  }
  // A missing enclave names its file.
  try {
    secured("aeroact_nobody", keystore).validate();
    ADD_FAILURE() << "an enclave that does not exist was accepted";
  } catch (const transport::TransportError& e) {
    EXPECT_NE(std::string(e.what()).find("enclaves/aeroact_nobody/identity_ca.cert.pem"), std::string::npos)
        << e.what();
  }

  process::ChildProcess monitor({AEROACT_SAFETY_BIN, "--implementation", "fastdds", "--network", "loopback", "--domain",
                                 std::to_string(test::kSecurityProcess)},
                                {{"ROS_SECURITY_KEYSTORE", keystore.string()}}, (dir / "safety.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "safety.log").string(), "ready", std::chrono::seconds(20)))
      << test::read_file(dir / "safety.log");

  {
    // The operator's identity: answered (a refusal: the monitor is disarmed, but it heard it).
    transport::Node op(secured("aeroact_operator", keystore));
    const auto ack = takeoff(op, std::chrono::seconds(15));
    ASSERT_TRUE(ack.has_value()) << "the permitted operator got no answer\n" << test::read_file(dir / "safety.log");
    EXPECT_FALSE(ack->accepted());
    EXPECT_NE(ack->reason().find("take-off needs armed"), std::string::npos) << ack->reason();
  }
  {
    // No credentials: it neither hears the monitor's latched mode nor gets an answer.
    auto plain = test::loopback_options("stranger", transport::Implementation::FastDds, test::kSecurityProcess);
    plain.ns = "drone0";
    transport::Node stranger(plain);
    auto modes = stranger.create_subscription<aeroact_msgs::msg::FlightMode>("flight_mode", transport::Qos::latched());
    EXPECT_FALSE(takeoff(stranger, std::chrono::seconds(3)).has_value()) << "an unauthenticated participant was heard";
    EXPECT_FALSE(modes->take().has_value()) << "an unauthenticated participant heard the flight mode";
  }
  {
    // Authenticated, permitted to read but not to write: it hears the mode, and its operator
    // command writer is refused by its own permissions (the monitor would refuse it too).
    transport::Node intruder(secured("aeroact_intruder", keystore));
    auto modes = intruder.create_subscription<aeroact_msgs::msg::FlightMode>("flight_mode", transport::Qos::latched());
    EXPECT_TRUE(modes->wait_for(std::chrono::seconds(15)).has_value()) << "an authenticated reader heard nothing";
    EXPECT_THROW(
        intruder.create_publisher<aeroact_msgs::msg::OperatorCommand>("operator/command", transport::Qos::control(50)),
        transport::TransportError);
  }
  EXPECT_EQ(monitor.stop(), 0) << test::read_file(dir / "safety.log");
  fs::remove_all(dir);
}

}  // namespace
