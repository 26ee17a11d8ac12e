#include "aeroact/world/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>

namespace aeroact::world {
namespace {

// Strict reading: every key is known, every value has the expected shape, and errors name the
// file and the dotted key.
class Reader {
 public:
  Reader(YAML::Node node, std::string origin, std::string path)
      : node_(node), origin_(std::move(origin)), path_(std::move(path)) {}

  void allow(std::initializer_list<const char*> keys) const {
    if (!node_ || node_.IsNull()) return;
    if (!node_.IsMap()) fail("", "expected a mapping");
    std::set<std::string> allowed(keys.begin(), keys.end());
    for (const auto& kv : node_) {
      const auto key = kv.first.as<std::string>();
      if (!allowed.count(key)) fail(key, "unknown key");
    }
  }
  bool has(const std::string& key) const { return node_ && node_.IsMap() && node_[key]; }
  Reader child(const std::string& key) const { return Reader(node_[key], origin_, join(key)); }
  YAML::Node raw(const std::string& key) const { return node_[key]; }

  template <class T>
  T get(const std::string& key, const T& fallback) const {
    if (!has(key)) return fallback;
    return required<T>(key);
  }
  template <class T>
  T required(const std::string& key) const {
    if (!has(key)) fail(key, "missing");
    try {
      return node_[key].as<T>();
    } catch (const YAML::Exception&) {
      fail(key, "cannot read '" + YAML::Dump(node_[key]) + "'");
    }
  }
  Vec3 vec3(const std::string& key, const Vec3& fallback, bool need = false) const {
    if (!has(key)) {
      if (need) fail(key, "missing");
      return fallback;
    }
    const auto v = required<std::vector<double>>(key);
    if (v.size() != 3) fail(key, "expected 3 numbers");
    return Vec3(v[0], v[1], v[2]);
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ScenarioError(origin_ + ": '" + join(key) + "': " + what);
  }
  const std::string& origin() const { return origin_; }

