#pragma once
// DDS helpers of the tests: the domain id of each test, loopback nodes, waiting for a condition.
#include <chrono>
#include <functional>
#include <thread>

#include "aeroact/transport/node.hpp"

namespace aeroact::test {

// Every test that touches DDS uses its own domain id, listed here so that no two collide when
// ctest runs them in parallel. Range 100..230 is reserved for tests (232 is the highest id the
// vendors' port mapping allows). Parametrized tests over backend pairings use four consecutive
// ids from base * 4 - 300 (base 101..108 -> 104..135), so the plain ids below start at 140.
// 170..189: the fault matrix's missions (tests/CMakeLists.txt); 190 on: after them.
enum Domain : uint32_t {
  kLoopbackAllTypes = 101,
  kReusedBuffers = 102,
  kKeyedInstances = 104,
  kQosMismatch = 105,
  kMalformed = 106,
  kLatched = 107,
  kLargeSamples = 108,
  kProcessFastProbe = 140,
  kProcessCycloneProbe = 141,
  kPeerDies = 142,
  kDiscoveryProfiles = 143,
  kStatusWhileDelivering = 144,
  kSimLockstep = 150,
  kSimRealtime = 151,
  kSimBadCommands = 152,
  kEstimatorProcess = 153,
  kSafetyProcess = 154,
  kOperatorNoAnswer = 155,
  kTrackerProcess = 156,
  kInferenceProcess = 157,
  kInferenceWorkerProcess = 158,
  kMissionProcess = 159,
  kClockSyncProcess = 160,
  kClockSyncStep = 161,
  kRecordProcess = 162,
  kReplayProcess = 163,
  kSourceTimestamps = 164,
  kReplayRecording = 165,
  kSecurityProcess = 166,
  kNodeSimClock = 167,
  kTopicRemap = 168,
  kNatNetMulticast = 169,
  kNatNetUnicast = 190,
  kMissionNatNet = 191,
  kEstimatorNoImu = 192,
  kMspBridgePty = 193,
  kMspBridgeTcp = 194,
  kVrpnProcess = 195,
  kMspBridgeFailsafe = 196,
  kMspBridgeGone = 197,
  kPx4BridgeCyclone = 198,
  kPx4BridgeFastDds = 199,
  kMspBridgeCrsf = 200,
  kSafetyStop = 201,
  kMissionSplit = 202,
  kMissionNetns = 203,
  kMissionImpairedSearch = 204,
  kMissionImpairedTrack = 205,
  kMissionImpairedHeavy = 206,
  kMissionLinkCut = 207,
  kMissionArm64 = 208,
  kMissionFleet = 209,
  kInferenceLearned = 210,
};

inline transport::NodeOptions loopback_options(const std::string& name, transport::Implementation impl,
                                               uint32_t domain) {
  transport::NodeOptions o;
  o.name = name;
  o.ns = "test";
  o.implementation = impl;
  o.domain_id = domain;
  o.network = transport::NetworkMode::Loopback;
  return o;
}

inline bool eventually(const std::function<bool()>& condition,
                       std::chrono::milliseconds timeout = std::chrono::milliseconds(10000)) {
  auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

inline const char* name_of(transport::Implementation impl) {
  return impl == transport::Implementation::FastDds ? "FastDds" : "CycloneDds";
}

}  // namespace aeroact::test
