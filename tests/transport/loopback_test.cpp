// Real DDS between nodes of one process, for the four pairings of the two backends: every
// message type round-trips, keyed instances stay apart, latched samples reach late joiners.
#include <gtest/gtest.h>

#include <mutex>
#include <set>
#include <thread>

#include "aeroact/dds_demo/exchange.hpp"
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

const auto kPairings = ::testing::Values(Pairing{Implementation::FastDds, Implementation::FastDds},
                                         Pairing{Implementation::CycloneDds, Implementation::CycloneDds},
                                         Pairing{Implementation::FastDds, Implementation::CycloneDds},
                                         Pairing{Implementation::CycloneDds, Implementation::FastDds});

// Distinct domain per (test, pairing): parallel ctest runs never share one.
uint32_t domain_for(uint32_t base, const Pairing& p) {
  return base * 4 - 300 + static_cast<uint32_t>(p.publisher) * 2 + static_cast<uint32_t>(p.subscriber);
}

class Loopback : public ::testing::TestWithParam<Pairing> {};

TEST_P(Loopback, EveryMessageTypeRoundTrips) {
  const uint32_t domain = domain_for(test::kLoopbackAllTypes, GetParam());
  Node prober(loopback_options("prober", GetParam().publisher, domain));
  Node echoer(loopback_options("echoer", GetParam().subscriber, domain));
  std::atomic<bool> stop{false};
  std::thread echo([&] { dds_demo::run_echo(echoer, stop); });
  dds_demo::ProbeOptions options;
  options.samples_per_type = 2;
  auto results = dds_demo::run_probe(prober, options);
  stop = true;
  echo.join();
  ASSERT_EQ(results.size(), std::tuple_size_v<msg::AllMessageTypes>);
  for (const auto& r : results) EXPECT_TRUE(r.ok()) << r.type << ": sent " << r.sent << ", echoed " << r.echoed;
}