 private:
  std::string join(const std::string& key) const {
    if (key.empty()) return path_;
    return path_.empty() ? key : path_ + "." + key;
  }
  YAML::Node node_;
  std::string origin_, path_;
};

SceneObject read_object(const Reader& r) {
  r.allow({"name", "category", "colour", "shape", "size", "position", "yaw", "solid"});
  SceneObject o;
  o.name = r.required<std::string>("name");
  o.category = r.get<std::string>("category", "object");
  o.colour_name = r.get<std::string>("colour", "grey");
  const auto colour = colour_by_name(o.colour_name);
  if (!colour) r.fail("colour", "unknown colour '" + o.colour_name + "'");
  o.colour = *colour;
  const auto shape = r.get<std::string>("shape", "box");
  if (shape == "box")
    o.shape.kind = Shape::Kind::Box;
  else if (shape == "cylinder")
    o.shape.kind = Shape::Kind::Cylinder;
  else
    r.fail("shape", "'" + shape + "' is not box | cylinder");
  o.shape.size = r.vec3("size", Vec3(1, 1, 1));
  if (!(o.shape.size.array() > 0).all()) r.fail("size", "must be positive");
  if (o.shape.kind == Shape::Kind::Cylinder) o.shape.size.y() = o.shape.size.x();
  o.shape.centre = r.vec3("position", Vec3::Zero(), true);
  o.shape.yaw = r.get<double>("yaw", 0.0);
  o.solid = r.get<bool>("solid", true);
  return o;
}

SceneObject wall_box(const std::string& name, const Vec3& centre, const Vec3& size, double yaw) {
  SceneObject w;
  w.name = name;
  w.category = "wall";
  w.colour_name = "white";
  w.colour = {0.8, 0.78, 0.72};
  w.shape.kind = Shape::Kind::Box;
  w.shape.centre = centre;
  w.shape.size = size;
  w.shape.yaw = yaw;
  w.textured = true;
  return w;
}

void add_arena(Scene& scene, double half, double height) {
  if (half <= 0) return;
  const double t = 0.2;
  scene.objects.push_back(
      wall_box("north wall", Vec3(0, half + t / 2, height / 2), Vec3(2 * half + 2 * t, t, height), 0));
  scene.objects.push_back(
      wall_box("south wall", Vec3(0, -half - t / 2, height / 2), Vec3(2 * half + 2 * t, t, height), 0));
  scene.objects.push_back(wall_box("east wall", Vec3(half + t / 2, 0, height / 2), Vec3(t, 2 * half, height), 0));
  scene.objects.push_back(wall_box("west wall", Vec3(-half - t / 2, 0, height / 2), Vec3(t, 2 * half, height), 0));
  scene.floor_size = 2 * half + 4;
}

double point_segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

// Corridor centreline: a random walk of straight segments with bounded turns that never comes
// back near itself; the walls are short boxes along both sides, dropped where they would come
// closer to the centreline than 0.4 width (at corners), so the path is always open.
std::vector<Vec3> corridor_polyline(const Scenario::Corridor& c, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> length(c.segment_length_min, c.segment_length_max);
  std::uniform_real_distribution<double> turn(c.turn_min_deg, c.turn_max_deg);
  std::bernoulli_distribution left(0.5);
  for (int attempt = 0; attempt < 200; ++attempt) {
    std::vector<Vec3> points = {Vec3(0, 0, c.altitude)};
    double heading = 0;
    bool ok = true;
    for (int i = 0; i < c.segments && ok; ++i) {
      if (i > 0) {
        double next = heading + (left(rng) ? 1 : -1) * turn(rng) * M_PI / 180;
        if (std::abs(next) > 100 * M_PI / 180) next = heading - (next - heading);  // keep going forward
        heading = next;
      }
      const Vec3 end = points.back() + length(rng) * Vec3(std::cos(heading), std::sin(heading), 0);
      // Self-avoidance: the new segment keeps two widths from all but the previous segment.
      for (size_t k = 0; k + 2 < points.size(); ++k)
        for (double s = 0; s <= 1.0; s += 0.05)
          if (point_segment_distance(points.back() + s * (end - points.back()), points[k], points[k + 1]) < 2 * c.width)
            ok = false;
      points.push_back(end);
    }
    if (ok) return points;
  }
  throw ScenarioError("corridor: no self-avoiding corridor found in 200 draws; loosen the turn range");
}

TargetPath path_along(const std::vector<Vec3>& polyline, double speed, double dt) {
  // Densely resample by arc length, smooth corners with a moving average (window ~1.5 m), and
  // walk it at constant speed.
  std::vector<Vec3> dense;
  const double step = 0.05;
  for (size_t i = 0; i + 1 < polyline.size(); ++i) {
    const double len = (polyline[i + 1] - polyline[i]).norm();
    const int n = std::max(1, static_cast<int>(len / step));
    for (int k = 0; k < n; ++k) dense.push_back(polyline[i] + (polyline[i + 1] - polyline[i]) * (double(k) / n));
  }
  dense.push_back(polyline.back());
  const int half_window = 15;
  std::vector<Vec3> smooth(dense.size());
  for (size_t i = 0; i < dense.size(); ++i) {
    Vec3 sum = Vec3::Zero();
    int n = 0;
    for (int k = -half_window; k <= half_window; ++k) {
      const long j = std::clamp<long>(static_cast<long>(i) + k, 0, static_cast<long>(dense.size()) - 1);
      sum += dense[j];
      ++n;
    }
    smooth[i] = sum / n;
  }
  std::vector<double> arc(smooth.size(), 0.0);
  for (size_t i = 1; i < smooth.size(); ++i) arc[i] = arc[i - 1] + (smooth[i] - smooth[i - 1]).norm();
  TargetPath path;
  size_t j = 0;
  for (double t = 0; t * speed <= arc.back(); t += dt) {
    const double s = t * speed;
    while (j + 1 < arc.size() && arc[j + 1] < s) ++j;
    const double span = j + 1 < arc.size() ? arc[j + 1] - arc[j] : 1.0;
    const double f = span > 0 ? std::clamp((s - arc[j]) / span, 0.0, 1.0) : 0.0;
    path.t.push_back(t);
    path.p.push_back(j + 1 < smooth.size() ? smooth[j] + f * (smooth[j + 1] - smooth[j]) : smooth.back());
  }
  return path;
}

}  // namespace

const char* to_string(Task t) {
  return t == Task::Search ? "search" : "track";
}

Vec3 TargetPath::position(double time) const {
  if (t.empty()) return Vec3::Zero();
  if (time <= t.front()) return p.front();
  if (time >= t.back()) return p.back();
  const size_t i = std::upper_bound(t.begin(), t.end(), time) - t.begin();
  const double f = (time - t[i - 1]) / (t[i] - t[i - 1]);
  return p[i - 1] + f * (p[i] - p[i - 1]);
}

Vec3 TargetPath::velocity(double time) const {
  if (t.size() < 2 || time < t.front() || time >= t.back()) return Vec3::Zero();
  const size_t i = std::upper_bound(t.begin(), t.end(), time) - t.begin();
  return (p[i] - p[i - 1]) / (t[i] - t[i - 1]);
}

std::string TargetPath::to_csv() const {
  std::ostringstream out;
  out << "t,x,y,z\n" << std::setprecision(10);
  for (size_t i = 0; i < t.size(); ++i) out << t[i] << ',' << p[i].x() << ',' << p[i].y() << ',' << p[i].z() << '\n';
  return out.str();
}

TargetPath TargetPath::from_csv(const std::string& text, const std::string& origin) {
  TargetPath path;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1 && line.rfind("t,", 0) == 0) continue;
    if (line.empty()) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream cells(line);
    double t, x, y, z;
    if (!(cells >> t >> x >> y >> z) || !std::isfinite(t) || !std::isfinite(x) || !std::isfinite(y) ||
        !std::isfinite(z))
      throw ScenarioError(origin + ":" + std::to_string(number) + ": expected four finite numbers t,x,y,z");
    if (!path.t.empty() && t <= path.t.back())
      throw ScenarioError(origin + ":" + std::to_string(number) + ": times must increase");
    path.t.push_back(t);
    path.p.emplace_back(x, y, z);
  }
  if (path.t.size() < 2) throw ScenarioError(origin + ": a target path needs at least two samples");
  return path;
}

