// Our MCAP writer and reader: what is written reads back byte for byte, through our reader and the
// official one (@mcap/core, with every message decoded from the IDL embedded in the file by
// Foxglove's independent CDR decoder); truncated and damaged files are told apart.
#include <gtest/gtest.h>

#include <set>

#include <filesystem>
#include <fstream>

#include "aeroact/config/config.hpp"
#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/sensor_msgs.hpp"
#include "aeroact/recording/catalog.hpp"
#include "aeroact/recording/mcap.hpp"
#include "aeroact/recording/recorder.hpp"
#include "aeroact/recording/replay.hpp"
#include "aeroact/transport/cdr.hpp"
#include "support/official_mcap.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;

std::vector<uint8_t> file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& p, const std::vector<uint8_t>& b) {
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<long>(b.size()));
}

aeroact_msgs::msg::ActionChunk chunk(uint64_t seq) {
  aeroact_msgs::msg::ActionChunk c;
  c.sequence_number(seq);
  c.model_id("test-model");
  c.vehicle_id(3);
  for (size_t i = 0; i < c.actions().size(); ++i) c.actions()[i] = static_cast<float>(seq) + 0.001f * i;
  c.t_obs().sec(100 + static_cast<int32_t>(seq));
  return c;
}

// Three channels of three types (one keyed, one with a byte sequence), in several chunks.
struct Written {
  std::vector<recording::McapMessage> messages;
  std::map<std::string, uint64_t> counts;
};

Written write_sample_file(const fs::path& path, size_t chunk_size) {
  recording::McapWriterOptions o;
  o.chunk_size = chunk_size;
  recording::McapWriter w(path.string(), o);
  const auto* chunk_type = recording::find_type("aeroact_msgs::msg::dds_::ActionChunk_");
  const auto* hb_type = recording::find_type("aeroact_msgs::msg::dds_::Heartbeat_");
  const auto* image_type = recording::find_type("sensor_msgs::msg::dds_::CompressedImage_");
  EXPECT_TRUE(chunk_type && hb_type && image_type);
  const uint16_t s1 = w.add_schema(chunk_type->name, "omgidl", chunk_type->idl);
  const uint16_t s2 = w.add_schema(hb_type->name, "omgidl", hb_type->idl);
  const uint16_t s3 = w.add_schema(image_type->name, "omgidl", image_type->idl);
  const uint16_t c1 = w.add_channel("/v/policy/action_chunk", s1, "cdr", {{"qos", "control"}});
  const uint16_t c2 = w.add_channel("/v/offboard/heartbeat", s2, "cdr", {{"qos", "control"}});
  const uint16_t c3 = w.add_channel("/v/camera/image/compressed", s3, "cdr", {{"qos", "sensor"}});
  w.add_metadata("aeroact", {{"test", "mcap_test"}});
  Written out;
  auto put = [&](uint16_t ch, const std::string& topic, uint64_t t, const std::vector<uint8_t>& data) {
    recording::McapMessage m{ch, static_cast<uint32_t>(out.messages.size() + 1), t, t - 1000, data};
    w.write(m.channel_id, m.sequence, m.log_time, m.publish_time, m.data);
    out.messages.push_back(m);
    ++out.counts[topic];
  };
  for (uint64_t k = 1; k <= 120; ++k) {
    const uint64_t t = 1'000'000'000ull + k * 10'000'000ull;
    put(c1, "/v/policy/action_chunk", t, transport::serialize(chunk(k)));
    if (k % 3 == 0) {
      aeroact_msgs::msg::Heartbeat hb;
      hb.vehicle_id(3);
      hb.node_id(7);
      hb.sequence_number(k);
      hb.node_name("aeroact_inference");
      put(c2, "/v/offboard/heartbeat", t + 1, transport::serialize(hb));
    }
    if (k % 10 == 0) {
      sensor_msgs::msg::CompressedImage img;
      img.format("jpeg");
      img.data(std::vector<uint8_t>(5000 + k, static_cast<uint8_t>(k)));
      put(c3, "/v/camera/image/compressed", t + 2, transport::serialize(img));
    }
  }
  w.close();
  return out;
}

TEST(Mcap, Crc32IsTheIeeePolynomial) {
  const std::string check = "123456789";
  EXPECT_EQ(recording::crc32({reinterpret_cast<const uint8_t*>(check.data()), check.size()}), 0xCBF43926u);
  // Incremental = whole.
  const auto a = recording::crc32({reinterpret_cast<const uint8_t*>(check.data()), 4});
  EXPECT_EQ(recording::crc32({reinterpret_cast<const uint8_t*>(check.data()) + 4, 5}, a), 0xCBF43926u);
}

