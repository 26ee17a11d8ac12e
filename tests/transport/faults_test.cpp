// Faults the transport must report instead of hiding: a QoS mismatch, and payloads that cannot
// be decoded (which are refused with a reason while the subscription keeps working).
#include <gtest/gtest.h>

#include "aeroact/msg/all.hpp"
#include "support/dds.hpp"

namespace aeroact {
namespace {

using test::eventually;
using test::loopback_options;
using transport::Implementation;
using transport::Node;
using transport::Qos;

struct Pairing {
  Implementation publisher;
  Implementation subscriber;
};

std::string pairing_name(const ::testing::TestParamInfo<Pairing>& info) {
  return std::string(test::name_of(info.param.publisher)) + "To" + test::name_of(info.param.subscriber);
}

uint32_t domain_for(uint32_t base, const Pairing& p) {
  return base * 4 - 300 + static_cast<uint32_t>(p.publisher) * 2 + static_cast<uint32_t>(p.subscriber);
}

class Faults : public ::testing::TestWithParam<Pairing> {};

TEST_P(Faults, QosMismatchIsReportedOnBothSides) {
  const uint32_t domain = domain_for(test::kQosMismatch, GetParam());
  Node a(loopback_options("a", GetParam().publisher, domain));
  Node b(loopback_options("b", GetParam().subscriber, domain));
  auto pub = a.create_publisher<geometry_msgs::msg::PoseStamped>("mocap/pose", Qos::sensor());
  auto sub = b.create_subscription<geometry_msgs::msg::PoseStamped>("mocap/pose", Qos::control());
  ASSERT_TRUE(eventually([&] { return sub->status().incompatible_qos > 0; }))
      << "a best-effort writer must be reported to a reliable reader";
  EXPECT_EQ(sub->status().last_incompatible_policy, "RELIABILITY");
  EXPECT_TRUE(eventually([&] { return pub->status().incompatible_qos > 0; }));
  EXPECT_EQ(pub->status().last_incompatible_policy, "RELIABILITY");
  EXPECT_EQ(sub->status().matched, 0);
}

TEST_P(Faults, MalformedPayloadsAreRefusedAndTheSubscriptionKeepsWorking) {
  const uint32_t domain = domain_for(test::kMalformed, GetParam());
  Node a(loopback_options("a", GetParam().publisher, domain));
  Node b(loopback_options("b", GetParam().subscriber, domain));
  using geometry_msgs::msg::PoseStamped;
  const auto& type = transport::type_support<PoseStamped>();
  auto raw = a.create_raw_publisher("mocap/pose", type, Qos::control());
  std::mutex mutex;
  std::vector<PoseStamped> received;
  auto sub = b.create_subscription<PoseStamped>("mocap/pose", Qos::control(),
                                                [&](const PoseStamped& m, const transport::SampleInfo&) {
                                                  std::lock_guard lock(mutex);
                                                  received.push_back(m);
                                                });
  ASSERT_TRUE(eventually([&] { return raw->matched() == 1 && sub->status().matched == 1; }));

  PoseStamped good;
  good.header().frame_id("world");
  good.pose().position().x(1.5);
  good.pose().orientation().w(1.0);
  transport::Bytes valid = transport::serialize(good);
  transport::Bytes truncated(valid.begin(), valid.begin() + 20);
  transport::Bytes xcdr2 = valid;
  xcdr2[1] = 0x07;  // D_CDR2_LE
  transport::Bytes garbage = {0x00, 0x01, 0x00, 0x00, 0xff, 0xff, 0xff, 0x7f};
  for (const auto* bad : {&truncated, &xcdr2, &garbage}) ASSERT_TRUE(raw->publish(*bad));
  ASSERT_TRUE(raw->publish(valid));

  ASSERT_TRUE(eventually([&] {
    std::lock_guard lock(mutex);
    return !received.empty() && sub->status().malformed == 3;
  }));
  std::lock_guard lock(mutex);
  ASSERT_EQ(received.size(), 1u);
  EXPECT_TRUE(received[0] == good);
  EXPECT_FALSE(sub->status().last_error.empty());
}

INSTANTIATE_TEST_SUITE_P(Pairings, Faults,
                         ::testing::Values(Pairing{Implementation::FastDds, Implementation::FastDds},
                                           Pairing{Implementation::CycloneDds, Implementation::CycloneDds},
                                           Pairing{Implementation::FastDds, Implementation::CycloneDds},
                                           Pairing{Implementation::CycloneDds, Implementation::FastDds}),
                         pairing_name);

}  // namespace
}  // namespace aeroact
