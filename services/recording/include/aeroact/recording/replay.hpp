#pragma once
// Replays a recording onto DDS: every message republished on its recorded topic, with its
// recorded type and QoS, in log_time order, paced by the original log times (scaled by `rate`)
// or as fast as possible.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "aeroact/recording/mcap.hpp"
#include "aeroact/transport/node.hpp"

namespace aeroact::recording {

struct ReplayOptions {
  double rate = 1.0;                  // 2: twice as fast; 0: as fast as possible
  std::vector<std::string> topics;    // recorded topic names to replay; empty: all
  double wait_for_subscribers_s = 0;  // before starting, wait up to this long for a reader per topic
  bool original_stamps = false;       // publish with the recorded source timestamps
};

struct ReplayStats {
  uint64_t messages = 0;
  double wall_s = 0;
  double max_lag_s = 0;                     // worst lateness of a publish against its schedule
  std::vector<std::string> unacknowledged;  // reliable topics some reader had not acknowledged at the end
};

class Player {
 public:
  // Throws McapError naming a channel that cannot be replayed (no type, unknown QoS).
  Player(const McapFile& file, transport::Node& node, ReplayOptions options);
  // progress(done, total) about once a second.
  ReplayStats run(const std::atomic<bool>& stop, const std::function<void(uint64_t, uint64_t)>& progress = {});
  uint64_t total() const { return order_.size(); }

 private:
  const McapFile& file_;
  ReplayOptions options_;
  std::map<uint16_t, std::unique_ptr<transport::RawPublisher>> publishers_;
  std::vector<const McapMessage*> order_;
};

// What is in a recording: per topic its type, count, rate and gaps (an interval longer than
// gap_factor times the topic's median interval).
struct ChannelSummary {
  std::string topic, type, qos;
  uint64_t messages = 0, bytes = 0;
  double first_s = 0, last_s = 0;  // log times, seconds since the recording's first message
  double rate_hz = 0;
  double median_interval_s = 0, max_gap_s = 0;
  uint64_t gaps = 0;
};

struct RecordingSummary {
  std::string profile, library;
  uint64_t messages = 0;
  double duration_s = 0;
  uint64_t start_ns = 0;
  std::vector<ChannelSummary> channels;
  bool truncated = false;
  std::string truncation;
};

RecordingSummary summarize(const McapFile& file, double gap_factor = 3.0);
std::string format_summary(const RecordingSummary& s);

}  // namespace aeroact::recording
