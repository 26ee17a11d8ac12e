// The NatNet codec against real Motive 2.1 packets (tests/mocap/data/natnet-v3) and what
// OptiTrack's own SampleClient printed for them; every layout 2.0 .. 4.1 by round trip; and
// malformed packets refused with their reason, never read out of bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>

#include "aeroact/mocap/natnet_codec.hpp"

namespace {

using namespace aeroact::mocap::natnet;

std::vector<uint8_t> golden(const std::string& name) {
  std::ifstream in(std::string(AEROACT_NATNET_DATA) + "/" + name, std::ios::binary);
  EXPECT_TRUE(in.good()) << name;
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// What the SampleClient printed for the first frame of its session (the frame recorded in
// mocapframe_packet_v3.bin), read from its output rather than copied into this test.
struct Printed {
  int frame_id = 0;
  double timestamp = 0, software_latency_ms = 0, system_latency_ms = 0;
  std::vector<std::array<double, 3>> other_markers;
  int rb_id = 0, rb_valid = 0;
  double rb_error = 0;
  std::array<double, 7> rb{};  // x y z qx qy qz qw
  struct Labeled {
    int model_id, marker_id, occluded, pc_solved, model_solved;
    double size, x, y, z;
  };
  std::vector<Labeled> labeled;
};

Printed first_printed_frame() {
  std::ifstream in(std::string(AEROACT_NATNET_DATA) + "/raw/SampleClient_output.txt");
  Printed p;
  std::string line;
  bool in_frame = false, rb_values_next = false;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, std::regex(R"(^FrameID : (\d+))"))) {
      if (in_frame) break;  // the second frame starts
      in_frame = true;
      p.frame_id = std::stoi(m[1]);
    }
    if (!in_frame) continue;
    if (std::regex_search(line, m, std::regex(R"(^Timestamp : ([\d.]+))"))) p.timestamp = std::stod(m[1]);
    if (std::regex_search(line, m, std::regex(R"(^Software latency : ([\d.]+))")))
      p.software_latency_ms = std::stod(m[1]);
    if (std::regex_search(line, m, std::regex(R"(^System latency : ([\d.]+))"))) p.system_latency_ms = std::stod(m[1]);
    if (std::regex_search(line, m, std::regex(R"(^Other Marker \d+ : (\S+)\s+(\S+)\s+(\S+))")))
      p.other_markers.push_back({std::stod(m[1]), std::stod(m[2]), std::stod(m[3])});
    if (std::regex_search(line, m, std::regex(R"(^Rigid Body \[ID=(\d+)\s+Error=([\d.]+)\s+Valid=(\d)\])"))) {
      p.rb_id = std::stoi(m[1]), p.rb_error = std::stod(m[2]), p.rb_valid = std::stoi(m[3]);
    }
    if (rb_values_next) {
      std::istringstream s(line);
      for (auto& v : p.rb) s >> v;
      rb_values_next = false;
    }
    if (line.find("\tx\ty\tz\tqx") == 0) rb_values_next = true;
    const std::regex labeled(
        R"(ModelID=(\d+), MarkerID=(\d+), Occluded=(\d), PCSolved=(\d), ModelSolved=(\d)\] \[size=([\d.]+)\] \[pos=([-\d.]+),([-\d.]+),([-\d.]+)\])");
    if (std::regex_search(line, m, labeled))
      p.labeled.push_back({std::stoi(m[1]), std::stoi(m[2]), std::stoi(m[3]), std::stoi(m[4]), std::stoi(m[5]),
                           std::stod(m[6]), std::stod(m[7]), std::stod(m[8]), std::stod(m[9])});
  }
  return p;
}

// The SampleClient prints two decimals: a decoded value matches when it rounds to the print.
void expect_printed(double decoded, double printed, const std::string& what) {
  EXPECT_NEAR(decoded, printed, 0.005 + 1e-9) << what;
}

