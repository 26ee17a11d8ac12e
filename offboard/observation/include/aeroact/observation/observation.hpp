#pragma once
// What one inference is conditioned on: the strided frame history, the state snapshot, the
// instruction. Frames carry both the decoded RGB (in-process models) and the original JPEG
// (forwarded to model workers without re-encoding).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace aeroact::observation {

struct Frame {
  int64_t stamp_ns = 0;  // capture time (publisher's clock)
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;   // width x height x 3, row-major
  std::vector<uint8_t> jpeg;  // as received
};

struct VehicleState {
  int64_t stamp_ns = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero(), velocity = Eigen::Vector3d::Zero(),
                  acceleration = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  std::array<double, 9> proprioception{};  // s = [v, a, u_z] in the yaw-aligned local frame
};

// Where and when the chunk will start: the service's prediction of the reference the tracker
// flies at t_exec = t_obs + the expected latency (world frame; yaw fixes the first local frame).
// A model plans its chunk from here; not valid: from the observed state at t_obs.
struct PlanStart {
  bool valid = false;
  int64_t t_exec_ns = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero(), velocity = Eigen::Vector3d::Zero(),
                  acceleration = Eigen::Vector3d::Zero();
  double yaw = 0;
};

struct Observation {
  uint32_t vehicle_id = 0;
  int64_t t_obs_ns = 0;                              // capture time of the newest frame
  std::vector<std::shared_ptr<const Frame>> frames;  // h frames, oldest first, stride apart
  int padded = 0;  // leading frames repeated from the oldest one while the history fills
  VehicleState state;
  std::string instruction;
  uint8_t task_kind = 0;
  PlanStart plan;
};

}  // namespace aeroact::observation
