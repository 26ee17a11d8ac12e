#include "aeroact/host/cpu_witness.hpp"

#include <pthread.h>
#include <sched.h>

#include <latch>
#include <string>

#include "cpu_sets.hpp"

namespace aeroact::host {
namespace {

int64_t steady_ns(CpuWitness::Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}

}  // namespace

std::vector<int> allowed_cpus() {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof(allowed), &allowed) != 0) return {};
  return detail::cpus_in(allowed);
}

CpuWitness::CpuWitness(std::chrono::milliseconds period) {
  const std::vector<int> wanted = allowed_cpus();
  std::vector<char> pinned(wanted.size(), 0);
  std::latch started(static_cast<std::ptrdiff_t>(wanted.size()));
  for (size_t i = 0; i < wanted.size(); ++i) {
    auto w = std::make_unique<Watch>();
    w->cpu = wanted[i];
    w->last_ns = steady_ns(Clock::now());
    Watch* watch = w.get();
    char* ok = &pinned[i];
    w->thread = std::thread([this, watch, ok, period, &started] {
      const cpu_set_t one = detail::mask_of({watch->cpu});
      *ok = pthread_setaffinity_np(pthread_self(), sizeof(one), &one) == 0;
      const std::string name = "cpu-witness-" + std::to_string(watch->cpu);
      pthread_setname_np(pthread_self(), name.substr(0, 15).c_str());
      const bool watching = *ok;
      started.count_down();  // `started` and `ok` are not touched after this
      if (!watching) return;
      while (!stop_.load(std::memory_order_relaxed)) {
        watch->last_ns.store(steady_ns(Clock::now()), std::memory_order_relaxed);
        std::this_thread::sleep_for(period);
      }
    });
    watches_.push_back(std::move(w));
  }
  started.wait();
  // Keep the threads that could be pinned (the others have returned already).
  std::vector<std::unique_ptr<Watch>> kept;
  for (size_t i = 0; i < watches_.size(); ++i) {
    if (pinned[i]) {
      cpus_.push_back(watches_[i]->cpu);
      kept.push_back(std::move(watches_[i]));
    } else {
      watches_[i]->thread.join();
    }
  }
  watches_ = std::move(kept);
}

CpuWitness::~CpuWitness() {
  stop_ = true;
  for (auto& w : watches_)
    if (w->thread.joinable()) w->thread.join();
}

CpuWitness::Silence CpuWitness::longest_silence(Clock::time_point now) const {
  Silence longest;
  const int64_t now_ns = steady_ns(now);
  for (const auto& w : watches_) {
    const double s = static_cast<double>(now_ns - w->last_ns.load(std::memory_order_relaxed)) * 1e-9;
    if (longest.cpu < 0 || s > longest.seconds) longest = {w->cpu, s};
  }
  return longest;
}

}  // namespace aeroact::host
