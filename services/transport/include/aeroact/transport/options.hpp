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

// DDS Security (OMG DDS Security 1.1 builtin plugins: PKI-DH authentication, signed governance
// and permissions, AES-GCM-GMAC), from a keystore laid out as SROS2 lays it out
// (deploy/security/make_keystore.sh): <keystore>/enclaves/<enclave>/ holds this identity's
// files. Fast DDS only: Debian's Cyclone DDS is built without the security plugins, so a
// secured participant on it is refused with a message saying so.
struct SecurityOptions {
  std::string keystore;  // empty: security off
  std::string enclave;   // the identity; empty: the node's name
  bool enabled() const { return !keystore.empty(); }
  std::string enclave_dir(const std::string& node_name) const;
  // The files of an enclave, in the order Fast DDS's properties take them.
  static const std::vector<std::string>& enclave_files();
};

struct NodeOptions {
  std::string name = "node";                  // shown in logs and (as participant name) in DDS tools
  std::string ns;                             // ROS namespace: relative topics become rt/<ns>/<topic>
  uint32_t vehicle_id = 0;                    // the vehicle this process serves (onboard) or is (sim)
  bool use_sim_time = false;                  // the node's clock is /clock (lockstep SITL), as in ROS 2
  double clock_offset_s = 0;                  // system time only: the node's clock reads this much ahead
  std::map<std::string, std::string> remaps;  // topic name -> the name this process uses (from:=to)
  Implementation implementation = Implementation::FastDds;
  uint32_t domain_id = 0;
  NetworkMode network = NetworkMode::Default;
  std::string interface_address;   // NetworkMode::Unicast only
  std::vector<std::string> peers;  // NetworkMode::Unicast only
  uint32_t max_participants_per_host = 32;
  double heartbeat_period_s = 0.1;
  SecurityOptions security;

  // From config, then AEROACT_DDS_IMPLEMENTATION, ROS_DOMAIN_ID, ROS_SECURITY_KEYSTORE and
  // ROS_SECURITY_ENCLAVE_OVERRIDE from `env` (pass process_environment()).
  static NodeOptions from_config(const config::Config& cfg, const std::string& name,
                                 const std::map<std::string, std::string>& env);
  void validate() const;  // throws TransportError naming the bad field
};

// The process environment as a map (for from_config).
std::map<std::string, std::string> process_environment();

// transport.remap ("from:=to" entries) as a map; throws TransportError naming a bad entry.
std::map<std::string, std::string> remaps_from_config(const config::Config& cfg);
// `name` as `remaps` rename it (itself when none does).
const std::string& remapped(const std::map<std::string, std::string>& remaps, const std::string& name);

// ROS 2 naming: "odom" in namespace "drone0" -> "rt/drone0/odom"; "/clock" -> "rt/clock".
std::string dds_topic_name(const std::string& ns, const std::string& topic);

}  // namespace aeroact::transport
