#pragma once
// The fault matrix: SITL missions of the whole stack (real processes over real DDS, started by
// aeroact-launch from deploy/launch/sitl_faults.yaml), each with one fault injected while the
// policy flies, and what the stack must do about it: the flight modes it goes through, the
// failsafe that ends the policy's flight (its reason and how soon after the fault), the final
// state (landed and disarmed; or, without a monitor, the FC's own failsafe on the floor), no
// collision, inside the fence, and for hostile input every bad chunk or command refused with
// the rule it broke. The runner (runner.hpp) flies a case; judge() says what went wrong.
#include <map>
#include <string>
#include <vector>

namespace aeroact::faults {

enum class FaultKind {
  None,            // the baseline: the same mission with nothing injected
  Kill,            // SIGKILL a process (the launch file says whether it is restarted)
  Stop,            // SIGSTOP a process for `length_s`, then SIGCONT
  MocapDropout,    // the simulator's mocap stops for `length_s` (0: for good)
  HostileChunks,   // a stranger on the domain publishes bad chunks (hostile.hpp)
  OperatorMisuse,  // operator commands in every wrong state, along the mission
  KillRepeatedly,  // SIGKILL `process`, and again as soon as the launcher restarted it: `count` times
  HostFreeze,      // SIGSTOP every process the launcher started for `length_s`, then SIGCONT
                   // (`process` first, 30 ms before the others)
  CpuFreeze,       // part of the host frozen: `process` pinned to one CPU, the safety monitor off
                   // it, then nothing else runs there for `length_s` (a real-time spin)
};
const char* to_string(FaultKind k);

struct Fault {
  FaultKind kind = FaultKind::None;
  std::string process;  // Kill, Stop, HostFreeze: the launch file's process name
  double at_s = 4;      // after the mission start
  double length_s = 0;
  int count = 1;  // KillRepeatedly
};

enum class FinalState {
  Landed,          // on the floor, the flight controller disarmed, the monitor disarmed
  FcFailsafeDown,  // on the floor in the FC's own failsafe (no monitor left to disarm it)
};
const char* to_string(FinalState s);

struct Expect {
  // Flight modes the monitor must announce after the mission start, in this order (others may
  // come between); the first is always "policy".
  std::vector<std::string> modes = {"policy", "land", "disarmed"};
  // Reason of the first transition out of policy that the operator did not ask for: empty = no
  // failsafe may happen; alternatives separated by '|'.
  std::string failsafe;
  double failsafe_within_s = 0;  // after the fault (0: not checked)
  // The failsafe may not come at all (a race the stack may win: a restart inside a timeout);
  // if it comes, its reason and delay are checked.
  bool failsafe_optional = false;
  FinalState final_state = FinalState::Landed;
  int min_restarts = 0;                 // of fault.process (the launcher restarted it)
  std::vector<std::string> no_mode;     // modes that must never come (e.g. "killed")
  std::vector<std::string> reasons;     // each in the reason of some transition after the mission start
  bool policy_to_the_end = false;       // the policy flew until the episode ended
  std::vector<std::string> safety_log;  // each in the safety monitor's log
};

struct Case {
  std::string name, description;
  std::string scenario = "deploy/scenarios/search_yellow_mat.yaml";
  int seed = 3;
  double duration_s = 12;
  std::map<std::string, std::string> launch_vars;  // e.g. inference_on_exit=ignore
  Fault fault;
  Expect expect;
};

// The matrix as shipped: every case the issue lists, named for ctest (FaultMatrix.<name>).
std::vector<Case> default_matrix();
const Case* find_case(const std::vector<Case>& cases, const std::string& name);

// What one flight did, as the runner saw it over DDS and from the processes.
struct ModeChange {
  double t = 0;  // s after the mission start (runner's clock, at receipt)
  std::string mode, previous, reason;
};
struct Refusal {
  std::string what;    // a hostile chunk kind, or an operator command and its state
  std::string expect;  // the reason it must be refused with (alternatives by '|')
  bool answered = false, accepted = false;
  std::string reason;  // what the stack said
};
struct FlightRecord {
  bool started = false;  // the mission started (else: `error`)
  std::string error;     // the run itself failed (a process did not start, no answer ...)
  double fault_t = -1;   // s after the mission start the fault was injected
  double episode_end_t = -1;
  std::vector<ModeChange> modes;
  std::vector<Refusal> refusals;
  bool collided = false;
  std::string collision_with;
  bool on_ground = false;
  std::string fc_state;  // the simulated FC's at the end: disarmed | armed | failsafe
  bool left_fence = false;
  double max_distance_m = 0;            // from the start, horizontally
  std::map<std::string, int> restarts;  // per launched process
  std::string final_mode;
  std::string safety_log;  // the monitor's log file (out/safety.log)
};

// Empty when the flight did what the case expects; else one line per miss.
std::vector<std::string> judge(const Case& c, const FlightRecord& r);

// True if `text` contains one of the '|'-separated alternatives in `pattern`.
bool matches(const std::string& text, const std::string& pattern);

// The matrix as a Markdown table: case, fault, mode sequence, failsafe (reason, delay), final
// state, verdict.
std::string format_table(const std::vector<Case>& cases, const std::vector<FlightRecord>& records,
                         const std::vector<std::vector<std::string>>& misses);

}  // namespace aeroact::faults
