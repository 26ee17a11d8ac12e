#pragma once
// What a flight-controller bridge accepts from fc/command (the safety monitor's output): finite
// values, a sequence number that moves forward (a replay or a second publisher is refused), a
// stamp neither too old nor from the future. Each refusal is counted by its reason. A command
// is fresh for `timeout_s` after it arrived (wall clock): after that the bridge must make the
// FC fail safe itself (PX4: stop the offboard heartbeat; Betaflight: throttle cut and disarm).
#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "aeroact/msg/aeroact_msgs.hpp"

namespace aeroact::fc {

struct FcCommand {
  double thrust_n = 0;
  double rate[3] = {0, 0, 0};  // rad/s, FLU body
  bool arm = false;
  uint64_t sequence = 0;
  int64_t stamp_ns = 0;
};

enum class Refusal { NonFinite, Replay, Stale, Future, WrongVehicle };
constexpr int kRefusalCount = 5;
const char* to_string(Refusal r);

class CommandGuard {
 public:
  using Clock = std::chrono::steady_clock;
  CommandGuard(uint32_t vehicle_id, double timeout_s, double max_age_s, double max_future_s)
      : vehicle_id_(vehicle_id), timeout_(timeout_s), max_age_s_(max_age_s), max_future_s_(max_future_s) {}

  // A refusal's reason, or nullopt when accepted. `now_ns`: this host's clock of the stamps.
  std::optional<Refusal> offer(const aeroact_msgs::msg::ControlCommand& msg, int64_t now_ns,
                               Clock::time_point arrival = Clock::now());
  // The command to fly now, or nullopt: none yet, or stale (older than the timeout).
  std::optional<FcCommand> current(Clock::time_point now = Clock::now()) const;
  const std::array<uint64_t, kRefusalCount>& refused() const { return refused_; }
  uint64_t accepted() const { return accepted_; }
  Clock::time_point last_arrival() const { return last_arrival_; }
  std::string describe_refusals() const;
  // The log line for a refusal offer() just counted: the first three of each reason, then every
  // 100th (a stream of bad commands must not flood the log); nullopt for the quiet ones.
  std::optional<std::string> report(Refusal r, uint64_t sequence) const;

 private:
  uint32_t vehicle_id_;
  std::chrono::duration<double> timeout_;
  double max_age_s_, max_future_s_;
  std::optional<FcCommand> last_;
  Clock::time_point last_arrival_{};
  std::array<uint64_t, kRefusalCount> refused_{};
  uint64_t accepted_ = 0;
};

}  // namespace aeroact::fc