TEST(Mcap, WhatIsWrittenReadsBackByteForByteAcrossChunks) {
  const auto dir = test::temp_dir("mcap-roundtrip");
  const auto path = dir / "a.mcap";
  const auto written = write_sample_file(path, 8 * 1024);  // many chunks
  const auto file = recording::read_mcap(path.string());
  EXPECT_FALSE(file.truncated);
  EXPECT_TRUE(file.has_summary);
  EXPECT_EQ(file.profile, "ros2");
  ASSERT_EQ(file.schemas.size(), 3u);
  EXPECT_EQ(file.schemas.at(1).name, "aeroact_msgs::msg::dds_::ActionChunk_");
  EXPECT_EQ(file.schemas.at(1).encoding, "omgidl");
  ASSERT_EQ(file.channels.size(), 3u);
  EXPECT_EQ(file.channels.at(2).topic, "/v/camera/image/compressed");
  EXPECT_EQ(file.metadata.at("aeroact").at("test"), "mcap_test");
  ASSERT_EQ(file.messages.size(), written.messages.size());
  for (size_t i = 0; i < written.messages.size(); ++i) {
    EXPECT_EQ(file.messages[i].channel_id, written.messages[i].channel_id);
    EXPECT_EQ(file.messages[i].sequence, written.messages[i].sequence);
    EXPECT_EQ(file.messages[i].log_time, written.messages[i].log_time);
    EXPECT_EQ(file.messages[i].publish_time, written.messages[i].publish_time);
    ASSERT_EQ(file.messages[i].data, written.messages[i].data) << "message " << i;
  }
  aeroact_msgs::msg::ActionChunk back;
  ASSERT_EQ(transport::deserialize(file.messages[0].data, back), "");
  EXPECT_EQ(back.model_id(), "test-model");
  const auto summary = recording::summarize(file);
  ASSERT_EQ(summary.channels.size(), 3u);
  EXPECT_EQ(summary.channels[0].messages, 120u);
  EXPECT_NEAR(summary.channels[0].rate_hz, 100.0, 1e-6);  // one per 10 ms
  EXPECT_EQ(summary.channels[0].gaps, 0u);
}

TEST(Mcap, TheOfficialReaderReadsOurFileAndDecodesEveryMessageFromTheEmbeddedIdl) {
  const auto dir = test::temp_dir("mcap-official");
  const auto path = dir / "b.mcap";
  const auto written = write_sample_file(path, 8 * 1024);
  const auto r = test::read_with_official_reader(
      path.string(),
      {"/v/policy/action_chunk:sequence_number", "/v/policy/action_chunk:actions.5", "/v/policy/action_chunk:model_id",
       "/v/offboard/heartbeat:node_name", "/v/offboard/heartbeat:node_id", "/v/camera/image/compressed:format"});
  ASSERT_EQ(r.exit_code, 0) << r.output << "\n(needs Node.js and `npm ci --prefix tests/mcap`)";
  EXPECT_EQ(r.schema_encoding.at("aeroact_msgs::msg::dds_::ActionChunk_"), "omgidl");
  EXPECT_EQ(r.schema_encoding.at("aeroact_msgs::msg::dds_::Heartbeat_"), "omgidl");
  EXPECT_EQ(r.channel_schema.at("/v/camera/image/compressed"), "sensor_msgs::msg::dds_::CompressedImage_");
  EXPECT_EQ(r.channel_encoding.at("/v/policy/action_chunk"), "cdr");
  for (const auto& [topic, n] : written.counts) {
    EXPECT_EQ(r.counts.at(topic), n) << topic;    // through the summary and the indexes
    EXPECT_EQ(r.streamed.at(topic), n) << topic;  // record by record
  }
  EXPECT_EQ(r.decoded, written.messages.size());
  EXPECT_EQ(r.statistics_messages, written.messages.size());
  EXPECT_EQ(r.values.at("/v/policy/action_chunk:sequence_number"), "1");
  EXPECT_NEAR(std::stod(r.values.at("/v/policy/action_chunk:actions.5")), 1.005, 1e-6);
  EXPECT_EQ(r.values.at("/v/policy/action_chunk:model_id"), "\"test-model\"");
  EXPECT_EQ(r.values.at("/v/offboard/heartbeat:node_name"), "\"aeroact_inference\"");
  EXPECT_EQ(r.values.at("/v/offboard/heartbeat:node_id"), "7");
  EXPECT_EQ(r.values.at("/v/camera/image/compressed:format"), "\"jpeg\"");
}

