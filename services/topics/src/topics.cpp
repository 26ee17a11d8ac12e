#include "aeroact/topics/topics.hpp"

#include <stdexcept>

namespace aeroact::topics {

const std::vector<TopicInfo>& all() {
  static const std::vector<TopicInfo> table{
#define AEROACT_TOPIC(constant, name, package, type, qos, depth, publisher) \
  {#constant, name, #package "::msg::dds_::" #type "_", #qos, publisher},
#include "aeroact/topics/topics.def"
#undef AEROACT_TOPIC
  };
  return table;
}

const TopicInfo* find(const std::string& name) {
  for (const auto& t : all())
    if (t.name == name) return &t;
  return nullptr;
}

void check_remaps(const std::map<std::string, std::string>& remaps) {
  for (const auto& [from, to] : remaps)
    if (!find(from))
      throw std::invalid_argument("config key 'transport.remap': '" + from + ":=" + to + "' renames '" + from +
                                  "', which is not a topic of the stack (aeroact-record --list)");
}

}  // namespace aeroact::topics
