#include "aeroact/recording/catalog.hpp"

#include <map>
#include <stdexcept>
#include <tuple>

#include "aeroact/config/config.hpp"
#include "aeroact/msg/all.hpp"
#include "aeroact/msg/schemas.hpp"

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
  const std::string A = "aeroact_msgs::msg::dds_::";
  // config key, type, QoS of its publisher (the sources: sim, estimator, safety, tracker,
  // inference, clocksync nodes; tests/recording checks each key and type exists).
  const std::vector<std::tuple<std::string, std::string, std::string>> entries{
      {"sim.topics.mocap", "geometry_msgs::msg::dds_::PoseStamped_", "sensor"},
      {"sim.topics.imu", "sensor_msgs::msg::dds_::Imu_", "sensor"},
      {"sim.topics.ground_truth", "nav_msgs::msg::dds_::Odometry_", "control"},
      {"sim.topics.camera", "sensor_msgs::msg::dds_::CompressedImage_", "sensor"},
      {"sim.topics.camera_info", "sensor_msgs::msg::dds_::CameraInfo_", "latched"},
      {"sim.topics.status", A + "SimStatus_", "control"},
      {"sim.topics.instruction", A + "Instruction_", "latched"},
      {"estimator.topics.odometry", "nav_msgs::msg::dds_::Odometry_", "control"},
      {"estimator.topics.state", A + "StateSnapshot_", "control"},
      {"estimator.topics.status", A + "EstimatorStatus_", "control"},
      {"safety.topics.operator_command", A + "OperatorCommand_", "control"},
      {"safety.topics.operator_ack", A + "OperatorAck_", "control"},
      {"safety.topics.flight_mode", A + "FlightMode_", "latched"},
      {"safety.topics.status", A + "SafetyStatus_", "control"},
      {"safety.topics.instruction", A + "Instruction_", "latched"},
      {"safety.topics.tracker_command", A + "ControlCommand_", "control"},
      {"safety.topics.tracker_status", A + "TrackerStatus_", "control"},
      {"safety.topics.offboard_heartbeat", A + "Heartbeat_", "control"},
      {"safety.topics.fc_command", A + "ControlCommand_", "control"},
      {"tracker.topics.chunk", A + "ActionChunk_", "control"},
      {"tracker.topics.reference", A + "TrajectoryReference_", "control"},
      {"tracker.topics.latency", A + "LatencyReport_", "control"},
      {"clocksync.topics.ping", A + "ClockSync_", "control"},
      {"clocksync.topics.pong", A + "ClockSync_", "control"},
      {"clocksync.topics.offset", A + "ClockOffset_", "latched"},
  };
  std::vector<CatalogTopic> out;
  for (const auto& [key, type, qos] : entries) {
    const auto name = cfg.get<std::string>(key);
    bool seen = false;  // sim and safety both name fc/command etc.: one entry per topic
    for (const auto& t : out) seen = seen || t.topic == name;
    if (!seen) out.push_back({name, type, qos, key});
  }
  out.push_back({"/clock", "rosgraph_msgs::msg::dds_::Clock_", "sensor", ""});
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
