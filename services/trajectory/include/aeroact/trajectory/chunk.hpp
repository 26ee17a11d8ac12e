#pragma once
// Chunk semantics: p actions, one per t_data; action k is a segment that starts at the state at
// t_obs + k * t_data and is followed for t_data, after which action k+1 takes over (receding
// horizon, as the expert that produced the data flies). A chunk becomes a world-frame reference
// indexed by absolute time (t_obs + offset), never by arrival time.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "aeroact/trajectory/action.hpp"

namespace aeroact::trajectory {

struct ChunkSpec {
  size_t num_actions = 24;        // p
  double t_data = 0.1;            // seconds between actions
  double segment_duration = 2.0;  // T of each quintic
};

// The action space has no yaw; the reference yaw (which also fixes the local frame of the next
// segment) follows one of these rules, changing by at most max_rate:
//   hold     - keep the yaw of the first anchor;
//   velocity - face the horizontal direction of motion (held below min_speed);
//   endpoint - keep the camera on the current segment's endpoint (held within min_distance).
struct YawRule {
  enum class Mode { Hold, Velocity, Endpoint };
  Mode mode = Mode::Velocity;
  double max_rate = 1.5;      // rad/s
  double min_speed = 0.3;     // m/s, velocity mode
  double min_distance = 0.3;  // m, endpoint mode

  static bool parse_mode(const std::string& text, Mode& out);
  // Yaw at the next anchor, dt later, given the reference there and the current segment's endpoint.
  double next_yaw(double yaw, const Vec3& velocity, const Vec3& position, const Vec3& endpoint_world, double dt) const;
};

// Segment k of a reference: its anchor, its local quintic and the yaw ramp to the next anchor.
struct Segment {
  Anchor anchor;
  Quintic3D local;
  double yaw_rate = 0;  // constant over the executed window

  KinematicSample world(double tau) const;  // tau: seconds since the anchor
  Vec3 endpoint_world() const;
};

struct ReferenceSample {
  double t = 0;         // seconds after t_obs
  KinematicSample kin;  // world frame
  double yaw = 0, yaw_rate = 0;
  size_t segment = 0;         // index of the action followed
  bool extrapolated = false;  // before the first anchor or past the last segment's end
};

class ChunkReference {
 public:
  // Anchor 0 is the state the chunk was computed from; anchor k+1 is segment k after t_data
  // (continuous position, velocity and acceleration), with its yaw from `yaw`.
  static ChunkReference chained(const std::vector<Action>& actions, const Anchor& start, const ChunkSpec& spec,
                                const YawRule& yaw);
  // One given anchor per action (e.g. the measured states when the chunk was flown).
  static ChunkReference anchored(const std::vector<Action>& actions, const std::vector<Anchor>& anchors,
                                 const ChunkSpec& spec);

  // t: seconds after t_obs. Within [k t_data, (k+1) t_data) segment k; after the last window the
  // last segment continues up to its own T, then holds its end state (extrapolated).
  ReferenceSample sample(double t) const;
  ReferenceSample sample_at(int64_t t_ns) const { return sample(static_cast<double>(t_ns - t_obs_ns) * 1e-9); }

  const std::vector<Segment>& segments() const { return segments_; }
  const ChunkSpec& spec() const { return spec_; }
  double horizon() const { return static_cast<double>(segments_.size()) * spec_.t_data; }
  int64_t t_obs_ns = 0;  // absolute time of offset 0 (the chunk's t_obs)

 private:
  std::vector<Segment> segments_;
  ChunkSpec spec_;
};

// World-frame state of a flown or planned trajectory at time t (seconds after t_obs).
struct TrajectoryPoint {
  Vec3 p = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero();
  double yaw = 0;
};
using Trajectory = std::function<TrajectoryPoint(double t)>;

// The one encode rule, the inverse of ChunkReference::chained: the actions whose chained decoding
// from `start` (same spec, same yaw rule) ends segment k in the trajectory's state at
// k t_data + T, for every k. Action k is labelled in the frame the decoder will have at anchor k
// (the state segment k-1 reaches after t_data, the yaw the rule gives there), never in the
// trajectory's own heading, so a producer (the expert, a dataset) and the tracker agree on every
// frame. Every producer of chunks calls this; the decoder is ChunkReference::chained.
std::vector<Action> encode_chunk(const Trajectory& trajectory, const Anchor& start, const ChunkSpec& spec,
                                 const YawRule& yaw);
// The same from the trajectory's own state at offset 0 (its p, v, a and yaw).
std::vector<Action> encode_chunk(const Trajectory& trajectory, const ChunkSpec& spec, const YawRule& yaw);

}  // namespace aeroact::trajectory