TEST(NatNetGolden, ServerInfoOfMotive21) {
  const auto info = decode_server_info(golden("serverinfo_packet_v3.bin"));
  EXPECT_EQ(info.app_name, "Motive");
  EXPECT_EQ(info.app_version, (Version{2, 1, 0, 0}));
  EXPECT_EQ(info.natnet_version, (Version{3, 0, 0, 0}));
  ASSERT_TRUE(info.has_connection_info);
  EXPECT_EQ(info.clock_frequency_hz, 3312787u);  // 0x328c93 at payload offset 264
  EXPECT_EQ(info.data_port, kDefaultDataPort);
  EXPECT_TRUE(info.multicast);
  EXPECT_EQ(info.multicast_group, kDefaultMulticastGroup);
}

TEST(NatNetGolden, FrameMatchesWhatTheSampleClientPrinted) {
  const Printed p = first_printed_frame();
  ASSERT_EQ(p.frame_id, 162734);
  const uint64_t hz = decode_server_info(golden("serverinfo_packet_v3.bin")).clock_frequency_hz;
  const Frame f = decode_frame(golden("mocapframe_packet_v3.bin"), {3, 0, 0, 0});
  EXPECT_EQ(f.frame_number, p.frame_id);
  expect_printed(f.timestamp_s, p.timestamp, "timestamp");
  ASSERT_TRUE(f.has_tick_stamps);
  const auto ms = [hz](uint64_t ticks) { return static_cast<double>(ticks) * 1000.0 / static_cast<double>(hz); };
  expect_printed(ms(f.transmit_ticks - f.data_received_ticks), p.software_latency_ms, "software latency");
  expect_printed(ms(f.transmit_ticks - f.mid_exposure_ticks), p.system_latency_ms, "system latency");

  ASSERT_EQ(f.other_markers.size(), p.other_markers.size());
  for (size_t i = 0; i < f.other_markers.size(); ++i)
    for (int k = 0; k < 3; ++k) expect_printed(f.other_markers[i][k], p.other_markers[i][k], "other marker");

  ASSERT_EQ(f.rigid_bodies.size(), 1u);
  const RigidBody& b = f.rigid_bodies[0];
  EXPECT_EQ(b.id, p.rb_id);
  EXPECT_EQ(b.tracking_valid, p.rb_valid == 1);
  expect_printed(b.mean_error, p.rb_error, "mean error");
  for (int k = 0; k < 3; ++k) expect_printed(b.position[k], p.rb[k], "position");
  for (int k = 0; k < 4; ++k) expect_printed(b.orientation[k], p.rb[3 + k], "orientation (x y z w)");

  ASSERT_EQ(f.labeled_markers.size(), p.labeled.size());
  for (size_t i = 0; i < p.labeled.size(); ++i) {
    const auto& m = f.labeled_markers[i];
    const auto& e = p.labeled[i];
    EXPECT_EQ(m.model_id(), e.model_id);
    EXPECT_EQ(m.marker_id(), e.marker_id);
    EXPECT_EQ((m.params & 0x01) != 0, e.occluded == 1);
    EXPECT_EQ((m.params & 0x02) != 0, e.pc_solved == 1);
    EXPECT_EQ((m.params & 0x04) != 0, e.model_solved == 1);
    expect_printed(m.size, e.size, "marker size");
    expect_printed(m.position[0], e.x, "marker x");
    expect_printed(m.position[1], e.y, "marker y");
    expect_printed(m.position[2], e.z, "marker z");
  }
  EXPECT_EQ(f.skeletons + f.force_plates + f.devices, 0);
}

