#pragma once
// cpu_set_t to and from CPU numbers (private to aeroact_host).
#include <sched.h>

#include <vector>

namespace aeroact::host::detail {

inline cpu_set_t mask_of(const std::vector<int>& cpus) {
  cpu_set_t m;
  CPU_ZERO(&m);
  for (const int c : cpus) CPU_SET(c, &m);
  return m;
}

inline std::vector<int> cpus_in(const cpu_set_t& m) {
  std::vector<int> cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &m)) cpus.push_back(c);
  return cpus;
}

}  // namespace aeroact::host::detail