const SceneObject& Episode::target_object() const {
  const SceneObject* o = scene.find(target);
  if (!o) throw ScenarioError("episode: target '" + target + "' is not in the scene");
  return *o;
}

Vec3 Episode::target_position(double t) const {
  if (task == Task::Track) return target_path.position(t);
  return target_object().shape.centre;
}

Scenario Scenario::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot open scenario");
  std::stringstream text;
  text << in.rdbuf();
  Scenario s = parse(text.str(), path);
  if (!s.corridor.path_file.empty() && std::filesystem::path(s.corridor.path_file).is_relative())
    s.corridor.path_file = (std::filesystem::path(path).parent_path() / s.corridor.path_file).string();
  return s;
}

Scenario Scenario::parse(const std::string& yaml_text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(origin + ": not YAML: " + e.what());
  }
  const Reader r(root, origin, "");
  r.allow({"name", "task", "instruction", "duration_s", "arena", "start", "objects", "target", "env_success",
           "distractors", "corridor"});
  Scenario s;
  s.name = r.required<std::string>("name");
  const auto task = r.required<std::string>("task");
  if (task == "search")
    s.task = Task::Search;
  else if (task == "track")
    s.task = Task::Track;
  else
    r.fail("task", "'" + task + "' is not search | track");
  s.instruction = r.required<std::string>("instruction");
  s.duration_s = r.required<double>("duration_s");
  if (!(s.duration_s > 0)) r.fail("duration_s", "must be positive");
  const Reader arena = r.child("arena");
  arena.allow({"half_size", "wall_height"});
  s.arena_half_size = arena.get<double>("half_size", 10.0);
  s.wall_height = arena.get<double>("wall_height", 3.0);
  const Reader start = r.child("start");
  start.allow({"position", "yaw", "position_spread", "yaw_spread", "airborne"});
  s.start.position = start.vec3("position", s.start.position);
  s.start.yaw = start.get<double>("yaw", 0.0);
  s.start.position_spread = start.vec3("position_spread", Vec3::Zero());
  s.start.yaw_spread = start.get<double>("yaw_spread", 0.0);
  s.start.airborne = start.get<bool>("airborne", true);
  if (r.has("objects")) {
    const auto list = r.raw("objects");
    if (!list.IsSequence()) r.fail("objects", "expected a list");
    for (size_t i = 0; i < list.size(); ++i)
      s.objects.push_back(read_object(Reader(list[i], origin, "objects[" + std::to_string(i) + "]")));
  }
  const Reader env = r.child("env_success");
  env.allow({"radius", "max_speed"});
  s.env_success_radius = env.get<double>("radius", 1.0);
  s.env_success_speed = env.get<double>("max_speed", 0.5);
  const Reader d = r.child("distractors");
  d.allow({"count", "region_min", "region_max", "min_separation", "randomize_target"});
  s.distractors.count = d.get<int>("count", 0);
  s.distractors.region_min = d.vec3("region_min", s.distractors.region_min);
  s.distractors.region_max = d.vec3("region_max", s.distractors.region_max);
  s.distractors.min_separation = d.get<double>("min_separation", 1.5);
  s.distractors.randomize_target = d.get<bool>("randomize_target", true);
  const Reader c = r.child("corridor");
  c.allow({"segments", "segment_length_min", "segment_length_max", "width", "turn_min_deg", "turn_max_deg", "speed",
           "altitude", "standoff", "target_size", "target_colour", "path_file"});
  auto& k = s.corridor;
  k.segments = c.get<int>("segments", k.segments);
  k.segment_length_min = c.get<double>("segment_length_min", k.segment_length_min);
  k.segment_length_max = c.get<double>("segment_length_max", k.segment_length_max);
  k.width = c.get<double>("width", k.width);
  k.turn_min_deg = c.get<double>("turn_min_deg", k.turn_min_deg);
  k.turn_max_deg = c.get<double>("turn_max_deg", k.turn_max_deg);
  k.speed = c.get<double>("speed", k.speed);
  k.altitude = c.get<double>("altitude", k.altitude);
  k.standoff = c.get<double>("standoff", k.standoff);
  k.target_size = c.get<double>("target_size", k.target_size);
  k.target_colour = c.get<std::string>("target_colour", k.target_colour);
  k.path_file = c.get<std::string>("path_file", "");
  if (!colour_by_name(k.target_colour)) c.fail("target_colour", "unknown colour '" + k.target_colour + "'");
  if (k.segments < 1 || !(k.speed > 0) || !(k.width > 0) || k.segment_length_min > k.segment_length_max)
    c.fail("", "needs segments >= 1, speed > 0, width > 0, segment_length_min <= segment_length_max");

  if (s.task == Task::Search) {
    s.target = r.required<std::string>("target");
    bool found = false;
    for (const auto& o : s.objects) found = found || o.name == s.target;
    if (!found) r.fail("target", "'" + s.target + "' is not one of the objects");
  } else {
    s.target = r.get<std::string>("target", "target");
  }
  return s;
}

