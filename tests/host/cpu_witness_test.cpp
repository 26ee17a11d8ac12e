// The CPU witness against a real partial freeze: a SCHED_FIFO thread spinning on one CPU runs
// nothing else there for 0.15 s (aeroact::host::starve_cpu), as a hypervisor that stopped that
// virtual CPU would, while this test samples the witness from another CPU.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <future>
#include <iostream>
#include <thread>

#include "aeroact/host/cpu_starve.hpp"
#include "aeroact/host/cpu_witness.hpp"

namespace {

using namespace aeroact;
using namespace std::chrono_literals;

TEST(CpuWitness, WatchesEveryCpuOfTheProcessAndSeesNoneSilentWhenIdle) {
  host::CpuWitness witness(5ms);
  cpu_set_t mine;
  ASSERT_EQ(sched_getaffinity(0, sizeof(mine), &mine), 0);
  EXPECT_EQ(static_cast<int>(witness.cpus().size()), CPU_COUNT(&mine));
  std::this_thread::sleep_for(50ms);
  const auto s = witness.longest_silence();
  EXPECT_GE(s.cpu, 0);
  EXPECT_LT(s.seconds, 0.05) << "cpu " << s.cpu;  // each ran within its last 5 ms period, give or take
}

TEST(CpuWitness, ACpuStarvedByARealTimeSpinIsSilentAsLongAndTheOthersAreNot) {
  if (std::thread::hardware_concurrency() < 2) GTEST_SKIP() << "needs two CPUs";
  host::CpuWitness witness(5ms);
  ASSERT_GE(witness.cpus().size(), 2u);
  const int starved = witness.cpus().back(), sampler = witness.cpus().front();
  // Sample from the other CPU (the witness of the starved one cannot tell while it is starved).
  cpu_set_t old, one;
  pthread_getaffinity_np(pthread_self(), sizeof(old), &old);
  CPU_ZERO(&one);
  CPU_SET(sampler, &one);
  ASSERT_EQ(pthread_setaffinity_np(pthread_self(), sizeof(one), &one), 0);
  auto hog = std::async(std::launch::async, [&] { return host::starve_cpu(starved, 150ms); });
  double longest = 0, other = 0;
  const auto end = std::chrono::steady_clock::now() + 250ms;
  while (std::chrono::steady_clock::now() < end) {
    const auto s = witness.longest_silence();
    if (s.cpu == starved) longest = std::max(longest, s.seconds);
    if (s.cpu != starved) other = std::max(other, s.seconds);
    std::this_thread::sleep_for(2ms);
  }
  const std::string error = hog.get();
  pthread_setaffinity_np(pthread_self(), sizeof(old), &old);
  if (!error.empty()) GTEST_SKIP() << "no real-time spin here: " << error;
  std::cout << "a 0.15 s spin on cpu " << starved << ": its witness silent " << longest << " s, the others at most "
            << other << " s\n";
  EXPECT_GT(longest, 0.12) << "the starved cpu " << starved << "'s witness ran within " << longest << " s";
  EXPECT_LT(longest, 0.25);
  EXPECT_LT(other, longest) << "another cpu looked silent longer";
  // Its witness runs again once the spin is over.
  std::this_thread::sleep_for(20ms);
  EXPECT_LT(witness.longest_silence().seconds, 0.05);
}

}  // namespace
