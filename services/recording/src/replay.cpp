#include "aeroact/recording/replay.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>
#include <thread>

#include "aeroact/recording/catalog.hpp"

namespace aeroact::recording {

Player::Player(const McapFile& file, transport::Node& node, ReplayOptions options)
    : file_(file), options_(std::move(options)) {
  if (!(options_.rate >= 0)) throw McapError("replay rate must be >= 0");
  for (const auto& t : options_.topics) {
    bool found = false;
    for (const auto& [id, ch] : file_.channels) found = found || ch.topic == t;
    if (!found) throw McapError("topic " + t + " is not in the recording");
  }
  for (const auto& [id, ch] : file_.channels) {
    if (!options_.topics.empty() &&
        std::find(options_.topics.begin(), options_.topics.end(), ch.topic) == options_.topics.end())
      continue;
    if (ch.message_encoding != "cdr")
      throw McapError("channel " + ch.topic + " is '" + ch.message_encoding + "', not cdr: it cannot go onto DDS");
    const std::string type = channel_type(file_, ch);
    if (type.empty()) throw McapError("channel " + ch.topic + " names no type");
    transport::TypeSupport support{type};
    if (const auto* ours = find_type(type)) support = ours->support;
    const std::string qos = channel_qos(ch, "sensor");
    transport::Qos profile;
    try {
      profile = qos_by_name(qos);
    } catch (const std::exception& e) {
      throw McapError("channel " + ch.topic + ": " + e.what());
    }
    const std::string topic = ch.topic.empty() || ch.topic.front() != '/' ? "/" + ch.topic : ch.topic;
    publishers_[id] = node.create_raw_publisher(topic, support, profile);
  }
  for (const auto& m : file_.messages)
    if (publishers_.count(m.channel_id)) order_.push_back(&m);
  std::stable_sort(order_.begin(), order_.end(),
                   [](const McapMessage* a, const McapMessage* b) { return a->log_time < b->log_time; });
}

ReplayStats Player::run(const std::atomic<bool>& stop, const std::function<void(uint64_t, uint64_t)>& progress) {
  using Clock = std::chrono::steady_clock;
  ReplayStats stats;
  if (options_.wait_for_subscribers_s > 0) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(options_.wait_for_subscribers_s);
    auto all_matched = [&] {
      for (const auto& [id, pub] : publishers_)
        if (pub->matched() == 0) return false;
      return true;
    };
    while (!stop && !all_matched() && Clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    // The writer sees a reader before the reader sees the writer, and a reader drops samples
    // from writers it has not discovered: let discovery settle (as aeroact-sim does).
    if (all_matched()) std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  const auto start = Clock::now();
  auto last_progress = start;
  const uint64_t t0 = order_.empty() ? 0 : order_.front()->log_time;
  for (const McapMessage* m : order_) {
    if (stop) break;
    if (options_.rate > 0) {
      const auto due =
          start + std::chrono::nanoseconds(static_cast<int64_t>(static_cast<double>(m->log_time - t0) / options_.rate));
      std::this_thread::sleep_until(due);
      stats.max_lag_s = std::max(stats.max_lag_s, std::chrono::duration<double>(Clock::now() - due).count());
    }
    publishers_.at(m->channel_id)
        ->publish(m->data, options_.original_stamps ? static_cast<int64_t>(m->publish_time) : 0);
    ++stats.messages;
    if (progress && Clock::now() - last_progress > std::chrono::seconds(1)) {
      last_progress = Clock::now();
      progress(stats.messages, order_.size());
    }
  }
  stats.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  // Flat out, the last samples are still being resent when the loop ends: wait for the readers.
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  for (const auto& [id, pub] : publishers_)
    if (!pub->wait_for_acknowledgments(std::max<Clock::duration>(deadline - Clock::now(), Clock::duration::zero())))
      stats.unacknowledged.push_back(file_.channels.at(id).topic);
  return stats;
}

RecordingSummary summarize(const McapFile& file, double gap_factor) {
  RecordingSummary s;
  s.profile = file.profile;
  s.library = file.library;
  s.truncated = file.truncated;
  s.truncation = file.truncation;
  s.messages = file.messages.size();
  std::map<uint16_t, std::vector<uint64_t>> times;
  std::map<uint16_t, uint64_t> bytes;
  uint64_t first = UINT64_MAX, last = 0;
  for (const auto& m : file.messages) {
    times[m.channel_id].push_back(m.log_time);
    bytes[m.channel_id] += m.data.size();
    first = std::min(first, m.log_time);
    last = std::max(last, m.log_time);
  }
  if (s.messages) {
    s.start_ns = first;
    s.duration_s = static_cast<double>(last - first) * 1e-9;
  }
  for (const auto& [id, ch] : file.channels) {
    ChannelSummary c;
    c.topic = ch.topic;
    c.type = channel_type(file, ch);
    c.qos = channel_qos(ch, "");
    auto t = times[id];
    std::sort(t.begin(), t.end());
    c.messages = t.size();
    c.bytes = bytes[id];
    if (!t.empty()) {
      c.first_s = static_cast<double>(t.front() - first) * 1e-9;
      c.last_s = static_cast<double>(t.back() - first) * 1e-9;
    }
    if (t.size() >= 2) {
      std::vector<double> dt;
      for (size_t k = 1; k < t.size(); ++k) dt.push_back(static_cast<double>(t[k] - t[k - 1]) * 1e-9);
      c.rate_hz = static_cast<double>(t.size() - 1) / (c.last_s - c.first_s > 0 ? c.last_s - c.first_s : 1e-9);
      auto sorted = dt;
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
      c.median_interval_s = sorted[sorted.size() / 2];
      for (double d : dt) {
        c.max_gap_s = std::max(c.max_gap_s, d);
        if (c.median_interval_s > 0 && d > gap_factor * c.median_interval_s) ++c.gaps;
      }
    }
    s.channels.push_back(std::move(c));
  }
  return s;
}

std::string format_summary(const RecordingSummary& s) {
  std::ostringstream o;
  char line[512];
  o << "profile: " << s.profile << "   library: " << s.library << "\n";
  std::snprintf(line, sizeof line, "messages: %llu   duration: %.3f s   topics: %zu\n",
                static_cast<unsigned long long>(s.messages), s.duration_s, s.channels.size());
  o << line;
  if (s.truncated) o << "TRUNCATED: " << s.truncation << "\n";
  std::snprintf(line, sizeof line, "%-40s %8s %9s %10s %10s %6s  %s\n", "topic", "messages", "rate Hz", "median s",
                "max gap s", "gaps", "type");
  o << line;
  for (const auto& c : s.channels) {
    std::snprintf(line, sizeof line, "%-40s %8llu %9.2f %10.4f %10.4f %6llu  %s\n", c.topic.c_str(),
                  static_cast<unsigned long long>(c.messages), c.rate_hz, c.median_interval_s, c.max_gap_s,
                  static_cast<unsigned long long>(c.gaps), c.type.c_str());
    o << line;
  }
  return o.str();
}

}  // namespace aeroact::recording
