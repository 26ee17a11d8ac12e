// aeroact-dds-demo: the README's main job until the SITL flight exists. Starts two processes on
// different DDS implementations, exchanges every message type both ways and prints the result.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include "aeroact/process/child_process.hpp"

namespace {
const char* kUsage = R"(usage: aeroact-dds-demo [--domain N] [--network loopback|default] [--samples N]

Runs the message exchange between separate processes in both directions:
  Fast DDS prober  <->  Cyclone DDS echoer
  Cyclone DDS prober  <->  Fast DDS echoer
and prints, per message type, what was sent and what came back.

options:
  --domain N        DDS domain id (default 0)
  --network MODE    loopback (default: 127.0.0.1 only, unicast discovery) or default
  --samples N       random samples per type (default 3)
  -h, --help        this text

exit codes: 0 every type came back intact both ways, 1 something failed, 2 usage
)";
}  // namespace

int main(int argc, char** argv) {
  using aeroact::process::ChildProcess;
  std::string domain = "0", network = "loopback", samples = "3";
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if (i + 1 >= argc) {
      std::cerr << "aeroact-dds-demo: unknown or incomplete argument '" << a << "'\n" << kUsage;
      return 2;
    }
    if (a == "--domain")
      domain = argv[++i];
    else if (a == "--network")
      network = argv[++i];
    else if (a == "--samples")
      samples = argv[++i];
    else {
      std::cerr << "aeroact-dds-demo: unknown argument '" << a << "'\n" << kUsage;
      return 2;
    }
  }
  const std::string peer = aeroact::process::executable_dir() + "/aeroact-dds-peer";
  bool ok = true;
  for (auto [probe, echo] : {std::pair{"fastdds", "cyclonedds"}, std::pair{"cyclonedds", "fastdds"}}) {
    std::cout << "\n=== " << probe << " prober <-> " << echo << " echoer, domain " << domain << ", network " << network
              << " ===\n"
              << std::flush;
    const std::string echo_log = "/tmp/aeroact-dds-demo-echo-" + std::to_string(getpid()) + ".log";
    ChildProcess echoer({peer, "--role", "echo", "--implementation", echo, "--domain", domain, "--network", network},
                        {}, echo_log);
    if (!aeroact::process::wait_for_text(echo_log, "echoing", std::chrono::seconds(20))) {
      std::cerr << "aeroact-dds-demo: the echoer did not come up; its log is " << echo_log << "\n";
      return 1;
    }
    ChildProcess prober({peer, "--role", "probe", "--implementation", probe, "--domain", domain, "--network", network,
                         "--samples", samples});
    std::cout << "echoer pid " << echoer.pid() << ", prober pid " << prober.pid() << "\n" << std::flush;
    auto code = prober.wait(std::chrono::minutes(3));
    if (!code) {
      std::cerr << "aeroact-dds-demo: prober did not finish in 3 minutes\n";
      prober.stop();
    }
    echoer.stop();
    std::ifstream log(echo_log);
    std::cout << log.rdbuf();
    std::remove(echo_log.c_str());
    ok = ok && code && *code == 0;
  }
  std::cout << "\n"
            << (ok ? "DEMO OK: every message type crossed Fast DDS <-> Cyclone DDS both ways\n" : "DEMO FAILED\n");
  return ok ? 0 : 1;
}
