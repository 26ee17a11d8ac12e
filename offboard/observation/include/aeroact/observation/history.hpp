#pragma once
// The strided frame history of one camera: h frames, stride frames apart at the action rate
// (h = 9, stride 3, t_data = 0.1 s: the newest frame and the ones 0.3, 0.6, ... 2.4 s before it).
// For each slot the frame whose capture time is nearest is taken. While the history is still
// filling (the slot's time is before the oldest frame held) the oldest frame is repeated and the
// slot counted as padded: the model always sees h frames, and the service reports how many are
// real. Frames are admitted with checks (stamp set, increasing, not in the future, size, JPEG
// that decodes); a refused frame changes nothing and its reason is returned.
#include <deque>
#include <string>

#include "aeroact/observation/observation.hpp"

namespace aeroact::observation {

struct HistorySettings {
  int frames = 9;                 // h
  int stride = 3;                 // Delta, in actions
  double t_data = 0.1;            // seconds per action
  int width = 320, height = 240;  // expected decoded size
  double max_future_s = 0.5;      // capture stamps later than now + this are refused
  double max_age_s = 1.0;         // frames older than this on arrival are refused (stale)
  // A slot farther than this from its frame is a gap (dropped frames); its nearest frame is used.
  double slot_tolerance_s() const { return 0.5 * stride * t_data; }
  double span_s() const { return (frames - 1) * stride * t_data; }
};

struct Selection {
  std::vector<std::shared_ptr<const Frame>> frames;  // oldest first
  int padded = 0, gaps = 0;
  int64_t t_newest_ns = 0;
};

class StridedHistory {
 public:
  explicit StridedHistory(HistorySettings settings);

  // Decodes and admits one compressed frame; returns "" when accepted, else why not.
  std::string push(int64_t stamp_ns, const std::string& format, std::vector<uint8_t> data, int64_t now_ns);
  // Admits an already decoded frame (same checks except decoding).
  std::string push_decoded(std::shared_ptr<const Frame> frame, int64_t now_ns);

  bool empty() const { return frames_.empty(); }
  size_t size() const { return frames_.size(); }
  int64_t newest_stamp_ns() const { return frames_.empty() ? 0 : frames_.back()->stamp_ns; }
  // The h slots ending at the newest frame. Empty selection when no frame has arrived.
  Selection select() const;
  const HistorySettings& settings() const { return settings_; }

 private:
  std::string stamp_problem(int64_t stamp_ns, int64_t now_ns) const;  // "" when the stamp is acceptable
  HistorySettings settings_;
  std::deque<std::shared_ptr<const Frame>> frames_;  // increasing stamps
};

// JPEG -> RGB with OpenCV; "" on success, else the reason (frame left untouched).
std::string decode_jpeg(const std::vector<uint8_t>& data, Frame& frame);

}  // namespace aeroact::observation
