#include "aeroact/fc/msp_bridge.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Geometry>

#include "aeroact/config/params.hpp"
#include "aeroact/fc/crsf.hpp"
#include "aeroact/log/log.hpp"
#include "aeroact/msg/eigen.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/topics/topics.hpp"

namespace aeroact::fc {
namespace {

constexpr const char* kLog = "fc-msp";

}  // namespace

MspBridgeSettings MspBridgeSettings::from_config(const config::Config& cfg) {
  MspBridgeSettings out;
  const std::string prefix = "fc.msp.";
#define AEROACT_PARAM(...) AEROACT_PARAM_READ(__VA_ARGS__)
#include "aeroact/fc/msp_bridge.params"
#undef AEROACT_PARAM
  if (out.msp_version != "v1" && out.msp_version != "v2")
    throw config::ConfigError("config key 'fc.msp.msp_version': '" + out.msp_version + "', expected v1 or v2");
  if (out.device.rfind("tcp:", 0) != 0 && !link::is_supported_baud(out.baud))
    throw config::ConfigError("config key 'fc.msp.baud': " + std::to_string(out.baud) +
                              " is not a standard rate (115200, 230400, 460800, 921600, 1000000, ...)");
  return out;
}

MspBridge::MspBridge(MspBridgeSettings settings, BetaflightRc rc, ThrustMap thrust,
                     std::unique_ptr<link::ByteStream> stream, transport::Node& node,
                     std::unique_ptr<link::ByteStream> crsf)
    : settings_(std::move(settings)),
      rc_(std::move(rc)),
      thrust_(std::move(thrust)),
      stream_(std::move(stream)),
      crsf_(std::move(crsf)),
      node_(node),
      version_(settings_.msp_version == "v1" ? msp::Version::V1 : msp::Version::V2),
      guard_(node.vehicle_id(), settings_.command_timeout_s, settings_.max_command_age_s,
             settings_.max_command_future_s),
      parser_([this](const msp::Frame& f) { on_reply(f); }) {
  imu_pub_ = node.create_publisher(topics::kImu);
  battery_pub_ = node.create_publisher(topics::kBattery);
  command_sub_ = node.create_subscription(
      topics::kFcCommand, [this](const aeroact_msgs::msg::ControlCommand& m, const transport::SampleInfo&) {
        const auto arrival = CommandGuard::Clock::now();
        std::lock_guard lock(mutex_);
        if (const auto why = guard_.offer(m, node_.clock().now_ns(), arrival)) {
          if (const auto line = guard_.report(*why, m.sequence_number())) log::warn(kLog, *line);
          return;
        }
        new_command_ = true;
        wake_.notify_one();
      });
  safety_sub_ = node.create_subscription(
      topics::kSafetyStatus, [this](const aeroact_msgs::msg::SafetyStatus& m, const transport::SampleInfo&) {
        if (m.action() != aeroact_msgs::msg::SafetyStatus_Constants::ACTION_FC_FAILSAFE) return;
        std::lock_guard lock(mutex_);
        fc_failsafe_said_ = CommandGuard::Clock::now();
      });
  writer_ = std::thread([this] { writer(); });
  reader_ = std::thread([this] { reader(); });
}

MspBridge::~MspBridge() {
  command_sub_.reset();
  safety_sub_.reset();
  stop_writer_ = true;
  wake_.notify_all();
  if (writer_.joinable()) writer_.join();
  // Never just go silent: Betaflight would hold the last sticks until its own failsafe.
  const bool gone = [&] {
    std::lock_guard lock(mutex_);
    return !link_lost_.empty();
  }();
  const auto disarm = rc_.disarmed();
  for (int i = 0; i < (gone ? 0 : settings_.shutdown_frames); ++i) {
    try {
      send_rc(disarm);
    } catch (const link::LinkError& e) {
      log::error(kLog, "shutdown disarm frames: ", e.what());
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // Read the FC's last replies before closing: unread data would reset a TCP link and drop
  // the frames just sent.
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  stop_reader_ = true;
  if (reader_.joinable()) reader_.join();
}

void MspBridge::lose_link(const std::string& why) {
  std::lock_guard lock(mutex_);
  if (link_lost_.empty())
    log::error(kLog, "the flight controller's link is gone (", why, "): exiting, its own failsafe flies");
  link_lost_ = why;
  lost_.notify_all();
}

bool MspBridge::wait_link_lost(const std::atomic<bool>& stop) {
  std::unique_lock lock(mutex_);
  while (!stop && link_lost_.empty()) lost_.wait_for(lock, std::chrono::milliseconds(50));
  return !link_lost_.empty();
}

msp::Frame MspBridge::rc_frame(const std::vector<uint16_t>& channels) const {
  msp::Frame f{version_, '<', msp::kSetRawRc, 0, {}};
  for (uint16_t v : channels) msp::put_u16(f.payload, v);
  return f;
}

void MspBridge::send_rc(const std::vector<uint16_t>& channels) {
  if (!crsf_) return send(rc_frame(channels));
  const auto frame = crsf::rc_channels_frame(channels);
  std::lock_guard lock(write_mutex_);
  crsf_->write(frame);
}

void MspBridge::send(const msp::Frame& f) {
  const auto bytes = msp::encode(f);
  std::lock_guard lock(write_mutex_);
  stream_->write(bytes);
}

void MspBridge::writer() {
  const auto period = std::chrono::duration<double>(1.0 / settings_.rc_rate_hz);
  const auto imu_period = settings_.imu_rate_hz > 0 ? std::chrono::duration<double>(1.0 / settings_.imu_rate_hz)
                                                    : std::chrono::duration<double>(1e9);
  const auto battery_period = settings_.battery_rate_hz > 0
                                  ? std::chrono::duration<double>(1.0 / settings_.battery_rate_hz)
                                  : std::chrono::duration<double>(1e9);
  auto next_imu = CommandGuard::Clock::now(), next_battery = next_imu;
  while (!stop_writer_) {
    std::vector<uint16_t> channels;
    std::optional<std::pair<uint64_t, CommandGuard::Clock::time_point>> carried;
    {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, period, [&] { return new_command_ || stop_writer_.load(); });
      if (stop_writer_) break;
      new_command_ = false;
      const auto now = CommandGuard::Clock::now();
      const auto cmd = guard_.current(now);
      const bool fly = cmd && cmd->arm;
      // Arming only from a frame whose arm switch was off (never a throttle dip in the air).
      if (fly && output_ == Output::Disarmed)
        arming_until_ = now + std::chrono::duration_cast<CommandGuard::Clock::duration>(
                                  std::chrono::duration<double>(settings_.arm_settle_s));
      Output out = Output::Disarmed;
      if (fly && now < arming_until_) {
        out = Output::Arming;
        channels = rc_.fly(Vec3::Zero(), 0.0);  // the switch on, throttle at minimum
      } else if (fly) {
        out = Output::Fly;
        channels = rc_.fly(Vec3(cmd->rate[0], cmd->rate[1], cmd->rate[2]), thrust_.throttle(cmd->thrust_n, battery_v_));
        if (cmd->sequence != last_sent_sequence_) carried = {cmd->sequence, guard_.last_arrival()};
      } else if (!cmd && rc_.has_failsafe_switch() && now - fc_failsafe_said_ < std::chrono::milliseconds(500)) {
        out = Output::FcFailsafe;
        channels = rc_.failsafe();  // the safety monitor's fc_failsafe: Betaflight's own procedure
        ++fc_failsafe_frames_;
      } else {
        channels = rc_.disarmed();
      }
      if (out != output_) {  // a change of what goes out
        if (out == Output::Disarmed) {
          ++failsafe_episodes_;
          log::warn(kLog, cmd ? "fc/command says disarm: throttle cut and disarm frames"
                              : "no fresh fc/command: throttle cut and disarm frames");
        } else if (out == Output::FcFailsafe) {
          log::warn(kLog, "the safety monitor's fc_failsafe: Betaflight's FAILSAFE switch on");
        } else if (out == Output::Fly) {
          log::info(kLog, "flying fc/command ", cmd->sequence);
        }
        output_ = out;
      }
    }
    try {
      send_rc(channels);
      ++rc_frames_;
      const auto now = CommandGuard::Clock::now();
      if (carried) {
        std::lock_guard lock(mutex_);
        last_sent_sequence_ = carried->first;
        latencies_.add(std::chrono::duration_cast<std::chrono::nanoseconds>(now - carried->second).count());
      }
      if (now >= next_imu) {
        next_imu = now + std::chrono::duration_cast<CommandGuard::Clock::duration>(imu_period);
        send({version_, '<', msp::kAttitude, 0, {}});
        send({version_, '<', msp::kRawImu, 0, {}});
      }
      if (now >= next_battery) {
        next_battery = now + std::chrono::duration_cast<CommandGuard::Clock::duration>(battery_period);
        send({version_, '<', msp::kAnalog, 0, {}});
      }
    } catch (const link::LinkError& e) {
      lose_link("writing to the FC: " + std::string(e.what()));
      return;
    }
  }
}

void MspBridge::reader() {
  std::vector<uint8_t> buffer(512);
  while (!stop_reader_) {
    try {
      const size_t n = stream_->read(buffer, std::chrono::milliseconds(20));
      if (n > 0) parser_.feed(std::span<const uint8_t>(buffer.data(), n));
    } catch (const link::LinkError& e) {
      lose_link("reading from " + stream_->describe() + ": " + e.what());
      return;
    }
  }
}

void MspBridge::on_reply(const msp::Frame& f) {
  if (f.direction == '!') {
    std::lock_guard lock(mutex_);
    if (++error_replies_ <= 3) log::warn(kLog, "the FC refused MSP command ", f.command);
    return;
  }
  if (f.direction != '>') return;
  const int64_t arrival = node_.clock().now_ns();
  try {
    switch (f.command) {
      case msp::kAttitude: {
        std::lock_guard lock(mutex_);
        const auto& s = settings_.gyro_signs;
        attitude_[0] = s.x() * msp::get_i16(f.payload, 0) * 0.1 * M_PI / 180;
        attitude_[1] = s.y() * msp::get_i16(f.payload, 2) * 0.1 * M_PI / 180;
        attitude_[2] = s.z() * msp::get_i16(f.payload, 4) * M_PI / 180;
        have_attitude_ = true;
        return;
      }
      case msp::kRawImu: {
        sensor_msgs::msg::Imu imu;
        imu.header().stamp(time::from_ns(arrival - time::from_seconds(settings_.imu_latency_s)));
        imu.header().frame_id("base_link");
        const double g = 9.80665 / settings_.acc_1g;
        const double dps = M_PI / 180;
        const auto& a = settings_.acc_signs;
        const auto& w = settings_.gyro_signs;
        imu.linear_acceleration().x(a.x() * g * msp::get_i16(f.payload, 0));
        imu.linear_acceleration().y(a.y() * g * msp::get_i16(f.payload, 2));
        imu.linear_acceleration().z(a.z() * g * msp::get_i16(f.payload, 4));
        imu.angular_velocity().x(w.x() * dps * msp::get_i16(f.payload, 6));
        imu.angular_velocity().y(w.y() * dps * msp::get_i16(f.payload, 8));
        imu.angular_velocity().z(w.z() * dps * msp::get_i16(f.payload, 10));
        {
          std::lock_guard lock(mutex_);
          if (have_attitude_) {
            // The FC's own attitude; its yaw is the FC's heading, not the mocap world's.
            const Eigen::Quaterniond q = Eigen::AngleAxisd(attitude_[2], Eigen::Vector3d::UnitZ()) *
                                         Eigen::AngleAxisd(attitude_[1], Eigen::Vector3d::UnitY()) *
                                         Eigen::AngleAxisd(attitude_[0], Eigen::Vector3d::UnitX());
            imu.orientation(msg::to_quaternion(q));
            imu.orientation_covariance()[0] = imu.orientation_covariance()[4] = 0.01;
            imu.orientation_covariance()[8] = 1e6;
          } else {
            imu.orientation_covariance()[0] = -1;  // ROS: no orientation
          }
          ++imu_published_;
        }
        imu_pub_->publish(imu);
        return;
      }
      case msp::kAnalog: {
        // vbat (0.1 V) u8, mAh drawn u16, rssi u16, amperage (0.01 A) i16, then (Betaflight 4+)
        // vbat (0.01 V) u16.
        if (f.payload.size() < 7) return;
        const double volts = f.payload.size() >= 9 ? msp::get_u16(f.payload, 7) * 0.01 : f.payload[0] * 0.1;
        sensor_msgs::msg::BatteryState b;
        b.header().stamp(time::from_ns(arrival));
        b.voltage(static_cast<float>(volts));
        b.current(static_cast<float>(-msp::get_i16(f.payload, 5) * 0.01));
        b.charge(static_cast<float>(-msp::get_u16(f.payload, 1) * 1e-3));
        b.temperature(NAN), b.capacity(NAN), b.design_capacity(NAN), b.percentage(NAN);
        b.power_supply_status(sensor_msgs::msg::BatteryState_Constants::POWER_SUPPLY_STATUS_DISCHARGING);
        b.power_supply_technology(sensor_msgs::msg::BatteryState_Constants::POWER_SUPPLY_TECHNOLOGY_LIPO);
        b.present(volts > 0.5);
        b.location("flight battery");
        {
          std::lock_guard lock(mutex_);
          battery_v_ = volts;
          ++battery_published_;
        }
        battery_pub_->publish(b);
        return;
      }
      default:
        return;  // SET_RAW_RC's empty ack, and what we did not ask for
    }
  } catch (const std::out_of_range&) {
    std::lock_guard lock(mutex_);
    ++error_replies_;  // a reply too short for its command
  }
}

std::string MspBridge::summary() const {
  std::lock_guard lock(mutex_);
  std::ostringstream out;
  const auto& p = parser_.stats();
  out << rc_frames_.load() << " RC frames to " << (crsf_ ? crsf_->describe() + " (CRSF)" : stream_->describe())
      << ", fc/command accepted " << guard_.accepted() << ", refused: " << guard_.describe_refusals()
      << ", failsafe episodes " << failsafe_episodes_ << ", FAILSAFE-switch frames " << fc_failsafe_frames_
      << "\n  telemetry: imu " << imu_published_ << ", battery " << battery_published_ << " (" << battery_v_
      << " V), MSP replies " << p.frames << ", bad checksums " << p.bad_checksum << ", garbage bytes "
      << p.garbage_bytes << ", error replies " << error_replies_;
  if (const auto l = latencies_.describe("commands"); !l.empty()) out << "\n  fc/command in -> RC frame out: " << l;
  return out.str();
}

}  // namespace aeroact::fc
