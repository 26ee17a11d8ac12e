// Separate processes on different DDS implementations exchange every message type, in both
// directions: this test process probes on one vendor, a child aeroact-dds-peer echoes on the
// other. The child is started and stopped by pid.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "aeroact/dds_demo/exchange.hpp"
#include "aeroact/msg/all.hpp"
#include "aeroact/process/child_process.hpp"
#include "support/dds.hpp"
#include "support/test_files.hpp"

namespace aeroact {
namespace {

using process::ChildProcess;
using transport::Implementation;

void exchange_with_peer(Implementation mine, Implementation peer, uint32_t domain) {
  ChildProcess echoer({AEROACT_DDS_PEER, "--role", "echo", "--implementation", transport::to_string(peer), "--domain",
                       std::to_string(domain), "--network", "loopback", "--namespace", "test"});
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
  auto echoer = std::make_unique<ChildProcess>(
      std::vector<std::string>{AEROACT_DDS_PEER, "--role", "echo", "--implementation", "cyclonedds", "--domain",
                               std::to_string(domain), "--network", "loopback", "--namespace", "test"});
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

namespace aeroact {
namespace {

// The shipped deploy/discovery profiles (unicast peers, no multicast), with their placeholder
// addresses set to 127.0.0.1: a Fast DDS process and a Cyclone DDS process configured only by
// those files (transport.network: default) find each other and exchange every type.
std::string profile_on_loopback(const std::string& name) {
  std::ifstream in(std::string(AEROACT_SOURCE_DIR) + "/deploy/discovery/" + name);
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  for (const char* placeholder : {"ONBOARD_IP", "OFFBOARD_IP", "THIS_HOST_IP"}) {
    for (size_t at; (at = xml.find(placeholder)) != std::string::npos;)
      xml.replace(at, std::strlen(placeholder), "127.0.0.1");
  }
  const std::string path = (test::temp_dir("discovery-profiles") / name).string();
  std::ofstream(path) << xml;
  return path;
}

TEST(DiscoveryProfiles, ShippedUnicastProfilesInteroperate) {
  const std::string fast_xml = profile_on_loopback("fastdds-unicast.xml");
  const std::string cyclone_xml = profile_on_loopback("cyclonedds-unicast.xml");
  const std::string domain = std::to_string(test::kDiscoveryProfiles);
  const std::string echo_log = (test::temp_dir("discovery-profiles") / "echo.log").string();
  process::ChildProcess echoer({AEROACT_DDS_PEER, "--role", "echo", "--implementation", "cyclonedds", "--domain",
                                domain, "--network", "default", "--namespace", "test"},
                               {{"CYCLONEDDS_URI", "file://" + cyclone_xml}}, echo_log);
  // Start the prober once the echoer holds its ports, as a user starting them one by one would.
  ASSERT_TRUE(process::wait_for_text(echo_log, "echoing", std::chrono::seconds(20)));
  process::ChildProcess prober({AEROACT_DDS_PEER, "--role", "probe", "--implementation", "fastdds", "--domain", domain,
                                "--network", "default", "--namespace", "test", "--samples", "1"},
                               {{"FASTRTPS_DEFAULT_PROFILES_FILE", fast_xml}});
  auto code = prober.wait(std::chrono::seconds(90));
  ASSERT_TRUE(code.has_value()) << "the prober did not finish";
  EXPECT_EQ(*code, 0) << "some type did not cross between the profile-configured processes";
  EXPECT_EQ(echoer.stop(), 0);
}

}  // namespace
}  // namespace aeroact