TEST(NatNetGolden, FrameWithAnOccludedMarker) {
  // Hand-worked from the bytes: two marker sets, rigid body 7 still tracked (params 0x0001) on
  // 4 of its 5 markers, marker 2 flagged occluded (params 0x000b), its stamps 8966.9 s in.
  const Frame f = decode_frame(golden("mocapframe_packet_occluded_v3.bin"), {3, 0, 0, 0});
  EXPECT_EQ(f.frame_number, 0x41acf);
  ASSERT_EQ(f.rigid_bodies.size(), 1u);
  EXPECT_EQ(f.rigid_bodies[0].id, 7);
  EXPECT_TRUE(f.rigid_bodies[0].tracking_valid);
  ASSERT_EQ(f.labeled_markers.size(), 4u);
  EXPECT_EQ(f.labeled_markers[0].model_id(), 7);
  EXPECT_EQ(f.labeled_markers[0].marker_id(), 2);
  EXPECT_EQ(f.labeled_markers[0].params & 0x01, 0x01);
  for (size_t i = 1; i < 4; ++i) EXPECT_EQ(f.labeled_markers[i].params & 0x01, 0) << i;
  EXPECT_NEAR(f.timestamp_s, 8966.9, 1e-9);
}

TEST(NatNetGolden, ModelDefinitionsNameTheRigidBody) {
  const auto defs = decode_model_definitions(golden("modeldef_packet_v3.bin"), {3, 0, 0, 0});
  ASSERT_EQ(defs.rigid_bodies.size(), 1u);
  EXPECT_EQ(defs.rigid_bodies[0].name, "RaceQuad");
  EXPECT_EQ(defs.rigid_bodies[0].id, first_printed_frame().rb_id);  // the body the frames stream
  EXPECT_EQ(defs.rigid_bodies[0].parent_id, -1);
  EXPECT_EQ(defs.rigid_bodies[0].markers.size(), 5u);
  EXPECT_EQ(defs.marker_sets, (std::vector<std::string>{"RaceQuad", "all"}));
}

TEST(NatNetGolden, ClientRequestsAreByteExact) {
  EXPECT_EQ(encode_connect("NatNetLib", {3, 0, 0, 0}), golden("connect_packet_v3.bin"));
  EXPECT_EQ(encode_request(kRequestModelDef), golden("requestmodeldef_packet_v3.bin"));
  const auto request = golden("echorequest_packet_v3.bin");
  const uint64_t stamp = decode_echo_request(request);
  EXPECT_EQ(encode_echo_request(stamp), request);
  const auto echo = decode_echo_response(golden("echoresponse_packet_v3.bin"));
  EXPECT_EQ(echo.request_stamp, stamp);  // the server echoes the client's stamp
  // ... and adds its own clock, in the frames' time base: seconds after frame 162734's stamps.
  const Frame f = decode_frame(golden("mocapframe_packet_v3.bin"), {3, 0, 0, 0});
  EXPECT_GT(echo.server_ticks, f.transmit_ticks);
  EXPECT_EQ(encode_echo_response(echo), golden("echoresponse_packet_v3.bin"));
}

// --- Every layout by round trip --------------------------------------------------------------

