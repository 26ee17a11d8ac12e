// aeroact-clocksync: the clock offset between the onboard and the offboard computer.
#include <csignal>
#include <iomanip>
#include <iostream>
#include <thread>

#include "aeroact/cli/args.hpp"
#include "aeroact/clocksync/node.hpp"
#include "aeroact/config/config.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

const char* kUsage = R"(usage: aeroact-clocksync --server | --client [options]

--server (offboard): answers clock pings on clock/ping with its receive and reply stamps.
--client (onboard): pings at clocksync.rate_hz, estimates offboard minus onboard clock offset
  and drift from the quickest exchanges, detects clock steps, publishes ClockOffset on
  clock/offset and prints the estimate once a second.

options:
  --server | --client    the role (one is required)
  --vehicle-id N         this vehicle's id (default 0)
  --client-id N          distinguishes clients sharing the topics (default 1)
  --namespace NS         server: answer the vehicle in namespace NS (repeatable: one server for a
                         fleet; default transport.namespace)
)";
const char* kExitCodes = "\nexit codes: 0 stopped by SIGINT/SIGTERM, 2 usage, 3 configuration/DDS error\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  std::string role;
  uint32_t vehicle_id = 0, client_id = 1;
  std::vector<std::string> namespaces;
  cli::Args args("aeroact-clocksync", std::string(kUsage) + cli::kCommonHelp + kExitCodes, argc, argv);
  args.parse([&](const std::string& a) {
    if (a == "--server" || a == "--client") {
      role = a.substr(2);
      return true;
    }
    if (a == "--vehicle-id") {
      vehicle_id = static_cast<uint32_t>(args.number());
      return true;
    }
    if (a == "--namespace") {
      namespaces.push_back(args.value());
      return true;
    }
    if (a == "--client-id") {
      client_id = static_cast<uint32_t>(args.number());
      return true;
    }
    return false;
  });
  if (role.empty()) args.usage_error("give --server or --client");
  if (role == "client" && !namespaces.empty())
    args.usage_error("--namespace is the server's (a client pings in its own, transport.namespace)");
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const auto cfg = args.load();
    const auto settings = clocksync::ClockSyncSettings::from_config(cfg);
    auto options =
        transport::NodeOptions::from_config(cfg, "aeroact_clocksync_" + role, transport::process_environment());
    transport::Node node(options);
    // System time, as the node's (with its injected offset, transport.inject_clock_offset_s).
    time::SystemClock system(time::from_seconds(options.clock_offset_s));
    if (role == "server") {
      clocksync::ShiftedClock clock(system, settings.inject_offset_s, settings.inject_drift_ppm);
      clocksync::ClockSyncServer server(clock, node, namespaces);
      std::cout << "aeroact-clocksync ready (server"
                << (namespaces.size() > 1 ? ", " + std::to_string(namespaces.size()) + " vehicles" : "") << ")"
                << std::endl;
      while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
      std::cout << "aeroact-clocksync: " << server.answered() << " pings answered" << std::endl;
      return 0;
    }
    clocksync::ClockSyncClient client(settings, system, vehicle_id, client_id, node);
    std::cout << "aeroact-clocksync ready (client)" << std::endl;
    auto next = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    while (!g_stop) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (std::chrono::steady_clock::now() < next) continue;
      next += std::chrono::seconds(1);
      const auto e = client.estimate();
      if (!e.valid) {
        std::cout << "offset: waiting for answers (" << e.samples << " exchanges)" << std::endl;
        continue;
      }
      std::cout << std::fixed << std::setprecision(6) << "offset " << e.offset_s << " s +- " << e.uncertainty_s
                << " s, drift " << std::setprecision(2) << e.drift * 1e6 << " ppm, quickest round trip "
                << std::setprecision(6) << e.min_delay_s << " s, " << e.samples << " exchanges, " << client.steps()
                << " steps" << std::endl;
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "aeroact-clocksync: " << e.what() << "\n";
    return 3;
  }
}
