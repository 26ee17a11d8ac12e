#pragma once
// The world the vehicle flies in (shared by the simulator and the SITL expert, which plans in
// the same scene the simulator renders): a textured floor at z = 0, walls, obstacles and the named,
// coloured objects a task refers to. Shapes are boxes (yawed) and vertical cylinders. The
// vehicle is a sphere; contact with the floor is landing unless it is an impact.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace aeroact::world {

using Vec3 = Eigen::Vector3d;

struct Colour {
  double r = 0.5, g = 0.5, b = 0.5;  // 0..1
};
// Named colours a scenario (and an instruction) may use.
std::optional<Colour> colour_by_name(const std::string& name);

struct Shape {
  enum class Kind { Box, Cylinder } kind = Kind::Box;
  Vec3 centre = Vec3::Zero();  // world, m
  Vec3 size = Vec3(1, 1, 1);   // box: full extents x, y, z; cylinder: (diameter, diameter, height)
  double yaw = 0;              // box rotation about z
  // Signed distance from a point to the surface (negative inside).
  double distance(const Vec3& point) const;
};

struct SceneObject {
  std::string name;      // "yellow foam mat"
  std::string category;  // "mat", "box", "wall", "person", ...
  std::string colour_name;
  Colour colour;
  Shape shape;
  bool solid = true;      // collisions count
  bool textured = false;  // walls and floor get a texture in the renderer
};

struct Contact {
  bool touching = false;
  std::string with;  // object name, or "ground"
  double depth = 0;  // m, penetration of the vehicle sphere
};

class Scene {
 public:
  std::vector<SceneObject> objects;
  double floor_size = 40;  // m, square floor drawn around the origin
  Colour floor_colour{0.55, 0.55, 0.5};

  // First solid object the sphere at p of radius r touches (the ground is not checked here).
  Contact touching(const Vec3& p, double radius) const;
  // Same along the straight sweep from a to b, in steps no longer than radius / 2, so fast
  // motion cannot tunnel through thin walls.
  Contact swept(const Vec3& a, const Vec3& b, double radius) const;
  const SceneObject* find(const std::string& name) const;
  // The names of its objects but the walls, comma separated (what an instruction may name).
  std::string object_names() const;
};

}  // namespace aeroact::world