Frame sample_frame(const Version& v) {
  Frame f;
  f.frame_number = 4242;
  f.other_markers = {{0.1f, 0.2f, 0.3f}, {-1, 2, 3}};
  RigidBody a;
  a.id = 2, a.position = {1.5f, 2.5f, -0.5f}, a.orientation = {0.1f, 0.2f, 0.3f, 0.927362f};
  a.mean_error = 0.0007f, a.tracking_valid = true;
  RigidBody b = a;
  b.id = 9, b.tracking_valid = false, b.position = {-3, 0, 1};
  if (v.major < 3) a.markers = {{1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  f.rigid_bodies = {a, b};
  if (v.at_least(2, 3)) f.labeled_markers = {{(2 << 16) | 1, {0.5f, 0.6f, 0.7f}, 0.02f, 0x0a, 0.0001f}};
  f.timecode = 7, f.timecode_subframe = 1;
  f.timestamp_s = 1356.125;
  if (v.major >= 3) {
    f.has_tick_stamps = true;
    f.mid_exposure_ticks = 1'000'000, f.data_received_ticks = 1'002'000, f.transmit_ticks = 1'003'000;
  }
  if (v.at_least(4, 1)) f.precision_seconds = 99, f.precision_fraction = 12345;
  if (v.major < 3) f.latency_s = 0.004f;
  return f;
}

class NatNetLayout : public ::testing::TestWithParam<Version> {};

TEST_P(NatNetLayout, FrameRoundTrips) {
  const Version v = GetParam();
  const Frame in = sample_frame(v);
  const Frame out = decode_frame(encode_frame(in, v), v);
  EXPECT_EQ(out.frame_number, in.frame_number);
  EXPECT_EQ(out.other_markers, in.other_markers);
  ASSERT_EQ(out.rigid_bodies.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(out.rigid_bodies[i].id, in.rigid_bodies[i].id);
    EXPECT_EQ(out.rigid_bodies[i].position, in.rigid_bodies[i].position);
    EXPECT_EQ(out.rigid_bodies[i].orientation, in.rigid_bodies[i].orientation);
    EXPECT_EQ(out.rigid_bodies[i].markers, in.rigid_bodies[i].markers);
    if (v.major >= 2) {
      EXPECT_EQ(out.rigid_bodies[i].mean_error, in.rigid_bodies[i].mean_error);
    }
  }
  // Tracking validity exists from 2.6; before, every body reads as tracked.
  EXPECT_EQ(out.rigid_bodies[1].tracking_valid, !v.at_least(2, 6));
  EXPECT_EQ(out.labeled_markers.size(), in.labeled_markers.size());
  if (!in.labeled_markers.empty()) {
    EXPECT_EQ(out.labeled_markers[0].id, in.labeled_markers[0].id);
    EXPECT_EQ(out.labeled_markers[0].position, in.labeled_markers[0].position);
  }
  // Before 2.7 the timestamp was a float (1356.125 is exact in both).
  EXPECT_EQ(out.timestamp_s, in.timestamp_s);
  EXPECT_EQ(out.has_tick_stamps, v.major >= 3);
  EXPECT_EQ(out.mid_exposure_ticks, in.mid_exposure_ticks);
  EXPECT_EQ(out.transmit_ticks, in.transmit_ticks);
  EXPECT_EQ(out.precision_fraction, in.precision_fraction);
  EXPECT_FLOAT_EQ(out.latency_s, in.latency_s);
}

TEST_P(NatNetLayout, ModelDefinitionsRoundTrip) {
  const Version v = GetParam();
  ModelDefinitions in;
  in.rigid_bodies = {{"RaceQuad", 2, -1, {0, 0, 0}, {}}, {"Wand", 5, -1, {0.1f, 0, 0}, {}}};
  if (v.major >= 3) in.rigid_bodies[0].markers = {{0.1f, 0, 0}, {0, 0.1f, 0}};
  in.marker_sets = {"RaceQuad", "all"};
  const auto out = decode_model_definitions(encode_model_definitions(in, v), v);
  ASSERT_EQ(out.rigid_bodies.size(), 2u);
  EXPECT_EQ(out.rigid_bodies[0].name, v.major >= 2 ? "RaceQuad" : "");
  EXPECT_EQ(out.rigid_bodies[1].id, 5);
  EXPECT_EQ(out.rigid_bodies[0].markers, in.rigid_bodies[0].markers);
  EXPECT_EQ(out.marker_sets, in.marker_sets);
}

TEST_P(NatNetLayout, EveryTruncationIsRefusedNotOverread) {
  const Version v = GetParam();
  const auto packet = encode_frame(sample_frame(v), v);
  for (size_t n = 4; n + 1 < packet.size(); ++n) {
    // A payload cut short under a header that agrees with it (so the content must be checked).
    std::vector<uint8_t> cut(packet.begin(), packet.begin() + static_cast<std::ptrdiff_t>(n));
    const auto size = static_cast<uint16_t>(n - 4);
    std::memcpy(cut.data() + 2, &size, 2);
    EXPECT_THROW(decode_frame(cut, v), DecodeError) << "cut at " << n << " of " << packet.size();
  }
}

INSTANTIATE_TEST_SUITE_P(Versions, NatNetLayout,
                         ::testing::Values(Version{2, 0}, Version{2, 6}, Version{2, 7}, Version{2, 9}, Version{2, 11},
                                           Version{3, 0}, Version{3, 1}, Version{4, 0}, Version{4, 1}),
                         [](const auto& param_info) {
                           return "v" + std::to_string(param_info.param.major) + "_" +
                                  std::to_string(param_info.param.minor);
                         });

// --- Malformed packets and their reasons -----------------------------------------------------

Reason reason_of(const std::vector<uint8_t>& packet, const Version& v) {
  try {
    decode_frame(packet, v);
  } catch (const DecodeError& e) {
    return e.reason;
  }
  ADD_FAILURE() << "accepted";
  return Reason::UnsupportedVersion;
}

TEST(NatNetMalformed, EachIsRefusedWithItsReason) {
  const Version v{3, 0};
  const auto good = golden("mocapframe_packet_v3.bin");

  auto lost_fragment = good;  // the header still claims the whole payload
  lost_fragment.resize(100);
  EXPECT_EQ(reason_of(lost_fragment, v), Reason::Truncated);

  auto longer = good;
  longer.push_back(0);
  EXPECT_EQ(reason_of(longer, v), Reason::SizeMismatch);

  auto huge_count = good;  // the rigid-body count at payload offset 72 (after 5 other markers)
  const int32_t huge = 1 << 28;
  std::memcpy(huge_count.data() + 4 + 72, &huge, 4);
  EXPECT_EQ(reason_of(huge_count, v), Reason::BadCount);

  auto negative = good;
  const int32_t minus = -1;
  std::memcpy(negative.data() + 4 + 8, &minus, 4);  // other markers
  EXPECT_EQ(reason_of(negative, v), Reason::BadCount);

  auto nan = good;  // rigid body 2's x, after its id
  const float not_a_number = std::nanf("");
  std::memcpy(nan.data() + 4 + 76 + 4, &not_a_number, 4);
  EXPECT_EQ(reason_of(nan, v), Reason::NonFinite);

  auto not_a_frame = good;
  not_a_frame[0] = kModelDef;
  EXPECT_EQ(reason_of(not_a_frame, v), Reason::WrongMessage);

  EXPECT_EQ(reason_of(good, {5, 0}), Reason::UnsupportedVersion);
  EXPECT_EQ(reason_of({7, 0}, v), Reason::Truncated);
}

TEST(NatNetMalformed, AFrameReadWithTheWrongLayoutIsRefused) {
  // A 3.0 frame decoded as 2.x or 4.1 must not come out as plausible numbers.
  const auto good = golden("mocapframe_packet_v3.bin");
  for (const Version& wrong : {Version{2, 11}, Version{4, 1}}) EXPECT_THROW(decode_frame(good, wrong), DecodeError);
}

TEST(NatNetMalformed, ASectionWhoseSizeDisagreesIsRefused) {
  const Version v{4, 1};
  auto packet = encode_frame(sample_frame(v), v);
  // payload: frame number, marker sets (count, size), other markers (count, size, 2 x 12)...
  int32_t size = 0;
  std::memcpy(&size, packet.data() + 4 + 4 + 8 + 4, 4);
  ASSERT_EQ(size, 24);
  size += 4;
  std::memcpy(packet.data() + 4 + 4 + 8 + 4, &size, 4);
  EXPECT_EQ(reason_of(packet, v), Reason::SizeMismatch);
}

TEST(NatNetVersion, ParsesAndRefuses) {
  EXPECT_EQ(parse_version("3.0"), (Version{3, 0, 0, 0}));
  EXPECT_EQ(parse_version("4.1.0.0"), (Version{4, 1, 0, 0}));
  for (const char* bad : {"", "3.", "x", "3.0.0.0.1", "300.0", "3,0"})
    EXPECT_THROW(parse_version(bad), std::invalid_argument) << bad;
  EXPECT_TRUE(is_supported({2, 0}));
  EXPECT_TRUE(is_supported({4, 1}));
  EXPECT_FALSE(is_supported({1, 9}));
  EXPECT_FALSE(is_supported({4, 2}));
}

}  // namespace