TEST(Mcap, EveryMessageTypeOfOursHasASchemaTheOfficialDecoderAccepts) {
  const auto dir = test::temp_dir("mcap-alltypes");
  const auto path = dir / "all.mcap";
  {
    recording::McapWriter w(path.string());
    for (const auto& name : recording::type_names()) {
      const auto* t = recording::find_type(name);
      ASSERT_TRUE(t);
      ASSERT_NE(t->idl.find("struct " + name.substr(name.rfind("::") + 2)), std::string::npos) << name;
      const uint16_t s = w.add_schema(name, "omgidl", t->idl);
      w.add_channel("/all/" + name, s, "cdr");
    }
    w.close();
  }
  const auto r = test::read_with_official_reader(path.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;  // parseIDL accepted every schema
  EXPECT_EQ(r.schema_encoding.size(), recording::type_names().size());
}

TEST(Mcap, ATruncatedFileYieldsWhatCameBeforeTheCutAndADamagedOneIsRefused) {
  const auto dir = test::temp_dir("mcap-damage");
  const auto path = dir / "c.mcap";
  const auto written = write_sample_file(path, 4 * 1024);
  const auto bytes = file_bytes(path);
  // Cut inside the data section, as a recorder killed mid-flight leaves it.
  for (size_t cut : {bytes.size() / 2, bytes.size() / 3, bytes.size() - 30}) {
    write_bytes(dir / "cut.mcap", std::vector<uint8_t>(bytes.begin(), bytes.begin() + static_cast<long>(cut)));
    const auto file = recording::read_mcap((dir / "cut.mcap").string());
    EXPECT_TRUE(file.truncated) << cut;
    EXPECT_FALSE(file.truncation.empty());
    ASSERT_LE(file.messages.size(), written.messages.size());
    if (cut < bytes.size() - 200) {
      EXPECT_LT(file.messages.size(), written.messages.size()) << cut;
    }
    for (size_t i = 0; i < file.messages.size(); ++i) ASSERT_EQ(file.messages[i].data, written.messages[i].data);
  }
  // One flipped byte inside a chunk's records: the chunk CRC names it.
  auto damaged = bytes;
  damaged[bytes.size() / 4] ^= 0x40;
  write_bytes(dir / "bad.mcap", damaged);
  try {
    recording::read_mcap((dir / "bad.mcap").string());
    FAIL() << "a damaged file was read";
  } catch (const recording::McapError& e) {
    EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
  }
  write_bytes(dir / "not.mcap", {'h', 'e', 'l', 'l', 'o', 0, 0, 0, 0, 0});
  EXPECT_THROW(recording::read_mcap((dir / "not.mcap").string()), recording::McapError);
}

TEST(Catalog, EveryStackTopicIsOnceInTheTableWithOneOfOurTypes) {
  auto cfg = config::Config::defaults();
  const auto topics = recording::stack_topics(cfg);
  EXPECT_GE(topics.size(), 20u);
  std::set<std::string> names;
  for (const auto& t : topics) {
    EXPECT_TRUE(recording::find_type(t.type)) << t.topic << " " << t.type;
    EXPECT_NO_THROW(recording::qos_by_name(t.qos)) << t.topic;
    EXPECT_TRUE(names.insert(t.topic).second) << t.topic << " is declared twice";
    EXPECT_FALSE(t.publisher.empty()) << t.topic;
  }
  EXPECT_THROW(recording::qos_by_name("fast"), std::invalid_argument);
  // A remap renames the topic for the recorder as for every node of that configuration.
  cfg.set("transport.remap=[\"camera/image/compressed:=camera/color/image_raw/compressed\"]");
  const auto remapped = recording::stack_topics(cfg);
  EXPECT_NO_THROW(recording::parse_topic_spec("camera/color/image_raw/compressed", remapped));
  EXPECT_THROW(recording::parse_topic_spec("camera/image/compressed", remapped), std::invalid_argument);
  const auto spec = recording::parse_topic_spec("kActionChunk", topics);
  EXPECT_EQ(spec.topic, "policy/action_chunk");
  EXPECT_EQ(spec.qos, "control");
  EXPECT_EQ(recording::parse_topic_spec("x/y:aeroact_msgs::msg::dds_::ClockOffset_:latched", topics).qos, "latched");
  EXPECT_THROW(recording::parse_topic_spec("no/such/topic", topics), std::invalid_argument);
  EXPECT_THROW(recording::parse_topic_spec("x:NotAType", topics), std::invalid_argument);
}

}  // namespace
