#pragma once
// Hostile chunks: well-formed ActionChunks a stranger on the DDS domain may publish, each wrong
// in one way, and the rule of the tracker that must refuse it. Built from the vehicle's state
// (ground truth: a stranger who sees it) or from a real chunk the stranger overheard.
#include <optional>
#include <string>
#include <vector>

#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/trajectory/chunk.hpp"

namespace aeroact::faults {

enum class HostileKind {
  Floor,           // descends 0.8 m/s: its reference goes below the floor clearance
  Stale,           // observed 2.3 s ago
  Future,          // observed 5 s from now
  NotFinite,       // a NaN among the actions
  Infinite,        // an infinity among the actions
  Huge,            // an endpoint 1e6 m away
  ZeroQuaternion,  // the observed orientation is (0, 0, 0, 0)
  FlippedFrame,    // an overheard plan whose plan start is yawed by 180 deg, one action later
  Replay,          // an overheard chunk sent again, unchanged
};
const char* to_string(HostileKind k);
std::vector<HostileKind> all_hostile_kinds();
bool needs_overheard_chunk(HostileKind k);
// The tracker's refusal for it (substrings, alternatives by '|').
std::string expected_refusal(HostileKind k);

struct VehicleView {
  trajectory::Vec3 p, v;
  double yaw = 0;
};

// The chunk for `kind`; `now_ns` on the onboard clock. FlippedFrame and Replay need `overheard`;
// every kind but Replay (which keeps the overheard one's) is numbered `sequence`.
aeroact_msgs::msg::ActionChunk hostile_chunk(HostileKind kind, const VehicleView& vehicle, int64_t now_ns,
                                             uint64_t sequence, const trajectory::ChunkSpec& spec,
                                             const trajectory::YawRule& yaw,
                                             const std::optional<aeroact_msgs::msg::ActionChunk>& overheard);

}  // namespace aeroact::faults
