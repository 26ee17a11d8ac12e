// aeroact-dds-peer: one side of the message exchange (see exchange.hpp).
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <thread>

#include "aeroact/config/config.hpp"
#include "aeroact/dds_demo/exchange.hpp"
#include "aeroact/log/log.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

const char* kUsage = R"(usage: aeroact-dds-peer --role echo|probe [options]

Exchanges every AeroAct message type over DDS. An echoer sends back whatever it receives on
exchange/in/<type>; a prober publishes random samples of every type and checks what returns.

options:
  --role echo|probe          which side to run (required)
  --implementation NAME      fastdds | cyclonedds (default: config / AEROACT_DDS_IMPLEMENTATION)
  --domain N                 DDS domain id (default: config transport.domain_id / ROS_DOMAIN_ID)
  --network MODE             default | loopback | unicast (default: config transport.network)
  --namespace NS             ROS namespace of the topics (default: config transport.namespace)
  --config FILE              YAML configuration over deploy/config/defaults.yaml
  --set KEY=VALUE            override one configuration key (repeatable)
  --samples N                probe: random samples per type (default 3)
  --match-timeout S          probe: seconds to wait for the echoer to match (default 10)
  --duration S               echo: stop after S seconds (default: until SIGINT/SIGTERM)
  -h, --help                 this text

exit codes: 0 success, 1 some type did not come back intact, 2 usage, 3 configuration/DDS error
)";

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  std::string role, impl, config_file;
  std::vector<std::string> sets;
  long domain = -1;
  int samples = 3;
  double duration = 0;
  double match_timeout = 10;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "aeroact-dds-peer: " << a << " needs a value\n" << kUsage;
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--role")
      role = value();
    else if (a == "--implementation")
      impl = value();
    else if (a == "--domain")
      domain = std::stol(value());
    else if (a == "--network")
      sets.push_back("transport.network=" + value());
    else if (a == "--namespace")
      sets.push_back("transport.namespace=" + value());
    else if (a == "--config")
      config_file = value();
    else if (a == "--set")
      sets.push_back(value());
    else if (a == "--samples")
      samples = std::stoi(value());
    else if (a == "--duration")
      duration = std::stod(value());
    else if (a == "--match-timeout")
      match_timeout = std::stod(value());
    else {
      std::cerr << "aeroact-dds-peer: unknown argument '" << a << "'\n" << kUsage;
      return 2;
    }
  }
  if (role != "echo" && role != "probe") {
    std::cerr << "aeroact-dds-peer: --role must be echo or probe\n" << kUsage;
    return 2;
  }
  try {
    auto cfg = config_file.empty() ? config::Config::defaults() : config::Config::load(config_file);
    for (const auto& s : sets) cfg.set(s);
    auto options = transport::NodeOptions::from_config(cfg, "dds-" + role, transport::process_environment());
    if (!impl.empty() && !transport::parse_implementation(impl, options.implementation)) {
      std::cerr << "aeroact-dds-peer: unknown implementation '" << impl << "'\n";
      return 2;
    }
    if (domain >= 0) options.domain_id = static_cast<uint32_t>(domain);
    transport::Node node(options);
    const std::string who = transport::to_string(options.implementation);
    if (role == "echo") {
      std::signal(SIGINT, on_signal);
      std::signal(SIGTERM, on_signal);
      std::thread timer;
      if (duration > 0) {
        timer = std::thread([duration] {
          auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration);
          while (!g_stop && std::chrono::steady_clock::now() < end)
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
          g_stop = true;
        });
      }
      uint64_t n = dds_demo::run_echo(node, g_stop);
      if (timer.joinable()) timer.join();
      std::cout << "echo (" << who << "): echoed " << n << " samples\n";
      return 0;
    }
    dds_demo::ProbeOptions po;
    po.samples_per_type = samples;
    po.match_timeout = std::chrono::milliseconds(static_cast<long>(match_timeout * 1000));
    auto results = dds_demo::run_probe(node, po);
    std::cout << "probe (" << who << ") on domain " << options.domain_id << ":\n" << dds_demo::format_results(results);
    bool ok = true;
    for (const auto& r : results) ok = ok && r.ok();
    std::cout << (ok ? "all types came back intact\n" : "SOME TYPES FAILED\n");
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "aeroact-dds-peer: " << e.what() << "\n";
    return 3;
  }
}
