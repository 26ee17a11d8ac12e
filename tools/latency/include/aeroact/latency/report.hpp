#pragma once
// The report mode of aeroact-latency: LatencyReports from a recording (or heard live) written
// out as latency.md (summary per vehicle), latency.csv (one row per chunk) and, per vehicle,
// histograms_<id>.png and time_series_<id>.png.
#include <string>
#include <vector>

#include "aeroact/latency/stats.hpp"
#include "aeroact/recording/mcap.hpp"

namespace aeroact::latency {

// Every LatencyReport in the file (channels whose type is aeroact_msgs LatencyReport); a message
// that does not decode is counted in `undecodable` and skipped.
struct LoadedReports {
  std::vector<ChunkLatency> chunks;
  uint64_t undecodable = 0;
  std::vector<std::string> topics;
};
LoadedReports load_reports(const recording::McapFile& file);

// Writes the files into `dir` (created if needed); returns their paths.
std::vector<std::string> write_report(const std::string& dir, const LatencyAccumulator& acc, const std::string& source);

}  // namespace aeroact::latency
