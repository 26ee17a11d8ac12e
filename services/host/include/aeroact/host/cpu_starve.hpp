#pragma once
// Fault injection (aeroact-faults, tests): part of the host frozen on purpose. A SCHED_FIFO
// thread spinning on one CPU runs nothing else there, as a hypervisor that stopped that virtual
// CPU would; processes pinned to it are frozen while the rest of the host goes on.
#include <sys/types.h>
#include <chrono>
#include <string>
#include <vector>

namespace aeroact::host {

// Spins on `cpu` at real-time priority for `length`, then returns; empty when it did, else why
// not (needs CAP_SYS_NICE, root here, and a real-time budget for this process's cgroup).
std::string starve_cpu(int cpu, std::chrono::nanoseconds length);

// Sets the CPU affinity of every thread of process `pid` to `cpus`, except threads whose name
// starts with `skip_prefix` (empty: none skipped). Returns the old mask of each thread changed
// (restore with restore_affinity) and sets `error` on a failure.
struct ThreadAffinity {
  pid_t tid = 0;
  std::vector<int> cpus;
};
std::vector<ThreadAffinity> pin_threads(pid_t pid, const std::vector<int>& cpus, const std::string& skip_prefix,
                                        std::string* error);
void restore_affinity(const std::vector<ThreadAffinity>& saved);

}  // namespace aeroact::host
