// aeroact-launch's policies on real child processes (/bin/sh scripts): stop everything when one
// ends, restart up to the limit and then fail, stop only on failure, wait for ready lines, and
// refuse malformed launch files naming the key. Every started process is stopped by pid.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>

#include "aeroact/launch/launcher.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;

launch::LaunchFile file_with(const fs::path& dir, const std::string& processes) {
  return launch::LaunchFile::parse("name: t\nlog_dir: " + dir.string() + "\nprocesses:\n" + processes, "test.yaml");
}

bool alive(int pid) {
  return pid > 0 && kill(pid, 0) == 0;
}

TEST(Launcher, OneEndingStopsEverythingAndItsExitCodeDecides) {
  const fs::path dir = test::temp_dir("launch_stop");
  launch::Launcher l(file_with(dir, R"(
  - {name: long, program: /bin/sh, args: [-c, "sleep 30"], on_exit: ignore}
  - {name: short, program: /bin/sh, args: [-c, "sleep 0.3; exit 3"]}
)"),
                     {});
  std::atomic<bool> stop{false};
  const auto r = l.run(stop);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.reason.find("short exited with 3"), std::string::npos) << r.reason;
  const auto st = l.status();
  EXPECT_EQ(st[0].state, "stopped");
  EXPECT_FALSE(alive(st[0].pid));
  EXPECT_EQ(st[1].exit_code, 3);
  const auto table = test::read_file(dir / "status.txt");
  EXPECT_NE(table.find("long"), std::string::npos);
  EXPECT_NE(table.find("exited 3"), std::string::npos) << table;
}

// status.txt reads back as it was written, a name longer than its column and a two-word state
// ("exited 3") included.
TEST(Launcher, TheStatusFileReadsBack) {
  const fs::path dir = test::temp_dir("launch_status");
  launch::Launcher l(file_with(dir, R"(
  - {name: clocksync-client, group: onboard, program: /bin/sh, args: [-c, "sleep 30"], on_exit: ignore}
  - {name: short, program: /bin/sh, args: [-c, "sleep 0.3; exit 3"]}
)"),
                     {});
  std::atomic<bool> stop{false};
  (void)l.run(stop);
  const auto written = l.status();
  const auto read = launch::read_status((dir / "status.txt").string());
  ASSERT_EQ(read.size(), 2u) << test::read_file(dir / "status.txt");
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(read[i].name, written[i].name);
    EXPECT_EQ(read[i].group, written[i].group);
    EXPECT_EQ(read[i].pid, written[i].pid);
    EXPECT_EQ(read[i].state, written[i].state);
    EXPECT_EQ(read[i].restarts, written[i].restarts);
    EXPECT_EQ(read[i].log, written[i].log);
  }
  EXPECT_EQ(read[0].group, "onboard");
  EXPECT_EQ(read[1].state, "exited 3");
  EXPECT_TRUE(launch::read_status((dir / "none.txt").string()).empty());
}

// --wrapper: every program runs as WRAPPER... PROGRAM ARGS (qemu-user for the arm64 build).
TEST(Launcher, AWrapperRunsEveryProgram) {
  const fs::path dir = test::temp_dir("launch_wrapper");
  launch::Launcher l(file_with(dir, R"(
  - {name: shown, program: /bin/sh, args: [-c, "echo wrapped=$AEROACT_WRAPPED"]}
)"),
                     {});
  l.set_wrapper({"/usr/bin/env", "AEROACT_WRAPPED=yes"});
  std::atomic<bool> stop{false};
  const auto r = l.run(stop);
  EXPECT_EQ(r.exit_code, 0) << r.reason;
  EXPECT_NE(test::read_file(dir / "shown.log").find("wrapped=yes"), std::string::npos)
      << test::read_file(dir / "shown.log");
}

TEST(Launcher, RestartsUpToTheLimitKeepsLogsThenFails) {
  const fs::path dir = test::temp_dir("launch_restart");
  const auto runs = dir / "runs.txt";
  launch::Launcher l(file_with(dir, R"(
  - {name: keeper, program: /bin/sh, args: [-c, "sleep 30"], on_exit: ignore}
  - {name: flaky, program: /bin/sh, args: [-c, "echo run >> )" +
                                        runs.string() + R"(; echo attempt; exit 1"], on_exit: restart, max_restarts: 2}
)"),
                     {});
  std::atomic<bool> stop{false};
  const auto r = l.run(stop);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.reason.find("kept failing (2 restarts)"), std::string::npos) << r.reason;
  const auto text = test::read_file(runs);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3) << text;  // first run + 2 restarts
  EXPECT_TRUE(fs::exists(dir / "flaky.log.1"));
  EXPECT_TRUE(fs::exists(dir / "flaky.log.2"));
  EXPECT_FALSE(alive(l.status()[0].pid));
  EXPECT_EQ(l.status()[1].state, "failed");
}

