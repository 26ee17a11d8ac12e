#include "aeroact/recording/recorder.hpp"

#include <stdexcept>

#include "aeroact/time/time.hpp"

namespace aeroact::recording {

Recorder::Recorder(transport::Node& node, McapWriter& writer, const std::vector<CatalogTopic>& topics)
    : writer_(writer) {
  std::map<std::string, uint16_t> schema_ids;
  std::lock_guard lock(mutex_);
  for (const auto& t : topics) {
    const MessageType* type = find_type(t.type);
    if (!type) throw std::invalid_argument("topic " + t.topic + ": '" + t.type + "' is not a message type of ours");
    const auto qos = qos_by_name(t.qos);
    auto [it, fresh] = schema_ids.try_emplace(type->name, 0);
    if (fresh) it->second = writer_.add_schema(type->name, "omgidl", type->idl);
    const std::string dds_topic = transport::dds_topic_name(node.options().ns, t.topic);
    const std::string ros_topic = dds_topic.substr(2);  // "rt/drone0/x" -> "/drone0/x"
    auto ch = std::make_unique<Channel>();
    ch->id = writer_.add_channel(ros_topic, it->second, "cdr", {{kTypeKey, type->name}, {kQosKey, t.qos}});
    ch->counts.topic = ros_topic;
    Channel* raw = ch.get();
    channels_.push_back(std::move(ch));
    // "/x" stays absolute, "x" is put under the node's namespace by the transport.
    raw->sub = node.create_raw_subscription(t.topic, type->support, qos,
                                            [this, raw](const transport::RawSample& s) { on_sample(*raw, s); });
  }
}

Recorder::~Recorder() {
  for (auto& ch : channels_) ch->sub.reset();
}

void Recorder::on_sample(Channel& ch, const transport::RawSample& sample) {
  const int64_t now = time::SystemClock().now_ns();
  std::lock_guard lock(mutex_);
  writer_.write(ch.id, ++ch.sequence, static_cast<uint64_t>(now),
                static_cast<uint64_t>(std::max<int64_t>(sample.info.source_timestamp_ns, 0)), sample.cdr);
  ++ch.counts.messages;
  ch.counts.bytes += sample.cdr.size();
  ++messages_;
}

std::vector<TopicCounts> Recorder::counts() const {
  std::lock_guard lock(mutex_);
  std::vector<TopicCounts> out;
  for (const auto& ch : channels_) out.push_back(ch->counts);
  return out;
}

CatalogTopic parse_topic_spec(const std::string& spec, const std::vector<CatalogTopic>& catalog) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos) {
    for (const auto& c : catalog)
      if (c.topic == spec || c.constant == spec) return c;
    throw std::invalid_argument("topic '" + spec +
                                "' is not one of the stack's (aeroact-record --list); give its type as topic:Type");
  }
  CatalogTopic t;
  t.topic = spec.substr(0, colon);
  t.qos = "sensor";  // hears every publisher
  std::string rest = spec.substr(colon + 1);
  // Type names are scoped ("a::msg::dds_::T_"): only a last single colon starts the QoS.
  if (const auto q = rest.rfind(':'); q != std::string::npos && q > 0 && rest[q - 1] != ':') {
    t.qos = rest.substr(q + 1);
    rest = rest.substr(0, q);
    qos_by_name(t.qos);  // throws naming it
  }
  t.type = rest;
  if (t.topic.empty() || !find_type(t.type))
    throw std::invalid_argument("'" + spec + "': expected topic:Type[:qos] with one of our types (e.g. " +
                                "aeroact_msgs::msg::dds_::ActionChunk_)");
  return t;
}

}  // namespace aeroact::recording
