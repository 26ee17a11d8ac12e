#pragma once
// What the recorder, replay and the latency monitor know of the stack's messages:
//   - every message type by its DDS name, with its transport type support and IDL schema;
//   - the stack's topics (names from the configuration), each with its type and the QoS its
//     publisher uses, so a recording matches every publisher and a replay republishes alike.
#include <string>
#include <vector>

#include "aeroact/recording/mcap.hpp"
#include "aeroact/transport/cdr.hpp"
#include "aeroact/transport/qos.hpp"

namespace aeroact::config {
class Config;
}

namespace aeroact::recording {

struct MessageType {
  std::string name;  // e.g. "aeroact_msgs::msg::dds_::ActionChunk_"
  transport::TypeSupport support;
  std::string idl;  // self-contained IDL that defines it (schema encoding "omgidl")
};

const MessageType* find_type(const std::string& dds_name);  // nullptr if it is not one of ours
std::vector<std::string> type_names();

// "sensor" | "control" | "latched" <-> the transport's profiles (depth kept deep for recording).
transport::Qos qos_by_name(const std::string& name);  // throws std::invalid_argument naming it
std::string qos_name(const transport::Qos& qos);

struct CatalogTopic {
  std::string topic;      // as a node of the vehicle's namespace writes it (relative: "estimator/state")
  std::string type;       // DDS type name
  std::string qos;        // sensor | control | latched
  std::string constant;   // its constant in the topic table (topics::kState)
  std::string publisher;  // who publishes it
};

// The stack's topics of one vehicle (the table of services/topics, with transport.remap).
std::vector<CatalogTopic> stack_topics(const config::Config& cfg);

// What the recorder notes on each channel: its DDS type and QoS profile name.
inline constexpr const char* kTypeKey = "dds_type";
inline constexpr const char* kQosKey = "qos";
// A channel's DDS type: the recorder's note, else its schema's name ("" without either).
std::string channel_type(const McapFile& file, const McapChannel& channel);
// A channel's QoS profile name: the recorder's note, else `fallback`.
std::string channel_qos(const McapChannel& channel, const std::string& fallback);

}  // namespace aeroact::recording
