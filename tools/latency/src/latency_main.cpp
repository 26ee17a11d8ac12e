// aeroact-latency: live latency view of the stack, and latency reports.
#include <unistd.h>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <thread>

#include "aeroact/cli/args.hpp"
#include "aeroact/config/config.hpp"
#include "aeroact/latency/report.hpp"
#include "aeroact/topics/topics.hpp"
#include "aeroact/transport/node.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

const char* kUsage = R"(usage: aeroact-latency [options]
       aeroact-latency --from FILE.mcap --report DIR

Live: listens to each vehicle's LatencyReports (<namespace>/latency/report: one per chunk, from
the tracker) and redraws, once a second, per vehicle: chunks per second, reports, refused and
missing chunks, stamps out of order, the clock offset used, and p50/p95/p99/max of every stage —
onboard send, uplink, queue, inference, downlink, hand-off — and end to end (capture -> first
command), over the last --window seconds.
Report: with --report DIR, writes DIR/latency.md (summary), DIR/latency.csv (one row per chunk)
and DIR/histograms_<vehicle>.png, DIR/time_series_<vehicle>.png: from a recording (--from; made
by aeroact-record with the latency/report topic), or from what was heard live when it stops.

options:
  --namespace NS         a vehicle to listen to (repeatable; default transport.namespace)
  --window S             live statistics over the last S seconds of captures (default 30)
  --interval S           redraw period (default 1)
  --duration S           stop after S seconds (default: until SIGINT/SIGTERM)
  --from FILE.mcap       read the reports from a recording instead of DDS
  --report DIR           write the report files there
  --plain                no screen clearing (logs, pipes); automatic when stdout is not a terminal
)";
const char* kExitCodes =
    "\nexit codes: 0 done, 1 no LatencyReport heard / found, 2 usage, 3 configuration/DDS/file error\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  std::vector<std::string> namespaces;
  double window = 30, interval = 1, duration = 0;
  std::string from, report_dir;
  bool plain = !isatty(STDOUT_FILENO);
  cli::Args args("aeroact-latency", std::string(kUsage) + cli::kCommonHelp + kExitCodes, argc, argv);
  args.parse([&](const std::string& a) {
    if (a == "--namespace")
      namespaces.push_back(args.value());
    else if (a == "--window")
      window = args.number();
    else if (a == "--interval")
      interval = args.number();
    else if (a == "--duration")
      duration = args.number();
    else if (a == "--from")
      from = args.value();
    else if (a == "--report")
      report_dir = args.value();
    else if (a == "--plain")
      plain = true;
    else
      return false;
    return true;
  });
  if (window <= 0 || interval <= 0 || duration < 0) args.usage_error("--window, --interval, --duration must be > 0");
  if (!from.empty() && report_dir.empty()) args.usage_error("--from needs --report DIR");
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const auto cfg = args.load();
    if (!from.empty()) {
      const auto loaded = latency::load_reports(recording::read_mcap(from));
      if (loaded.undecodable) std::cerr << "aeroact-latency: " << loaded.undecodable << " reports did not decode\n";
      latency::LatencyAccumulator acc;
      for (const auto& c : loaded.chunks) acc.add(c);
      std::cout << latency::format_table(acc.summarize());
      for (const auto& p : latency::write_report(report_dir, acc, from)) std::cout << "wrote " << p << "\n";
      return loaded.chunks.empty() ? 1 : 0;
    }
    auto options = transport::NodeOptions::from_config(cfg, "aeroact_latency", transport::process_environment());
    if (namespaces.empty()) namespaces.push_back(options.ns);
    transport::Node node(options);
    std::mutex mutex;
    latency::LatencyAccumulator live(window), all;
    std::vector<std::unique_ptr<transport::Subscription<aeroact_msgs::msg::LatencyReport>>> subs;
    for (const auto& ns : namespaces)
      subs.push_back(
          node.create_subscription(topics::kLatencyReport.with_depth(100).in_namespace(ns),
                                   [&](const aeroact_msgs::msg::LatencyReport& r, const transport::SampleInfo&) {
                                     const auto c = latency::from_report(r);
                                     std::lock_guard lock(mutex);
                                     live.add(c);
                                     if (!report_dir.empty()) all.add(c);
                                   }));
    const auto start = std::chrono::steady_clock::now();
    auto next = start;
    while (!g_stop) {
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(interval));
      std::this_thread::sleep_until(next);
      std::string table;
      {
        std::lock_guard lock(mutex);
        table = latency::format_table(live.summarize());
      }
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!plain) std::cout << "\033[H\033[2J";
      std::printf("aeroact-latency  %.0f s  window %.0f s  (%s)\n%s\n", elapsed, window,
                  transport::to_string(options.implementation).c_str(), table.c_str());
      std::fflush(stdout);
      if (duration > 0 && elapsed >= duration) break;
    }
    subs.clear();
    if (!report_dir.empty())
      for (const auto& p :
           latency::write_report(report_dir, all, "live, " + std::to_string(namespaces.size()) + " vehicle(s)"))
        std::cout << "wrote " << p << "\n";
    std::lock_guard lock(mutex);
    return live.vehicles().empty() ? 1 : 0;
  } catch (const std::exception& e) {
    std::cerr << "aeroact-latency: " << e.what() << "\n";
    return 3;
  }
}
