// aeroact-tracker: follows the policy's action chunks with OM-MPC (SE(3) fallback).
#include "aeroact/runner/runner.hpp"
#include "aeroact/tracker/node.hpp"

namespace {

using namespace aeroact;

const char* kUsage = R"(usage: aeroact-tracker [options]

Turns ActionChunks (policy/action_chunk) into a time-indexed reference (absolute time from each
chunk's t_exec or t_obs; stale, late, replayed, malformed and flipped-frame chunks refused, and
any whose reference would leave the fence or go below its floor clearance; switches continuous,
braking to a hover when chunks run out) and tracks it with OM-MPC on the estimator's state, publishing
ControlCommand on tracker/command, TrackerStatus on tracker/status (solver figures, errors,
refusal reasons) and TrajectoryReference on tracker/reference. It is in control only while the
safety monitor's flight mode is policy. Each chunk's stage stamps (capture ... first command)
go out as a LatencyReport on latency/report (aeroact-latency shows them).

options:
)";

runner::Running start(const config::Config& cfg, transport::Node& node) {
  auto tracker = std::make_shared<tracker::TrackerNode>(tracker::TrackerSettings::from_config(cfg), node);
  auto sent = [tracker] { return std::to_string(tracker->commands()) + " commands sent"; };
  return {.keep = tracker, .ready = cfg.get<std::string>("tracker.controller"), .summary = sent};
}

}  // namespace

int main(int argc, char** argv) {
  return runner::run({.name = "aeroact-tracker", .node_name = "aeroact_tracker", .usage = kUsage, .start = start}, argc,
                     argv);
}
