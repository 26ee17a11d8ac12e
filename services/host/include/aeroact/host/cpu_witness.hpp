#pragma once
// A witness of freezes that stop part of the host. One thread pinned to each CPU this process
// may run on wakes every `period` and notes when it ran. A CPU whose witness has not run for
// much longer than that ran nothing of ours meanwhile: the hypervisor stopped that virtual CPU
// (a shared CI or SITL VM; the CI saw a tracker frozen 0.114 s while the safety monitor, on the
// other CPU, went on), or a real-time task hogs it. Whatever process was on that CPU was frozen
// with it, while the rest of the host went on and can tell from here.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

namespace aeroact::host {

// The CPUs this process may run on (its affinity mask), ascending; empty if it cannot be read.
std::vector<int> allowed_cpus();

class CpuWitness {
 public:
  using Clock = std::chrono::steady_clock;
  // Starts one thread per CPU in this process's affinity mask (each named "cpu-witness-N").
  // A CPU its thread cannot be pinned to is not watched.
  explicit CpuWitness(std::chrono::milliseconds period = std::chrono::milliseconds(5));
  ~CpuWitness();  // stops and joins the threads (within one period)
  CpuWitness(const CpuWitness&) = delete;
  CpuWitness& operator=(const CpuWitness&) = delete;

  struct Silence {
    int cpu = -1;        // -1: no CPU watched
    double seconds = 0;  // since its witness last ran
  };
  // The watched CPU whose witness ran longest ago, and how long ago that was at `now`.
  Silence longest_silence(Clock::time_point now = Clock::now()) const;
  const std::vector<int>& cpus() const { return cpus_; }  // the watched ones

 private:
  struct Watch {
    int cpu = 0;
    std::atomic<int64_t> last_ns{0};  // steady clock
    std::thread thread;
  };
  std::vector<std::unique_ptr<Watch>> watches_;
  std::vector<int> cpus_;
  std::atomic<bool> stop_{false};
};

}  // namespace aeroact::host
