#include "aeroact/host/cpu_starve.hpp"

#include <pthread.h>
#include <sched.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "cpu_sets.hpp"

namespace aeroact::host {

using detail::mask_of;

std::string starve_cpu(int cpu, std::chrono::nanoseconds length) {
  std::string error;
  std::thread hog([&] {
    const cpu_set_t one = mask_of({cpu});
    if (int e = pthread_setaffinity_np(pthread_self(), sizeof(one), &one); e != 0) {
      error = "cannot pin to cpu " + std::to_string(cpu) + ": " + std::strerror(e);
      return;
    }
    sched_param p{};
    p.sched_priority = 1;  // above every normal thread; below the kernel's own real-time ones
    if (int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p); e != 0) {
      error = std::string("cannot run SCHED_FIFO: ") + std::strerror(e);
      return;
    }
    const auto end = std::chrono::steady_clock::now() + length;
    while (std::chrono::steady_clock::now() < end) {
    }
  });
  hog.join();
  return error;
}

std::vector<ThreadAffinity> pin_threads(pid_t pid, const std::vector<int>& cpus, const std::string& skip_prefix,
                                        std::string* error) {
  std::vector<ThreadAffinity> saved;
  const cpu_set_t want = mask_of(cpus);
  std::error_code ec;
  const std::filesystem::path tasks = "/proc/" + std::to_string(pid) + "/task";
  for (const auto& entry : std::filesystem::directory_iterator(tasks, ec)) {
    const pid_t tid = static_cast<pid_t>(std::stol(entry.path().filename().string()));
    std::string name;
    std::getline(std::ifstream(entry.path() / "comm"), name);
    if (!skip_prefix.empty() && name.rfind(skip_prefix, 0) == 0) continue;
    cpu_set_t old;
    CPU_ZERO(&old);
    if (sched_getaffinity(tid, sizeof(old), &old) != 0) continue;  // the thread has ended
    if (sched_setaffinity(tid, sizeof(want), &want) != 0) {
      if (errno == ESRCH) continue;
      if (error) *error = "cannot pin thread " + std::to_string(tid) + ": " + std::strerror(errno);
      continue;
    }
    saved.push_back({tid, detail::cpus_in(old)});
  }
  if (ec && error) *error = "cannot list the threads of pid " + std::to_string(pid) + ": " + ec.message();
  return saved;
}

void restore_affinity(const std::vector<ThreadAffinity>& saved) {
  for (const auto& a : saved) {
    const cpu_set_t m = mask_of(a.cpus);
    sched_setaffinity(a.tid, sizeof(m), &m);  // a thread that has ended since: nothing to restore
  }
}

}  // namespace aeroact::host
