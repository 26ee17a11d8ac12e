#pragma once
// The chunk hand-off: from ActionChunks to the time-indexed world-frame reference the MPC samples.
//   - Planned chunks (t_exec set; what aeroact-inference sends): planned from where the vehicle
//     will be. Action k belongs to t_exec + k t_data, t_exec = t_obs + the service's expected
//     latency, on the action grid of the previous chunk. The chunk is decoded from this tracker's
//     plan start (the sender's replay of this tracker's reference at t_exec) and becomes the
//     reference at t_exec, not on arrival: where that start is our committed reference at t_exec
//     (p, v, a and yaw; the normal case) the switch is continuous by construction, with no blend
//     and no jerk limit (the reported gap says what jerk the switch really has); where it is not
//     (the first chunk after a hold, one of ours refused) it blends as below. A chunk that
//     arrives more than late_tolerance_s after its t_exec is refused as late (its plan started
//     from a state already flown past); one whose t_exec is not after the scheduled chunk's is
//     refused as out of order.
//   - Observation-anchored chunks (t_exec = 0): action k belongs to t_obs + k t_data (t_obs is the
//     newest frame's capture stamp: the onboard clock with an onboard camera; converted with
//     clock_offset_s otherwise). Actions whose time has passed when the chunk arrives are skipped,
//     never executed late; a chunk whose whole horizon is past is refused; the switch blends
//     (below).
//   - Anchor: `committed` builds the chunk from the position, velocity and acceleration of the
//     reference that was being flown at t_obs (so consecutive chunks agree where they overlap);
//     `estimated` from the state the policy saw (the chunk's StateSnapshot). The local frame's
//     yaw is the observed one in both: the actions are expressed in it.
//   - Switch: the new chunk is flown from the switch plus a correction that closes the gap to
//     the reference being flown (a quintic from the gap in p, v, a to zero over blend_time_s):
//     position, velocity and acceleration are continuous, and after the blend the reference is
//     the chunk's own. A gap that cannot be closed within blend_max_accel and blend_max_jerk
//     added to the chunk's own (jerk is tilt rate) gets a longer blend, up to the chunk's end; a
//     chunk that cannot be joined within them even then is refused (an infeasible switch).
//   - Run-out: after the chunk's last action window the reference brakes to rest over
//     stop_time_s (a quintic to zero velocity and acceleration) and then hovers.
//   - Refused, each with the rule it broke (well-formed but wrong input included): a chunk that
//     would start more than max_observation_age_s after its observation or leave less than
//     min_useful_horizon_s of its horizon; one whose observation precedes the flown chunk's (a
//     replay); a plan start whose yaw is more than max_plan_start_yaw_rad from ours (a flipped
//     frame); one whose reference, brake included, leaves the fence or goes below its floor
//     clearance (the predictive check: a chunk that flies into the floor never starts). A plan
//     start more than plan_start_tolerance_m from our committed reference is not trusted: the
//     chunk is decoded from ours (re-anchored); so is one the blend cannot join within its
//     limits before the chunk runs out.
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

// Where chunks may take the vehicle: a box and a clearance above the floor (z = 0). The safety
// monitor's geofence (`safety.triggers.geofence`): the same numbers.
struct Fence {
  Vec3 min = Vec3(-15, -15, -1), max = Vec3(15, 15, 4);
  double min_height = 0.25;  // m above the floor
  static Fence from_config(const config::Config& cfg);
  // Empty when p is inside; else what it broke.
  std::string violation(const Vec3& p) const;
};

struct HandoffSettings {
  enum class Anchor { Committed, Estimated } anchor = Anchor::Committed;
  double blend_time_s = 0.2;
  double blend_max_accel = 4.0;  // m/s^2, peak the blend adds to the chunk's own
  double blend_max_jerk = 30.0;  // m/s^3, peak the blend adds to the chunk's own
  double stop_time_s = 2.0;
  double late_tolerance_s = 0.02;  // a planned chunk may switch this long after its t_exec
  // t_obs's clock minus ours: 0 when the camera stamps frames on our (onboard) clock.
  double clock_offset_s = 0;
  bool use_clock_offset_estimate = false;  // a camera stamped offboard: aeroact-clocksync's estimate
  double max_observation_age_s = 1.5;      // from the observation to the switch
  double min_useful_horizon_s = 1.0;       // of the chunk's actions left after the switch
  double max_plan_start_yaw_rad = 0.5;
  double plan_start_tolerance_m = 2.0;
  double reanchor_distance_m = 1.0;  // vehicle from the reference: see reanchor_if_far
  Fence fence;
  trajectory::ChunkSpec spec;
  trajectory::YawRule yaw;
  trajectory::VehicleLimits limits;
  static HandoffSettings from_config(const config::Config& cfg);  // `tracker.handoff`, `trajectory`
};

