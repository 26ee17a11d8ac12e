#pragma once
// The egocentric camera's images: the scene rasterized with OpenGL on the CPU (Mesa's OSMesa,
// off-screen, no display or GPU needed), then JPEG-encoded (libturbojpeg) for
// sensor_msgs/CompressedImage. Boxes and cylinders are flat-shaded by a fixed sun direction;
// the floor is a checkerboard and walls carry a brick-like texture so motion is visible.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "aeroact/sim/camera.hpp"
#include "aeroact/world/scene.hpp"

namespace aeroact::sim {

class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // row-major, top row first, 3 bytes per pixel
  const uint8_t* at(int u, int v) const { return &rgb[(static_cast<size_t>(v) * width + u) * 3]; }
};

class Renderer {
 public:
  explicit Renderer(const CameraModel& camera);  // throws RenderError if no GL context
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  RgbImage render(const world::Scene& scene, const Vec3& body_p, const Quat& body_q);

 private:
  struct Context;
  std::unique_ptr<Context> context_;
  CameraModel camera_;
};

// JPEG of an image (quality 1..100); throws RenderError on failure.
std::vector<uint8_t> encode_jpeg(const RgbImage& image, int quality);
RgbImage decode_jpeg(const std::vector<uint8_t>& jpeg);

}  // namespace aeroact::sim
