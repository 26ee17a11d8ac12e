#pragma once
// Replays refused per sender: each DDS writer (its GUID) must number its chunks upward. A
// restarted inference service is a new writer and starts afresh; a chunk repeated by its writer,
// or re-sent with an old number, is refused. (A different participant replaying a recording is
// a new writer: the hand-off's age and order rules refuse its old chunks.)
#include <array>
#include <cstdint>
#include <map>
#include <string>

namespace aeroact::tracker {

class SequenceGuard {
 public:
  using WriterId = std::array<uint8_t, 16>;
  // Empty when `sequence` is after everything `writer` sent before; else the refusal.
  std::string check(const WriterId& writer, uint64_t sequence) const {
    const auto it = last_.find(writer);
    if (it == last_.end() || sequence > it->second) return "";
    return "replay: sequence " + std::to_string(sequence) + " is not after " + std::to_string(it->second) +
           " from the same writer";
  }
  // Records a chunk that was taken (accepted or refused on its merits): its number is used.
  void record(const WriterId& writer, uint64_t sequence) {
    if (last_.size() >= kMaxWriters && !last_.count(writer)) last_.erase(last_.begin());
    auto& last = last_[writer];
    last = std::max(last, sequence);
  }

 private:
  static constexpr size_t kMaxWriters = 64;
  std::map<WriterId, uint64_t> last_;
};

}  // namespace aeroact::tracker
