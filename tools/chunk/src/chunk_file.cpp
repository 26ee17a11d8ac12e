#include "aeroact/chunk_tool/chunk_file.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "aeroact/trajectory/flatness.hpp"

namespace aeroact::chunk_tool {
namespace {

using trajectory::Vec3;

Vec3 read_vec3(const YAML::Node& node, const std::string& key, const std::string& origin) {
  if (!node || !node.IsSequence() || node.size() != 3)
    throw ChunkFileError(origin + ": '" + key + "' must be a list of 3 numbers");
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    try {
      v[i] = node[i].as<double>();
    } catch (const YAML::Exception&) {
      throw ChunkFileError(origin + ": '" + key + "[" + std::to_string(i) + "]' is not a number");
    }
  }
  return v;
}

}  // namespace

ChunkFile parse_chunk_yaml(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ChunkFileError(origin + ": not YAML: " + e.what());
  }
  if (!root.IsMap()) throw ChunkFileError(origin + ": expected a mapping with 'start' and 'actions'");
  for (const auto& kv : root) {
    const auto key = kv.first.as<std::string>();
    if (key != "start" && key != "actions") throw ChunkFileError(origin + ": unknown key '" + key + "'");
  }
  const YAML::Node start = root["start"];
  if (!start || !start.IsMap()) throw ChunkFileError(origin + ": missing 'start' mapping");
  ChunkFile chunk;
  chunk.start.p = read_vec3(start["position"], "start.position", origin);
  chunk.start.v = start["velocity"] ? read_vec3(start["velocity"], "start.velocity", origin) : Vec3::Zero();
  chunk.start.a = start["acceleration"] ? read_vec3(start["acceleration"], "start.acceleration", origin) : Vec3::Zero();
  if (!start["yaw"]) throw ChunkFileError(origin + ": missing 'start.yaw'");
  try {
    chunk.start.yaw = start["yaw"].as<double>();
  } catch (const YAML::Exception&) {
    throw ChunkFileError(origin + ": 'start.yaw' is not a number");
  }
  const YAML::Node actions = root["actions"];
  if (!actions || !actions.IsSequence()) throw ChunkFileError(origin + ": missing 'actions' list");
  for (size_t k = 0; k < actions.size(); ++k) {
    const YAML::Node row = actions[k];
    if (!row.IsSequence() || row.size() != 9)
      throw ChunkFileError(origin + ": actions[" + std::to_string(k) + "] must have 9 values");
    for (size_t c = 0; c < 9; ++c) {
      // Non-finite values (.nan, .inf) are read as such so that validity refuses them with its reason.
      try {
        chunk.rows.push_back(row[c].as<float>());
      } catch (const YAML::Exception&) {
        throw ChunkFileError(origin + ": actions[" + std::to_string(k) + "][" + std::to_string(c) +
                             "] is not a number");
      }
    }
  }
  return chunk;
}

ChunkFile example_chunk(const trajectory::ChunkSpec& spec, const trajectory::YawRule& yaw) {
  // Climb at 0.2 m/s while turning left on a 4 m radius circle at 1 m/s.
  const double radius = 4.0, speed = 1.0, climb = 0.2, w = speed / radius;
  auto point = [=](double t) {
    trajectory::TrajectoryPoint q;
    q.p = Vec3(radius * std::sin(w * t), radius * (1 - std::cos(w * t)), 1.0 + climb * t);
    q.v = Vec3(speed * std::cos(w * t), speed * std::sin(w * t), climb);
    q.a = Vec3(-speed * w * std::sin(w * t), speed * w * std::cos(w * t), 0);
    q.yaw = w * t;
    return q;
  };
  ChunkFile chunk;
  const auto p0 = point(0);
  chunk.start.p = p0.p;
  chunk.start.v = p0.v;
  chunk.start.a = p0.a;
  chunk.start.yaw = p0.yaw;
  chunk.rows = trajectory::actions_to_rows(trajectory::encode_chunk(point, spec, yaw));
  return chunk;
}

std::string to_yaml(const ChunkFile& chunk) {
  std::ostringstream out;
  out << std::setprecision(9);
  auto vec = [&](const Vec3& v) { out << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]"; };
  out << "start:\n  position: ";
  vec(chunk.start.p);
  out << "\n  velocity: ";
  vec(chunk.start.v);
  out << "\n  acceleration: ";
  vec(chunk.start.a);
  out << "\n  yaw: " << chunk.start.yaw << "\nactions:\n";
  for (size_t k = 0; k + 9 <= chunk.rows.size(); k += 9) {
    out << "  - [";
    for (size_t c = 0; c < 9; ++c) {
      const float x = chunk.rows[k + c];
      out << (c ? ", " : "");
      // YAML spells non-finite numbers .nan / .inf, which is what the reader accepts.
      if (std::isnan(x))
        out << ".nan";
      else if (std::isinf(x))
        out << (x > 0 ? ".inf" : "-.inf");
      else
        out << x;
    }
    out << "]\n";
  }
  return out.str();
}

void write_reference_csv(std::ostream& out, const trajectory::ChunkReference& reference, double t0, double t1,
                         double dt, double gravity) {
  out << "t,segment,extrapolated,px,py,pz,vx,vy,vz,ax,ay,az,jx,jy,jz,yaw,yaw_rate,qw,qx,qy,qz,"
         "collective_accel,wx,wy,wz\n";
  out << std::setprecision(9);
  const long steps = std::lround((t1 - t0) / dt);
  for (long i = 0; i <= steps; ++i) {
    const double t = t0 + static_cast<double>(i) * dt;
    const auto s = reference.sample(t);
    trajectory::FlatOutput f{s.kin.p, s.kin.v, s.kin.a, s.kin.j, s.yaw, s.yaw_rate};
    const auto flat = trajectory::flat_to_state(f, gravity);
    const Eigen::Quaterniond q(flat.R);
    out << t << ',' << s.segment << ',' << (s.extrapolated ? 1 : 0);
    for (const Vec3* v : {&s.kin.p, &s.kin.v, &s.kin.a, &s.kin.j})
      out << ',' << v->x() << ',' << v->y() << ',' << v->z();
    out << ',' << s.yaw << ',' << s.yaw_rate << ',' << q.w() << ',' << q.x() << ',' << q.y() << ',' << q.z() << ','
        << flat.collective_accel << ',' << flat.body_rates.x() << ',' << flat.body_rates.y() << ','
        << flat.body_rates.z() << '\n';
  }
}

}  // namespace aeroact::chunk_tool
