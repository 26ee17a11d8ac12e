// Fuzz target: the onboard chunk path from the wire on: an ActionChunk payload decoded, checked
// (malformed_chunk), converted and offered to the hand-off (validator, plan start, predictive
// fence) of a tracker holding at 1.2 m. Refusals are fine; a crash, a hang or an accepted chunk
// whose reference is not finite or leaves the fence is not (trap).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "aeroact/config/config.hpp"
#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/tracker/handoff.hpp"
#include "aeroact/tracker/node.hpp"
#include "aeroact/transport/cdr.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace aeroact;
  static const auto settings = tracker::HandoffSettings::from_config(config::Config::defaults());
  aeroact_msgs::msg::ActionChunk msg;
  if (!transport::deserialize(std::span(data, size), msg).empty()) return 0;
  if (!tracker::malformed_chunk(msg).empty()) return 0;
  const auto input = tracker::chunk_input(msg);
  // "Now" near the chunk's own stamp, so that the time rules are not all it meets.
  const double now = std::isfinite(input.t_obs) ? input.t_obs + 0.05 : 0.0;
  tracker::TrajectoryManager m(settings);
  m.hold(now - 1, trajectory::Vec3(0, 0, 1.2), 0);
  const auto v = m.accept(now, input);
  if (!v.accepted) return 0;
  for (double t = v.switch_t; t < v.switch_t + 5; t += 0.05) {
    const auto f = m.sample(t);
    if (!f.p.allFinite() || !f.v.allFinite() || !std::isfinite(f.yaw)) __builtin_trap();
    if (!settings.fence.violation(f.p).empty()) __builtin_trap();
  }
  return 0;
}
