// The recorder and replay as processes over real DDS: samples published by this test are recorded
// by aeroact-record (exact counts, payloads, timing; the official reader agrees), and aeroact-replay
// republishes them in the same order with the original timing, or faster. Also: a publisher's own
// source timestamp reaches the subscriber on both vendors (the latency stages rely on it).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/recording/mcap.hpp"
#include "aeroact/time/time.hpp"
#include "support/dds.hpp"
#include "support/official_mcap.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
using transport::Implementation;
using transport::Qos;
namespace fs = std::filesystem;

const std::string kChunkType = "aeroact_msgs::msg::dds_::ActionChunk_";
const std::string kHeartbeatType = "aeroact_msgs::msg::dds_::Heartbeat_";

aeroact_msgs::msg::ActionChunk chunk(uint64_t seq) {
  aeroact_msgs::msg::ActionChunk c;
  c.sequence_number(seq);
  c.model_id("replay");
  for (size_t i = 0; i < c.actions().size(); ++i) c.actions()[i] = static_cast<float>(seq * 1000 + i);
  return c;
}

bool wait_for_log(const fs::path& log, const std::string& text, std::chrono::seconds timeout) {
  return test::eventually([&] { return test::read_file(log).find(text) != std::string::npos; }, timeout);
}

TEST(SourceTimestamps, APublishersOwnStampReachesTheSubscriberOnBothVendors) {
  for (auto [pub_impl, sub_impl] : {std::pair{Implementation::FastDds, Implementation::CycloneDds},
                                    std::pair{Implementation::CycloneDds, Implementation::FastDds}}) {
    transport::Node a(test::loopback_options("stamper", pub_impl, test::kSourceTimestamps));
    transport::Node b(test::loopback_options("reader", sub_impl, test::kSourceTimestamps));
    auto sub = b.create_subscription<aeroact_msgs::msg::ActionChunk>("stamps", Qos::control());
    auto pub = a.create_publisher<aeroact_msgs::msg::ActionChunk>("stamps", Qos::control());
    // Both ends: a reader drops samples from a writer it has not discovered yet.
    ASSERT_TRUE(test::eventually([&] { return pub->status().matched > 0 && sub->status().matched > 0; },
                                 std::chrono::seconds(10)));
    const int64_t given = 1'234'567'890'123'456'789;
    ASSERT_TRUE(pub->publish(chunk(1), given));
    transport::SampleInfo info;
    ASSERT_TRUE(sub->wait_for(std::chrono::seconds(5), &info));
    EXPECT_EQ(info.source_timestamp_ns, given);
    const int64_t before = time::SystemClock().now_ns();
    ASSERT_TRUE(pub->publish(chunk(2)));  // the vendor's own stamp: now
    ASSERT_TRUE(sub->wait_for(std::chrono::seconds(5), &info));
    EXPECT_NEAR(static_cast<double>(info.source_timestamp_ns - before) * 1e-9, 0.0, 0.5);
  }
}

