#include "aeroact/latency/stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "aeroact/time/time.hpp"

namespace aeroact::latency {

ChunkLatency from_report(const aeroact_msgs::msg::LatencyReport& r) {
  ChunkLatency c;
  c.vehicle_id = r.vehicle_id();
  c.sequence = r.chunk_sequence();
  c.accepted = r.accepted();
  c.refusal = r.refusal();
  c.clock_offset_s = r.clock_offset_s();
  c.clock_offset_uncertainty_s = r.clock_offset_uncertainty_s();
  const std::array<int64_t, kStamps> t{time::to_ns(r.capture()),
                                       time::to_ns(r.sent_onboard()),
                                       time::to_ns(r.received_offboard()),
                                       time::to_ns(r.inference_start()),
                                       time::to_ns(r.inference_end()),
                                       time::to_ns(r.received_onboard()),
                                       time::to_ns(r.first_action_applied())};
  c.capture_ns = t[0];
  // Stamps across the two hosts can be off by the offset's error; within one host never.
  const double slack = std::max(c.clock_offset_uncertainty_s, 0.0) + 1e-6;
  for (int k = 0; k + 1 < kStamps; ++k) {
    if (t[k] == 0 || t[k + 1] == 0) continue;
    const double d = static_cast<double>(t[k + 1] - t[k]) * 1e-9;
    c.stage_s[k] = d;
    if (d < -slack && c.out_of_order.empty())
      c.out_of_order = std::string(kStampNames[k + 1]) + " before " + kStampNames[k];
  }
  // End to end only for chunks that flew (a refused one has no first command).
  if (c.accepted && t[0] != 0 && t[kStamps - 1] != 0)
    c.stage_s[kStages - 1] = static_cast<double>(t[kStamps - 1] - t[0]) * 1e-9;
  return c;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double rank = p / 100.0 * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(rank));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (rank - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

Percentiles percentiles(const std::vector<double>& v) {
  Percentiles p;
  p.count = v.size();
  if (v.empty()) return p;
  p.p50 = percentile(v, 50);
  p.p95 = percentile(v, 95);
  p.p99 = percentile(v, 99);
  p.max = *std::max_element(v.begin(), v.end());
  p.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  return p;
}

void LatencyAccumulator::add(const ChunkLatency& c) {
  auto& v = vehicles_[c.vehicle_id];
  if (v.reports == 0) v.first_seq = c.sequence;
  v.first_seq = std::min(v.first_seq, c.sequence);
  v.last_seq = std::max(v.last_seq, c.sequence);
  ++v.reports;
  if (c.accepted)
    ++v.accepted;
  else {
    ++v.refused;
    v.last_refusal = "chunk " + std::to_string(c.sequence) + ": " + c.refusal;
  }
  if (!c.out_of_order.empty()) ++v.out_of_order;
  v.chunks.push_back(c);
  if (window_s_ > 0)
    while (!v.chunks.empty() && static_cast<double>(c.capture_ns - v.chunks.front().capture_ns) * 1e-9 > window_s_)
      v.chunks.pop_front();
}

std::vector<uint32_t> LatencyAccumulator::vehicles() const {
  std::vector<uint32_t> out;
  for (const auto& [id, _] : vehicles_) out.push_back(id);
  return out;
}

const std::deque<ChunkLatency>& LatencyAccumulator::chunks(uint32_t vehicle_id) const {
  static const std::deque<ChunkLatency> none;
  auto it = vehicles_.find(vehicle_id);
  return it == vehicles_.end() ? none : it->second.chunks;
}

std::vector<VehicleSummary> LatencyAccumulator::summarize() const {
  std::vector<VehicleSummary> out;
  for (const auto& [id, v] : vehicles_) {
    VehicleSummary s;
    s.vehicle_id = id;
    s.reports = v.reports;
    s.accepted = v.accepted;
    s.refused = v.refused;
    s.out_of_order = v.out_of_order;
    s.last_refusal = v.last_refusal;
    // Every sequence number between the first and the last seen should have been reported.
    s.missing = v.last_seq - v.first_seq + 1 > v.reports ? v.last_seq - v.first_seq + 1 - v.reports : 0;
    std::array<std::vector<double>, kStages> values;
    for (const auto& c : v.chunks)
      for (int k = 0; k < kStages; ++k)
        if (c.stage_s[k]) values[k].push_back(*c.stage_s[k]);
    for (int k = 0; k < kStages; ++k) s.stages[k] = percentiles(values[k]);
    if (v.chunks.size() >= 2) {
      const double span = static_cast<double>(v.chunks.back().capture_ns - v.chunks.front().capture_ns) * 1e-9;
      if (span > 0) s.rate_hz = static_cast<double>(v.chunks.size() - 1) / span;
    }
    if (!v.chunks.empty()) {
      s.clock_offset_s = v.chunks.back().clock_offset_s;
      s.clock_offset_uncertainty_s = v.chunks.back().clock_offset_uncertainty_s;
    }
    out.push_back(s);
  }
  return out;
}

namespace {

std::string offset_text(const VehicleSummary& v) {
  char b[96];
  if (v.clock_offset_uncertainty_s < 0)
    std::snprintf(b, sizeof b, "none (one clock assumed)");
  else
    std::snprintf(b, sizeof b, "%+.3f ms +- %.3f ms", v.clock_offset_s * 1e3, v.clock_offset_uncertainty_s * 1e3);
  return b;
}

}  // namespace

std::string format_table(const std::vector<VehicleSummary>& summaries) {
  std::ostringstream o;
  char line[256];
  if (summaries.empty()) o << "no LatencyReports yet\n";
  for (const auto& v : summaries) {
    std::snprintf(line, sizeof line,
                  "vehicle %u: %.2f chunks/s  reports %llu  accepted %llu  refused %llu  missing %llu  "
                  "out of order %llu\n",
                  v.vehicle_id, v.rate_hz, static_cast<unsigned long long>(v.reports),
                  static_cast<unsigned long long>(v.accepted), static_cast<unsigned long long>(v.refused),
                  static_cast<unsigned long long>(v.missing), static_cast<unsigned long long>(v.out_of_order));
    o << line << "  clock offset: " << offset_text(v) << "\n";
    if (!v.last_refusal.empty()) o << "  last refusal: " << v.last_refusal << "\n";
    std::snprintf(line, sizeof line, "  %-14s %6s %9s %9s %9s %9s\n", "stage (ms)", "n", "p50", "p95", "p99", "max");
    o << line;
    for (int k = 0; k < kStages; ++k) {
      const auto& p = v.stages[k];
      std::snprintf(line, sizeof line, "  %-14s %6zu %9.2f %9.2f %9.2f %9.2f\n", kStageNames[k], p.count, p.p50 * 1e3,
                    p.p95 * 1e3, p.p99 * 1e3, p.max * 1e3);
      o << line;
    }
  }
  return o.str();
}

std::string format_markdown(const std::vector<VehicleSummary>& summaries) {
  std::ostringstream o;
  char line[256];
  for (const auto& v : summaries) {
    std::snprintf(line, sizeof line,
                  "## Vehicle %u\n\n%llu reports (%.2f chunks/s), %llu accepted, %llu refused, %llu missing, "
                  "%llu with stamps out of order; clock offset %s.\n\n",
                  v.vehicle_id, static_cast<unsigned long long>(v.reports), v.rate_hz,
                  static_cast<unsigned long long>(v.accepted), static_cast<unsigned long long>(v.refused),
                  static_cast<unsigned long long>(v.missing), static_cast<unsigned long long>(v.out_of_order),
                  offset_text(v).c_str());
    o << line;
    if (!v.last_refusal.empty()) o << "Last refusal: " << v.last_refusal << "\n\n";
    o << "| stage | n | p50 ms | p95 ms | p99 ms | max ms | mean ms |\n|---|---|---|---|---|---|---|\n";
    for (int k = 0; k < kStages; ++k) {
      const auto& p = v.stages[k];
      std::snprintf(line, sizeof line, "| %s | %zu | %.2f | %.2f | %.2f | %.2f | %.2f |\n", kStageNames[k], p.count,
                    p.p50 * 1e3, p.p95 * 1e3, p.p99 * 1e3, p.max * 1e3, p.mean * 1e3);
      o << line;
    }
    o << "\n";
  }
  return o.str();
}

}  // namespace aeroact::latency
