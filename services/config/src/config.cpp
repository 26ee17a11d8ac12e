#include "aeroact/config/config.hpp"

#include <fstream>
#include <sstream>

namespace aeroact::config {
extern const char* const kEmbeddedDefaults;

namespace {

std::vector<std::string> split(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream s(key);
  std::string part;
  while (std::getline(s, part, '.')) parts.push_back(part);
  return parts;
}

const char* kind(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Scalar:
      return "a value";
    default:
      return "empty";
  }
}

// Overlays `user` on `base`. Only keys the defaults know are accepted, with the same shape
// (mapping, list or value), so a typo is an error instead of a silently ignored setting.
void overlay(YAML::Node base, const YAML::Node& user, const std::string& path, const std::string& origin) {
  for (const auto& item : user) {
    const std::string name = item.first.as<std::string>();
    const std::string key = path.empty() ? name : path + "." + name;
    const YAML::Node& const_base = base;  // const operator[] does not insert
    YAML::Node slot = const_base[name];
    if (!slot.IsDefined()) throw ConfigError("config " + origin + ": unknown key '" + key + "'");
    const bool shape_differs = slot.IsMap() != item.second.IsMap() ||
                               (slot.IsSequence() && !item.second.IsSequence()) ||
                               (slot.IsScalar() && !item.second.IsScalar());
    if (shape_differs) {
      throw ConfigError("config " + origin + ": key '" + key + "' must be " + kind(slot) + ", not " +
                        kind(item.second));
    }
    if (slot.IsMap()) {
      overlay(slot, item.second, key, origin);
    } else {
      base[name] = item.second;
    }
  }
}

}  // namespace

Config Config::defaults() {
  return Config(YAML::Load(kEmbeddedDefaults), "defaults");
}

Config Config::parse(const std::string& yaml_text, const std::string& origin) {
  Config cfg = defaults();
  YAML::Node user;
  try {
    user = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError("config " + origin + ": not valid YAML: " + e.what());
  }
  cfg.merge(user, origin);
  return cfg;
}

Config Config::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("config " + path + ": cannot open the file");
  std::stringstream text;
  text << in.rdbuf();
  return parse(text.str(), path);
}

void Config::merge(const YAML::Node& user, const std::string& origin) {
  if (user.IsNull()) return;
  if (!user.IsMap()) throw ConfigError("config " + origin + ": top level must be a mapping");
  overlay(root_, user, "", origin);
  origin_ = origin;
}

void Config::set(const std::string& assignment) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw ConfigError("--set '" + assignment + "': expected key=value");
  const std::string key = assignment.substr(0, eq);
  YAML::Node tree;
  try {
    tree = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception&) {
    throw ConfigError("--set '" + assignment + "': value is not valid YAML");
  }
  // Build {a: {b: value}} and overlay it, so the same unknown-key and shape checks apply.
  auto parts = split(key);
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) {
    YAML::Node parent(YAML::NodeType::Map);
    parent[*it] = tree;
    tree = parent;
  }
  overlay(root_, tree, "", "--set " + key);
}

YAML::Node Config::lookup(const std::string& key) const {
  YAML::Node node;
  node.reset(root_);  // reset() rebinds; operator= would assign through the node
  for (const auto& part : split(key)) {
    const YAML::Node& parent = node;
    if (!parent.IsMap() || !parent[part].IsDefined()) {
      throw ConfigError("missing config key '" + key + "' (" + origin_ + ")");
    }
    YAML::Node child = parent[part];
    node.reset(child);
  }
  return node;
}

bool Config::has(const std::string& key) const {
  try {
    lookup(key);
    return true;
  } catch (const ConfigError&) {
    return false;
  }
}

}  // namespace aeroact::config
