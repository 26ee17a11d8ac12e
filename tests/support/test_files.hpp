#pragma once
// Files the tests write and read: per-test temporary folders (named by the test and the pid, so
// parallel runs never share one) and whole-file reads (child process logs, results). The
// folders temp_dir() makes are removed when the test program passes and kept, with a line
// naming each, when it fails (AEROACT_KEEP_TEST_FILES=1 keeps them always).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace aeroact::test {

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The number a process's log (its closing summary) gives for `pattern`'s first group, e.g.
// R"(refused (\d+))"; 0 when the pattern is not there.
inline uint64_t number_in(const std::string& log, const std::string& pattern) {
  std::smatch m;
  return std::regex_search(log, m, std::regex(pattern)) ? std::stoull(m[1]) : 0;
}

// $TMPDIR/aeroact-<name>-<pid>, created.
std::filesystem::path temp_dir(const std::string& name);

}  // namespace aeroact::test
