#pragma once
// Flies one case of the fault matrix: starts the stack with aeroact-launch (its processes log to
// <out>/<case>/), acts as the operator over DDS (arm, take off, start the mission, land when the
// episode is over or 2 s into a failsafe hold), injects the case's fault at its time, and
// records what the stack did (flight modes, refusals, the simulator's final state). The current
// directory must be the source tree's root (the launch file's relative paths).
#include <cstdint>
#include <functional>
#include <string>

#include "aeroact/faults/matrix.hpp"

namespace aeroact::faults {

struct RunnerOptions {
  std::string build_dir;  // the build tree (tools/launch/aeroact-launch and the stack)
  std::string out_dir;    // each case writes to out_dir/<case name>
  uint32_t domain_id = 0;
  // A DDS Security keystore (deploy/security/make_keystore.sh): every process secured, on Fast
  // DDS, the runner as enclave aeroact_faults (an operator's rights). Empty: off.
  std::string keystore;
  std::function<void(const std::string&)> progress;  // one line per step (may be empty)
};

FlightRecord run_case(const Case& c, const RunnerOptions& options);

}  // namespace aeroact::faults
