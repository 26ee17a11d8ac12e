#include "aeroact/sim/wire.hpp"

#include "aeroact/msg/eigen.hpp"
#include "aeroact/time/time.hpp"

namespace aeroact::sim {
namespace {

std_msgs::msg::Header header(int64_t stamp_ns, const std::string& frame) {
  std_msgs::msg::Header h;
  h.stamp(time::from_ns(stamp_ns));
  h.frame_id(frame);
  return h;
}

}  // namespace

nav_msgs::msg::Odometry ground_truth_message(const Simulator& sim, int64_t stamp_ns) {
  const auto& s = sim.truth();
  nav_msgs::msg::Odometry m;
  m.header(header(stamp_ns, "world"));
  m.child_frame_id("base_link");
  m.pose().pose().position(msg::to_point(s.p));
  m.pose().pose().orientation(msg::to_quaternion(s.q));
  m.twist().twist().linear(msg::to_vector3(s.q.conjugate() * s.v));
  m.twist().twist().angular(msg::to_vector3(s.w));
  return m;
}

geometry_msgs::msg::PoseStamped mocap_message(const MocapSample& s, int64_t stamp_ns, const std::string& frame_id) {
  geometry_msgs::msg::PoseStamped m;
  m.header(header(stamp_ns, frame_id));
  m.pose().position(msg::to_point(s.position));
  m.pose().orientation(msg::to_quaternion(s.orientation));
  return m;
}

sensor_msgs::msg::Imu imu_message(const ImuSample& s, int64_t stamp_ns, const ImuParams& params) {
  sensor_msgs::msg::Imu m;
  m.header(header(stamp_ns, "imu_link"));
  // No orientation estimate: covariance[0] = -1 says so (sensor_msgs/Imu convention).
  m.orientation_covariance()[0] = -1;
  m.angular_velocity(msg::to_vector3(s.angular_velocity));
  m.linear_acceleration(msg::to_vector3(s.specific_force));
  for (int i = 0; i < 3; ++i) {
    m.angular_velocity_covariance()[i * 4] = params.gyro_noise * params.gyro_noise;
    m.linear_acceleration_covariance()[i * 4] = params.accel_noise * params.accel_noise;
  }
  return m;
}

sensor_msgs::msg::CameraInfo camera_info_message(const CameraModel& c, int64_t stamp_ns) {
  sensor_msgs::msg::CameraInfo m;
  m.header(header(stamp_ns, "camera_optical"));
  m.width(c.width);
  m.height(c.height);
  m.distortion_model("plumb_bob");
  m.d(std::vector<double>(5, 0.0));
  m.k({c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1});
  m.r({1, 0, 0, 0, 1, 0, 0, 0, 1});
  m.p({c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0});
  return m;
}

aeroact_msgs::msg::SimStatus status_message(const Simulator& sim, int64_t stamp_ns, uint32_t vehicle_id,
                                            uint32_t episode) {
  aeroact_msgs::msg::SimStatus m;
  m.header(header(stamp_ns, "world"));
  m.vehicle_id(vehicle_id);
  m.episode(episode);
  m.scenario(sim.episode().scenario);
  m.seed(sim.episode().seed);
  m.episode_time_s(sim.episode_time());
  switch (sim.fc().state()) {
    case FlightController::State::Disarmed:
      m.fc_state(aeroact_msgs::msg::SimStatus_Constants::FC_DISARMED);
      break;
    case FlightController::State::Armed:
      m.fc_state(aeroact_msgs::msg::SimStatus_Constants::FC_ARMED);
      break;
    case FlightController::State::Failsafe:
      m.fc_state(aeroact_msgs::msg::SimStatus_Constants::FC_FAILSAFE);
      break;
  }
  m.fc_reason(sim.fc().reason());
  m.on_ground(sim.events().on_ground);
  m.collided(sim.events().collided);
  m.collision_with(sim.events().collision_with);
  m.motors_saturated(sim.fc().saturated());
  m.target_position(msg::to_point(sim.target_position()));
  m.target_distance((sim.truth().p - sim.target_position()).norm());
  const auto proj = sim.target_projection();
  m.target_in_view(in_view(proj));
  m.target_centered(centered(proj, sim.settings().metrics.centered_threshold));
  return m;
}

PilotObservation pilot_observation(const nav_msgs::msg::Odometry& odom, const aeroact_msgs::msg::SimStatus& status) {
  PilotObservation o;
  o.t = time::to_seconds(odom.header().stamp());
  o.p = msg::from_msg(odom.pose().pose().position());
  const auto& q = odom.pose().pose().orientation();
  o.q = Quat(q.w(), q.x(), q.y(), q.z());
  o.v = o.q * msg::from_msg(odom.twist().twist().linear());
  o.w = msg::from_msg(odom.twist().twist().angular());
  o.target = msg::from_msg(status.target_position());
  o.armed = status.fc_state() != aeroact_msgs::msg::SimStatus_Constants::FC_DISARMED;
  return o;
}

aeroact_msgs::msg::ControlCommand command_message(const RateCommand& cmd, int64_t stamp_ns, uint32_t vehicle_id,
                                                  uint64_t sequence) {
  aeroact_msgs::msg::ControlCommand m;
  m.header(header(stamp_ns, "base_link"));
  m.vehicle_id(vehicle_id);
  m.sequence_number(sequence);
  m.collective_thrust_n(cmd.collective_thrust_n);
  m.body_rates(msg::to_vector3(cmd.body_rates));
  m.source(aeroact_msgs::msg::ControlCommand_Constants::SOURCE_TRACKER);
  m.arm(cmd.arm);
  return m;
}

}  // namespace aeroact::sim
