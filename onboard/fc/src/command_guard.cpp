#include "aeroact/fc/command_guard.hpp"

#include <cmath>

#include "aeroact/time/time.hpp"

namespace aeroact::fc {

const char* to_string(Refusal r) {
  switch (r) {
    case Refusal::NonFinite:
      return "non-finite";
    case Refusal::Replay:
      return "sequence not increasing";
    case Refusal::Stale:
      return "stamp too old";
    case Refusal::Future:
      return "stamp in the future";
    case Refusal::WrongVehicle:
      return "another vehicle's";
  }
  return "?";
}

std::optional<Refusal> CommandGuard::offer(const aeroact_msgs::msg::ControlCommand& msg, int64_t now_ns,
                                           Clock::time_point arrival) {
  auto refuse = [&](Refusal r) {
    ++refused_[static_cast<size_t>(r)];
    return std::optional<Refusal>(r);
  };
  if (msg.vehicle_id() != vehicle_id_) return refuse(Refusal::WrongVehicle);
  const auto& w = msg.body_rates();
  if (!std::isfinite(msg.collective_thrust_n()) || !std::isfinite(w.x()) || !std::isfinite(w.y()) ||
      !std::isfinite(w.z()))
    return refuse(Refusal::NonFinite);
  // While commands flow the sequence must move forward; after a stale gap a restarted publisher
  // may begin again (an old message replayed then is refused by its stamp).
  if (last_ && current(arrival) && msg.sequence_number() <= last_->sequence) return refuse(Refusal::Replay);
  const int64_t stamp = time::to_ns(msg.header().stamp());
  const double age = time::to_seconds(now_ns - stamp);
  if (age > max_age_s_) return refuse(Refusal::Stale);
  if (-age > max_future_s_) return refuse(Refusal::Future);
  last_ = FcCommand{msg.collective_thrust_n(), {w.x(), w.y(), w.z()}, msg.arm(), msg.sequence_number(), stamp};
  last_arrival_ = arrival;
  ++accepted_;
  return std::nullopt;
}

std::optional<FcCommand> CommandGuard::current(Clock::time_point now) const {
  if (!last_ || now - last_arrival_ > timeout_) return std::nullopt;
  return last_;
}

std::optional<std::string> CommandGuard::report(Refusal r, uint64_t sequence) const {
  const uint64_t n = refused_[static_cast<size_t>(r)];
  if (n > 3 && n % 100 != 0) return std::nullopt;
  return "fc/command " + std::to_string(sequence) + " refused: " + to_string(r) + " (" + std::to_string(n) + " so far)";
}

std::string CommandGuard::describe_refusals() const {
  std::string out;
  for (int i = 0; i < kRefusalCount; ++i)
    if (refused_[static_cast<size_t>(i)] > 0)
      out += (out.empty() ? "" : ", ") + std::string(to_string(static_cast<Refusal>(i))) + " " +
             std::to_string(refused_[static_cast<size_t>(i)]);
  return out.empty() ? "none" : out;
}

}  // namespace aeroact::fc
