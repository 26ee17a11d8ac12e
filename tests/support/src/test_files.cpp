#include "support/test_files.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <mutex>
#include <vector>

namespace aeroact::test {
namespace {

// Removes the folders made by temp_dir() at the end of a test program that passed; a failed
// one keeps them for the post-mortem (child logs, recordings) and says where they are.
class TempDirCleaner : public ::testing::EmptyTestEventListener {
 public:
  void add(const std::filesystem::path& dir) {
    std::lock_guard lock(mutex_);
    dirs_.push_back(dir);
  }
  void OnTestProgramEnd(const ::testing::UnitTest& unit) override {
    std::lock_guard lock(mutex_);
    const bool keep = !unit.Passed() || std::getenv("AEROACT_KEEP_TEST_FILES") != nullptr;
    for (const auto& d : dirs_) {
      if (keep) {
        std::cerr << "test files kept in " << d.string() << "\n";
        continue;
      }
      std::error_code ec;
      std::filesystem::remove_all(d, ec);
    }
    dirs_.clear();
  }

 private:
  std::mutex mutex_;
  std::vector<std::filesystem::path> dirs_;
};

TempDirCleaner& cleaner() {
  // gtest owns (and deletes) the listeners it is given.
  static TempDirCleaner* c = [] {
    auto* l = new TempDirCleaner;
    ::testing::UnitTest::GetInstance()->listeners().Append(l);
    return l;
  }();
  return *c;
}

}  // namespace

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("aeroact-" + name + "-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  cleaner().add(dir);
  return dir;
}

}  // namespace aeroact::test
