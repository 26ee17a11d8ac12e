#pragma once
// The simulator as a DDS participant: publishes mocap, IMU, camera, ground truth, status, the
// episode's instruction and (lockstep) /clock; takes ControlCommand for the flight controller.
//   realtime - physics paced by the wall clock, stamps on the system clock;
//   lockstep - each tick (sim.clock.tick_s) the simulator publishes the tick's outputs and
//              /clock, then waits for the command stamped with that tick before simulating on,
//              so the distributed stack runs as fast as it computes and deterministically.
#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/geometry_msgs.hpp"
#include "aeroact/msg/nav_msgs.hpp"
#include "aeroact/msg/rosgraph_msgs.hpp"
#include "aeroact/msg/sensor_msgs.hpp"
#include "aeroact/sim/renderer.hpp"
#include "aeroact/sim/sensors.hpp"
#include "aeroact/sim/simulator.hpp"
#include "aeroact/transport/node.hpp"

namespace aeroact::sim {

enum class ClockMode { Realtime, Lockstep };

struct SimNodeSettings {
  ClockMode mode = ClockMode::Realtime;
  double tick_s = 0.01;
  double lockstep_timeout_s = 2.0;
  double start_timeout_s = 30;  // lockstep: wall seconds to wait for a controller to appear
  uint32_t episode = 0;
  // The episode starts when the mission does (the first Instruction on topics::kInstruction): a flight
  // with take-off, scored from the mission start (the vehicle starts on the floor).
  bool start_on_mission = false;
  // Scripted mocap dropouts (fault injection), their starts in seconds after the episode's start.
  std::vector<DropoutWindow> mocap_dropouts;
  // The other vehicles of this world (sim.fleet): their namespaces and body size.
  std::vector<std::string> other_vehicles;
  Vec3 other_body_size = Vec3(0.4, 0.4, 0.15);
  static SimNodeSettings from_config(const config::Config& cfg);  // `sim.clock`, `sim.topics`
};

struct SimRunStats {
  long ticks = 0;
  long lockstep_timeouts = 0;
  long commands = 0;
  long commands_refused = 0;
  long frames = 0;
  double wall_s = 0;
  double max_behind_s = 0;  // realtime: how far the simulation fell behind the wall clock
};

class SimNode {
 public:
  // renderer may be null (no camera images).
  SimNode(SimNodeSettings settings, transport::Node& node, Simulator& sim, Renderer* renderer);
  ~SimNode();
  // Runs the episode to its end (or until stop is set). Returns what happened.
  SimRunStats run(const std::atomic<bool>& stop);

 private:
  double last_behind_warning_t_ = -1e9;
  void publish_outputs(int64_t stamp_ns);  // everything due at this tick
  void publish_sensors();                  // mocap and IMU samples released by now
  void apply_pending_command();            // the newest accepted command, to the FC
  void on_command(const aeroact_msgs::msg::ControlCommand& msg);
  void schedule_dropouts();  // settings_.mocap_dropouts, from the episode's start
  int64_t stamp_of(double sim_t) const;
  bool command_matched() const;

  SimNodeSettings settings_;
  transport::Node& node_;
  uint32_t vehicle_id_;  // the node's
  Simulator& sim_;
  Renderer* renderer_;
  int64_t epoch_ns_ = 0;  // realtime: system time of sim time 0
  double next_truth_t_ = 0, next_frame_t_ = 0;

  std::shared_ptr<transport::Publisher<geometry_msgs::msg::PoseStamped>> mocap_pub_;
  std::shared_ptr<transport::Publisher<sensor_msgs::msg::Imu>> imu_pub_;
  std::shared_ptr<transport::Publisher<nav_msgs::msg::Odometry>> truth_pub_;
  std::shared_ptr<transport::Publisher<sensor_msgs::msg::CompressedImage>> camera_pub_;
  std::shared_ptr<transport::Publisher<sensor_msgs::msg::CameraInfo>> info_pub_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::SimStatus>> status_pub_;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::Instruction>> instruction_pub_;
  std::shared_ptr<transport::Publisher<rosgraph_msgs::msg::Clock>> clock_pub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::ControlCommand>> command_sub_;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::Instruction>> mission_sub_;
  std::vector<std::shared_ptr<transport::Subscription<nav_msgs::msg::Odometry>>> other_subs_;
  struct OtherPose {
    Vec3 p;
    double yaw;
    bool fresh;  // not yet placed in the scene
  };
  std::map<std::string, OtherPose> others_;  // guarded by mutex_; placed by apply_pending_command
  std::atomic<bool> mission_started_{false};

  std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<aeroact_msgs::msg::ControlCommand> pending_;
  int64_t newest_command_stamp_ = -1;
  uint64_t last_sequence_ = 0;
  SimRunStats stats_;
};

// A command is refused (counted, logged with the reason) when its values are not finite, its
// vehicle id is not ours, or it is older than the last one applied.
std::string command_problem(const aeroact_msgs::msg::ControlCommand& msg, uint32_t vehicle_id);

}  // namespace aeroact::sim