TEST_P(Loopback, KeyedInstancesStayApart) {
  const uint32_t domain = domain_for(test::kKeyedInstances, GetParam());
  Node a(loopback_options("a", GetParam().publisher, domain));
  using aeroact_msgs::msg::Heartbeat;
  // Transient-local keep-last 1 keeps one sample per instance: three instances keep three
  // samples, and the second write to instance (1,1) replaces its first. Only right if both
  // vendors derive the same instance from the key.
  auto pub = a.create_publisher<Heartbeat>("heartbeat", Qos::latched(1));
  for (auto [vehicle, node, seq] : {std::tuple{1u, 1u, 10ull}, {1u, 2u, 11ull}, {2u, 1u, 12ull}, {1u, 1u, 13ull}}) {
    Heartbeat hb;
    hb.vehicle_id(vehicle);
    hb.node_id(node);
    hb.sequence_number(seq);
    ASSERT_TRUE(pub->publish(hb));
  }
  Node b(loopback_options("b", GetParam().subscriber, domain));
  auto sub = b.create_subscription<Heartbeat>("heartbeat", Qos::latched(1));
  std::set<uint64_t> seen;
  eventually([&] {
    while (auto hb = sub->take()) seen.insert(hb->sequence_number());
    return seen.size() >= 3;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  while (auto hb = sub->take()) seen.insert(hb->sequence_number());
  EXPECT_EQ(seen, (std::set<uint64_t>{11, 12, 13}));
}

TEST_P(Loopback, LatchedSampleReachesALateSubscriber) {
  const uint32_t domain = domain_for(test::kLatched, GetParam());
  Node a(loopback_options("a", GetParam().publisher, domain));
  auto pub = a.create_publisher<aeroact_msgs::msg::FlightMode>("flight_mode", Qos::latched(1));
  for (uint8_t mode : {1, 2, 3}) {
    aeroact_msgs::msg::FlightMode m;
    m.mode(mode);
    m.reason("step");
    pub->publish(m);
  }
  Node b(loopback_options("b", GetParam().subscriber, domain));
  auto sub = b.create_subscription<aeroact_msgs::msg::FlightMode>("flight_mode", Qos::latched(1));
  auto m = sub->wait_for(std::chrono::seconds(10));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->mode(), 3) << "only the newest sample is kept for late joiners";
  EXPECT_FALSE(sub->wait_for(std::chrono::milliseconds(300)).has_value());
}

TEST_P(Loopback, LargeFragmentedSamplesArriveIntact) {
  const uint32_t domain = domain_for(test::kLargeSamples, GetParam());
  Node a(loopback_options("a", GetParam().publisher, domain));
  Node b(loopback_options("b", GetParam().subscriber, domain));
  using sensor_msgs::msg::Image;
  const Qos qos{transport::Reliability::Reliable, transport::Durability::TransientLocal, 16};
  auto pub = a.create_publisher<Image>("camera/image_raw", qos);
  auto sub = b.create_subscription<Image>("camera/image_raw", qos);
  ASSERT_TRUE(eventually([&] { return pub->status().matched == 1 && sub->status().matched == 1; }));
  constexpr int kFrames = 12;
  for (int f = 0; f < kFrames; ++f) {
    Image img;
    img.height(480);
    img.width(640);
    img.encoding("rgb8");
    img.step(640 * 3);
    img.header().stamp().sec(f);
    img.data().resize(640 * 480 * 3);
    for (size_t i = 0; i < img.data().size(); ++i) img.data()[i] = static_cast<uint8_t>((i * 131 + f * 7) >> 3);
    ASSERT_TRUE(pub->publish(img));
  }
  for (int f = 0; f < kFrames; ++f) {
    auto img = sub->wait_for(std::chrono::seconds(10));
    ASSERT_TRUE(img.has_value()) << "frame " << f << " missing";
    EXPECT_EQ(img->header().stamp().sec(), f) << "frames arrive in order";
    ASSERT_EQ(img->data().size(), 640u * 480u * 3u);
    size_t bad = 0;
    for (size_t i = 0; i < img->data().size(); ++i) {
      if (img->data()[i] != static_cast<uint8_t>((i * 131 + img->header().stamp().sec() * 7) >> 3)) {
        if (bad++ == 0) ADD_FAILURE() << "frame " << f << ": first wrong byte at " << i;
      }
    }
    EXPECT_EQ(bad, 0u);
  }
}

// The publisher serializes into a buffer it keeps, the reader takes into buffers it swaps, and a
// callback sees one message decoded into again and again: samples that grow, shrink and empty
// each arrive exactly as sent, nothing of a longer one before them left over.
TEST_P(Loopback, ReusedBuffersNeverLeakAnEarlierSample) {
  const uint32_t domain = domain_for(test::kReusedBuffers, GetParam());
  Node a(loopback_options("a", GetParam().publisher, domain));
  Node b(loopback_options("b", GetParam().subscriber, domain));
  using sensor_msgs::msg::Image;
  const Qos qos{transport::Reliability::Reliable, transport::Durability::Volatile, 16};
  std::mutex mutex;
  std::vector<std::pair<std::string, std::vector<uint8_t>>> seen;
  auto pub = a.create_publisher<Image>("camera/image_raw", qos);
  auto sub = b.create_subscription<Image>("camera/image_raw", qos, [&](const Image& m, const transport::SampleInfo&) {
    std::lock_guard lock(mutex);
    seen.emplace_back(m.encoding(), m.data());
  });
  ASSERT_TRUE(eventually([&] { return pub->status().matched == 1 && sub->status().matched == 1; }));
  const std::vector<size_t> sizes = {300000, 17, 0, 120000, 300001};
  for (size_t k = 0; k < sizes.size(); ++k) {
    Image img;
    img.encoding(k % 2 ? "mono8" : "rgb8-long-name");
    img.data().resize(sizes[k]);
    for (size_t i = 0; i < sizes[k]; ++i) img.data()[i] = static_cast<uint8_t>(i * 7 + k);
    ASSERT_TRUE(pub->publish(img));
    // One at a time: each callback's message follows a longer one.
    ASSERT_TRUE(eventually([&] {
      std::lock_guard lock(mutex);
      return seen.size() == k + 1;
    }));
  }
  std::lock_guard lock(mutex);
  for (size_t k = 0; k < sizes.size(); ++k) {
    EXPECT_EQ(seen[k].first, k % 2 ? "mono8" : "rgb8-long-name") << k;
    ASSERT_EQ(seen[k].second.size(), sizes[k]) << k;
    for (size_t i = 0; i < sizes[k]; ++i)
      if (seen[k].second[i] != static_cast<uint8_t>(i * 7 + k)) {
        ADD_FAILURE() << "sample " << k << ": wrong byte at " << i;
        break;
      }
  }
}

INSTANTIATE_TEST_SUITE_P(Pairings, Loopback, kPairings, pairing_name);

}  // namespace
}  // namespace aeroact

namespace aeroact {

// Regression: status() polled from one thread while the vendor delivers to a callback on
// another must not deadlock (the vendor holds its reader lock around on_data()).
TEST(Subscription, StatusWhileCallbacksAreDeliveredDoesNotDeadlock) {
  for (auto impl : {transport::Implementation::FastDds, transport::Implementation::CycloneDds}) {
    transport::Node node(test::loopback_options("status-poll", impl, test::kStatusWhileDelivering));
    std::atomic<int> received{0};
    auto sub = node.create_subscription<geometry_msgs::msg::Point>(
        "points", transport::Qos::control(100),
        [&](const geometry_msgs::msg::Point&, const transport::SampleInfo&) { ++received; });
    auto pub = node.create_publisher<geometry_msgs::msg::Point>("points", transport::Qos::control(100));
    ASSERT_TRUE(test::eventually([&] { return pub->status().matched > 0 && sub->status().matched > 0; }));
    std::atomic<bool> done{false};
    std::thread poller([&] {
      while (!done) (void)sub->status();
    });
    geometry_msgs::msg::Point p;
    for (int i = 0; i < 2000; ++i) {
      p.x(i);
      pub->publish(p);
    }
    const bool all = test::eventually([&] { return received.load() == 2000; }, std::chrono::milliseconds(20000));
    done = true;
    poller.join();
    EXPECT_TRUE(all) << test::name_of(impl) << ": " << received.load() << " of 2000 delivered";
  }
}

}  // namespace aeroact
