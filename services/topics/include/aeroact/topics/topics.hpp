#pragma once
// The stack's topics, declared once in topics.def: a typed constant per topic for the nodes
//   auto pub = node.create_publisher(topics::kState);
//   auto sub = node.create_subscription(topics::kImu, on_imu);
// and the catalog of them all (the recorder, aeroact-record --list, the remap check). Only the
// message types are forward-declared here: a node includes the message headers it uses.
#include <map>
#include <string>
#include <vector>

#include "aeroact/transport/topic.hpp"

#define AEROACT_TOPIC(constant, name, package, type, qos, depth, publisher) \
  namespace package::msg::dds_ {                                            \
  class type##_;                                                            \
  }
#include "aeroact/topics/topics.def"
#undef AEROACT_TOPIC

namespace aeroact::topics {

#define AEROACT_TOPIC(constant, name, package, type, qos, depth, publisher) \
  inline const transport::Topic<package::msg::dds_::type##_> constant{name, transport::Qos::qos(depth), {}};
#include "aeroact/topics/topics.def"
#undef AEROACT_TOPIC

struct TopicInfo {
  std::string constant;  // "kState"
  std::string name;      // "estimator/state"
  std::string type;      // DDS type name: "aeroact_msgs::msg::dds_::StateSnapshot_"
  std::string qos;       // sensor | control | latched (the profile; its depth is the constant's)
  std::string publisher;
};

// Every topic, in the table's order.
const std::vector<TopicInfo>& all();
const TopicInfo* find(const std::string& name);  // by name

// Throws std::invalid_argument naming a transport.remap entry that renames a topic the table
// does not have (a typo would otherwise leave the topic unrenamed, silently).
void check_remaps(const std::map<std::string, std::string>& remaps);

}  // namespace aeroact::topics
