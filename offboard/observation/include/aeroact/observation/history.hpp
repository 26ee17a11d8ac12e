#pragma once
// The strided frame history of one camera: h frames, stride frames apart at the action rate
// (h = 9, stride 3, t_data = 0.1 s: the newest frame and the ones 0.3, 0.6, ... 2.4 s before it).
// For each slot the frame whose capture time is nearest is taken. While the history is still
// filling (the slot's time is before the oldest frame held) the oldest frame is repeated and the
// slot counted as padded: the model always sees h frames, and the service reports how many are
// real. Frames are admitted with checks (stamp set, increasing, not in the future, size, JPEG
// that decodes); a refused frame changes nothing and its reason is returned.
//
// Pixel buffers of decoded frames are reused: a frame's returns to the history's pool when its
// last holder (the history, an inference's selection) lets go of it, and the next frame is
// decoded into it. Fresh frame-sized buffers cost page faults when first written (~1 ms a
// 320x240 frame on a small VM, while the history fills: aeroact-bench-inference), so the
// service makes its buffers ready at start (reserve_buffers).
#include <cmath>
#include <deque>
#include <memory>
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
  double camera_rate_hz = 30;     // the camera's rate at most: what frames_alive() plans for
  // A slot farther than this from its frame is a gap (dropped frames); its nearest frame is used.
  double slot_tolerance_s() const { return 0.5 * stride * t_data; }
  double span_s() const { return (frames - 1) * stride * t_data; }
  // Frames alive at once at camera_rate_hz: those the history keeps (the span, the tolerance,
  // one before it, the one being decoded) and up to h an inference still holds.
  size_t frames_alive() const {
    return static_cast<size_t>(std::ceil((span_s() + slot_tolerance_s()) * camera_rate_hz)) + 2 +
           static_cast<size_t>(frames);
  }
};

struct Selection {
  std::vector<std::shared_ptr<const Frame>> frames;  // oldest first
  int padded = 0, gaps = 0;
  int64_t t_newest_ns = 0;
};

class StridedHistory {
 public:
  explicit StridedHistory(HistorySettings settings);

  // Decodes and admits one compressed frame (into a pooled pixel buffer); returns "" when
  // accepted, else why not.
  std::string push(int64_t stamp_ns, const std::string& format, std::vector<uint8_t> data, int64_t now_ns);
  // Makes pixel buffers for n frames of the expected size ready in the pool (allocated and
  // written once, so that decoding into them costs no page faults).
  void reserve_buffers(size_t n);
  size_t buffers_ready() const;  // in the pool, not held by any frame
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
  struct BufferPool;
  std::shared_ptr<Frame> pooled_frame();  // a frame whose pixel buffer returns to the pool

  HistorySettings settings_;
  std::deque<std::shared_ptr<const Frame>> frames_;  // increasing stamps
  std::shared_ptr<BufferPool> pool_;                 // shared with the frames' deleters
};

// JPEG -> RGB with OpenCV; "" on success, else the reason. A frame whose width, height and
// pixel buffer are already of the JPEG's size is decoded in place (no allocation); otherwise
// they are set from the JPEG. On failure its pixels are unspecified (a pooled frame's) or left
// untouched (an empty frame's).
std::string decode_jpeg(const std::vector<uint8_t>& data, Frame& frame);

}  // namespace aeroact::observation
