#pragma once
// The pinhole camera: mounting on the body, projection, and the frustum tests the metrics use.
// Optical frame: x right, y down, z forward (as sensor_msgs/CameraInfo); body is FLU.
#include <optional>

#include "aeroact/sim/vehicle.hpp"

namespace aeroact::sim {

struct CameraModel {
  int width = 320, height = 240;
  double fx = 231, fy = 231, cx = 160, cy = 120;
  double near_m = 0.05, far_m = 60;
  Vec3 position_body = Vec3(0.05, 0, 0.02);
  double pitch_deg = 0;  // optical axis tilted up above body x
  double rate_hz = 10;
  int jpeg_quality = 85;
  bool enabled = true;

  static CameraModel from_config(const config::Config& cfg);  // the `sim.camera` section

  Mat3 R_body_optical() const;  // optical -> body
  // Camera pose in the world (optical frame -> world) for a body pose.
  void pose(const Vec3& body_p, const Quat& body_q, Vec3& cam_p, Mat3& R_world_optical) const;

  struct Projection {
    double u = 0, v = 0, depth = 0;  // pixels (u right, v down), metres along the optical axis
    bool in_frustum = false;         // in front, within near/far, inside the image
    double offset = 0;               // normalized image-plane offset (see centered())
  };
  Projection project(const Vec3& point_world, const Vec3& body_p, const Quat& body_q) const;
};

// The metrics' indicators (paper appendix): v(t) the target centre is inside the camera
// frustum; c(t) its normalized image-plane offset |((u - cx) / (W/2), (v - cy) / (H/2))| (1 at
// the middle of an image edge) is at most tau_c. c(t) implies v(t).
inline bool in_view(const CameraModel::Projection& p) {
  return p.in_frustum;
}
inline bool centered(const CameraModel::Projection& p, double tau_c) {
  return p.in_frustum && p.offset <= tau_c;
}

}  // namespace aeroact::sim
