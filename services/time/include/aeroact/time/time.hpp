#pragma once
// Time bases of the stack. Every stamp on the wire is builtin_interfaces/Time on one of:
//   system time    - CLOCK_REALTIME of the publishing host (real flights, real-time SITL);
//   simulation time - the simulator's /clock (lockstep SITL), from 0 at the episode start.
// Components take a Clock so the same code runs on either.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

#include "aeroact/msg/builtin_interfaces.hpp"

namespace aeroact::time {

using Stamp = builtin_interfaces::msg::Time;

int64_t to_ns(const Stamp& stamp);
Stamp from_ns(int64_t ns);  // negative times clamp to 0 (Time cannot carry them)
inline double to_seconds(int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}
inline double to_seconds(const Stamp& stamp) {
  return to_seconds(to_ns(stamp));
}
inline int64_t from_seconds(double s) {
  return static_cast<int64_t>(s * 1e9 + (s >= 0 ? 0.5 : -0.5));
}

// CLOCK_REALTIME now, ns: system time (what SystemClock reads; sockets stamp arrivals with it).
int64_t system_now_ns();

class Clock {
 public:
  virtual ~Clock() = default;
  virtual int64_t now_ns() const = 0;
  double now_s() const { return to_seconds(now_ns()); }
  // Blocks until the clock reads at least `ns` or `wall_timeout` of wall time passes; true if
  // the time was reached.
  virtual bool wait_until(int64_t ns, std::chrono::milliseconds wall_timeout) = 0;
  // Simulation time: it advances only when the simulator steps (lockstep loops follow it).
  virtual bool simulated() const = 0;
};

class SystemClock : public Clock {
 public:
  // `offset_ns`: this clock reads that much ahead of the system's (a host whose clock is off;
  // transport.inject_clock_offset_s, for tests and demonstrations).
  explicit SystemClock(int64_t offset_ns = 0) : offset_ns_(offset_ns) {}
  int64_t now_ns() const override;
  bool wait_until(int64_t ns, std::chrono::milliseconds wall_timeout) override;
  bool simulated() const override { return false; }

 private:
  int64_t offset_ns_;
};

// Simulation time, advanced by whoever receives /clock (a transport::Node on use_sim_time).
class SimClock : public Clock {
 public:
  int64_t now_ns() const override { return now_.load(); }
  void set(int64_t ns);
  bool wait_until(int64_t ns, std::chrono::milliseconds wall_timeout) override;
  bool simulated() const override { return true; }
  bool started() const { return started_.load(); }

 private:
  std::atomic<int64_t> now_{0};
  std::atomic<bool> started_{false};
  std::mutex mutex_;
  std::condition_variable cv_;
};

}  // namespace aeroact::time
