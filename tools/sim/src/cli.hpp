#pragma once
// Argument handling shared by the simulator's programs: configuration flags, DDS flags and
// numbers with their errors. Usage errors exit 2, configuration errors 3.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "aeroact/config/config.hpp"
#include "aeroact/transport/options.hpp"

namespace aeroact::sim::cli {

struct Common {
  explicit Common(std::string name) : program(std::move(name)) {}
  std::string program;
  std::string config_file;
  std::vector<std::string> sets;
  std::string implementation;
  long domain = -1;
  std::string network;
};

[[noreturn]] inline void usage_error(const std::string& program, const std::string& message, const char* usage) {
  std::cerr << program << ": " << message << "\n\n" << usage;
  std::exit(2);
}

inline double to_number(const std::string& program, const std::string& flag, const std::string& text,
                        const char* usage) {
  try {
    size_t used = 0;
    const double x = std::stod(text, &used);
    if (used == text.size()) return x;
  } catch (const std::exception&) {
  }
  usage_error(program, flag + " needs a number, not '" + text + "'", usage);
}

// Consumes a common flag at argv[i] (advancing i past its value). False if not a common flag.
inline bool common_flag(Common& c, int& i, int argc, char** argv, const char* usage) {
  const std::string a = argv[i];
  auto value = [&]() -> std::string {
    if (i + 1 >= argc) usage_error(c.program, a + " needs a value", usage);
    return argv[++i];
  };
  if (a == "--config")
    c.config_file = value();
  else if (a == "--set")
    c.sets.push_back(value());
  else if (a == "--implementation")
    c.implementation = value();
  else if (a == "--domain")
    c.domain = static_cast<long>(to_number(c.program, a, value(), usage));
  else if (a == "--network")
    c.network = value();
  else
    return false;
  return true;
}

inline config::Config load_config(const Common& c) {
  auto cfg = c.config_file.empty() ? config::Config::defaults() : config::Config::load(c.config_file);
  for (const auto& s : c.sets) cfg.set(s);
  if (!c.implementation.empty()) cfg.set("transport.implementation=" + c.implementation);
  if (c.domain >= 0) cfg.set("transport.domain_id=" + std::to_string(c.domain));
  if (!c.network.empty()) cfg.set("transport.network=" + c.network);
  return cfg;
}

// A data file (scenario, path) named relative to the working directory, else to the source tree.
inline std::string find_data_file(const std::string& path) {
  namespace fs = std::filesystem;
  if (fs::exists(path) || fs::path(path).is_absolute()) return path;
  const fs::path in_tree = fs::path(AEROACT_SOURCE_DIR) / path;
  return fs::exists(in_tree) ? in_tree.string() : path;
}

inline const char* kCommonHelp = R"(  --config FILE          YAML configuration over deploy/config/defaults.yaml
  --set KEY=VALUE        override one configuration key (repeatable)
  --implementation NAME  fastdds | cyclonedds (default: config / AEROACT_DDS_IMPLEMENTATION)
  --domain N             DDS domain id (default: config / ROS_DOMAIN_ID)
  --network MODE         default | loopback | unicast
)";

}  // namespace aeroact::sim::cli
