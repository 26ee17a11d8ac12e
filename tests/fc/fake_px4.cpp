#include "fc/fake_px4.hpp"

#include "aeroact/time/time.hpp"

namespace aeroact::test {
namespace {

namespace px4 = px4_msgs::msg;
// The agent's QoS: its writers best effort + transient local (depth 1), its readers best effort.
const transport::Qos kAgentWriter{transport::Reliability::BestEffort, transport::Durability::TransientLocal, 1};
const transport::Qos kAgentReader = transport::Qos::sensor(10);

template <class Status>
Status make_status(bool armed, uint8_t nav_state, bool failsafe) {
  Status s;
  s.timestamp(static_cast<uint64_t>(time::system_now_ns() / 1000));
  s.arming_state(armed ? px4::VehicleStatus_Constants::ARMING_STATE_ARMED
                       : px4::VehicleStatus_Constants::ARMING_STATE_DISARMED);
  s.nav_state(nav_state);
  s.nav_state_user_intention(nav_state);
  s.failsafe(failsafe);
  s.vehicle_type(1);  // rotary wing
  s.system_id(1);
  s.component_id(1);
  s.pre_flight_checks_pass(true);
  return s;
}

}  // namespace

FakePx4::FakePx4(FakePx4Options options)
    : options_(std::move(options)), topics_(fc::px4_topics(options_.release, options_.px4_namespace)) {
  transport::NodeOptions o;
  o.name = "fake_px4";
  o.implementation = options_.implementation;
  o.domain_id = options_.domain;
  o.network = transport::NetworkMode::Loopback;
  node_ = std::make_unique<transport::Node>(o);
  const std::string wire = fc::kVehicleStatusWireType;
  if (options_.release == fc::Px4Release::V1_15)
    status_v1_15_ = node_->create_publisher<px4_msgs_v1_15::msg::dds_::VehicleStatus_>(
        topics_.vehicle_status, kAgentWriter,
        transport::type_support_as<px4_msgs_v1_15::msg::dds_::VehicleStatus_>(wire));
  else
    status_v1_16_ = node_->create_publisher<px4_msgs_v1_16::msg::dds_::VehicleStatus_>(
        topics_.vehicle_status, kAgentWriter,
        transport::type_support_as<px4_msgs_v1_16::msg::dds_::VehicleStatus_>(wire));
  ack_pub_ = node_->create_publisher<px4::dds_::VehicleCommandAck_>(topics_.vehicle_command_ack, kAgentWriter);
  odometry_pub_ = node_->create_publisher<px4::dds_::VehicleOdometry_>(topics_.vehicle_odometry, kAgentWriter);
  imu_pub_ = node_->create_publisher<px4::dds_::SensorCombined_>(topics_.sensor_combined, kAgentWriter);
  heartbeat_sub_ = node_->create_subscription<px4::dds_::OffboardControlMode_>(
      topics_.offboard_control_mode, kAgentReader,
      [this](const px4::dds_::OffboardControlMode_& m, const transport::SampleInfo&) {
        std::lock_guard lock(mutex_);
        const auto now = Clock::now();
        if (heartbeats_.empty() || now - heartbeats_.back() > std::chrono::duration<double>(options_.offboard_loss_s))
          stream_since_ = now;
        heartbeats_.push_back(now);
        last_heartbeat_ = m;
      });
  rates_sub_ = node_->create_subscription<px4::dds_::VehicleRatesSetpoint_>(
      topics_.vehicle_rates_setpoint, kAgentReader,
      [this](const px4::dds_::VehicleRatesSetpoint_& m, const transport::SampleInfo&) {
        std::lock_guard lock(mutex_);
        last_rates_ = m;
      });
  command_sub_ = node_->create_subscription<px4::dds_::VehicleCommand_>(
      topics_.vehicle_command, kAgentReader,
      [this](const px4::dds_::VehicleCommand_& c, const transport::SampleInfo&) { on_command(c); });
  visual_odometry_sub_ = node_->create_subscription<px4::dds_::VehicleOdometry_>(
      topics_.vehicle_visual_odometry, kAgentReader,
      [this](const px4::dds_::VehicleOdometry_& m, const transport::SampleInfo&) {
        std::lock_guard lock(mutex_);
        visual_odometry_.emplace_back(Clock::now(), m);
      });
  thread_ = std::thread([this] { run(); });
}

FakePx4::~FakePx4() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void FakePx4::publish_status() {
  if (status_v1_15_)
    status_v1_15_->publish(make_status<px4_msgs_v1_15::msg::dds_::VehicleStatus_>(armed_, nav_state_, failsafe_));
  else
    status_v1_16_->publish(make_status<px4_msgs_v1_16::msg::dds_::VehicleStatus_>(armed_, nav_state_, failsafe_));
}

void FakePx4::on_command(const px4::dds_::VehicleCommand_& c) {
  namespace vc = px4::VehicleCommand_Constants;
  namespace ac = px4::VehicleCommandAck_Constants;
  std::lock_guard lock(mutex_);
  const auto now = Clock::now();
  const bool signal = !heartbeats_.empty() &&
                      now - heartbeats_.back() < std::chrono::duration<double>(options_.offboard_loss_s) &&
                      last_heartbeat_ && last_heartbeat_->body_rate();
  uint8_t result = ac::VEHICLE_CMD_RESULT_UNSUPPORTED;
  if (c.target_system() != 1) {
    result = ac::VEHICLE_CMD_RESULT_DENIED;
  } else if (c.command() == vc::VEHICLE_CMD_DO_SET_MODE && c.param1() == 1.f &&
             c.param2() == vc::PX4_CUSTOM_MAIN_MODE_OFFBOARD) {
    const bool warm =
        signal && stream_since_ && now - *stream_since_ >= std::chrono::duration<double>(options_.offboard_warmup_s);
    result = warm ? ac::VEHICLE_CMD_RESULT_ACCEPTED : ac::VEHICLE_CMD_RESULT_TEMPORARILY_REJECTED;
    if (warm) nav_state_ = px4::VehicleStatus_Constants::NAVIGATION_STATE_OFFBOARD, failsafe_ = false;
  } else if (c.command() == vc::VEHICLE_CMD_COMPONENT_ARM_DISARM) {
    if (c.param1() == 1.f) {
      armed_ = true;
      result = ac::VEHICLE_CMD_RESULT_ACCEPTED;
    } else if (!in_air_ || c.param2() == vc::ARMING_FORCE) {
      armed_ = false;
      result = ac::VEHICLE_CMD_RESULT_ACCEPTED;
    } else {
      result = ac::VEHICLE_CMD_RESULT_TEMPORARILY_REJECTED;  // PX4: "not landed"
    }
  }
  commands_.push_back({now, c, result});
  px4::dds_::VehicleCommandAck_ ack;
  ack.timestamp(static_cast<uint64_t>(time::system_now_ns() / 1000));
  ack.command(c.command());
  ack.result(result);
  ack.target_system(c.source_system());
  ack.target_component(c.source_component());
  ack.from_external(false);
  ack_pub_->publish(ack);
  publish_status();
}

void FakePx4::run() {
  int tick = 0;
  while (!stop_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ++tick;
    std::lock_guard lock(mutex_);
    const auto now = Clock::now();
    const bool lost =
        heartbeats_.empty() || now - heartbeats_.back() > std::chrono::duration<double>(options_.offboard_loss_s);
    if (nav_state_ == px4::VehicleStatus_Constants::NAVIGATION_STATE_OFFBOARD && lost) {
      nav_state_ = px4::VehicleStatus_Constants::NAVIGATION_STATE_AUTO_LAND;  // COM_OBL_RC_ACT: land
      failsafe_ = true;
      ++failsafes_;
      publish_status();
    }
    if (tick % 10 == 0) publish_status();
    if (tick % 2 == 0) {
      const auto us = static_cast<uint64_t>(time::system_now_ns() / 1000);
      auto odom = options_.odometry;
      odom.timestamp(us), odom.timestamp_sample(us);
      odometry_pub_->publish(odom);
      auto imu = options_.imu;
      imu.timestamp(us);
      imu_pub_->publish(imu);
    }
  }
}

void FakePx4::set_in_air(bool in_air) {
  std::lock_guard lock(mutex_);
  in_air_ = in_air;
}
bool FakePx4::armed() const {
  std::lock_guard lock(mutex_);
  return armed_;
}
uint8_t FakePx4::nav_state() const {
  std::lock_guard lock(mutex_);
  return nav_state_;
}
bool FakePx4::failsafe() const {
  std::lock_guard lock(mutex_);
  return failsafe_;
}
int FakePx4::failsafes() const {
  std::lock_guard lock(mutex_);
  return failsafes_;
}
std::vector<ReceivedCommand> FakePx4::commands() const {
  std::lock_guard lock(mutex_);
  return commands_;
}
std::vector<FakePx4::Clock::time_point> FakePx4::heartbeat_arrivals() const {
  std::lock_guard lock(mutex_);
  return heartbeats_;
}
std::optional<px4::dds_::OffboardControlMode_> FakePx4::last_heartbeat() const {
  std::lock_guard lock(mutex_);
  return last_heartbeat_;
}
std::optional<px4::dds_::VehicleRatesSetpoint_> FakePx4::last_rates() const {
  std::lock_guard lock(mutex_);
  return last_rates_;
}
std::vector<std::pair<FakePx4::Clock::time_point, px4::dds_::VehicleOdometry_>> FakePx4::visual_odometry() const {
  std::lock_guard lock(mutex_);
  return visual_odometry_;
}
bool FakePx4::bridge_matched() const {
  const bool status = status_v1_15_ ? status_v1_15_->status().matched > 0 : status_v1_16_->status().matched > 0;
  return status && ack_pub_->status().matched > 0 && heartbeat_sub_->status().matched > 0 &&
         rates_sub_->status().matched > 0 && command_sub_->status().matched > 0 &&
         visual_odometry_sub_->status().matched > 0;
}

}  // namespace aeroact::test
