#include "aeroact/observation/history.hpp"

#include "aeroact/log/format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>

namespace aeroact::observation {
using log::seconds;

// Frame-sized pixel buffers not held by any frame. A frame's deleter may run on any thread (the
// last holder can be an inference), hence the lock.
struct StridedHistory::BufferPool {
  size_t buffer_bytes = 0;
  size_t limit = 0;  // kept at most: reserved, or what the history needed so far
  std::mutex mutex;
  std::vector<std::vector<uint8_t>> free;

  std::vector<uint8_t> take() {
    std::lock_guard lock(mutex);
    if (free.empty()) {
      // Every pooled buffer is held: the history needs one more than so far (it grows to what
      // it keeps at the camera's rate, plus the frames inferences still hold).
      ++limit;
      return std::vector<uint8_t>(buffer_bytes);
    }
    auto b = std::move(free.back());
    free.pop_back();
    return b;
  }
  void give_back(std::vector<uint8_t>&& b) {
    std::lock_guard lock(mutex);
    if (b.size() == buffer_bytes && free.size() < limit) free.push_back(std::move(b));
  }
};

StridedHistory::StridedHistory(HistorySettings settings) : settings_(settings), pool_(std::make_shared<BufferPool>()) {
  pool_->buffer_bytes = static_cast<size_t>(settings_.width) * settings_.height * 3;
}

void StridedHistory::reserve_buffers(size_t n) {
  std::lock_guard lock(pool_->mutex);
  pool_->limit = std::max(pool_->limit, n);
  while (pool_->free.size() < n) {
    std::vector<uint8_t> b(pool_->buffer_bytes);  // value-initialised: every page written once
    pool_->free.push_back(std::move(b));
  }
}

size_t StridedHistory::buffers_ready() const {
  std::lock_guard lock(pool_->mutex);
  return pool_->free.size();
}

std::shared_ptr<Frame> StridedHistory::pooled_frame() {
  auto buffer = pool_->take();
  std::shared_ptr<Frame> frame(new Frame, [pool = pool_](Frame* f) {
    pool->give_back(std::move(f->rgb));
    delete f;
  });
  frame->width = settings_.width, frame->height = settings_.height;
  frame->rgb = std::move(buffer);
  return frame;
}

std::string StridedHistory::push(int64_t stamp_ns, const std::string& format, std::vector<uint8_t> data,
                                 int64_t now_ns) {
  std::string lower = format;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  // ROS image_transport writes e.g. "rgb8; jpeg compressed bgr8"; plain "jpeg" is ours.
  if (lower.find("jpeg") == std::string::npos && lower.find("jpg") == std::string::npos)
    return "format '" + format + "' is not JPEG";
  // Stamp checks first: a refused frame costs no decoding.
  if (auto problem = stamp_problem(stamp_ns, now_ns); !problem.empty()) return problem;
  auto frame = pooled_frame();
  frame->stamp_ns = stamp_ns;
  if (const auto e = decode_jpeg(data, *frame); !e.empty()) return e;
  frame->jpeg = std::move(data);
  return push_decoded(std::move(frame), now_ns);
}

std::string StridedHistory::stamp_problem(int64_t stamp_ns, int64_t now_ns) const {
  const double to_s = 1e-9;
  if (stamp_ns <= 0) return "capture stamp is zero (not set)";
  if (stamp_ns > now_ns + static_cast<int64_t>(settings_.max_future_s * 1e9))
    return "capture stamp is " + seconds((stamp_ns - now_ns) * to_s) + " in the future (clock offset?)";
  if (now_ns - stamp_ns > static_cast<int64_t>(settings_.max_age_s * 1e9))
    return "stale: captured " + seconds((now_ns - stamp_ns) * to_s) + " ago";
  if (!frames_.empty() && stamp_ns <= frames_.back()->stamp_ns)
    return "capture stamp " + seconds(stamp_ns * to_s) + " is not after the previous frame's " +
           seconds(frames_.back()->stamp_ns * to_s);
  return "";
}

std::string StridedHistory::push_decoded(std::shared_ptr<const Frame> frame, int64_t now_ns) {
  if (auto problem = stamp_problem(frame->stamp_ns, now_ns); !problem.empty()) return problem;
  if (frame->width != settings_.width || frame->height != settings_.height)
    return "size " + std::to_string(frame->width) + "x" + std::to_string(frame->height) + ", expected " +
           std::to_string(settings_.width) + "x" + std::to_string(settings_.height);
  if (frame->rgb.size() != static_cast<size_t>(frame->width) * frame->height * 3)
    return "pixel buffer of " + std::to_string(frame->rgb.size()) + " bytes does not match its size";
  frames_.push_back(std::move(frame));
  // Keep what the oldest slot can still need, plus one frame before it.
  const int64_t keep_from =
      frames_.back()->stamp_ns - static_cast<int64_t>((settings_.span_s() + settings_.slot_tolerance_s()) * 1e9);
  while (frames_.size() > 2 && frames_[1]->stamp_ns < keep_from) frames_.pop_front();
  return "";
}

Selection StridedHistory::select() const {
  Selection s;
  if (frames_.empty()) return s;
  s.t_newest_ns = frames_.back()->stamp_ns;
  const double tol = settings_.slot_tolerance_s();
  s.frames.resize(settings_.frames);
  for (int j = 0; j < settings_.frames; ++j) {
    // Slot j (0 = newest) at t_newest - j * stride * t_data; stored oldest first.
    const double back = j * settings_.stride * settings_.t_data;
    const int64_t target = s.t_newest_ns - static_cast<int64_t>(std::llround(back * 1e9));
    std::shared_ptr<const Frame> best;
    int64_t best_dt = INT64_MAX;
    for (const auto& f : frames_) {
      const int64_t dt = std::llabs(f->stamp_ns - target);
      if (dt < best_dt) best_dt = dt, best = f;
    }
    if (static_cast<double>(best_dt) * 1e-9 > tol) {
      if (target < frames_.front()->stamp_ns)
        ++s.padded;  // before the first frame: the history is still filling
      else
        ++s.gaps;
    }
    s.frames[settings_.frames - 1 - j] = best;
  }
  return s;
}

}  // namespace aeroact::observation
