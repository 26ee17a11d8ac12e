// The PX4 bridge's pieces: ENU/FLU <-> NED/FRD against hand-worked cases, the CDR bytes of each
// message it sends against hand-worked layouts (offsets by XCDR1's alignment rules), the two
// releases' vehicle_status layouts refusing each other, PX4's topic names per release, and the
// linear thrust model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "aeroact/fc/px4_frames.hpp"
#include "aeroact/fc/px4_topics.hpp"
#include "aeroact/fc/thrust_map.hpp"
#include "aeroact/transport/cdr.hpp"
#include "px4_msgs.h"
#include "px4_vehicle_status.h"

namespace {

using namespace aeroact;
using fc::frames::attitude_enu_flu_ned_frd;
using fc::frames::enu_ned;
using fc::frames::flu_frd;
namespace px4 = px4_msgs::msg::dds_;

// A little-endian CDR body written by offset, behind the encapsulation header of plain CDR LE.
class Layout {
 public:
  explicit Layout(size_t body_size) : body_(body_size, 0) {}
  template <class T>
  Layout& at(size_t offset, T value) {
    std::memcpy(body_.data() + offset, &value, sizeof value);  // x86-64 and arm64: little endian
    return *this;
  }
  transport::Bytes payload() const {
    transport::Bytes out(4 + body_.size(), 0);
    out[1] = 0x01;  // CDR little endian; out[3]: the padding count
    std::copy(body_.begin(), body_.end(), out.begin() + 4);
    const size_t pad = (4 - out.size() % 4) % 4;
    out.resize(out.size() + pad, 0);
    out[3] = static_cast<uint8_t>(pad);
    return out;
  }

