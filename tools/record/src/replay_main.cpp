// aeroact-replay: republishes an MCAP recording onto DDS.
#include <csignal>
#include <cstdio>
#include <iostream>

#include "aeroact/cli/args.hpp"
#include "aeroact/recording/replay.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

const char* kUsage = R"(usage: aeroact-replay FILE.mcap [options]

Republishes a recording (aeroact-record's, or any MCAP of CDR messages) on the topics it was
recorded from, with their recorded types and QoS, in log-time order and with the original
timing, or faster. Topic names in the file are absolute (/drone0/...), so the namespace of this
node does not move them; --domain picks the DDS domain to replay into.

options:
  --rate X               X times the original speed (default 1); 0: as fast as possible
  --topic NAME           replay only this recorded topic (repeatable)
  --wait-subscribers S   wait up to S s for a subscriber on every replayed topic first (default 2)
  --original-stamps      publish with the recorded DDS source timestamps
  --quiet                no progress line
)";
const char* kExitCodes = "\nexit codes: 0 replayed (or stopped by a signal), 2 usage, 3 file/configuration/DDS error\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  std::string path;
  recording::ReplayOptions options;
  options.wait_for_subscribers_s = 2;
  bool quiet = false;
  cli::Args args("aeroact-replay", std::string(kUsage) + cli::kCommonHelp + kExitCodes, argc, argv);
  args.parse([&](const std::string& a) {
    if (a == "--rate")
      options.rate = args.number();
    else if (a == "--topic")
      options.topics.push_back(args.value());
    else if (a == "--wait-subscribers")
      options.wait_for_subscribers_s = args.number();
    else if (a == "--original-stamps")
      options.original_stamps = true;
    else if (a == "--quiet")
      quiet = true;
    else if (!a.empty() && a[0] != '-' && path.empty())
      path = a;
    else
      return false;
    return true;
  });
  if (path.empty()) args.usage_error("which recording? (FILE.mcap)");
  if (options.rate < 0) args.usage_error("--rate must be >= 0");
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const auto cfg = args.load();
    const auto file = recording::read_mcap(path);
    if (file.truncated) std::cerr << "aeroact-replay: warning: " << file.truncation << "; replaying what is there\n";
    transport::Node node(transport::NodeOptions::from_config(cfg, "aeroact_replay", transport::process_environment()));
    recording::Player player(file, node, options);
    std::cout << "aeroact-replay ready: " << player.total() << " messages" << std::endl;
    const auto stats = player.run(g_stop, [&](uint64_t done, uint64_t total) {
      if (!quiet)
        std::fprintf(stderr, "\r%llu / %llu messages", static_cast<unsigned long long>(done),
                     static_cast<unsigned long long>(total));
    });
    if (!quiet) std::fprintf(stderr, "\n");
    std::printf("aeroact-replay: %llu messages in %.3f s (worst lateness %.1f ms)\n",
                static_cast<unsigned long long>(stats.messages), stats.wall_s, stats.max_lag_s * 1e3);
    for (const auto& t : stats.unacknowledged)
      std::cerr << "aeroact-replay: warning: a reader of " << t << " had not acknowledged everything after 5 s\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "aeroact-replay: " << e.what() << "\n";
    return 3;
  }
}
