#include "aeroact/runner/runner.hpp"

#include <csignal>
#include <iostream>
#include <thread>

#include "aeroact/topics/topics.hpp"

namespace aeroact::runner {
namespace {

std::atomic<bool> g_stop{false}, g_stop_now{false};
void on_signal(int) {
  if (g_stop) g_stop_now = true;  // the second one
  g_stop = true;
}

const char* kSimTimeFlag = R"(  --sim-time             run on the simulator's /clock (transport.use_sim_time=true)
)";
const char* kVehicleFlag = R"(  --vehicle-id N         this vehicle's id (transport.vehicle_id, default 0)
)";

}  // namespace

const std::atomic<bool>& second_signal() {
  return g_stop_now;
}

int run(const Program& program, int argc, char** argv) {
  const std::string help = program.usage + (program.takes_sim_time ? kSimTimeFlag : "") +
                           (program.takes_vehicle_id ? kVehicleFlag : "") + cli::kCommonHelp +
                           "\nexit codes: " + program.exit_codes + "\n";
  cli::Args args(program.name, help, argc, argv);
  args.parse([&](const std::string& a) {
    if (a == "--sim-time" && program.takes_sim_time) {
      args.set("transport.use_sim_time=true");
      return true;
    }
    if (a == "--vehicle-id" && program.takes_vehicle_id) {
      args.set("transport.vehicle_id=" + std::to_string(static_cast<long>(args.number())));
      return true;
    }
    return program.flag && program.flag(args, a);
  });
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const auto cfg = args.load();
    if (program.offline)
      if (const auto done = program.offline(cfg)) return *done;
    auto options = transport::NodeOptions::from_config(cfg, program.node_name, transport::process_environment());
    topics::check_remaps(options.remaps);
    transport::Node node(options);
    Running running = program.start(cfg, node);
    std::cout << program.name << " ready" << (running.ready.empty() ? "" : ": " + running.ready) << std::endl;
    if (running.run)
      running.run(g_stop);
    else
      while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (running.summary) {
      const auto text = running.summary();
      if (!text.empty()) std::cout << program.name << ": " << text << std::endl;
    }
    const int code = running.exit_code ? running.exit_code() : 0;
    // What runs, then what it keeps: a summary or loop holding a component must not outlive it.
    running.exit_code = nullptr;
    running.summary = nullptr;
    running.run = nullptr;
    running.keep.reset();
    return code;
  } catch (const std::exception& e) {
    std::cerr << program.name << ": " << e.what() << "\n";
    return 3;
  }
}

}  // namespace aeroact::runner