 private:
  std::vector<uint8_t> body_;
};

TEST(Px4Frames, WorldAndBodyVectors) {
  EXPECT_EQ(enu_ned({1, 2, 3}), Eigen::Vector3d(2, 1, -3));  // east 1, north 2, up 3
  EXPECT_EQ(enu_ned(enu_ned({1, 2, 3})), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(flu_frd({0.1, 0.2, 0.3}), Eigen::Vector3d(0.1, -0.2, -0.3));  // roll right-wing-down stays +
}

TEST(Px4Frames, AttitudeHandWorked) {
  const auto near = [](const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
    return a.angularDistance(b) < 1e-9;
  };
  // Level, nose east: identity in ENU/FLU; PX4's heading 90 deg (yaw about down).
  EXPECT_TRUE(near(attitude_enu_flu_ned_frd(Eigen::Quaterniond::Identity()),
                   Eigen::Quaterniond(std::cos(M_PI / 4), 0, 0, std::sin(M_PI / 4))));
  // Level, nose north: yaw +90 deg in ENU; heading 0 in NED.
  EXPECT_TRUE(near(attitude_enu_flu_ned_frd(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()))),
                   Eigen::Quaterniond::Identity()));
  // Nose east, rolled 30 deg right wing down (FLU: +30 deg about forward lifts the left wing): in NED the nose
  // points east (0, 1, 0) and the right wing (FRD +y) points south and down (-cos30, 0, sin30).
  const Eigen::Quaterniond rolled(Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitX()));
  const Eigen::Matrix3d r = attitude_enu_flu_ned_frd(rolled).toRotationMatrix();
  EXPECT_NEAR((r * Eigen::Vector3d::UnitX() - Eigen::Vector3d(0, 1, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((r * Eigen::Vector3d::UnitY() - Eigen::Vector3d(-std::cos(M_PI / 6), 0, std::sin(M_PI / 6))).norm(), 0,
              1e-12);
  // The map is its own inverse, and keeps w >= 0.
  const Eigen::Quaterniond q = Eigen::Quaterniond(0.3, -0.5, 0.7, 0.2).normalized();
  const auto there = attitude_enu_flu_ned_frd(q);
  EXPECT_GE(there.w(), 0);
  EXPECT_TRUE(near(attitude_enu_flu_ned_frd(there), q));
}

TEST(Px4Cdr, OffboardControlModeBytes) {
  px4::OffboardControlMode_ m;
  m.timestamp(0x0102030405060708ull);
  m.body_rate(true);
  // u64 at 0, seven booleans at 8..14 (body_rate the fifth), 15 bytes, padded to 16 after the header.
  EXPECT_EQ(transport::serialize(m), Layout(15).at<uint64_t>(0, 0x0102030405060708ull).at<uint8_t>(12, 1).payload());
  EXPECT_EQ(transport::serialize(m).size(), 20u);
}

TEST(Px4Cdr, VehicleRatesSetpointBytes) {
  px4::VehicleRatesSetpoint_ m;
  m.timestamp(1000);
  m.roll(0.5f), m.pitch(-0.25f), m.yaw(1.0f);
  m.thrust_body({0.f, 0.f, -0.5f});
  // u64 0..8, roll/pitch/yaw 8..20, thrust_body 20..32, reset_integral at 32: 33 bytes.
  const auto expected = Layout(33)
                            .at<uint64_t>(0, 1000)
                            .at<float>(8, 0.5f)
                            .at<float>(12, -0.25f)
                            .at<float>(16, 1.0f)
                            .at<float>(28, -0.5f)
                            .payload();
  EXPECT_EQ(transport::serialize(m), expected);
  EXPECT_EQ(expected[3], 3);  // 37 bytes padded to 40
}

TEST(Px4Cdr, VehicleCommandBytes) {
  px4::VehicleCommand_ m;
  m.timestamp(1);
  m.param1(1.f), m.param2(6.f);
  m.param5(2.5), m.param6(-1.0);
  m.command(176);
  m.target_system(1), m.target_component(1), m.source_system(1), m.source_component(191);
  m.from_external(true);
  // param1..4 at 8..24, the doubles param5/param6 at 24 and 32 (8-aligned), param7 40..44,
  // command 44..48, the three u8 at 48..50, source_component (u16) 2-aligned at 52,
  // confirmation 54, from_external 55: 56 bytes.
  const auto expected = Layout(56)
                            .at<uint64_t>(0, 1)
                            .at<float>(8, 1.f)
                            .at<float>(12, 6.f)
                            .at<double>(24, 2.5)
                            .at<double>(32, -1.0)
                            .at<uint32_t>(44, 176)
                            .at<uint8_t>(48, 1)
                            .at<uint8_t>(49, 1)
                            .at<uint8_t>(50, 1)
                            .at<uint16_t>(52, 191)
                            .at<uint8_t>(55, 1)
                            .payload();
  EXPECT_EQ(transport::serialize(m), expected);
}

TEST(Px4Cdr, VehicleOdometryBytes) {
  px4::VehicleOdometry_ m;
  m.timestamp(2), m.timestamp_sample(3);
  m.pose_frame(1);
  m.position({1.f, 2.f, -3.f});
  m.q({1.f, 0.f, 0.f, 0.f});
  m.velocity_frame(3);
  m.velocity({0.5f, 0.f, 0.f});
  m.position_variance({0.01f, 0.01f, 0.01f});
  m.reset_counter(7);
  m.quality(-1);
  // pose_frame at 16, position 4-aligned at 20..32, q 32..48, velocity_frame 48, velocity at
  // 52..64, angular_velocity 64..76, the variances 76..112, reset_counter 112, quality 113.
  const auto expected = Layout(114)
                            .at<uint64_t>(0, 2)
                            .at<uint64_t>(8, 3)
                            .at<uint8_t>(16, 1)
                            .at<float>(20, 1.f)
                            .at<float>(24, 2.f)
                            .at<float>(28, -3.f)
                            .at<float>(32, 1.f)
                            .at<uint8_t>(48, 3)
                            .at<float>(52, 0.5f)
                            .at<float>(76, 0.01f)
                            .at<float>(80, 0.01f)
                            .at<float>(84, 0.01f)
                            .at<uint8_t>(112, 7)
                            .at<int8_t>(113, -1)
                            .payload();
  EXPECT_EQ(transport::serialize(m), expected);
}

// What PX4 sends, decoded from hand-laid bytes.
TEST(Px4Cdr, VehicleCommandAckFromBytes) {
  // command 8..12, result 12, result_param1 13, result_param2 (i32) 4-aligned at 16,
  // target_system 20, target_component (u16) at 22, from_external 24: 25 bytes.
  const auto bytes = Layout(25)
                         .at<uint64_t>(0, 77)
                         .at<uint32_t>(8, 400)
                         .at<uint8_t>(12, 1)
                         .at<uint8_t>(13, 9)
                         .at<int32_t>(16, -2)
                         .at<uint8_t>(20, 1)
                         .at<uint16_t>(22, 191)
                         .at<uint8_t>(24, 1)
                         .payload();
  px4::VehicleCommandAck_ m;
  ASSERT_EQ(transport::deserialize(bytes, m), "");
  EXPECT_EQ(m.timestamp(), 77u);
  EXPECT_EQ(m.command(), 400u);
  EXPECT_EQ(m.result(), 1);
  EXPECT_EQ(m.result_param1(), 9);
  EXPECT_EQ(m.result_param2(), -2);
  EXPECT_EQ(m.target_system(), 1);
  EXPECT_EQ(m.target_component(), 191);
  EXPECT_TRUE(m.from_external());
  EXPECT_EQ(transport::serialize(m), bytes);
}

TEST(Px4Cdr, SensorCombinedFromBytes) {
  // gyro 8..20, gyro_integral_dt 20..24, accelerometer_timestamp_relative 24..28, accel 28..40,
  // accelerometer_integral_dt 40..44, the four u8 counters 44..48.
  const auto bytes = Layout(48)
                         .at<uint64_t>(0, 5)
                         .at<float>(8, 0.25f)
                         .at<float>(16, -1.5f)
                         .at<uint32_t>(20, 4000)
                         .at<int32_t>(24, -100)
                         .at<float>(36, -9.75f)
                         .at<uint32_t>(40, 4000)
                         .at<uint8_t>(47, 3)
                         .payload();
  px4::SensorCombined_ m;
  ASSERT_EQ(transport::deserialize(bytes, m), "");
  EXPECT_EQ(m.gyro_rad()[0], 0.25f);
  EXPECT_EQ(m.gyro_rad()[2], -1.5f);
  EXPECT_EQ(m.gyro_integral_dt(), 4000u);
  EXPECT_EQ(m.accelerometer_timestamp_relative(), -100);
  EXPECT_EQ(m.accelerometer_m_s2()[2], -9.75f);
  EXPECT_EQ(m.gyro_calibration_count(), 3);
}

TEST(Px4Cdr, VehicleStatusLayoutsOfTheReleasesRefuseEachOther) {
  px4_msgs_v1_16::msg::dds_::VehicleStatus_ v16;
  v16.arming_state(2), v16.nav_state(14), v16.pre_flight_checks_pass(true);
  px4_msgs_v1_15::msg::dds_::VehicleStatus_ v15;
  v15.arming_state(2), v15.nav_state(14), v15.pre_flight_checks_pass(true);
  const auto b16 = transport::serialize(v16), b15 = transport::serialize(v15);
  // 1.16: 80 bytes (the two avoidance flags of 1.15 gone), 1.15: 82.
  EXPECT_EQ(b16.size(), 4u + 80u);
  EXPECT_EQ(b15.size(), 4u + 84u);
  EXPECT_EQ(b16[4 + 24], 2);   // arming_state
  EXPECT_EQ(b16[4 + 41], 14);  // nav_state, after nav_state_timestamp (32..40) and the user intention
  EXPECT_EQ(b16[4 + 79], 1);   // pre_flight_checks_pass, the last byte
  EXPECT_EQ(b15[4 + 81], 1);
  px4_msgs_v1_15::msg::dds_::VehicleStatus_ as15;
  px4_msgs_v1_16::msg::dds_::VehicleStatus_ as16;
  EXPECT_NE(transport::deserialize(b16, as15).find("ends before the message"), std::string::npos);
  EXPECT_NE(transport::deserialize(b15, as16).find("left over"), std::string::npos);
  EXPECT_EQ(transport::deserialize(b16, as16), "");
  EXPECT_EQ(as16.nav_state(), 14);
  // Both go on the wire under PX4's one name.
  EXPECT_EQ(transport::type_support_as<px4_msgs_v1_15::msg::dds_::VehicleStatus_>(fc::kVehicleStatusWireType).name,
            "px4_msgs::msg::dds_::VehicleStatus_");
  EXPECT_EQ(transport::type_support<px4::VehicleOdometry_>().name, "px4_msgs::msg::dds_::VehicleOdometry_");
}

TEST(Px4Topics, NamesPerReleaseAndNamespace) {
  const auto t15 = fc::px4_topics(fc::Px4Release::V1_15, "");
  const auto t16 = fc::px4_topics(fc::Px4Release::V1_16, "px4_1");
  EXPECT_EQ(t15.vehicle_status, "/fmu/out/vehicle_status");
  EXPECT_EQ(t16.vehicle_status, "/px4_1/fmu/out/vehicle_status_v1");
  EXPECT_EQ(t15.offboard_control_mode, "/fmu/in/offboard_control_mode");
  EXPECT_EQ(t16.vehicle_visual_odometry, "/px4_1/fmu/in/vehicle_visual_odometry");
  EXPECT_EQ(t16.vehicle_command_ack, "/px4_1/fmu/out/vehicle_command_ack");
  EXPECT_EQ(fc::parse_px4_release("1.15"), fc::Px4Release::V1_15);
  EXPECT_THROW(fc::parse_px4_release("1.14"), std::exception);
}

TEST(ThrustMap, LinearModelForPx4) {
  fc::ThrustMapSettings s;
  s.model = "linear";
  s.hover_throttle = 0.4;
  s.voltage_compensation = false;
  const double hover_n = 0.6 * 9.81;
  fc::ThrustMap map(s, hover_n);
  EXPECT_NEAR(map.throttle(hover_n), 0.4, 1e-12);
  EXPECT_NEAR(map.throttle(hover_n / 2), 0.2, 1e-12);  // linear: half the thrust, half the command
  EXPECT_NEAR(map.thrust(0.3), hover_n * 0.3 / 0.4, 1e-12);
  EXPECT_NEAR(map.throttle(hover_n * 10), s.max_throttle, 1e-12);
  EXPECT_EQ(map.throttle(NAN), 0.0);
}

}  // namespace
