#pragma once
// The latency one stage of a bridge adds (input in -> output written), kept up to a cap for the
// percentiles its process summary prints.
#include <algorithm>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace aeroact::time {

class LatencySamples {
 public:
  explicit LatencySamples(size_t cap = size_t{1} << 16) : cap_(cap) {}
  void add(int64_t ns) {
    if (ns_.size() < cap_) ns_.push_back(ns);
  }
  const std::vector<int64_t>& values() const { return ns_; }
  // "p50 12.3 us, p99 45.6 us over 1000 <what>"; "" before the first sample.
  std::string describe(const std::string& what) const {
    if (ns_.empty()) return {};
    auto sorted = ns_;
    std::sort(sorted.begin(), sorted.end());
    const auto at = [&](double q) { return sorted[static_cast<size_t>(q * static_cast<double>(sorted.size() - 1))]; };
    std::ostringstream out;
    out << "p50 " << at(0.5) / 1000.0 << " us, p99 " << at(0.99) / 1000.0 << " us over " << sorted.size() << " "
        << what;
    return out.str();
  }

 private:
  size_t cap_;
  std::vector<int64_t> ns_;
};

}  // namespace aeroact::time
