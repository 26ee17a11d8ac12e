// Separate processes on different DDS implementations exchange every message type, in both
// directions: this test process probes on one vendor, a child aeroact-dds-peer echoes on the
// other. The child is started and stopped by pid.
#include <gtest/gtest.h>

#include "aeroact/dds_demo/exchange.hpp"
#include "aeroact/msg/all.hpp"
#include "aeroact/process/child_process.hpp"
#include "test_support.hpp"

namespace aeroact {
namespace {

using process::ChildProcess;
using transport::Implementation;

void exchange_with_peer(Implementation mine, Implementation peer, uint32_t domain) {
  ChildProcess echoer({AEROACT_DDS_PEER, "--role", "echo", "--implementation", transport::to_string(peer),
                       "--domain", std::to_string(domain), "--network", "loopback", "--namespace", "test"});
  transport::Node node(test::loopback_options("prober", mine, domain));
  dds_demo::ProbeOptions options;
  options.samples_per_type = 3;
  auto results = dds_demo::run_probe(node, options);
  for (const auto& r : results) EXPECT_TRUE(r.ok()) << r.type << ": sent " << r.sent << ", echoed " << r.echoed;
  EXPECT_TRUE(echoer.running()) << "the echoer died during the exchange";
  EXPECT_EQ(echoer.stop(), 0) << "the echoer must exit cleanly on SIGTERM";
}

TEST(ProcessInterop, FastDdsProcessAndCycloneDdsProcessExchangeEveryType) {
  exchange_with_peer(Implementation::FastDds, Implementation::CycloneDds, test::kProcessFastProbe);
}

TEST(ProcessInterop, CycloneDdsProcessAndFastDdsProcessExchangeEveryType) {
  exchange_with_peer(Implementation::CycloneDds, Implementation::FastDds, test::kProcessCycloneProbe);
}

TEST(ProcessInterop, PeerExitIsSeenAsUnmatched) {
  const uint32_t domain = test::kPeerDies;
  auto echoer = std::make_unique<ChildProcess>(std::vector<std::string>{
      AEROACT_DDS_PEER, "--role", "echo", "--implementation", "cyclonedds", "--domain", std::to_string(domain),
      "--network", "loopback", "--namespace", "test"});
  transport::Node node(test::loopback_options("watcher", Implementation::FastDds, domain));
  auto sub = node.create_subscription<geometry_msgs::msg::PoseStamped>("exchange/out/geometry_msgs_PoseStamped",
                                                                       transport::Qos::control(64));
  ASSERT_TRUE(test::eventually([&] { return sub->status().matched == 1; }));
  EXPECT_EQ(echoer->stop(), 0);
  EXPECT_TRUE(test::eventually([&] { return sub->status().matched == 0; }, std::chrono::seconds(15)))
      << "a publisher that left must be reported as gone";
}

}  // namespace
}  // namespace aeroact
