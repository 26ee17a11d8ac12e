// The OSMesa renderer draws objects where the pinhole model projects them; JPEG round trip.
#include <gtest/gtest.h>

#include <cmath>

#include "aeroact/sim/renderer.hpp"
#include "support/sim_episodes.hpp"

namespace {

using namespace aeroact::sim;
using namespace aeroact::world;

struct Blob {
  double u = 0, v = 0;
  int pixels = 0;
};

Blob red_blob(const RgbImage& img) {
  Blob b;
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u) {
      const uint8_t* p = img.at(u, v);
      if (p[0] > 60 && p[0] > 3 * p[1] && p[0] > 3 * p[2]) {
        b.u += u;
        b.v += v;
        ++b.pixels;
      }
    }
  if (b.pixels) b.u /= b.pixels, b.v /= b.pixels;
  return b;
}

Scene scene_with_red_cube(const Vec3& centre, double size) {
  Scene scene;
  SceneObject cube;
  cube.name = "red cube";
  cube.colour = *colour_by_name("red");
  cube.shape.centre = centre;
  cube.shape.size = Vec3::Constant(size);
  scene.objects.push_back(cube);
  return scene;
}

TEST(Renderer, DrawsAnObjectWhereThePinholeModelPutsIt) {
  const auto settings = simtest::default_settings();
  Renderer renderer(settings.camera);
  const Vec3 body(0, 0, 1.5);
  for (const Vec3& centre : {Vec3(5, 0, 1.5), Vec3(6, 1.5, 2.2), Vec3(4, -1.2, 0.9)}) {
    // A small cube seen face-on: the centroid of its visible pixels is its centre's projection
    // (to within perspective asymmetry, well under a pixel for a 0.2 m cube at 4-6 m).
    const auto image = renderer.render(scene_with_red_cube(centre, 0.2), body, Quat::Identity());
    const auto expected = settings.camera.project(centre, body, Quat::Identity());
    const auto blob = red_blob(image);
    ASSERT_GT(blob.pixels, 20) << "cube at " << centre.transpose() << " not drawn";
    EXPECT_NEAR(blob.u, expected.u, 1.0) << centre.transpose();
    EXPECT_NEAR(blob.v, expected.v, 1.0) << centre.transpose();
    // Its apparent width: 0.2 m at depth (x - 0.1) in front of the camera's centre.
    const double depth = centre.x() - 0.1 - settings.camera.position_body.x();
    const double side = settings.camera.fx * 0.2 / depth;
    EXPECT_NEAR(std::sqrt(blob.pixels), side, 0.2 * side);
  }
}

TEST(Renderer, FollowsTheVehicleAttitude) {
  const auto settings = simtest::default_settings();
  Renderer renderer(settings.camera);
  // Cube to the left; yawing the vehicle 90 degrees left brings it to the image centre.
  const auto scene = scene_with_red_cube(Vec3(0, 5, 1.5), 0.3);
  EXPECT_EQ(red_blob(renderer.render(scene, Vec3(0, 0, 1.5), Quat::Identity())).pixels, 0);
  const Quat yaw(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()));
  const auto blob = red_blob(renderer.render(scene, Vec3(0, 0, 1.5), yaw));
  ASSERT_GT(blob.pixels, 20);
  const auto expected = settings.camera.project(Vec3(0, 5, 1.5), Vec3(0, 0, 1.5), yaw);
  EXPECT_NEAR(blob.u, expected.u, 1.0);
  EXPECT_NEAR(blob.v, expected.v, 1.0);
}

TEST(Renderer, FloorFillsTheLowerHalfAndSkyTheUpper) {
  const auto settings = simtest::default_settings();
  Renderer renderer(settings.camera);
  Scene scene;
  const auto image = renderer.render(scene, Vec3(0, 0, 1.5), Quat::Identity());
  const uint8_t* sky = image.at(160, 10);
  const uint8_t* floor = image.at(160, 230);
  EXPECT_GT(sky[2], sky[0]);            // bluish
  EXPECT_NEAR(floor[0], floor[2], 40);  // greyish checkerboard
  EXPECT_NE(sky[2], floor[2]);
}

TEST(Renderer, JpegRoundTripKeepsTheImage) {
  const auto settings = simtest::default_settings();
  Renderer renderer(settings.camera);
  const auto image = renderer.render(scene_with_red_cube(Vec3(4, 0, 1.5), 0.5), Vec3(0, 0, 1.5), Quat::Identity());
  const auto jpeg = encode_jpeg(image, 85);
  ASSERT_GT(jpeg.size(), 500u);
  EXPECT_EQ(jpeg[0], 0xFF);
  EXPECT_EQ(jpeg[1], 0xD8);
  const auto back = decode_jpeg(jpeg);
  ASSERT_EQ(back.width, image.width);
  ASSERT_EQ(back.height, image.height);
  double err = 0;
  for (size_t i = 0; i < image.rgb.size(); ++i) err += std::abs(int(image.rgb[i]) - int(back.rgb[i]));
  EXPECT_LT(err / image.rgb.size(), 6.0);
  EXPECT_THROW(decode_jpeg({1, 2, 3}), RenderError);
}

}  // namespace
