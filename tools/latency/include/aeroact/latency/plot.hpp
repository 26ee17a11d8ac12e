#pragma once
// PNG figures of a latency report, drawn with OpenCV (no plotting library in the dependency set):
// one histogram panel per stage, and the stages over time.
#include <deque>
#include <string>

#include "aeroact/latency/stats.hpp"

namespace aeroact::latency {

// Throws std::runtime_error if the PNG cannot be written.
void write_histograms(const std::string& path, const std::deque<ChunkLatency>& chunks, const std::string& title);
void write_time_series(const std::string& path, const std::deque<ChunkLatency>& chunks, const std::string& title);

}  // namespace aeroact::latency
