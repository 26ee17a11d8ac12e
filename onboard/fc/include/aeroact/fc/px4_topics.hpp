#pragma once
// Which PX4 release the bridge talks to decides its topic names and the layout of
// vehicle_status (idl/px4/): from 1.16 on, a message whose MESSAGE_VERSION is above 0 has the
// version in its topic name (vehicle_status_v1). Used by the bridge and by the tests' fake PX4.
#include <string>

namespace aeroact::fc {

enum class Px4Release { V1_15, V1_16 };

// "1.15" or "1.16"; anything else throws config::ConfigError naming fc.px4.release.
Px4Release parse_px4_release(const std::string& text);
const char* to_string(Px4Release r);

// PX4's topic names (ROS 2 style, absolute) under the agent's namespace (empty: none).
struct Px4Topics {
  // PX4's readers (the bridge writes).
  std::string offboard_control_mode, vehicle_rates_setpoint, vehicle_command, vehicle_visual_odometry;
  // PX4's writers (the bridge reads).
  std::string vehicle_status, vehicle_command_ack, vehicle_odometry, sensor_combined;
};
Px4Topics px4_topics(Px4Release release, const std::string& px4_namespace);

// The DDS type name of vehicle_status in every release (the C++ classes differ per release).
inline constexpr const char* kVehicleStatusWireType = "px4_msgs::msg::dds_::VehicleStatus_";

}  // namespace aeroact::fc
