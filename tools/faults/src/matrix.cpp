#include "aeroact/faults/matrix.hpp"

#include <iomanip>
#include <sstream>

namespace aeroact::faults {

const char* to_string(FaultKind k) {
  static const char* names[] = {
      "none",        "kill",      "stop", "mocap dropout", "hostile chunks", "operator misuse", "kill repeatedly",
      "host freeze", "cpu freeze"};
  return names[static_cast<int>(k)];
}

const char* to_string(FinalState s) {
  return s == FinalState::Landed ? "landed, disarmed" : "on the floor in the FC's failsafe";
}

namespace {

Expect expect(std::vector<std::string> modes, std::string failsafe, double within_s) {
  Expect e;
  e.modes = std::move(modes);
  e.failsafe = std::move(failsafe);
  e.failsafe_within_s = within_s;
  return e;
}

Fault fault(FaultKind kind, std::string process = "", double at_s = 4, double length_s = 0) {
  Fault f;
  f.kind = kind;
  f.process = std::move(process);
  f.at_s = at_s;
  f.length_s = length_s;
  return f;
}

}  // namespace

std::vector<Case> default_matrix() {
  std::vector<Case> m;
  auto add = [&](std::string name, std::string description, Fault fault, Expect expect) {
    Case c;
    c.name = std::move(name);
    c.description = std::move(description);
    c.fault = std::move(fault);
    c.expect = std::move(expect);
    m.push_back(std::move(c));
    return &m.back();
  };
  const std::vector<std::string> held = {"policy", "hold", "land", "disarmed"};
  const std::vector<std::string> landed = {"policy", "land", "disarmed"};
  Expect nominal;
  nominal.policy_to_the_end = true;
  nominal.no_mode = {"hold", "killed"};
  add("baseline", "nothing injected", fault(FaultKind::None), nominal);
  {
    // A race with three right outcomes: back and planning before the flown chunk runs out, the
    // mission flies on (~0.3 s restart on an idle machine); back after the 1 s heartbeat timeout
    // (1.5 s with a build beside it), the heartbeat hold; back in time for the heartbeat but its
    // first chunk (planned for the initial 1 s latency) not switched before the flown one's 2.4 s
    // horizon ends, the reference hold. Anything else (another failsafe, a kill, a crash) is not.
    Expect e = expect(landed, "offboard: no heartbeat|reference: executing a chunk", 2.5);
    e.failsafe_optional = true;
    e.no_mode = {"killed"};
    e.min_restarts = 1;
    add("inference_killed_restarted", "SIGKILL the inference service; the launcher restarts it",
        fault(FaultKind::Kill, "inference"), e);
  }
  {
    // The inference service crashes at once each time it is restarted: after max_restarts (3)
    // the launcher stops everything. The safety monitor, asked to stop in the air, lands and
    // disarms first (its stop timeout 40 s, as in the mission files); the tracker, stopped
    // before it, may end the policy first ("tracker command: none"), a hold the landing follows.
    Expect e = expect(landed, "asked to stop while airborne|tracker command: none", 1.5);
    e.no_mode = {"killed"};
    e.reasons = {"asked to stop while airborne", "landed"};
    Case* c = add("inference_crash_loop", "SIGKILL the inference service at each restart, 4 times: the launch gives up",
                  fault(FaultKind::KillRepeatedly, "inference"), e);
    c->fault.count = 4;
    c->launch_vars = {{"safety_stop_timeout", "40"}};
  }
  add("inference_killed", "SIGKILL the inference service, not restarted", fault(FaultKind::Kill, "inference"),
      expect(held, "offboard: no heartbeat", 1.15))
      ->launch_vars = {{"inference_on_exit", "ignore"}};
  add("inference_stopped", "SIGSTOP the inference service for 3 s", fault(FaultKind::Stop, "inference", 4, 3),
      expect(held, "offboard: no heartbeat", 1.15));
  // Not restarted: a restart comes back in ~80 ms here, inside the 0.1 s command timeout, which
  // would make the outcome a race.
  add("tracker_killed", "SIGKILL the tracker, not restarted", fault(FaultKind::Kill, "tracker"),
      expect(held, "tracker command: none", 0.25))
      ->launch_vars = {{"tracker_on_exit", "ignore"}};
  add("tracker_stopped", "SIGSTOP the tracker for 2 s", fault(FaultKind::Stop, "tracker", 4, 2),
      expect(held, "tracker command: none", 0.25));
  {
    // The tracker steps on the estimator's state: its commands stop first (hold at 0.1 s), then
    // the estimator's silence (0.5 s) lands.
    Expect e = expect(held, "tracker command: none", 0.25);
    e.reasons = {"estimator: silent"};
    add("estimator_killed", "SIGKILL the estimator, not restarted", fault(FaultKind::Kill, "estimator"), e)
        ->launch_vars = {{"estimator_on_exit", "ignore"}};
  }
  {
    // No monitor: nothing forwards the tracker's commands; the FC's own failsafe levels and
    // descends to the floor (and stays armed there: nothing is left to disarm it).
    Expect e = expect({"policy"}, "", 0);
    e.final_state = FinalState::FcFailsafeDown;
    add("safety_killed", "SIGKILL the safety monitor, not restarted", fault(FaultKind::Kill, "safety"), e)
        ->launch_vars = {{"safety_on_exit", "ignore"}};
  }
  {
    // Restarted in the air (the launcher here; systemd restarts the whole onboard launch on a
    // real aircraft): the new monitor starts disarmed, and a disarm sent then would drop the
    // vehicle out of the FC's failsafe descent. It sends nothing until a pose says where the
    // vehicle is, then holds there (the operator lands it). It starts in "disarmed", so no
    // transition leaves "policy": no failsafe to judge, the reason is.
    Expect e = expect({"policy", "hold", "land", "disarmed"}, "", 0);
    e.no_mode = {"killed"};
    e.reasons = {"started with the vehicle airborne"};
    e.min_restarts = 1;
    add("safety_killed_restarted", "SIGKILL the safety monitor; the launcher restarts it in the air",
        fault(FaultKind::Kill, "safety"), e)
        ->launch_vars = {{"safety_on_exit", "restart"}};
  }
  {
    Expect e = nominal;
    add("mocap_dropout_0.2s", "the mocap stream stops for 0.2 s (below the 0.3 s timeout)",
        fault(FaultKind::MocapDropout, "", 4, 0.2), e);
  }
  {
    Expect e = expect(landed, "mocap: no pose", 0.4);
    e.no_mode = {"killed"};
    e.reasons = {"landed"};  // by the monitor's guard, once mocap is back
    add("mocap_dropout_1s", "the mocap stream stops for 1 s: the FC's failsafe, then the monitor lands",
        fault(FaultKind::MocapDropout, "", 4, 1), e);
  }
  {
    Expect e = expect(landed, "mocap: no pose", 0.4);
    e.no_mode = {"killed"};
    e.reasons = {"touchdown detected by the IMU"};
    add("mocap_lost", "the mocap stream stops for good: blind FC-failsafe descent, touchdown disarms",
        fault(FaultKind::MocapDropout, "", 4, 0), e);
  }
  add("hostile_chunks",
      "a stranger publishes bad chunks: floor, stale, future, NaN, inf, huge, zero quaternion, "
      "flipped plan start, replay",
      fault(FaultKind::HostileChunks, "", 3), nominal);
  // The host stops, every process at once (a loaded SITL laptop, a companion computer swapping;
  // the CI saw 0.15 s), and the safety monitor runs again first: its first step comes before the
  // tracker's next command, 0.15 s after the last one (over the 0.1 s timeout). Its own late step
  // says nothing could be heard meanwhile, so no failsafe.
  add("host_freeze", "SIGSTOP every process of the stack for 0.15 s; the monitor continues 30 ms first",
      fault(FaultKind::HostFreeze, "safety", 4, 0.15), nominal);
  // Part of the host stops: a hypervisor stopped one virtual CPU 0.114 s, the CI's tracker with
  // it, while the monitor on the other CPU went on (and held on "tracker command: none" before
  // it had a CPU witness). Made here by a real-time spin on the tracker's CPU; the monitor's
  // witness of that CPU is silent as long, so that time is no silence of the tracker's.
  {
    Expect e = nominal;
    e.safety_log = {"ran nothing of ours for"};
    add("cpu_freeze", "the tracker's CPU runs nothing else for 0.15 s (a real-time spin); the monitor is on another",
        fault(FaultKind::CpuFreeze, "tracker", 4, 0.15), e);
  }
  add("operator_misuse", "operator commands in every wrong state along the mission", fault(FaultKind::OperatorMisuse),
      nominal);
  return m;
}

const Case* find_case(const std::vector<Case>& cases, const std::string& name) {
  for (const auto& c : cases)
    if (c.name == name) return &c;
  return nullptr;
}

bool matches(const std::string& text, const std::string& pattern) {
  std::stringstream alternatives(pattern);
  for (std::string a; std::getline(alternatives, a, '|');)
    if (!a.empty() && text.find(a) != std::string::npos) return true;
  return false;
}

namespace {

// The first transition out of policy that the operator did not ask for.
const ModeChange* failsafe_of(const FlightRecord& r) {
  for (const auto& m : r.modes)
    if (m.previous == "policy" && m.reason.rfind("operator ", 0) != 0) return &m;
  return nullptr;
}

std::string fixed(double x, int digits = 2) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

}  // namespace

std::vector<std::string> judge(const Case& c, const FlightRecord& r) {
  std::vector<std::string> miss;
  if (!r.started) return {"the mission did not start: " + r.error};
  if (!r.error.empty()) miss.push_back("run: " + r.error);
  const auto& e = c.expect;
  // Mode sequence (a subsequence, from the mission start).
  size_t k = 0;
  for (const auto& m : r.modes)
    if (k < e.modes.size() && m.mode == e.modes[k]) ++k;
  if (k < e.modes.size()) {
    std::string seen;
    for (const auto& m : r.modes) seen += (seen.empty() ? "" : " > ") + m.mode;
    miss.push_back("modes: expected ... " + e.modes[k] + " ... in order, saw " + seen);
  }
  for (const auto& forbidden : e.no_mode)
    for (const auto& m : r.modes)
      if (m.mode == forbidden) {
        miss.push_back("mode " + forbidden + " at " + fixed(m.t) + " s: " + m.reason);
        break;
      }
  const ModeChange* fs = failsafe_of(r);
  if (e.failsafe.empty()) {
    if (fs && (r.episode_end_t < 0 || fs->t < r.episode_end_t))
      miss.push_back("a failsafe ended the policy's flight: " + fs->mode + " at " + fixed(fs->t) + " s: " + fs->reason);
  } else if (!fs) {
    if (!e.failsafe_optional) miss.push_back("no failsafe (expected \"" + e.failsafe + "\")");
  } else {
    if (!matches(fs->reason, e.failsafe))
      miss.push_back("failsafe reason \"" + fs->reason + "\", expected \"" + e.failsafe + "\"");
    const double after = fs->t - r.fault_t;
    if (e.failsafe_within_s > 0 && (after < -0.05 || after > e.failsafe_within_s))
      miss.push_back("failsafe " + fixed(after) + " s after the fault (expected within " + fixed(e.failsafe_within_s) +
                     " s)");
  }
  for (const auto& want : e.reasons) {
    bool found = false;
    for (const auto& m : r.modes) found = found || m.reason.find(want) != std::string::npos;
    if (!found) miss.push_back("no transition for \"" + want + "\"");
  }
  for (const auto& want : e.safety_log)
    if (r.safety_log.find(want) == std::string::npos) miss.push_back("the monitor's log has no \"" + want + "\"");
  if (e.policy_to_the_end) {
    if (r.episode_end_t < 0) miss.push_back("the episode did not run to its end");
  }
  switch (e.final_state) {
    case FinalState::Landed:
      if (!r.on_ground || r.fc_state != "disarmed" || r.final_mode != "disarmed")
        miss.push_back("final state: on the floor " + std::string(r.on_ground ? "yes" : "no") + ", FC " + r.fc_state +
                       ", mode " + r.final_mode + " (expected landed and disarmed)");
      break;
    case FinalState::FcFailsafeDown:
      if (!r.on_ground || r.fc_state != "failsafe")
        miss.push_back("final state: on the floor " + std::string(r.on_ground ? "yes" : "no") + ", FC " + r.fc_state +
                       " (expected on the floor in the FC's failsafe)");
      break;
  }
  if (r.collided) miss.push_back("collision with " + r.collision_with);
  if (r.left_fence) miss.push_back("left the fence");
  if (e.min_restarts > 0) {
    const auto it = r.restarts.find(c.fault.process);
    const int n = it == r.restarts.end() ? 0 : it->second;
    if (n < e.min_restarts) miss.push_back(c.fault.process + " restarted " + std::to_string(n) + " times");
  }
  for (const auto& x : r.refusals) {
    if (!x.answered)
      miss.push_back(x.what + ": no answer");
    else if (x.accepted)
      miss.push_back(x.what + ": ACCEPTED (" + x.reason + ")");
    else if (!matches(x.reason, x.expect))
      miss.push_back(x.what + ": refused with \"" + x.reason + "\", expected \"" + x.expect + "\"");
  }
  return miss;
}

std::string format_table(const std::vector<Case>& cases, const std::vector<FlightRecord>& records,
                         const std::vector<std::vector<std::string>>& misses) {
  std::ostringstream s;
  s << "| case | fault | modes after the mission start | failsafe (after the fault) | final | refusals | verdict |\n"
    << "|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < cases.size() && i < records.size(); ++i) {
    const auto& c = cases[i];
    const auto& r = records[i];
    std::string modes;
    for (const auto& m : r.modes) modes += (modes.empty() ? "" : " > ") + m.mode;
    const ModeChange* fs = failsafe_of(r);
    std::string failsafe = "none";
    if (fs) failsafe = fs->reason + " (" + (r.fault_t >= 0 ? fixed(fs->t - r.fault_t) + " s" : "-") + ")";
    int refused = 0;
    for (const auto& x : r.refusals) refused += x.answered && !x.accepted;
    std::string final_state = (r.on_ground ? "on the floor, FC " : "in the air, FC ") + r.fc_state;
    if (r.collided) final_state += ", COLLIDED (" + r.collision_with + ")";
    s << "| " << c.name << " | " << to_string(c.fault.kind) << (c.fault.process.empty() ? "" : " " + c.fault.process)
      << " | " << modes << " | " << failsafe << " | " << final_state << " | "
      << (r.refusals.empty() ? "-" : std::to_string(refused) + "/" + std::to_string(r.refusals.size())) << " | "
      << (misses[i].empty() ? "pass" : "FAIL: " + misses[i].front()) << " |\n";
  }
  return s.str();
}

}  // namespace aeroact::faults
