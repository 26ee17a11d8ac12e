#pragma once
// YAML configuration over the compiled-in defaults (deploy/config/defaults.yaml).
// Keys are dotted paths ("transport.domain_id"). Every error names the key and the file.
#include <yaml-cpp/yaml.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace aeroact::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Config {
 public:
  // The defaults alone.
  static Config defaults();
  // Defaults overridden by a user file; unknown keys and type mismatches are refused.
  static Config load(const std::string& path);
  // Same, from YAML text (origin names it in errors).
  static Config parse(const std::string& yaml_text, const std::string& origin);

  // Overrides one key from "dotted.key=value" (value parsed as YAML).
  void set(const std::string& assignment);

  template <class T>
  T get(const std::string& key) const {
    YAML::Node node = lookup(key);
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      throw ConfigError("config key '" + key + "' (" + origin_ + "): cannot read '" + YAML::Dump(node) +
                        "' as the expected type");
    }
  }
  bool has(const std::string& key) const;
  const std::string& origin() const { return origin_; }
  std::string dump() const { return YAML::Dump(root_); }

 private:
  Config(YAML::Node root, std::string origin) : root_(std::move(root)), origin_(std::move(origin)) {}
  YAML::Node lookup(const std::string& key) const;
  void merge(const YAML::Node& user, const std::string& origin);

  YAML::Node root_;
  std::string origin_;
};

}  // namespace aeroact::config
