#pragma once
// The chunk hand-off: from ActionChunks to the time-indexed world-frame reference the MPC samples.
//   - Time is absolute: action k belongs to t_obs + k t_data (t_obs is the newest frame's capture
//     stamp: the onboard clock with an onboard camera; converted with clock_offset_s otherwise).
//     Actions whose time has passed when the chunk arrives are skipped, never executed late; a
//     chunk whose whole horizon is past is refused.
//   - Anchor: `committed` builds the chunk from the position, velocity and acceleration of the
//     reference that was being flown at t_obs (so consecutive chunks agree where they overlap);
//     `estimated` from the state the policy saw (the chunk's StateSnapshot). The local frame's
//     yaw is the observed one in both: the actions are expressed in it.
//   - Switch: the new reference is joined to the one being flown by a quintic over blend_time_s
//     (longer when the gap needs it to stay within the acceleration limit) from the old
//     reference's (p, v, a) at the switch to the new one's at the end of the blend: position,
//     velocity and acceleration are continuous.
//   - Run-out: after the chunk's last action window the reference brakes to rest over
//     stop_time_s (a quintic to zero velocity and acceleration) and then hovers.
#include <optional>
#include <string>
#include <vector>

#include "aeroact/trajectory/chunk.hpp"
#include "aeroact/trajectory/flatness.hpp"
#include "aeroact/trajectory/quintic.hpp"
#include "aeroact/trajectory/validity.hpp"

namespace aeroact::config {
class Config;
}

namespace aeroact::tracker {

using trajectory::Vec3;

struct HandoffSettings {
  enum class Anchor { Committed, Estimated } anchor = Anchor::Committed;
  double blend_time_s = 0.2;
  double stop_time_s = 2.0;
  // t_obs's clock minus ours: 0 when the camera stamps frames on our (onboard) clock.
  double clock_offset_s = 0;
  bool use_clock_offset_estimate = false;  // a camera stamped offboard: aeroact-clocksync's estimate
  trajectory::ChunkSpec spec;
  trajectory::YawRule yaw;
  trajectory::VehicleLimits limits;
  static HandoffSettings from_config(const config::Config& cfg);  // `tracker.handoff`, `trajectory`
};

struct ChunkInput {
  uint64_t sequence = 0;
  double t_obs = 0;  // publisher's clock, seconds
  std::vector<float> rows;
  trajectory::Anchor observed;  // the state the policy saw (world frame), t relative to t_obs = 0
};

struct HandoffVerdict {
  bool accepted = false;
  std::string reason;
  int skipped_actions = 0;  // already in the past on arrival
};

enum class ReferenceState { Idle, Blending, Tracking, Decelerating, Hover };
const char* to_string(ReferenceState s);

class TrajectoryManager {
 public:
  explicit TrajectoryManager(HandoffSettings settings);

  // Hover at a point (when the tracker takes over, e.g. entering policy mode).
  void hold(double t, const Vec3& p, double yaw);
  HandoffVerdict accept(double now, const ChunkInput& chunk);

  trajectory::FlatOutput sample(double t) const;
  ReferenceState state(double t) const;
  double reference_age(double now) const;  // now minus the active chunk's t_obs (0 without one)
  uint64_t active_sequence() const { return active_ ? active_->sequence : 0; }
  const HandoffSettings& settings() const { return settings_; }
  // The clock offset estimate changes while flying (aeroact-clocksync); applies to later chunks.
  void set_clock_offset(double offset_s) { settings_.clock_offset_s = offset_s; }

 private:
  struct Active {
    uint64_t sequence = 0;
    double t_obs = 0;  // ours
    trajectory::ChunkReference reference;
    double switch_t = 0, blend_end = 0;
    trajectory::Quintic3D blend;
    double blend_yaw0 = 0, blend_yaw1 = 0;
    double chunk_end = 0, stop_end = 0;
    trajectory::Quintic3D stop;
    double stop_yaw = 0;
  };
  trajectory::FlatOutput sample_active(const Active& a, double t) const;

  // The composite before the active chunk's switch, for sampling times before it (the committed
  // anchor at a t_obs that precedes the switch): the last few chunks, oldest first.
  const Active* active_at(double t) const;

  HandoffSettings settings_;
  std::optional<Active> active_;
  std::vector<Active> history_;
  Vec3 hover_p_ = Vec3::Zero();
  double hover_yaw_ = 0;
  bool holding_ = false;
};

}  // namespace aeroact::tracker
