#include <gtest/gtest.h>

#include "aeroact/transport/options.hpp"
#include "aeroact/transport/qos.hpp"

namespace aeroact::transport {
namespace {

TEST(Naming, FollowsRos2TopicMangling) {
  EXPECT_EQ(dds_topic_name("drone0", "odom"), "rt/drone0/odom");
  EXPECT_EQ(dds_topic_name("drone0", "camera/image/compressed"), "rt/drone0/camera/image/compressed");
  EXPECT_EQ(dds_topic_name("drone0", "/clock"), "rt/clock");
  EXPECT_EQ(dds_topic_name("", "odom"), "rt/odom");
  EXPECT_THROW(dds_topic_name("drone0", ""), TransportError);
}

TEST(Naming, ImplementationNamesIncludeRos2RmwNames) {
  Implementation impl{};
  ASSERT_TRUE(parse_implementation("rmw_cyclonedds_cpp", impl));
  EXPECT_EQ(impl, Implementation::CycloneDds);
  ASSERT_TRUE(parse_implementation("fastdds", impl));
  EXPECT_EQ(impl, Implementation::FastDds);
  EXPECT_FALSE(parse_implementation("opendds", impl));
}

TEST(Naming, QosPolicyIdsUseDdsSpecNumbering) {
  EXPECT_EQ(qos_policy_name(11), "RELIABILITY");
  EXPECT_EQ(qos_policy_name(2), "DURABILITY");
  EXPECT_EQ(qos_policy_name(99), "policy 99");
}

}  // namespace
}  // namespace aeroact::transport
