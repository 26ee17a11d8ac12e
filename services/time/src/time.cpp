#include "aeroact/time/time.hpp"

#include <ctime>
#include <thread>

namespace aeroact::time {

int64_t to_ns(const Stamp& stamp) {
  return static_cast<int64_t>(stamp.sec()) * 1000000000LL + static_cast<int64_t>(stamp.nanosec());
}

Stamp from_ns(int64_t ns) {
  if (ns < 0) ns = 0;
  Stamp s;
  s.sec(static_cast<int32_t>(ns / 1000000000LL));
  s.nanosec(static_cast<uint32_t>(ns % 1000000000LL));
  return s;
}

int64_t system_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

int64_t SystemClock::now_ns() const {
  return system_now_ns() + offset_ns_;
}

bool SystemClock::wait_until(int64_t ns, std::chrono::milliseconds wall_timeout) {
  const int64_t wait = ns - now_ns();
  if (wait <= 0) return true;
  if (wait > std::chrono::nanoseconds(wall_timeout).count()) {
    std::this_thread::sleep_for(wall_timeout);
    return false;
  }
  std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
  return true;
}

void SimClock::set(int64_t ns) {
  {
    std::lock_guard lock(mutex_);
    // Simulation time never runs backwards within a run; a reset starts a new SimClock.
    if (ns > now_.load() || !started_.load()) now_.store(ns);
    started_.store(true);
  }
  cv_.notify_all();
}

bool SimClock::wait_until(int64_t ns, std::chrono::milliseconds wall_timeout) {
  std::unique_lock lock(mutex_);
  return cv_.wait_for(lock, wall_timeout, [&] { return started_.load() && now_.load() >= ns; });
}

}  // namespace aeroact::time