Episode Scenario::make_episode(uint64_t seed) const {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ULL + 12345);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Episode e;
  e.scenario = name;
  e.task = task;
  e.seed = seed;
  e.instruction = instruction;
  e.duration_s = duration_s;
  e.target = target;
  e.airborne = start.airborne;
  e.env_success_radius = env_success_radius;
  e.env_success_speed = env_success_speed;
  e.scene.objects = objects;

  if (task == Task::Search) {
    add_arena(e.scene, arena_half_size, wall_height);
    // The target (optionally) and the distractors are placed at random in the region, apart
    // from each other and from the start.
    std::vector<SceneObject*> movable;
    for (auto& o : e.scene.objects)
      if (o.category != "wall" && (o.name != target || distractors.randomize_target)) movable.push_back(&o);
    if (distractors.count > 0 || distractors.randomize_target) {
      std::vector<Vec3> placed = {start.position};
      std::uniform_real_distribution<double> ux(distractors.region_min.x(), distractors.region_max.x());
      std::uniform_real_distribution<double> uy(distractors.region_min.y(), distractors.region_max.y());
      for (auto* o : movable) {
        for (int attempt = 0; attempt < 500; ++attempt) {
          const Vec3 c(ux(rng), uy(rng), o->shape.centre.z());
          bool clear = true;
          for (const auto& q : placed)
            clear = clear && (Vec3(c.x(), c.y(), 0) - Vec3(q.x(), q.y(), 0)).norm() >= distractors.min_separation;
          if (clear) {
            o->shape.centre = c;
            o->shape.yaw = unit(rng) * M_PI;
            placed.push_back(c);
            break;
          }
        }
      }
    }
    const Vec3 spread(unit(rng), unit(rng), unit(rng));
    e.start_position = start.position + start.position_spread.cwiseProduct(spread);
    e.start_yaw = start.yaw + start.yaw_spread * unit(rng);
    return e;
  }

  // Track: corridor, walls, the target cube and its path; the vehicle starts behind it.
  if (!corridor.path_file.empty()) {
    std::ifstream in(corridor.path_file);
    if (!in) throw ScenarioError(corridor.path_file + ": cannot open target path");
    std::stringstream text;
    text << in.rdbuf();
    e.target_path = TargetPath::from_csv(text.str(), corridor.path_file);
  } else {
    e.target_path = path_along(corridor_polyline(corridor, rng), corridor.speed, 0.05);
  }
  // Walls from the path itself (so saved paths get walls too): 1 m pieces on both sides of the
  // path, dropped where a piece would come closer than 0.4 width to any part of the path.
  const double w = corridor.width;
  const auto& P = e.target_path.p;
  int piece = 0;
  double since = 1e9;
  for (size_t i = 1; i < P.size(); ++i) {
    since += (P[i] - P[i - 1]).norm();
    if (since < 1.0) continue;
    since = 0;
    const Vec3 dir = (P[i] - P[i - 1]).normalized();
    const Vec3 normal(-dir.y(), dir.x(), 0);
    for (double side : {-1.0, 1.0}) {
      const Vec3 c = Vec3(P[i].x(), P[i].y(), wall_height / 2) + side * (w / 2 + 0.1) * normal;
      SceneObject wall = wall_box("corridor wall " + std::to_string(piece), c, Vec3(1.05, 0.2, wall_height),
                                  std::atan2(dir.y(), dir.x()));
      bool clear = true;
      for (size_t k = 0; k < P.size() && clear; k += 2) clear = wall.shape.distance(P[k]) >= 0.4 * w;
      if (clear) {
        e.scene.objects.push_back(wall);
        ++piece;
      }
    }
  }
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (const auto& p : P) {
    min_x = std::min(min_x, p.x()), max_x = std::max(max_x, p.x());
    min_y = std::min(min_y, p.y()), max_y = std::max(max_y, p.y());
  }
  e.scene.floor_size = 2 * std::max({std::abs(min_x), std::abs(max_x), std::abs(min_y), std::abs(max_y)}) + 10;
  SceneObject cube;
  cube.name = target;
  cube.category = "target";
  cube.colour_name = corridor.target_colour;
  cube.colour = *colour_by_name(corridor.target_colour);
  cube.shape.kind = Shape::Kind::Box;
  cube.shape.size = Vec3::Constant(corridor.target_size);
  cube.shape.centre = P.front();
  e.scene.objects.push_back(cube);
  const Vec3 dir0 = (P[std::min<size_t>(10, P.size() - 1)] - P[0]).normalized();
  const Vec3 spread(unit(rng), unit(rng), unit(rng));
  e.start_position = P.front() - corridor.standoff * dir0 + start.position_spread.cwiseProduct(spread);
  e.start_yaw = std::atan2(dir0.y(), dir0.x()) + start.yaw_spread * unit(rng);
  e.duration_s = std::min(duration_s, e.target_path.duration());
  return e;
}

}  // namespace aeroact::world
