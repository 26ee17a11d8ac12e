// aeroact-operator: send an operator command to the safety monitor and show the flight mode.
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <iostream>
#include <map>
#include <thread>

#include "aeroact/cli/args.hpp"
#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/topics/topics.hpp"
#include "aeroact/transport/node.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

const char* kUsage = R"(usage: aeroact-operator COMMAND [INSTRUCTION] [options]

Commands (answered by aeroact-safety with accepted/refused and the reason):
  arm | disarm | takeoff | hold | land | kill | reset
  mission "INSTRUCTION" [--task search|track]   start the policy with a language instruction
Views:
  status                 print the current flight mode and safety status
  wait MODE              wait until the flight mode is MODE (e.g. hover, disarmed)
  watch                  print every mode change and failsafe until Ctrl-C

options:
  --timeout S            how long to wait for the answer / mode (default 10)
  --vehicle-id N         the vehicle (default 0)
  --config FILE, --set KEY=VALUE, --implementation NAME, --domain N, --network MODE
  -h, --help             this text

exit codes: 0 accepted (or mode reached), 1 refused (reason printed), 2 usage,
            3 no answer in time / configuration or DDS error
)";

const std::map<std::string, uint8_t> kCommands = {
    {"arm", aeroact_msgs::msg::OperatorCommand_Constants::ARM},
    {"disarm", aeroact_msgs::msg::OperatorCommand_Constants::DISARM},
    {"takeoff", aeroact_msgs::msg::OperatorCommand_Constants::TAKEOFF},
    {"mission", aeroact_msgs::msg::OperatorCommand_Constants::START_MISSION},
    {"hold", aeroact_msgs::msg::OperatorCommand_Constants::HOLD},
    {"land", aeroact_msgs::msg::OperatorCommand_Constants::LAND},
    {"kill", aeroact_msgs::msg::OperatorCommand_Constants::KILL},
    {"reset", aeroact_msgs::msg::OperatorCommand_Constants::RESET}};

const char* mode_name(uint8_t m) {
  static const char* names[] = {"disarmed", "armed", "takeoff", "hover", "policy", "hold", "land", "killed"};
  return m < 8 ? names[m] : "?";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  std::string command, argument, task = "search";
  double timeout = 10;
  uint32_t vehicle_id = 0;
  cli::Args args("aeroact-operator", kUsage, argc, argv);
  args.parse([&](const std::string& a) {
    if (a == "--timeout")
      timeout = args.number();
    else if (a == "--vehicle-id")
      vehicle_id = static_cast<uint32_t>(args.number());
    else if (a == "--task")
      task = args.value();
    else if (a.rfind("--", 0) == 0)
      return false;
    else if (command.empty())
      command = a;
    else if (argument.empty())
      argument = a;
    else
      args.usage_error("unexpected argument '" + a + "'");
    return true;
  });
  const bool is_command = kCommands.count(command) > 0;
  if (!is_command && command != "status" && command != "wait" && command != "watch") {
    std::cerr << "aeroact-operator: " << (command.empty() ? "no command" : "unknown command '" + command + "'")
              << "\n\n"
              << kUsage;
    return 2;
  }
  if ((command == "mission" || command == "wait") && argument.empty()) {
    std::cerr << "aeroact-operator: " << command << " needs " << (command == "wait" ? "a mode" : "an instruction")
              << "\n\n"
              << kUsage;
    return 2;
  }
  if (task != "search" && task != "track") {
    std::cerr << "aeroact-operator: --task is search or track\n";
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const auto cfg = args.load();
    auto options = transport::NodeOptions::from_config(cfg, "aeroact_operator", transport::process_environment());
    transport::Node node(options);
    auto mode_sub = node.create_subscription(topics::kFlightMode);
    auto status_sub = node.create_subscription(topics::kSafetyStatus);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    auto before_deadline = [&] { return std::chrono::steady_clock::now() < deadline && !g_stop; };

    if (command == "status" || command == "wait" || command == "watch") {
      std::optional<aeroact_msgs::msg::FlightMode> mode;
      while (before_deadline() || command == "watch") {
        if (g_stop) break;
        if (auto m = mode_sub->wait_for(std::chrono::milliseconds(100))) {
          mode = m;
          if (command == "watch")
            std::cout << mode_name(m->mode()) << " (from " << mode_name(m->previous_mode()) << "): " << m->reason()
                      << std::endl;
          if (command == "wait" && argument == mode_name(m->mode())) {
            std::cout << "mode " << argument << ": " << m->reason() << "\n";
            return 0;
          }
        }
        if (command == "status" && mode) {
          const auto s = status_sub->wait_for(std::chrono::milliseconds(500));
          std::cout << "mode " << mode_name(mode->mode()) << " (from " << mode_name(mode->previous_mode())
                    << "): " << mode->reason() << "\n";
          if (s)
            std::cout << "triggers 0x" << std::hex << s->active_triggers() << std::dec << ", mocap age "
                      << s->mocap_age_s() << " s, heartbeat age " << s->heartbeat_age_s() << " s, estimator "
                      << (s->estimator_healthy() ? "healthy" : "NOT healthy") << "\n";
          return 0;
        }
      }
      if (command == "watch") return 0;
      std::cerr << "aeroact-operator: "
                << (mode ? "mode " + std::string(mode_name(mode->mode())) + ", not " + argument
                         : std::string("no flight mode heard (is aeroact-safety running?)"))
                << "\n";
      return 3;
    }

    auto pub = node.create_publisher(topics::kOperatorCommand);
    auto ack_sub = node.create_subscription(topics::kOperatorAck.with_depth(50));
    aeroact_msgs::msg::OperatorCommand msg;
    msg.header().stamp(time::from_ns(time::SystemClock().now_ns()));
    msg.vehicle_id(vehicle_id);
    // Unique per invocation: the monitor answers a repeat without executing it twice.
    msg.sequence_number((static_cast<uint64_t>(getpid()) << 32) ^ static_cast<uint64_t>(time::SystemClock().now_ns()));
    msg.command(kCommands.at(command));
    msg.instruction(argument);
    msg.task_kind(task == "track" ? aeroact_msgs::msg::Instruction_Constants::TASK_TRACK
                                  : aeroact_msgs::msg::Instruction_Constants::TASK_SEARCH);
    while (pub->status().matched == 0 && before_deadline()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    // Discovery may be one-sided for a moment: repeat until answered.
    auto next_send = std::chrono::steady_clock::now();
    while (before_deadline()) {
      if (std::chrono::steady_clock::now() >= next_send) {
        pub->publish(msg);
        next_send += std::chrono::milliseconds(300);
      }
      if (auto ack = ack_sub->wait_for(std::chrono::milliseconds(50))) {
        if (ack->sequence_number() != msg.sequence_number()) continue;
        std::cout << command << ": " << (ack->accepted() ? "accepted" : "REFUSED") << " - " << ack->reason()
                  << " (mode " << mode_name(ack->mode()) << ")\n";
        return ack->accepted() ? 0 : 1;
      }
    }
    std::cerr << "aeroact-operator: no answer from aeroact-safety within " << timeout << " s\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "aeroact-operator: " << e.what() << "\n";
    return 3;
  }
}
