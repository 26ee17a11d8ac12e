#pragma once
// The ping side of a ping-pong, the same loop for our transport and the bare Fast DDS reference:
// ping 0 goes out, each echo of the current ping sends the next, the first count / 10 (at least
// 10) are warm-up; a ping with no echo for a second (a lost first sample, late matching) is sent
// again. Round trips in microseconds.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace aeroact::bench {

class RoundTrips {
 public:
  using Clock = std::chrono::steady_clock;
  RoundTrips(size_t count, std::function<void(uint32_t seq)> send)
      : count_(count), warmup_(std::max<size_t>(count / 10, 10)), send_(std::move(send)) {
    rtts_.reserve(count);
  }

  // From the receive thread, for every echo heard; echoes of anything but the current ping
  // (stale, repeated) are ignored.
  void on_echo(uint32_t seq) {
    const auto now = Clock::now();
    if (!started_ || seq != next_.load()) return;
    if (seq >= warmup_) rtts_.push_back(std::chrono::duration<double, std::micro>(now - sent_at_).count());
    if (seq + 1 >= warmup_ + count_) {
      std::lock_guard lock(mutex_);
      done_ = true;
      cv_.notify_all();
      return;
    }
    next_ = seq + 1;
    send(seq + 1);
  }

  // Waits (20 s at most) until `matched`, lets the pong side finish matching, then runs the
  // loop (120 s at most). Empty when it did not finish.
  std::vector<double> run(const std::function<bool()>& matched) {
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    while (!matched()) {
      if (Clock::now() > deadline) return {};
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    started_ = true;
    send(0);
    std::unique_lock lock(mutex_);
    const auto limit = Clock::now() + std::chrono::seconds(120);
    uint32_t last = 0;
    while (!done_ && Clock::now() < limit) {
      if (cv_.wait_for(lock, std::chrono::seconds(1), [&] { return done_; })) break;
      if (next_.load() == last) {
        lock.unlock();
        send(last);
        lock.lock();
      }
      last = next_.load();
    }
    started_ = false;  // echoes after this are not ours to count
    return done_ ? rtts_ : std::vector<double>{};
  }

 private:
  void send(uint32_t seq) {
    sent_at_ = Clock::now();
    send_(seq);
  }
  const size_t count_, warmup_;
  std::function<void(uint32_t)> send_;
  std::atomic<bool> started_{false};
  std::atomic<uint32_t> next_{0};
  Clock::time_point sent_at_;
  std::vector<double> rtts_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool done_ = false;
};

}  // namespace aeroact::bench