TEST(Launcher, StopOnFailureIgnoresSuccessAndAllEndingIsSuccess) {
  const fs::path dir = test::temp_dir("launch_ok");
  launch::Launcher l(file_with(dir, R"(
  - {name: a, program: /bin/sh, args: [-c, "sleep 0.2"], on_exit: stop_on_failure}
  - {name: b, program: /bin/sh, args: [-c, "sleep 0.5"], on_exit: ignore}
)"),
                     {});
  std::atomic<bool> stop{false};
  const auto r = l.run(stop);
  EXPECT_EQ(r.exit_code, 0) << r.reason;
  EXPECT_EQ(r.reason, "every process ended");
  EXPECT_EQ(l.status()[1].exit_code, 0);  // b was not stopped when a ended
}

TEST(Launcher, WaitsForReadyLinesAndSubstitutesVariables) {
  const fs::path dir = test::temp_dir("launch_ready");
  const auto order = dir / "order.txt";
  auto f = launch::LaunchFile::parse("name: t\nlog_dir: " + dir.string() +
                                         "\nvariables: {word: hello, extra: ''}\nenvironment: {GREETING: '${word}'}\n" +
                                         R"(processes:
  - {name: slow, program: /bin/sh, args: [-c, "sleep 0.5; echo late >> )" +
                                         order.string() +
                                         R"(; echo ready now; sleep 30"], ready_text: ready now, on_exit: ignore}
  - {name: next, program: /bin/sh, args: [-c, "echo $GREETING-${word} >> )" +
                                         order.string() + R"(", {split: "${extra}"}], on_exit: stop_all}
)",
                                     "test.yaml", {{"word", "bonjour"}});
  ASSERT_EQ(f.processes[1].args.size(), 2u);  // the empty split added nothing
  launch::Launcher l(f, {});
  std::atomic<bool> stop{false};
  EXPECT_EQ(l.run(stop).exit_code, 0);
  EXPECT_EQ(test::read_file(order), "late\nbonjour-bonjour\n");
}

TEST(Launcher, RefusesMalformedFilesNamingTheKey) {
  auto refused = [](const std::string& yaml, const std::string& expect) {
    try {
      launch::LaunchFile::parse(yaml, "bad.yaml");
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const launch::LaunchError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  };
  refused("processes: [{name: a, program: x}]\n", "missing key 'name'");
  refused("name: t\n", "'processes' must list");
  refused("name: t\nprocesses: [{name: a}]\n", "processes[0]: missing key 'program'");
  refused("name: t\nprocesses: [{name: a, program: x, on_exit: sometimes}]\n", "on_exit: 'sometimes'");
  refused("name: t\nprocesses: [{name: a, program: x, colour: red}]\n", "unknown key 'colour'");
  refused("name: t\nprocesses: [{name: a, program: x}, {name: a, program: y}]\n", "used twice");
  refused("name: t\nprocesses: [{name: a, program: x, args: ['${nope}']}]\n", "unknown variable ${nope}");
  refused("name: t\nprocesses: [{name: a, program: x, implementation: zenoh}]\n", "'zenoh' is not");
  refused("name: t\nprocesses: [{name: a, program: x, stop_timeout_s: soon}]\n",
          "stop_timeout_s: 'soon' is not a number");
  refused("name: t\nvariables: {t: 4x}\nprocesses: [{name: a, program: x, stop_timeout_s: '${t}'}]\n",
          "stop_timeout_s: '4x' is not a number");
  // A number may come from a variable (sitl_faults.yaml's safety_stop_timeout).
  const auto f = launch::LaunchFile::parse(
      "name: t\nvariables: {t: '3'}\nprocesses: [{name: a, program: x, stop_timeout_s: '${t}', max_restarts: 5}]\n",
      "ok.yaml", {{"t", "40"}});
  EXPECT_EQ(f.processes.at(0).stop_timeout_s, 40);
  EXPECT_EQ(f.processes.at(0).max_restarts, 5);
  EXPECT_THROW(launch::LaunchFile::parse("name: t\nprocesses: [{name: a, program: x}]\n", "f.yaml", {{"seed", "2"}}),
               launch::LaunchError);
  // An unknown program is refused before anything starts.
  const fs::path dir = test::temp_dir("launch_missing");
  EXPECT_THROW(launch::Launcher(file_with(dir, "  - {name: a, program: no-such-program-xyz}\n"), {}),
               launch::LaunchError);
}

}  // namespace

