#pragma once
// Latency figures from LatencyReports: each chunk's round trip split into stages between
// consecutive stamps (all on the onboard time base), per vehicle, with percentiles, rates,
// drops (chunks that never reached the tracker, or that it refused) and the clock offset.
#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "aeroact/msg/aeroact_msgs.hpp"

namespace aeroact::latency {

// The stamps of a report, in order, and the stages between them.
inline constexpr int kStamps = 7;
inline constexpr std::array<const char*, kStamps> kStampNames{
    "capture",       "sent_onboard",     "received_offboard",   "inference_start",
    "inference_end", "received_onboard", "first_action_applied"};
inline constexpr int kStages = kStamps;  // six consecutive stages + end to end
inline constexpr std::array<const char*, kStages> kStageNames{
    "onboard send",  // capture -> sent onboard (encode, queue)
    "uplink",        // -> received offboard
    "queue",         // -> inference start (waiting for the rate slot)
    "inference",     // -> inference end (model, emulated latency)
    "downlink",      // -> received onboard
    "hand-off",      // -> first command computed from the chunk
    "end to end"};   // capture -> first command

// One chunk's figures, seconds; a stage is empty when a stamp is missing (0).
struct ChunkLatency {
  uint32_t vehicle_id = 0;
  uint64_t sequence = 0;
  int64_t capture_ns = 0;
  bool accepted = false;
  std::string refusal;
  std::array<std::optional<double>, kStages> stage_s{};
  double clock_offset_s = 0, clock_offset_uncertainty_s = -1;
  // Stamps out of order (a stage < 0 beyond the clock offset's uncertainty): which pair.
  std::string out_of_order;
};

ChunkLatency from_report(const aeroact_msgs::msg::LatencyReport& r);

struct Percentiles {
  size_t count = 0;
  double p50 = 0, p95 = 0, p99 = 0, max = 0, mean = 0;
};
// Linear interpolation between closest ranks (numpy's default).
double percentile(std::vector<double> values, double p);
Percentiles percentiles(const std::vector<double>& values);

struct VehicleSummary {
  uint32_t vehicle_id = 0;
  uint64_t reports = 0, accepted = 0, refused = 0;
  uint64_t missing = 0;  // chunk sequence numbers never reported (lost before the tracker)
  uint64_t out_of_order = 0;
  double rate_hz = 0;  // reports per second over the window
  std::array<Percentiles, kStages> stages{};
  double clock_offset_s = 0, clock_offset_uncertainty_s = -1;
  std::string last_refusal;
};

// Accumulates chunks; summaries over everything, or over the newest window_s of capture time.
class LatencyAccumulator {
 public:
  explicit LatencyAccumulator(double window_s = 0) : window_s_(window_s) {}  // 0: keep all
  void add(const ChunkLatency& c);
  std::vector<VehicleSummary> summarize() const;
  const std::deque<ChunkLatency>& chunks(uint32_t vehicle_id) const;
  std::vector<uint32_t> vehicles() const;

 private:
  struct Vehicle {
    std::deque<ChunkLatency> chunks;
    uint64_t reports = 0, accepted = 0, refused = 0, out_of_order = 0;
    uint64_t first_seq = 0, last_seq = 0;
    std::string last_refusal;
  };
  double window_s_;
  std::map<uint32_t, Vehicle> vehicles_;
};

std::string format_table(const std::vector<VehicleSummary>& s);     // terminal view
std::string format_markdown(const std::vector<VehicleSummary>& s);  // report summary

}  // namespace aeroact::latency