struct ChunkInput {
  uint64_t sequence = 0;
  double t_obs = 0;   // publisher's clock, seconds
  double t_exec = 0;  // publisher's clock; 0: an observation-anchored chunk
  std::vector<float> rows;
  trajectory::Anchor observed;                // the state the policy saw (world frame), t relative to t_obs = 0
  std::optional<trajectory::Anchor> planned;  // the plan start the service used (world frame)
};

// The reference just before and just after a switch, at the switch time.
struct SwitchGap {
  double p = 0, v = 0, a = 0, j = 0, yaw = 0;  // norms of after - before
};

struct HandoffVerdict {
  bool accepted = false;
  std::string reason;
  int skipped_actions = 0;  // already in the past on arrival
  bool late = false;        // refused for arriving after its t_exec
  double switch_t = 0;      // when it becomes the reference (ours)
  SwitchGap gap;
  double plan_mismatch_m = 0;   // |plan start the service used - committed reference at t_exec|
  bool reanchored = false;      // decoded from our committed reference, not the sender's plan start
  std::string reanchor_reason;  // why: too far, or a gap no blend within the limits closes
};

enum class ReferenceState { Idle, Blending, Tracking, Decelerating, Hover };
const char* to_string(ReferenceState s);

class TrajectoryManager {
 public:
  explicit TrajectoryManager(HandoffSettings settings);

  // Hover at a point (when the tracker takes over, e.g. entering policy mode); a vehicle moving
  // at v is braked to rest over stop_time_s first, 0.5 stop_time_s v further on.
  void hold(double t, const Vec3& p, double yaw, const Vec3& v = Vec3::Zero());
  HandoffVerdict accept(double now, const ChunkInput& chunk);
  // Before a chunk: a vehicle more than reanchor_distance_m from the reference it should be on
  // (pushed off, stuck, a reference it cannot follow) must not have chunks chained onto that
  // reference: it holds where the vehicle is, and the next chunk starts there. True if it did.
  bool reanchor_if_far(double now, const Vec3& vehicle_p, double vehicle_yaw, const Vec3& vehicle_v = Vec3::Zero());

  trajectory::FlatOutput sample(double t) const;
  ReferenceState state(double t) const;
  double reference_age(double now) const;  // now minus the t_obs of the chunk flown now (0 without one)
  uint64_t sequence_at(double t) const;    // the chunk flown at t (0: none, the hold)
  const HandoffSettings& settings() const { return settings_; }
  // The clock offset estimate changes while flying (aeroact-clocksync); applies to later chunks.
  void set_clock_offset(double offset_s) { settings_.clock_offset_s = offset_s; }

 private:
  struct Active {
    uint64_t sequence = 0;
    double t_obs = 0;   // ours
    double origin = 0;  // ours: t_exec, or t_obs for an observation-anchored chunk
    trajectory::ChunkReference reference;
    double switch_t = 0, blend_end = 0;
    trajectory::Quintic3D correction;                  // added to the chunk over [switch_t, blend_end): gap -> 0
    double blend_yaw_offset = 0;                       // likewise the yaw's, closed linearly
    double blend_peak_accel = 0, blend_peak_jerk = 0;  // of the correction
    double chunk_end = 0, stop_end = 0;
    trajectory::Quintic3D stop;
    double stop_yaw = 0;
  };
  trajectory::FlatOutput sample_active(const Active& a, double t) const;
  HandoffVerdict accept_planned(double now, const ChunkInput& chunk, double t_obs);
  // The chunk's reference decoded from `anchor`, its time origin at `origin` (ours).
  Active decoded(const ChunkInput& chunk, const trajectory::Anchor& anchor, double t_obs, double origin) const;
  // Adds the brake to rest after the chunk's last action window and installs `a` (switch_t set)
  // as the newest chunk; returns v accepted, with the switch's time and gap.
  HandoffVerdict install(Active a, HandoffVerdict v);
  // Joins `a` to the reference being flown at t0 (its switch) by a quintic blend, the shortest
  // from blend_time_s up that keeps within the blend limits; false when even the longest does not.
  bool blend_into(Active& a, double t0) const;
  std::string blend_refusal(const Active& a) const;  // why blend_into failed, with the numbers
  // The refusal (empty: none) of `a`, switching at its switch_t: too old, too little left, or a
  // reference (blend, chunk and brake) that leaves the fence.
  std::string refusal(const Active& a) const;

  // The composite before the active chunk's switch, for sampling times before it (the committed
  // anchor at a t_obs that precedes the switch): the last few chunks, oldest first.
  const Active* active_at(double t) const;

  HandoffSettings settings_;
  std::optional<Active> active_;
  std::vector<Active> history_;
  Vec3 hover_p_ = Vec3::Zero();  // where the hold comes to rest
  double hold_t_ = 0, hold_end_ = 0;
  trajectory::Quintic3D hold_brake_;  // over [hold_t_, hold_end_): a moving vehicle braked to rest
  double hover_yaw_ = 0;
  bool holding_ = false;
};

}  // namespace aeroact::tracker
