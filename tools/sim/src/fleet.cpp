#include "aeroact/sim/fleet.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "aeroact/world/scenario.hpp"

namespace aeroact::sim {

Fleet Fleet::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw world::ScenarioError(path + ": cannot open the fleet file");
  std::stringstream text;
  text << in.rdbuf();
  return parse(text.str(), path, std::filesystem::path(path).parent_path().string());
}

Fleet Fleet::parse(const std::string& yaml_text, const std::string& origin, const std::string& folder) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw world::ScenarioError(origin + ": not YAML: " + e.what());
  }
  auto fail = [&](const std::string& key, const std::string& why) -> Fleet {
    throw world::ScenarioError(origin + ": key '" + key + "': " + why);
  };
  if (!root.IsMap()) return fail("scenario", "expected a mapping with scenario and vehicles");
  for (const auto& kv : root)
    if (const auto k = kv.first.as<std::string>(); k != "scenario" && k != "vehicles") return fail(k, "unknown key");
  Fleet f;
  if (!root["scenario"] || !root["scenario"].IsScalar()) return fail("scenario", "missing (a scenario file)");
  const std::filesystem::path scenario = root["scenario"].as<std::string>();
  f.scenario_file = scenario.is_absolute() || folder.empty() ? scenario.string() : (folder / scenario).string();
  const auto vehicles = root["vehicles"];
  if (!vehicles || !vehicles.IsSequence() || vehicles.size() == 0) return fail("vehicles", "a list of at least one");
  for (size_t i = 0; i < vehicles.size(); ++i) {
    const auto v = vehicles[i];
    const std::string key = "vehicles[" + std::to_string(i) + "]";
    if (!v.IsMap()) return fail(key, "expected a mapping");
    FleetVehicle e;
    try {
      for (const auto& kv : v)
        if (const auto k = kv.first.as<std::string>();
            k != "namespace" && k != "id" && k != "target" && k != "start_offset")
          return fail(key + "." + k, "unknown key");
      if (!v["namespace"] || !v["id"]) return fail(key, "needs namespace and id");
      e.ns = v["namespace"].as<std::string>();
      e.id = v["id"].as<uint32_t>();
      if (v["target"]) e.target = v["target"].as<std::string>();
      if (v["start_offset"]) {
        const auto o = v["start_offset"].as<std::vector<double>>();
        if (o.size() != 3) return fail(key + ".start_offset", "three numbers, m");
        e.start_offset = {o[0], o[1], o[2]};
      }
    } catch (const YAML::Exception& ex) {
      return fail(key, std::string("malformed: ") + ex.what());
    }
    if (e.ns.empty()) return fail(key + ".namespace", "empty");
    for (const auto& other : f.vehicles) {
      if (other.ns == e.ns || other.id == e.id)
        return fail(key, "namespace '" + e.ns + "' / id " + std::to_string(e.id) + " used twice");
      if ((other.start_offset - e.start_offset).norm() < 1.0)
        return fail(key + ".start_offset", "less than 1 m from " + other.ns + "'s start");
    }
    f.vehicles.push_back(e);
  }
  return f;
}

const FleetVehicle* Fleet::find(const std::string& ns) const {
  for (const auto& v : vehicles)
    if (v.ns == ns) return &v;
  return nullptr;
}

}  // namespace aeroact::sim
