#pragma once
// Exchanges every message type between two processes (or nodes): the prober publishes seeded
// random samples of each type on exchange/in/<type>, the echoer sends each back on
// exchange/out/<type>, and the prober checks that what returns equals what it sent.
// Used by the README's demo (aeroact-dds-demo) and by the interop tests.
#include <atomic>
#include <chrono>
#include <string>
#include <vector>

#include "aeroact/transport/node.hpp"

namespace aeroact::dds_demo {

struct TypeResult {
  std::string type;  // DDS type name
  int sent = 0;
  int echoed = 0;        // came back equal
  int mismatched = 0;    // came back different
  size_t max_bytes = 0;  // largest CDR payload sent
  double max_round_trip_ms = 0;
  bool ok() const { return sent > 0 && echoed == sent && mismatched == 0; }
};

struct ProbeOptions {
  int samples_per_type = 3;
  bool include_large_image = true;  // one 640x480 rgb8 Image (fragmented on the wire)
  std::chrono::milliseconds match_timeout{10000};
  std::chrono::milliseconds reply_timeout{5000};
  uint64_t seed = 1;
};

// "geometry_msgs::msg::dds_::PoseStamped_" -> "geometry_msgs_PoseStamped" (a valid ROS name).
std::string topic_suffix(const std::string& dds_type_name);

// Echoes every type until `stop` becomes true. Returns the number of samples echoed.
uint64_t run_echo(transport::Node& node, const std::atomic<bool>& stop);

std::vector<TypeResult> run_probe(transport::Node& node, const ProbeOptions& options);

// A table of results, one line per type.
std::string format_results(const std::vector<TypeResult>& results);

}  // namespace aeroact::dds_demo
