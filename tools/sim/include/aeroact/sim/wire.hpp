#pragma once
// The simulator's state as the messages it publishes, and back: one conversion used by the
// `aeroact-sim` process, the scripted pilot process and the batch evaluator, so the batch and
// distributed modes see bit-identical inputs.
#include <cstdint>

#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/geometry_msgs.hpp"
#include "aeroact/msg/nav_msgs.hpp"
#include "aeroact/msg/sensor_msgs.hpp"
#include "aeroact/msg/std_msgs.hpp"
#include "aeroact/sim/pilot.hpp"
#include "aeroact/sim/simulator.hpp"

namespace aeroact::sim {

// Ground truth as nav_msgs/Odometry: pose in `world`, twist in the body frame (child_frame_id
// `base_link`, the ROS convention).
nav_msgs::msg::Odometry ground_truth_message(const Simulator& sim, int64_t stamp_ns);
geometry_msgs::msg::PoseStamped mocap_message(const MocapSample& s, int64_t stamp_ns, const std::string& frame_id);
sensor_msgs::msg::Imu imu_message(const ImuSample& s, int64_t stamp_ns, const ImuParams& params);
sensor_msgs::msg::CameraInfo camera_info_message(const CameraModel& camera, int64_t stamp_ns);
aeroact_msgs::msg::SimStatus status_message(const Simulator& sim, int64_t stamp_ns, uint32_t vehicle_id,
                                            uint32_t episode);

// What the scripted pilot sees, from the two messages it subscribes to.
PilotObservation pilot_observation(const nav_msgs::msg::Odometry& odom, const aeroact_msgs::msg::SimStatus& status);
aeroact_msgs::msg::ControlCommand command_message(const RateCommand& cmd, int64_t stamp_ns, uint32_t vehicle_id,
                                                  uint64_t sequence);

}  // namespace aeroact::sim