namespace {

// A launch file's exit policy may come from a variable (the fault matrix turns restarts off).
TEST(Launcher, ExitPolicyFromAVariable) {
  const std::string text =
      "name: t\nvariables: {policy: restart}\nprocesses:\n  - {name: a, program: /bin/true, on_exit: '${policy}'}\n";
  EXPECT_EQ(launch::LaunchFile::parse(text, "t.yaml").processes[0].on_exit, launch::OnExit::Restart);
  EXPECT_EQ(launch::LaunchFile::parse(text, "t.yaml", {{"policy", "ignore"}}).processes[0].on_exit,
            launch::OnExit::Ignore);
  try {
    launch::LaunchFile::parse(text, "t.yaml", {{"policy", "sometimes"}});
    ADD_FAILURE() << "an unknown policy was accepted";
  } catch (const launch::LaunchError& e) {
    EXPECT_NE(std::string(e.what()).find("on_exit: 'sometimes'"), std::string::npos) << e.what();
  }
}

// A variant leaves processes out by a variable (the SITL mission's NatNet mocap).
TEST(Launcher, ProcessesEnabledByAVariable) {
  const std::string text =
      "name: t\nvariables: {natnet: 'false'}\nprocesses:\n  - {name: a, program: /bin/true}\n"
      "  - {name: b, program: /bin/true, enabled: '${natnet}'}\n";
  EXPECT_EQ(launch::LaunchFile::parse(text, "t.yaml").processes.size(), 1u);
  const auto with = launch::LaunchFile::parse(text, "t.yaml", {{"natnet", "true"}});
  ASSERT_EQ(with.processes.size(), 2u);
  EXPECT_EQ(with.processes[1].name, "b");
  try {
    launch::LaunchFile::parse(text, "t.yaml", {{"natnet", "yes"}});
    ADD_FAILURE() << "enabled: yes was accepted";
  } catch (const launch::LaunchError& e) {
    EXPECT_NE(std::string(e.what()).find("enabled: 'yes' is not true | false"), std::string::npos) << e.what();
  }
}

// for_each: one process per word of a variable, ${each} and ${index} in its keys (a fleet's
// per-vehicle processes); an empty list is refused.
TEST(Launcher, ForEachStartsOneProcessPerWord) {
  const std::string text =
      "name: t\nvariables: {vehicles: drone0 drone1 drone2}\nprocesses:\n"
      "  - {name: sim, program: /bin/true}\n"
      "  - {name: 'tracker-${each}', for_each: '${vehicles}', program: /bin/true,\n"
      "     args: [--set, 'transport.namespace=${each}', --vehicle-id, '${index}']}\n";
  const auto f = launch::LaunchFile::parse(text, "t.yaml");
  ASSERT_EQ(f.processes.size(), 4u);
  for (int k = 0; k < 3; ++k) {
    const auto& p = f.processes[static_cast<size_t>(k) + 1];
    EXPECT_EQ(p.name, "tracker-drone" + std::to_string(k));
    EXPECT_EQ(p.args, (std::vector<std::string>{"--set", "transport.namespace=drone" + std::to_string(k),
                                                "--vehicle-id", std::to_string(k)}));
  }
  EXPECT_EQ(launch::LaunchFile::parse(text, "t.yaml", {{"vehicles", "a"}}).processes.size(), 2u);
  // {each: WORDS, args: [...]}: the args once per word (one recorder for every vehicle).
  const auto recorder = launch::LaunchFile::parse(
      "name: t\nvariables: {vehicles: drone0 drone1}\nprocesses:\n"
      "  - {name: rec, program: /bin/true, args: [-o, f.mcap, {each: '${vehicles}', args: [--namespace, "
      "'${each}']}]}\n",
      "t.yaml");
  EXPECT_EQ(recorder.processes[0].args,
            (std::vector<std::string>{"-o", "f.mcap", "--namespace", "drone0", "--namespace", "drone1"}));
  try {
    launch::LaunchFile::parse(text, "t.yaml", {{"vehicles", " "}});
    ADD_FAILURE() << "an empty for_each was accepted";
  } catch (const launch::LaunchError& e) {
    EXPECT_NE(std::string(e.what()).find("for_each: names nothing to start"), std::string::npos) << e.what();
  }
}

// stop_all_after_last: the launch goes on while any of them runs and ends with the last one
// (every vehicle's simulator of a fleet); the others are stopped then.
TEST(Launcher, StopAllAfterLastEndsWithTheLastOfThem) {
  const fs::path dir = test::temp_dir("launch_after_last");
  launch::Launcher l(file_with(dir, R"(
  - {name: a, program: /bin/sh, args: [-c, "sleep 0.2"], on_exit: stop_all_after_last}
  - {name: b, program: /bin/sh, args: [-c, "sleep 1.2"], on_exit: stop_all_after_last}
  - {name: other, program: /bin/sh, args: [-c, "sleep 30"], on_exit: ignore}
)"),
                     {});
  std::atomic<bool> stop{false};
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = l.run(stop);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exit_code, 0) << r.reason;
  EXPECT_NE(r.reason.find("b ended"), std::string::npos) << r.reason;
  EXPECT_GE(took, 1.1) << "ended with the first of them";
  const auto st = l.status();
  EXPECT_EQ(st[0].state, "exited 0");
  EXPECT_EQ(st[1].state, "exited 0");
  EXPECT_EQ(st[2].state, "stopped");
  EXPECT_FALSE(alive(st[2].pid));
}

}  // namespace

