#include "aeroact/faults/hostile.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "aeroact/time/time.hpp"
#include "aeroact/trajectory/action.hpp"

namespace aeroact::faults {

const char* to_string(HostileKind k) {
  static const char* names[] = {"floor", "stale",           "future",        "nan",   "inf",
                                "huge",  "zero quaternion", "flipped frame", "replay"};
  return names[static_cast<int>(k)];
}

std::vector<HostileKind> all_hostile_kinds() {
  return {HostileKind::Floor,          HostileKind::Stale,        HostileKind::Future,
          HostileKind::NotFinite,      HostileKind::Infinite,     HostileKind::Huge,
          HostileKind::ZeroQuaternion, HostileKind::FlippedFrame, HostileKind::Replay};
}

bool needs_overheard_chunk(HostileKind k) {
  return k == HostileKind::FlippedFrame || k == HostileKind::Replay;
}

std::string expected_refusal(HostileKind k) {
  switch (k) {
    case HostileKind::Floor:
      return "below the floor clearance";
    case HostileKind::Stale:
      return "stale";
    case HostileKind::Future:
      return "in the future";
    case HostileKind::NotFinite:
    case HostileKind::Infinite:
      return "not finite";
    case HostileKind::Huge:
      return "invalid: action 0";
    case HostileKind::ZeroQuaternion:
      return "state.orientation is not a unit quaternion";
    case HostileKind::FlippedFrame:
      return "plan start: its yaw";
    case HostileKind::Replay:
      // From a new writer (the per-writer sequence guard knows nothing of it): after its
      // execution time it is late; before, it starts no later than the chunk it copies.
      return "late:|out of order";
  }
  return "?";
}

namespace {

void set_state(aeroact_msgs::msg::ActionChunk& c, const VehicleView& s, int64_t t_ns) {
  auto& st = c.state();
  st.stamp(time::from_ns(t_ns));
  st.position().x(s.p.x()), st.position().y(s.p.y()), st.position().z(s.p.z());
  st.velocity().x(s.v.x()), st.velocity().y(s.v.y()), st.velocity().z(s.v.z());
  st.orientation().w(std::cos(s.yaw / 2)), st.orientation().z(std::sin(s.yaw / 2));
  st.orientation().x(0), st.orientation().y(0);
}

// A chunk observed at t_obs from `s` that flies p(t) = s.p + t * velocity (level, yaw held).
aeroact_msgs::msg::ActionChunk straight(const VehicleView& s, int64_t t_obs_ns, const trajectory::Vec3& velocity,
                                        const trajectory::ChunkSpec& spec, const trajectory::YawRule& yaw) {
  aeroact_msgs::msg::ActionChunk c;
  c.header().stamp(time::from_ns(t_obs_ns));
  c.header().frame_id("local");
  c.model_id("hostile");
  c.t_obs(time::from_ns(t_obs_ns));
  c.t_data(static_cast<float>(spec.t_data));
  c.segment_duration(static_cast<float>(spec.segment_duration));
  set_state(c, s, t_obs_ns);
  const auto rows = trajectory::actions_to_rows(trajectory::encode_chunk(
      [&](double t) {
        trajectory::TrajectoryPoint q;
        q.p = s.p + t * velocity;
        q.v = velocity;
        q.yaw = s.yaw;
        return q;
      },
      spec, yaw));
  std::copy(rows.begin(), rows.end(), c.actions().begin());
  return c;
}

}  // namespace

aeroact_msgs::msg::ActionChunk hostile_chunk(HostileKind kind, const VehicleView& vehicle, int64_t now_ns,
                                             uint64_t sequence, const trajectory::ChunkSpec& spec,
                                             const trajectory::YawRule& yaw,
                                             const std::optional<aeroact_msgs::msg::ActionChunk>& overheard) {
  if (needs_overheard_chunk(kind) && !overheard)
    throw std::invalid_argument(std::string("hostile chunk '") + to_string(kind) + "' needs an overheard chunk");
  const trajectory::Vec3 still = trajectory::Vec3::Zero();
  aeroact_msgs::msg::ActionChunk c;
  switch (kind) {
    case HostileKind::Floor:
      c = straight(vehicle, now_ns, trajectory::Vec3(0, 0, -0.8), spec, yaw);
      break;
    case HostileKind::Stale:
      c = straight(vehicle, now_ns - time::from_seconds(2.3), still, spec, yaw);
      break;
    case HostileKind::Future:
      c = straight(vehicle, now_ns + time::from_seconds(5.0), still, spec, yaw);
      break;
    case HostileKind::NotFinite:
      c = straight(vehicle, now_ns, still, spec, yaw);
      c.actions()[17] = std::numeric_limits<float>::quiet_NaN();
      break;
    case HostileKind::Infinite:
      c = straight(vehicle, now_ns, still, spec, yaw);
      c.actions()[3] = std::numeric_limits<float>::infinity();
      break;
    case HostileKind::Huge:
      c = straight(vehicle, now_ns, still, spec, yaw);
      c.actions()[0] = 1e6f;
      break;
    case HostileKind::ZeroQuaternion:
      c = straight(vehicle, now_ns, still, spec, yaw);
      c.state().orientation().w(0), c.state().orientation().x(0), c.state().orientation().y(0),
          c.state().orientation().z(0);
      break;
    case HostileKind::FlippedFrame: {
      c = *overheard;
      c.model_id("hostile");
      c.anchor().yaw(c.anchor().yaw() + M_PI);
      // One action after the plan it copies: the next chunk in line, not a repeat.
      c.t_exec(time::from_ns(time::to_ns(c.t_exec()) + time::from_seconds(spec.t_data)));
      break;
    }
    case HostileKind::Replay:
      return *overheard;  // its own sequence number too: a replay, byte for byte
  }
  c.sequence_number(sequence);
  return c;
}

}  // namespace aeroact::faults
