#pragma once
// A child process started with posix_spawn and owned by its parent: the destructor stops it
// (SIGTERM, then SIGKILL after a grace period) so no test or tool leaves processes behind.
#include <sys/types.h>

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace aeroact::process {

class ChildProcess {
 public:
  // argv[0] is the program path. `env` entries are added to (or replace in) the parent's
  // environment. stdout/stderr go to `log_path` if given, else are inherited.
  ChildProcess(std::vector<std::string> argv, const std::map<std::string, std::string>& env = {},
               const std::string& log_path = "");
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool running();
  // Waits for exit; returns the exit code (128+signal if killed), or nullopt on timeout.
  std::optional<int> wait(std::chrono::milliseconds timeout);
  // SIGTERM, wait up to `grace`, then SIGKILL. Returns the exit code.
  int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));

 private:
  bool reap(bool block);
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
};

// Waits until the file at `path` contains `text` (a child's "ready" line in its log).
bool wait_for_text(const std::string& path, const std::string& text, std::chrono::milliseconds timeout);

// Directory of the running executable (to find sibling programs).
std::string executable_dir();

}  // namespace aeroact::process
