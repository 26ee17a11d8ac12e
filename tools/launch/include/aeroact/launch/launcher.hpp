#pragma once
// aeroact-launch: starts, watches and stops a set of processes described in one YAML file (see
// deploy/launch/README.md for the format): which programs, in which host group (sim, onboard,
// offboard, tools), with which DDS implementation and config files, in order (optionally waiting
// for a "ready" line in each log), and what to do when one ends: restart it (up to a limit),
// stop everything, or ignore it. Each process logs to <log_dir>/<name>.log; the launcher keeps
// <log_dir>/status.txt current (name, group, pid, state, restarts, log).
#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "aeroact/process/child_process.hpp"

namespace aeroact::launch {

class LaunchError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What happens when a process ends on its own: stop everything; restart it (any exit, up to
// max_restarts, then the launch fails); stop everything only if it failed (non-zero exit); nothing.
// StopAllAfterLast: the launch ends once every process with this policy has ended (a fleet's
// simulators, each done with its own vehicle's episode).
enum class OnExit { StopAll, Restart, StopOnFailure, Ignore, StopAllAfterLast };

struct ProcessSpec {
  std::string name, group, program;
  std::vector<std::string> args;
  std::string implementation;        // fastdds | cyclonedds | "" (no --implementation)
  std::vector<std::string> configs;  // --config each
  OnExit on_exit = OnExit::StopAll;
  int max_restarts = 3;
  std::string ready_text;  // wait for it in the log before starting the next process
  double ready_timeout_s = 15;
  double start_delay_s = 0;
  double stop_timeout_s = 3;  // after SIGTERM, before SIGKILL (the safety monitor lands first)
};

struct LaunchFile {
  std::string name;
  std::string log_dir;
  std::map<std::string, std::string> environment;
  std::vector<ProcessSpec> processes;
  // Parses YAML; ${var} in program, args and configs is replaced from `variables` (the file's,
  // overridden by `overrides`). Errors name the file and the key.
  static LaunchFile parse(const std::string& yaml_text, const std::string& origin,
                          const std::map<std::string, std::string>& overrides = {});
  static LaunchFile load(const std::string& path, const std::map<std::string, std::string>& overrides = {});
  // Only the processes of these groups (one host's share of a file: --group onboard); a group
  // the file does not have is refused, naming the ones it has. Empty: all.
  LaunchFile only_groups(const std::vector<std::string>& groups) const;
};

struct ProcessStatus {
  std::string name, group, state;  // waiting, starting, running, exited N, stopped, failed
  int pid = -1, restarts = 0;
  std::optional<int> exit_code;
  std::string log;
};

struct LaunchResult {
  int exit_code = 0;  // 0: every process that ended on its own exited 0 (or the launch was stopped)
  std::string reason;
};

class Launcher {
 public:
  // program_dirs: where bare program names are looked for (before PATH).
  Launcher(LaunchFile file, std::vector<std::string> program_dirs);
  ~Launcher();  // stops whatever still runs
  // Starts everything, then watches until a policy stops the launch, every process has ended,
  // or `stop` is set. Prints state changes on stdout.
  LaunchResult run(const std::atomic<bool>& stop);
  std::vector<ProcessStatus> status() const;
  std::string resolve(const std::string& program) const;
  // Every program runs as WRAPPER... PROGRAM ARGS (e.g. qemu-aarch64-static -L / for the arm64
  // build on an amd64 host; valgrind, perf).
  void set_wrapper(std::vector<std::string> wrapper) { wrapper_ = std::move(wrapper); }

 private:
  struct Running;
  void start(Running& r);
  void stop_all(const std::string& why);
  void write_status() const;

  LaunchFile file_;
  std::vector<std::string> program_dirs_;
  std::vector<std::string> wrapper_;
  std::vector<std::unique_ptr<Running>> procs_;
};

// A program's path: as given when it has a '/', else the first executable of that name under
// `program_dirs` (the build tree), else in PATH; throws LaunchError naming it.
std::string find_program(const std::string& program, const std::vector<std::string>& program_dirs);

// Formats a status table (as written to status.txt).
std::string format_status(const std::vector<ProcessStatus>& status);
// Reads a launch's status.txt back (name, group, pid, state, restarts, log; exit_code unset);
// empty when there is none.
std::vector<ProcessStatus> read_status(const std::string& status_file);

}  // namespace aeroact::launch
