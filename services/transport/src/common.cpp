// Pieces of the transport that do not depend on a vendor: names, options, CDR framing, QoS text.
#include <cxxabi.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "aeroact/config/config.hpp"
#include "aeroact/transport/cdr.hpp"
#include "aeroact/transport/options.hpp"
#include "aeroact/transport/qos.hpp"

extern char** environ;

namespace aeroact::transport {

std::string Qos::describe() const {
  std::ostringstream s;
  s << (reliability == Reliability::Reliable ? "reliable" : "best-effort") << ", "
    << (durability == Durability::TransientLocal ? "transient-local" : "volatile") << ", keep-last " << depth;
  return s.str();
}

std::string qos_policy_name(uint32_t id) {
  // DDS 1.4, 2.2.3 "Supported QoS": the ids both vendors report.
  switch (id) {
    case 1:
      return "USER_DATA";
    case 2:
      return "DURABILITY";
    case 3:
      return "PRESENTATION";
    case 4:
      return "DEADLINE";
    case 5:
      return "LATENCY_BUDGET";
    case 6:
      return "OWNERSHIP";
    case 7:
      return "OWNERSHIP_STRENGTH";
    case 8:
      return "LIVELINESS";
    case 9:
      return "TIME_BASED_FILTER";
    case 10:
      return "PARTITION";
    case 11:
      return "RELIABILITY";
    case 12:
      return "DESTINATION_ORDER";
    case 13:
      return "HISTORY";
    case 14:
      return "RESOURCE_LIMITS";
    case 23:
      return "DATA_REPRESENTATION";
    case 24:
      return "TYPE_CONSISTENCY_ENFORCEMENT";
    default:
      return "policy " + std::to_string(id);
  }
}

std::string to_string(Implementation impl) {
  return impl == Implementation::FastDds ? "fastdds" : "cyclonedds";
}

bool parse_implementation(const std::string& text, Implementation& out) {
  if (text == "fastdds" || text == "rmw_fastrtps_cpp") {
    out = Implementation::FastDds;
  } else if (text == "cyclonedds" || text == "rmw_cyclonedds_cpp") {
    out = Implementation::CycloneDds;
  } else {
    return false;
  }
  return true;
}

std::map<std::string, std::string> remaps_from_config(const config::Config& cfg) {
  std::map<std::string, std::string> out;
  for (const auto& e : cfg.get<std::vector<std::string>>("transport.remap")) {
    const auto at = e.find(":=");
    const std::string from = at == std::string::npos ? "" : e.substr(0, at);
    const std::string to = at == std::string::npos ? "" : e.substr(at + 2);
    if (from.empty() || to.empty()) throw TransportError("config key 'transport.remap': '" + e + "' is not from:=to");
    if (!out.emplace(from, to).second)
      throw TransportError("config key 'transport.remap': '" + from + "' is remapped twice");
  }
  return out;
}

const std::string& remapped(const std::map<std::string, std::string>& remaps, const std::string& name) {
  auto it = remaps.find(name);
  return it == remaps.end() ? name : it->second;
}

std::map<std::string, std::string> process_environment() {
  std::map<std::string, std::string> env;
  for (char** e = environ; e && *e; ++e) {
    std::string entry(*e);
    auto eq = entry.find('=');
    if (eq != std::string::npos) env[entry.substr(0, eq)] = entry.substr(eq + 1);
  }
  return env;
}

NodeOptions NodeOptions::from_config(const config::Config& cfg, const std::string& name,
                                     const std::map<std::string, std::string>& env) {
  NodeOptions o;
  o.name = name;
  o.ns = cfg.get<std::string>("transport.namespace");
  const double vehicle_id = cfg.get<double>("transport.vehicle_id");
  if (!(vehicle_id >= 0) || vehicle_id > 0xffffffffu ||
      vehicle_id != static_cast<double>(static_cast<int64_t>(vehicle_id)))
    throw TransportError("config key 'transport.vehicle_id': must be an integer 0..4294967295");
  o.vehicle_id = static_cast<uint32_t>(vehicle_id);
  o.use_sim_time = cfg.get<bool>("transport.use_sim_time");
  o.clock_offset_s = cfg.get<double>("transport.inject_clock_offset_s");
  if (!std::isfinite(o.clock_offset_s) || std::abs(o.clock_offset_s) > 86400)
    throw TransportError("config key 'transport.inject_clock_offset_s': must be a finite number of seconds");
  if (o.use_sim_time && o.clock_offset_s != 0)
    throw TransportError("config key 'transport.inject_clock_offset_s': only with system time (use_sim_time is on)");
  o.remaps = remaps_from_config(cfg);
  std::string impl = cfg.get<std::string>("transport.implementation");
  std::string impl_origin = "config key transport.implementation";
  if (auto it = env.find("AEROACT_DDS_IMPLEMENTATION"); it != env.end() && !it->second.empty()) {
    impl = it->second;
    impl_origin = "AEROACT_DDS_IMPLEMENTATION";
  }
  if (!parse_implementation(impl, o.implementation)) {
    throw TransportError(impl_origin + ": unknown DDS implementation '" + impl + "' (expected fastdds or cyclonedds)");
  }
  long domain = cfg.get<long>("transport.domain_id");
  if (auto it = env.find("ROS_DOMAIN_ID"); it != env.end() && !it->second.empty()) {
    char* end = nullptr;
    domain = std::strtol(it->second.c_str(), &end, 10);
    if (*end != '\0') throw TransportError("ROS_DOMAIN_ID: '" + it->second + "' is not a number");
  }
  if (domain < 0 || domain > 232) throw TransportError("domain id " + std::to_string(domain) + " is outside 0..232");
  o.domain_id = static_cast<uint32_t>(domain);
  const std::string network = cfg.get<std::string>("transport.network");
  if (network == "default")
    o.network = NetworkMode::Default;
  else if (network == "loopback")
    o.network = NetworkMode::Loopback;
  else if (network == "unicast")
    o.network = NetworkMode::Unicast;
  else
    throw TransportError("config key transport.network: '" + network + "' is not default, loopback or unicast");
  o.interface_address = cfg.get<std::string>("transport.interface");
  o.peers = cfg.get<std::vector<std::string>>("transport.peers");
  o.max_participants_per_host = cfg.get<uint32_t>("transport.max_participants_per_host");
  o.heartbeat_period_s = cfg.get<double>("transport.heartbeat_period_s");
  o.security.keystore = cfg.get<std::string>("transport.security.keystore");
  o.security.enclave = cfg.get<std::string>("transport.security.enclave");
  if (auto it = env.find("ROS_SECURITY_KEYSTORE"); it != env.end() && !it->second.empty())
    o.security.keystore = it->second;
  if (auto it = env.find("ROS_SECURITY_ENCLAVE_OVERRIDE"); it != env.end() && !it->second.empty())
    o.security.enclave = it->second;
  o.validate();
  return o;
}

std::string SecurityOptions::enclave_dir(const std::string& node_name) const {
  std::string e = enclave.empty() ? node_name : enclave;
  while (!e.empty() && e.front() == '/') e.erase(e.begin());  // SROS2 writes enclaves as /name
  return keystore + "/enclaves/" + e;
}

const std::vector<std::string>& SecurityOptions::enclave_files() {
  static const std::vector<std::string> files = {"identity_ca.cert.pem",    "cert.pem",       "key.pem",
                                                 "permissions_ca.cert.pem", "governance.p7s", "permissions.p7s"};
  return files;
}

void NodeOptions::validate() const {
  if (domain_id > 232) throw TransportError("domain id " + std::to_string(domain_id) + " is outside 0..232");
  if (network == NetworkMode::Unicast && peers.empty()) {
    throw TransportError("network 'unicast' needs at least one peer (transport.peers)");
  }
  if (max_participants_per_host == 0 || max_participants_per_host > 120) {
    throw TransportError("transport.max_participants_per_host must be in 1..120");
  }
  if (!(heartbeat_period_s > 0.0) || heartbeat_period_s > 10.0) {
    throw TransportError("transport.heartbeat_period_s must be in (0, 10]");
  }
  if (!ns.empty() && (ns.front() == '/' || ns.back() == '/')) {
    throw TransportError("namespace '" + ns + "' must not start or end with '/'");
  }
  if (security.enabled()) {
    if (implementation == Implementation::CycloneDds)
      throw TransportError(
          "DDS Security (transport.security.keystore / ROS_SECURITY_KEYSTORE) needs Fast DDS: "
          "Debian's Cyclone DDS has no security plugins; run this process with --implementation "
          "fastdds");
    const std::string dir = security.enclave_dir(name);
    for (const auto& f : SecurityOptions::enclave_files())
      if (access((dir + "/" + f).c_str(), R_OK) != 0)
        throw TransportError("DDS Security: " + dir + "/" + f + " is missing or unreadable (enclave '" +
                             (security.enclave.empty() ? name : security.enclave) +
                             "'; make one with deploy/security/make_keystore.sh)");
  }
}

std::string dds_topic_name(const std::string& ns, const std::string& topic) {
  if (topic.empty()) throw TransportError("empty topic name");
  if (topic.front() == '/') return "rt" + topic;
  return ns.empty() ? "rt/" + topic : "rt/" + ns + "/" + topic;
}

std::string check_encapsulation(std::span<const uint8_t> cdr) {
  if (cdr.size() < kEncapsulationSize) {
    return "payload of " + std::to_string(cdr.size()) + " bytes is shorter than the encapsulation header";
  }
  if (cdr[0] != 0x00 || cdr[1] > 0x01) {
    char text[64];
    std::snprintf(text, sizeof text, "encapsulation 0x%02x%02x is not plain CDR (XCDR1)", cdr[0], cdr[1]);
    return text;
  }
  return {};
}

void finish_payload(Bytes& cdr) {
  const size_t padding = (4 - cdr.size() % 4) % 4;
  cdr.resize(cdr.size() + padding, 0);
  cdr[3] = static_cast<uint8_t>((cdr[3] & ~0x3u) | padding);
}

std::string demangled_type_name(const char* mangled) {
  int status = 0;
  char* text = abi::__cxa_demangle(mangled, nullptr, nullptr, &status);
  std::string name = status == 0 && text ? text : mangled;
  std::free(text);
  return name;
}

}  // namespace aeroact::transport
