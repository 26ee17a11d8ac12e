// The topic table: typed constants with their publisher's QoS, remaps applied by the node (a
// remapped publisher is heard on its new name over DDS), and a remap of a topic the table does
// not have refused by name.
#include <gtest/gtest.h>

#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/topics/topics.hpp"
#include "support/dds.hpp"

namespace aeroact {
namespace {

using transport::Implementation;

TEST(TopicTable, ConstantsCarryTheTableNameAndThePublishersQos) {
  EXPECT_EQ(topics::kState.name, "estimator/state");
  EXPECT_EQ(topics::kImu.qos.reliability, transport::Reliability::BestEffort);
  EXPECT_EQ(topics::kFlightMode.qos.durability, transport::Durability::TransientLocal);
  EXPECT_EQ(topics::kLatencyReport.qos.depth, 50u);
  EXPECT_EQ(topics::kImu.with_depth(50).qos.depth, 50u);
  const auto* info = topics::find("policy/action_chunk");
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(info->type, "aeroact_msgs::msg::dds_::ActionChunk_");
  EXPECT_EQ(info->constant, "kActionChunk");
  EXPECT_EQ(topics::find("no/such/topic"), nullptr);
}

TEST(TopicTable, RemapsOfUnknownTopicsAreRefusedByName) {
  EXPECT_NO_THROW(topics::check_remaps({{"camera/image/compressed", "camera/color/image_raw/compressed"}}));
  try {
    topics::check_remaps({{"camera/imag/compressed", "x"}});
    FAIL() << "a misspelt remap was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("camera/imag/compressed"), std::string::npos) << e.what();
  }
}

TEST(TopicTable, TheNodeAppliesRemapsAndVehicleNamespaces) {
  auto options = test::loopback_options("remapping", Implementation::FastDds, test::kTopicRemap);
  options.remaps["estimator/state"] = "vicon/state";
  transport::Node remapping(options);
  EXPECT_EQ(remapping.resolve("estimator/state"), "vicon/state");
  EXPECT_EQ(remapping.resolve("estimator/state", "drone3"), "/drone3/vicon/state");
  EXPECT_EQ(remapping.resolve("flight_mode", "drone3"), "/drone3/flight_mode");
  EXPECT_EQ(remapping.resolve("/clock", "drone3"), "/clock");

  // Over DDS: the table's publisher on the remapping node is heard on the new name only.
  transport::Node listener(test::loopback_options("listener", Implementation::CycloneDds, test::kTopicRemap));
  auto on_new =
      listener.create_subscription<aeroact_msgs::msg::StateSnapshot>("vicon/state", transport::Qos::control());
  auto on_old = listener.create_subscription(topics::kState);
  auto pub = remapping.create_publisher(topics::kState);
  aeroact_msgs::msg::StateSnapshot msg;
  msg.position().x(7.5);
  // Both ends matched: a Cyclone reader that has not yet matched the Fast DDS writer treats what
  // came before as history a volatile reader never gets (this failed CI once, writer-side only).
  ASSERT_TRUE(test::eventually([&] { return pub->status().matched >= 1 && on_new->status().matched >= 1; }));
  pub->publish(msg);
  auto got = on_new->wait_for(std::chrono::seconds(5));
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->position().x(), 7.5);
  EXPECT_FALSE(on_old->wait_for(std::chrono::milliseconds(300)).has_value());
}

}  // namespace
}  // namespace aeroact
