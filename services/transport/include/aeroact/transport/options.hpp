#pragma once
// How a node joins DDS: which vendor, which domain, which network. Read from the `transport`
// section of the configuration (deploy/config/defaults.yaml documents each key) with the
// environment overrides ROS 2 users expect.
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace aeroact::config {
class Config;
}

namespace aeroact::transport {

enum class Implementation { FastDds, CycloneDds };
enum class NetworkMode { Default, Loopback, Unicast };

std::string to_string(Implementation impl);
// Accepts fastdds | cyclonedds and the ROS 2 names rmw_fastrtps_cpp | rmw_cyclonedds_cpp.
bool parse_implementation(const std::string& text, Implementation& out);

class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct NodeOptions {
  std::string name = "node";  // shown in logs and (as participant name) in DDS tools
  std::string ns;             // ROS namespace: relative topics become rt/<ns>/<topic>
  Implementation implementation = Implementation::FastDds;
  uint32_t domain_id = 0;
  NetworkMode network = NetworkMode::Default;
  std::string interface_address;   // NetworkMode::Unicast only
  std::vector<std::string> peers;  // NetworkMode::Unicast only
  uint32_t max_participants_per_host = 32;
  double heartbeat_period_s = 0.1;

  // From config, then AEROACT_DDS_IMPLEMENTATION and ROS_DOMAIN_ID from `env` (pass environ()).
  static NodeOptions from_config(const config::Config& cfg, const std::string& name,
                                 const std::map<std::string, std::string>& env);
  void validate() const;  // throws TransportError naming the bad field
};

// The process environment as a map (for from_config).
std::map<std::string, std::string> process_environment();

// ROS 2 naming: "odom" in namespace "drone0" -> "rt/drone0/odom"; "/clock" -> "rt/clock".
std::string dds_topic_name(const std::string& ns, const std::string& topic);

}  // namespace aeroact::transport
