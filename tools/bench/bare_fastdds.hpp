#pragma once
// The bare Fast DDS reference for aeroact-bench-transport: the same ping-pong loop written
// against Fast DDS's own API (a hand-written TopicDataType of one sequence number and an octet
// payload, listener callbacks, the same QoS and transports as our backend's loopback or
// 127.0.0.1-unicast mode), with none of our layer (no typed messages, no CDR codec, no copies
// into and out of byte vectors). Ours over it is what our layer costs.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace aeroact::bench {

struct BareOptions {
  uint32_t domain = 77;
  size_t payload_bytes = 1024;
  bool shared_memory = true;  // false: UDP on 127.0.0.1 only
};

// The pong side: echoes every ping until SIGTERM (`stop` set). Returns an exit code.
int bare_fastdds_pong(const BareOptions& o, const std::atomic<bool>& stop);

// Starts `self --bare-pong ...` and measures `count` round trips (us), after a warm-up. Empty
// when it did not finish.
std::vector<double> bare_fastdds_ping(const BareOptions& o, size_t count, const std::string& self);

}  // namespace aeroact::bench
