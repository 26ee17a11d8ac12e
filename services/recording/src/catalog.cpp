#include "aeroact/recording/catalog.hpp"

#include <map>
#include <stdexcept>
#include <tuple>

#include "aeroact/config/config.hpp"
#include "aeroact/msg/all.hpp"
#include "aeroact/msg/schemas.hpp"
#include "aeroact/topics/topics.hpp"
#include "aeroact/transport/options.hpp"

namespace aeroact::recording {
namespace {

template <class... T>
std::map<std::string, MessageType> make_registry(std::tuple<T...>*) {
  std::map<std::string, std::string> idl;
  for (const auto& s : msg::idl_schemas()) idl[s.type] = s.idl;
  std::map<std::string, MessageType> out;
  (
      [&] {
        const auto& support = transport::type_support<T>();
        out[support.name] = MessageType{support.name, support, idl.at(support.name)};
      }(),
      ...);
  return out;
}

const std::map<std::string, MessageType>& registry() {
  static const auto r = make_registry(static_cast<msg::AllMessageTypes*>(nullptr));
  return r;
}

}  // namespace

const MessageType* find_type(const std::string& dds_name) {
  auto it = registry().find(dds_name);
  return it == registry().end() ? nullptr : &it->second;
}

std::vector<std::string> type_names() {
  std::vector<std::string> out;
  for (const auto& [name, _] : registry()) out.push_back(name);
  return out;
}

transport::Qos qos_by_name(const std::string& name) {
  // Deeper than the publishers' histories: a recorder must not lose a burst while it writes.
  if (name == "sensor") return transport::Qos::sensor(50);
  if (name == "control") return transport::Qos::control(100);
  if (name == "latched") return transport::Qos::latched(1);
  throw std::invalid_argument("unknown QoS profile '" + name + "' (sensor | control | latched)");
}

std::string qos_name(const transport::Qos& qos) {
  if (qos.durability == transport::Durability::TransientLocal) return "latched";
  return qos.reliability == transport::Reliability::Reliable ? "control" : "sensor";
}

std::vector<CatalogTopic> stack_topics(const config::Config& cfg) {
  // The table (services/topics), under this configuration's remaps.
  const auto remaps = transport::remaps_from_config(cfg);
  std::vector<CatalogTopic> out;
  for (const auto& t : topics::all())
    out.push_back({transport::remapped(remaps, t.name), t.type, t.qos, t.constant, t.publisher});
  return out;
}

std::string channel_type(const McapFile& file, const McapChannel& channel) {
  if (auto it = channel.metadata.find(kTypeKey); it != channel.metadata.end()) return it->second;
  if (auto it = file.schemas.find(channel.schema_id); it != file.schemas.end()) return it->second.name;
  return "";
}

std::string channel_qos(const McapChannel& channel, const std::string& fallback) {
  auto it = channel.metadata.find(kQosKey);
  return it != channel.metadata.end() ? it->second : fallback;
}

}  // namespace aeroact::recording