class RecordReplay : public ::testing::Test {
 protected:
  // Records 60 chunks every 20 ms and 20 heartbeats (two types, one keyed) with aeroact-record.
  void SetUp() override {
    // Each test of the fixture records on a domain of its own (ctest runs them in parallel).
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    const uint32_t domain = name.rfind("Replay", 0) == 0 ? test::kReplayRecording : test::kRecordProcess;
    dir_ = test::temp_dir("record-replay-" + name.substr(0, 12));
    path_ = dir_ / "flight.mcap";
    process::ChildProcess recorder({AEROACT_RECORD_BIN, "--network", "loopback", "--domain", std::to_string(domain),
                                    "--quiet", "--implementation", "cyclonedds", "-o", path_.string(),
                                    "t/chunk:" + kChunkType + ":control", "t/heartbeat:" + kHeartbeatType + ":control"},
                                   {}, (dir_ / "recorder.log").string());
    ASSERT_TRUE(wait_for_log(dir_ / "recorder.log", "aeroact-record ready", std::chrono::seconds(15)))
        << test::read_file(dir_ / "recorder.log");
    auto opts = test::loopback_options("source", Implementation::FastDds, domain);
    opts.ns = "drone0";  // the recorder's namespace (its default)
    transport::Node node(opts);
    auto chunks = node.create_publisher<aeroact_msgs::msg::ActionChunk>("t/chunk", Qos::control(100));
    auto beats = node.create_publisher<aeroact_msgs::msg::Heartbeat>("t/heartbeat", Qos::control(100));
    ASSERT_TRUE(test::eventually([&] { return chunks->status().matched > 0 && beats->status().matched > 0; },
                                 std::chrono::seconds(10)));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    auto next = std::chrono::steady_clock::now();
    for (uint64_t k = 1; k <= 60; ++k) {
      std::this_thread::sleep_until(next);
      next += std::chrono::milliseconds(20);
      ASSERT_TRUE(chunks->publish(chunk(k)));
      if (k % 3 == 0) {
        aeroact_msgs::msg::Heartbeat hb;
        hb.vehicle_id(0);
        hb.node_id(static_cast<uint32_t>(k % 2));  // two instances of the keyed type
        hb.sequence_number(k);
        ASSERT_TRUE(beats->publish(hb));
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    ASSERT_EQ(recorder.stop(), 0) << test::read_file(dir_ / "recorder.log");  // SIGTERM: closes the file
  }

  fs::path dir_, path_;
};

TEST_F(RecordReplay, TheRecorderKeepsEverySampleWithItsTimingAndTheOfficialReaderAgrees) {
  const auto file = recording::read_mcap(path_.string());
  ASSERT_FALSE(file.truncated) << file.truncation;
  std::map<std::string, uint16_t> ids;
  for (const auto& [id, ch] : file.channels) ids[ch.topic] = id;
  ASSERT_TRUE(ids.count("/drone0/t/chunk") && ids.count("/drone0/t/heartbeat"));
  EXPECT_EQ(file.channels.at(ids["/drone0/t/chunk"]).metadata.at("dds_type"), kChunkType);
  std::vector<const recording::McapMessage*> chunks;
  size_t beats = 0;
  for (const auto& m : file.messages) {
    if (m.channel_id == ids["/drone0/t/chunk"]) chunks.push_back(&m);
    if (m.channel_id == ids["/drone0/t/heartbeat"]) ++beats;
  }
  ASSERT_EQ(chunks.size(), 60u);
  EXPECT_EQ(beats, 20u);
  for (size_t i = 0; i < chunks.size(); ++i) {
    EXPECT_EQ(chunks[i]->data, transport::serialize(chunk(i + 1))) << i;  // the wire bytes, untouched
    EXPECT_GT(chunks[i]->publish_time, 0u);
    if (i > 0) {
      const double dt = static_cast<double>(chunks[i]->log_time - chunks[i - 1]->log_time) * 1e-9;
      EXPECT_NEAR(dt, 0.020, 0.015) << i;
    }
  }
  const auto r = test::read_with_official_reader(path_.string(), {"/drone0/t/chunk:model_id"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.counts.at("/drone0/t/chunk"), 60u);
  EXPECT_EQ(r.counts.at("/drone0/t/heartbeat"), 20u);
  EXPECT_EQ(r.schema_encoding.at(kChunkType), "omgidl");
  EXPECT_EQ(r.values.at("/drone0/t/chunk:model_id"), "\"replay\"");
  EXPECT_EQ(r.decoded, 80u);
}

// Replays the recording into another domain and times what arrives.
struct Arrivals {
  std::vector<uint64_t> sequences;
  std::vector<double> at_s;  // steady clock
  size_t heartbeats = 0;
};

Arrivals replay(const fs::path& dir, const fs::path& path, const std::string& rate) {
  auto opts = test::loopback_options("sink", Implementation::CycloneDds, test::kReplayProcess);
  transport::Node node(opts);
  Arrivals a;
  std::mutex m;
  auto sub = node.create_subscription<aeroact_msgs::msg::ActionChunk>(
      "/drone0/t/chunk", Qos::control(100), [&](const aeroact_msgs::msg::ActionChunk& c, const transport::SampleInfo&) {
        std::lock_guard lock(m);
        a.sequences.push_back(c.sequence_number());
        a.at_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count());
      });
  auto hb = node.create_subscription<aeroact_msgs::msg::Heartbeat>(
      "/drone0/t/heartbeat", Qos::control(100), [&](const aeroact_msgs::msg::Heartbeat&, const transport::SampleInfo&) {
        std::lock_guard lock(m);
        ++a.heartbeats;
      });
  process::ChildProcess player(
      {AEROACT_REPLAY_BIN, path.string(), "--network", "loopback", "--domain", std::to_string(test::kReplayProcess),
       "--rate", rate, "--wait-subscribers", "10", "--quiet", "--implementation", "fastdds"},
      {}, (dir / ("replay-" + rate + ".log")).string());
  const auto code = player.wait(std::chrono::seconds(30));
  EXPECT_EQ(code.value_or(-1), 0) << test::read_file(dir / ("replay-" + rate + ".log"));
  test::eventually(
      [&] {
        std::lock_guard lock(m);
        return a.sequences.size() >= 60 && a.heartbeats >= 20;
      },
      std::chrono::seconds(5));
  std::lock_guard lock(m);
  return a;
}

TEST_F(RecordReplay, ReplayRepublishesInTheRecordedOrderWithTheOriginalTimingOrFaster) {
  const auto file = recording::read_mcap(path_.string());
  std::vector<double> recorded;  // log times of the chunks, s
  for (const auto& m : file.messages)
    if (file.channels.at(m.channel_id).topic == "/drone0/t/chunk")
      recorded.push_back(static_cast<double>(m.log_time) * 1e-9);
  ASSERT_EQ(recorded.size(), 60u);
  for (const std::string rate : {"1", "4"}) {
    SCOPED_TRACE("rate " + rate);
    const auto a = replay(dir_, path_, rate);
    ASSERT_EQ(a.sequences.size(), 60u);
    EXPECT_EQ(a.heartbeats, 20u);
    for (size_t i = 0; i < 60; ++i) EXPECT_EQ(a.sequences[i], i + 1);  // the recorded order
    // Each arrival against the schedule: (recorded log time since the first) / rate, anchored on
    // the median offset, not on the first arrival alone (its own delivery delay would shift every
    // other one by as much).
    const double scale = 1.0 / std::stod(rate);
    std::vector<double> offset;
    for (size_t i = 0; i < 60; ++i) offset.push_back((a.at_s[i] - a.at_s[0]) - (recorded[i] - recorded[0]) * scale);
    std::vector<double> sorted = offset;
    std::sort(sorted.begin(), sorted.end());
    const double anchor = sorted[sorted.size() / 2];
    std::vector<double> err;
    for (double d : offset) err.push_back(std::abs(d - anchor));
    std::sort(err.begin(), err.end());
    std::cout << "replay at rate " << rate << ": timing error median " << err[err.size() / 2] * 1e3 << " ms, worst "
              << err.back() * 1e3 << " ms\n";
    EXPECT_LT(err[err.size() / 2], 0.003) << "median timing error";
    EXPECT_LT(err.back(), 0.030) << "worst timing error";
  }
  // As fast as possible: all of it, in order, well under the recorded 1.2 s.
  const auto fast = replay(dir_, path_, "0");
  ASSERT_EQ(fast.sequences.size(), 60u);
  EXPECT_TRUE(std::is_sorted(fast.sequences.begin(), fast.sequences.end()));
  EXPECT_LT(fast.at_s.back() - fast.at_s.front(), 0.5 * (recorded.back() - recorded.front()));
}

TEST(RecordCli, RefusesAnUnknownTopicTypeAndAMissingOutputWithTheirNames) {
  const auto dir = test::temp_dir("record-cli");
  process::ChildProcess a({AEROACT_RECORD_BIN, "-o", (dir / "x.mcap").string(), "x:NoSuchType"}, {},
                          (dir / "a.log").string());
  EXPECT_EQ(a.wait(std::chrono::seconds(10)).value_or(-1), 3);
  EXPECT_NE(test::read_file(dir / "a.log").find("NoSuchType"), std::string::npos);
  process::ChildProcess b({AEROACT_RECORD_BIN, "t/chunk"}, {}, (dir / "b.log").string());
  EXPECT_EQ(b.wait(std::chrono::seconds(10)).value_or(-1), 2);
  process::ChildProcess c({AEROACT_REPLAY_BIN, (dir / "missing.mcap").string()}, {}, (dir / "c.log").string());
  EXPECT_EQ(c.wait(std::chrono::seconds(10)).value_or(-1), 3);
  EXPECT_NE(test::read_file(dir / "c.log").find("missing.mcap"), std::string::npos);
}

}  // namespace
