#include "aeroact/fc/px4_topics.hpp"

#include "aeroact/config/config.hpp"

namespace aeroact::fc {

Px4Release parse_px4_release(const std::string& text) {
  if (text == "1.15") return Px4Release::V1_15;
  if (text == "1.16") return Px4Release::V1_16;
  throw config::ConfigError("config key 'fc.px4.release': '" + text + "', expected 1.15 or 1.16");
}

const char* to_string(Px4Release r) {
  return r == Px4Release::V1_15 ? "1.15" : "1.16";
}

Px4Topics px4_topics(Px4Release release, const std::string& px4_namespace) {
  const std::string root = (px4_namespace.empty() ? "" : "/" + px4_namespace) + "/fmu/";
  Px4Topics t;
  t.offboard_control_mode = root + "in/offboard_control_mode";
  t.vehicle_rates_setpoint = root + "in/vehicle_rates_setpoint";
  t.vehicle_command = root + "in/vehicle_command";
  t.vehicle_visual_odometry = root + "in/vehicle_visual_odometry";
  // 1.16: VehicleStatus is at MESSAGE_VERSION 1; the others here are at 0 (no suffix).
  t.vehicle_status = root + (release == Px4Release::V1_16 ? "out/vehicle_status_v1" : "out/vehicle_status");
  t.vehicle_command_ack = root + "out/vehicle_command_ack";
  t.vehicle_odometry = root + "out/vehicle_odometry";
  t.sensor_combined = root + "out/sensor_combined";
  return t;
}

}  // namespace aeroact::fc
