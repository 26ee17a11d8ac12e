#pragma once
// Data files (scenarios, paths) for programs run from anywhere: relative to the working
// directory, else to the source tree. The program defines AEROACT_SOURCE_DIR.
#include <filesystem>
#include <string>

#include "aeroact/cli/args.hpp"

namespace aeroact::sim::cli {

// A data file (scenario, path) named relative to the working directory, else to the source tree.
inline std::string find_data_file(const std::string& path) {
  namespace fs = std::filesystem;
  if (fs::exists(path) || fs::path(path).is_absolute()) return path;
  const fs::path in_tree = fs::path(AEROACT_SOURCE_DIR) / path;
  return fs::exists(in_tree) ? in_tree.string() : path;
}

}  // namespace aeroact::sim::cli
