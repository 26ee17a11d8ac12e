#pragma once
// One body for the main of every long-running DDS process (the onboard nodes, the inference
// service, the simulator): the common flags (configuration, DDS, --vehicle-id, --sim-time),
// SIGINT/SIGTERM, the configuration, the DDS node, the ready line, the closing summary and the
// exit codes (0 stopped by a signal, 2 usage, 3 configuration / DDS error). A process main is
// a Program: its name, its help, its own flags and how it starts on a node.
#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "aeroact/cli/args.hpp"
#include "aeroact/config/config.hpp"
#include "aeroact/transport/node.hpp"

namespace aeroact::runner {

// What a started process runs. `keep` owns the components (destroyed before the DDS node).
struct Running {
  std::shared_ptr<void> keep;
  std::string ready = {};                                  // shown as "<program> ready: <ready>"
  std::function<void(const std::atomic<bool>&)> run = {};  // the process's loop; empty: wait for a signal
  std::function<std::string()> summary = {};               // the closing lines; empty: none
  std::function<int()> exit_code = {};                     // after run; empty: 0
};

struct Program {
  std::string name;       // "aeroact-tracker"
  std::string node_name;  // DDS participant name and default security enclave: "aeroact_tracker"
  std::string usage;      // "usage: ...", what it does, and "options:" with its own flags
  bool takes_vehicle_id = true;
  bool takes_sim_time = true;  // false for the simulator: it is the /clock
  // The program's own flags: true if `arg` was one (read its value with args.value()).
  std::function<bool(cli::Args& args, const std::string& arg)> flag = {};
  // Work that needs no DDS (e.g. render one frame and exit): an exit code when it did it all,
  // nullopt to go on and join the domain. Empty: always go on.
  std::function<std::optional<int>(const config::Config& cfg)> offline = {};
  // Reads its settings from `cfg` and starts on `node` (throws on a bad configuration).
  std::function<Running(const config::Config& cfg, transport::Node& node)> start = {};
  std::string exit_codes = "0 stopped by SIGINT/SIGTERM, 2 usage, 3 configuration/DDS error";
};

int run(const Program& program, int argc, char** argv);
// Set by a second SIGINT/SIGTERM (the first sets run's `stop`): "now", for a process whose
// stopping takes a while (the safety monitor landing an airborne vehicle first).
const std::atomic<bool>& second_signal();

}  // namespace aeroact::runner
