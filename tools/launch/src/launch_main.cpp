// aeroact-launch: starts, watches and stops the process set of a launch file.
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "aeroact/launch/launcher.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

const char* kUsage = R"(usage: aeroact-launch FILE [--var NAME=VALUE]... [--group GROUP]...
       aeroact-launch --check FILE [--var NAME=VALUE]... [--group GROUP]...
       aeroact-launch --status LOG_DIR

Starts the processes of the launch file FILE in order (each after the previous one printed its
ready_text, when it has one), with their DDS implementation and config files, and watches them:
a process that ends is restarted, stops everything or is ignored, as its on_exit says. Logs go to
<log_dir>/<process>.log (a restarted process's previous log is kept as .log.N); <log_dir>/status.txt
shows every process's group, pid, state and restarts. SIGINT/SIGTERM stop everything (last
started first). Bare program names are looked up in the build tree, then in PATH.
Format: deploy/launch/README.md; examples: deploy/launch/*.yaml.

  --var NAME=VALUE   override a variable the file declares (${NAME} in its args)
  --group GROUP      start only the processes of GROUP (repeatable): one host's share of a file
  --programs DIR     look bare program names up in the build tree DIR instead of this launcher's
                     (e.g. build-arm64: deploy/arm64/build.sh)
  --wrapper "CMD"    run every program as CMD PROGRAM ARGS (split on spaces; e.g.
                     "qemu-aarch64-static -L /" for arm64 programs on an amd64 host)
  --check            parse FILE and find every program, start nothing (exit 0, or 3 naming the problem)
  --status LOG_DIR   print the status table of a launch (running or finished) and exit

exit codes: 0 every process that ended on its own exited 0 (or stopped by a signal),
            1 a process failed, kept failing or never got ready, 2 usage, 3 bad launch file
)";

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  std::string file, status_dir;
  std::map<std::string, std::string> vars;
  std::vector<std::string> groups;
  bool check = false;
  std::string programs_dir;
  std::vector<std::string> wrapper;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--var" && i + 1 < argc) {
      const std::string kv = argv[++i];
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) {
        std::cerr << "aeroact-launch: --var expects NAME=VALUE, got '" << kv << "'\n";
        return 2;
      }
      vars[kv.substr(0, eq)] = kv.substr(eq + 1);
    } else if (a == "--check") {
      check = true;
    } else if (a == "--group" && i + 1 < argc) {
      groups.push_back(argv[++i]);
    } else if (a == "--programs" && i + 1 < argc) {
      programs_dir = argv[++i];
      if (!std::filesystem::is_directory(programs_dir)) {
        std::cerr << "aeroact-launch: --programs '" << programs_dir << "' is not a directory\n";
        return 2;
      }
    } else if (a == "--wrapper" && i + 1 < argc) {
      std::istringstream words(argv[++i]);
      for (std::string w; words >> w;) wrapper.push_back(w);
      if (wrapper.empty()) {
        std::cerr << "aeroact-launch: --wrapper needs a command\n";
        return 2;
      }
    } else if (a == "--status" && i + 1 < argc) {
      status_dir = argv[++i];
    } else if (!a.empty() && a[0] != '-' && file.empty()) {
      file = a;
    } else {
      std::cerr << "aeroact-launch: unexpected argument '" << a << "'\n" << kUsage;
      return 2;
    }
  }
  if (!status_dir.empty()) {
    std::ifstream in(std::filesystem::path(status_dir) / "status.txt");
    if (!in) {
      std::cerr << "aeroact-launch: no status.txt in " << status_dir << "\n";
      return 2;
    }
    std::cout << in.rdbuf();
    return 0;
  }
  if (file.empty()) {
    std::cerr << kUsage;
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    auto launch = launch::LaunchFile::load(file, vars).only_groups(groups);
    const auto build_root = programs_dir.empty()
                                ? std::filesystem::path(process::executable_dir()).parent_path().parent_path()
                                : std::filesystem::path(programs_dir);
    if (check) {
      std::cout << "aeroact-launch: " << launch.name << ": " << launch.processes.size() << " processes:";
      for (const auto& p : launch.processes) {
        (void)launch::find_program(p.program, {build_root.string()});
        std::cout << " " << p.name << " [" << p.group << "]";
      }
      std::cout << "\n";
      return 0;
    }
    launch::Launcher launcher(launch, {build_root.string()});
    if (!wrapper.empty()) wrapper.front() = launch::find_program(wrapper.front(), {});  // from PATH
    launcher.set_wrapper(wrapper);
    std::cout << "aeroact-launch: " << launch.name << ", " << launch.processes.size() << " processes, logs in "
              << launch.log_dir << std::endl;
    const auto result = launcher.run(g_stop);
    std::cout << launch::format_status(launcher.status()) << "aeroact-launch: " << result.reason << std::endl;
    return result.exit_code;
  } catch (const launch::LaunchError& e) {
    std::cerr << "aeroact-launch: " << e.what() << "\n";
    return 3;
  }
}