// One host's share of a file: --group selects processes by group; an unknown group is refused.
TEST(Launcher, GroupsSelectOneHostsShare) {
  const auto f = launch::LaunchFile::parse(
      "name: t\nprocesses:\n  - {name: sim, group: sim, program: /bin/true}\n"
      "  - {name: safety, group: onboard, program: /bin/true}\n"
      "  - {name: tracker, group: onboard, program: /bin/true}\n"
      "  - {name: inference, group: offboard, program: /bin/true}\n",
      "t.yaml");
  const auto onboard = f.only_groups({"onboard"});
  ASSERT_EQ(onboard.processes.size(), 2u);
  EXPECT_EQ(onboard.processes[0].name, "safety");
  EXPECT_EQ(onboard.processes[1].name, "tracker");
  const auto two = f.only_groups({"offboard", "sim"});
  ASSERT_EQ(two.processes.size(), 2u);
  EXPECT_EQ(two.processes[0].name, "sim");  // the file's order, not the flags'
  EXPECT_EQ(f.only_groups({}).processes.size(), 4u);
  try {
    f.only_groups({"ground"});
    ADD_FAILURE() << "an unknown group was accepted";
  } catch (const launch::LaunchError& e) {
    EXPECT_NE(std::string(e.what()).find("no process in group 'ground' (its groups: offboard, onboard, sim)"),
              std::string::npos)
        << e.what();
  }
}

// A process that takes a while to stop (the safety monitor landing first) gets its
// stop_timeout_s before SIGKILL; one without it gets the default 3 s.
TEST(Launcher, StopTimeoutLetsASlowStopFinish) {
  const fs::path dir = test::temp_dir("launch_stop_timeout");
  // Traps SIGTERM, then takes 1.5 s to finish and exits 0 (the default 3 s would be enough too:
  // the short one shows the SIGKILL).
  const std::string slow = R"([-c, "trap 'sleep 1.5; exit 0' TERM; while true; do sleep 0.05; done"])";
  launch::Launcher l(file_with(dir, "  - {name: patient, program: /bin/sh, args: " + slow +
                                        ", stop_timeout_s: 4}\n"
                                        "  - {name: hasty, program: /bin/sh, args: " +
                                        slow +
                                        ", stop_timeout_s: 0.5}\n"
                                        "  - {name: ender, program: /bin/sh, args: [-c, 'sleep 0.5']}\n"),
                     {});
  std::atomic<bool> stop{false};
  const auto r = l.run(stop);
  EXPECT_NE(r.reason.find("ender"), std::string::npos) << r.reason;
  const auto st = l.status();
  ASSERT_TRUE(st[0].exit_code.has_value());
  EXPECT_EQ(*st[0].exit_code, 0) << "the patient one was not given its stop_timeout_s";
  ASSERT_TRUE(st[1].exit_code.has_value());
  EXPECT_EQ(*st[1].exit_code, 128 + SIGKILL) << "the hasty one outlived its 0.5 s";
  EXPECT_FALSE(alive(st[0].pid));
  EXPECT_FALSE(alive(st[1].pid));
  EXPECT_THROW(launch::LaunchFile::parse("name: t\nprocesses:\n  - {name: a, program: /bin/true, stop_timeout_s: 0}\n",
                                         "t.yaml"),
               launch::LaunchError);
}
