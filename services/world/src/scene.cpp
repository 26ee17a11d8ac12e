#include "aeroact/world/scene.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace aeroact::world {

std::optional<Colour> colour_by_name(const std::string& name) {
  static const std::map<std::string, Colour> table = {
      {"red", {0.85, 0.1, 0.1}},     {"green", {0.1, 0.7, 0.2}},    {"blue", {0.1, 0.25, 0.85}},
      {"yellow", {0.95, 0.85, 0.1}}, {"orange", {0.95, 0.5, 0.1}},  {"purple", {0.55, 0.2, 0.7}},
      {"white", {0.92, 0.92, 0.92}}, {"black", {0.08, 0.08, 0.08}}, {"grey", {0.5, 0.5, 0.5}},
      {"gray", {0.5, 0.5, 0.5}},     {"brown", {0.5, 0.32, 0.15}},  {"pink", {0.95, 0.55, 0.7}},
      {"cyan", {0.1, 0.8, 0.85}}};
  auto it = table.find(name);
  if (it == table.end()) return std::nullopt;
  return it->second;
}

double Shape::distance(const Vec3& point) const {
  const Vec3 d = point - centre;
  if (kind == Kind::Cylinder) {
    const double radial = std::hypot(d.x(), d.y()) - size.x() / 2;
    const double vertical = std::abs(d.z()) - size.z() / 2;
    const double outside = std::hypot(std::max(radial, 0.0), std::max(vertical, 0.0));
    return outside > 0 ? outside : std::max(radial, vertical);
  }
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Vec3 local(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  const Vec3 q = local.cwiseAbs() - size / 2;
  const double outside = q.cwiseMax(0).norm();
  return outside > 0 ? outside : q.maxCoeff();
}

Contact Scene::touching(const Vec3& p, double radius) const {
  Contact best;
  for (const auto& o : objects) {
    if (!o.solid) continue;
    const double depth = radius - o.shape.distance(p);
    if (depth > 0 && depth > best.depth) best = {true, o.name, depth};
  }
  return best;
}

Contact Scene::swept(const Vec3& a, const Vec3& b, double radius) const {
  const double length = (b - a).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(length / (radius / 2))));
  for (int i = 1; i <= steps; ++i) {
    const Contact c = touching(a + (b - a) * (static_cast<double>(i) / steps), radius);
    if (c.touching) return c;
  }
  return {};
}

const SceneObject* Scene::find(const std::string& name) const {
  for (const auto& o : objects)
    if (o.name == name) return &o;
  return nullptr;
}

std::string Scene::object_names() const {
  std::string names;
  for (const auto& o : objects)
    if (o.category != "wall") names += (names.empty() ? "" : ", ") + o.name;
  return names;
}

}  // namespace aeroact::world
