#include "aeroact/sim/camera.hpp"

#include <cmath>

#include "aeroact/config/checked.hpp"

namespace aeroact::sim {

CameraModel CameraModel::from_config(const config::Config& cfg) {
  CameraModel c;
  c.width = cfg.get<int>("sim.camera.width");
  c.height = cfg.get<int>("sim.camera.height");
  if (c.width <= 0 || c.height <= 0 || c.width > 4096 || c.height > 4096)
    throw config::ConfigError("config keys 'sim.camera.width/height': must be 1..4096");
  c.fx = cfg.get<double>("sim.camera.fx");
  c.fy = cfg.get<double>("sim.camera.fy");
  c.cx = cfg.get<double>("sim.camera.cx");
  c.cy = cfg.get<double>("sim.camera.cy");
  if (!(c.fx > 0 && c.fy > 0)) throw config::ConfigError("config keys 'sim.camera.fx/fy': must be positive");
  c.near_m = cfg.get<double>("sim.camera.near_m");
  c.far_m = cfg.get<double>("sim.camera.far_m");
  if (!(c.near_m > 0 && c.far_m > c.near_m))
    throw config::ConfigError("config keys 'sim.camera.near_m/far_m': need 0 < near < far");
  c.position_body = config::get_vec3(cfg, "sim.camera.position");
  c.pitch_deg = cfg.get<double>("sim.camera.pitch_deg");
  c.rate_hz = cfg.get<double>("sim.camera.rate_hz");
  if (!(c.rate_hz > 0)) throw config::ConfigError("config key 'sim.camera.rate_hz': must be positive");
  c.jpeg_quality = cfg.get<int>("sim.camera.jpeg_quality");
  if (c.jpeg_quality < 1 || c.jpeg_quality > 100)
    throw config::ConfigError("config key 'sim.camera.jpeg_quality': must be 1..100");
  c.enabled = cfg.get<bool>("sim.camera.enabled");
  return c;
}

Mat3 CameraModel::R_body_optical() const {
  // Columns: optical x (right) = body -y, optical y (down) = body -z, optical z (forward) = body x;
  // then the up-tilt, a rotation about body y by -pitch.
  Mat3 base;
  base.col(0) = Vec3(0, -1, 0);
  base.col(1) = Vec3(0, 0, -1);
  base.col(2) = Vec3(1, 0, 0);
  const Mat3 tilt = Eigen::AngleAxisd(-pitch_deg * M_PI / 180.0, Vec3::UnitY()).toRotationMatrix();
  return tilt * base;
}

void CameraModel::pose(const Vec3& body_p, const Quat& body_q, Vec3& cam_p, Mat3& R_world_optical) const {
  const Mat3 R = body_q.toRotationMatrix();
  cam_p = body_p + R * position_body;
  R_world_optical = R * R_body_optical();
}

CameraModel::Projection CameraModel::project(const Vec3& point_world, const Vec3& body_p, const Quat& body_q) const {
  Vec3 cam_p;
  Mat3 R;
  pose(body_p, body_q, cam_p, R);
  const Vec3 x = R.transpose() * (point_world - cam_p);
  Projection p;
  p.depth = x.z();
  if (x.z() <= 1e-9) {
    p.offset = INFINITY;
    return p;
  }
  p.u = fx * x.x() / x.z() + cx;
  p.v = fy * x.y() / x.z() + cy;
  p.in_frustum = x.z() >= near_m && x.z() <= far_m && p.u >= 0 && p.u <= width && p.v >= 0 && p.v <= height;
  p.offset = std::hypot((p.u - cx) / (width / 2.0), (p.v - cy) / (height / 2.0));
  return p;
}

}  // namespace aeroact::sim
