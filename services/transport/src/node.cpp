#include "aeroact/transport/node.hpp"

#include "aeroact/log/log.hpp"
#include "aeroact/msg/rosgraph_msgs.hpp"

namespace aeroact::transport {

EndpointMonitor::EndpointMonitor(std::string node, std::string topic, std::string type, Qos qos, bool is_reader)
    : node_(std::move(node)), topic_(std::move(topic)), type_(std::move(type)), qos_(qos), is_reader_(is_reader) {}

EndpointEvents EndpointMonitor::events(std::function<void()> on_data) {
  EndpointEvents ev;
  ev.on_data = std::move(on_data);
  ev.on_matched = [this](int matched) {
    std::lock_guard lock(mutex_);
    status_.matched = matched;
  };
  ev.on_incompatible_qos = [this](const std::string& policy) {
    {
      std::lock_guard lock(mutex_);
      ++status_.incompatible_qos;
      status_.last_incompatible_policy = policy;
    }
    log::warn(node_, is_reader_ ? "subscription " : "publisher ", topic_, " (", qos_.describe(), "): a ",
              is_reader_ ? "publisher" : "subscription", " with incompatible QoS was found; policy ", policy,
              " differs, so they will not communicate");
  };
  return ev;
}

void EndpointMonitor::count_sample() {
  std::lock_guard lock(mutex_);
  ++status_.samples;
}

void EndpointMonitor::refuse(const std::string& reason) {
  uint64_t count;
  {
    std::lock_guard lock(mutex_);
    count = ++status_.malformed;
    status_.last_error = reason;
  }
  // The first few in full, then one line per 100 so a flood cannot drown the log.
  if (count <= 5 || count % 100 == 0) {
    log::error(node_, "refused a malformed sample on ", topic_, " (type ", type_, "): ", reason, " [", count,
               " refused so far]");
  }
}

EndpointStatus EndpointMonitor::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

Node::Node(NodeOptions options) : options_(std::move(options)) {
  options_.validate();
  backend_ = options_.implementation == Implementation::FastDds ? make_fastdds_backend(options_)
                                                                : make_cyclonedds_backend(options_);
  log::debug(options_.name, "joined DDS domain ", options_.domain_id, " with ", to_string(options_.implementation));
  if (!options_.use_sim_time) {
    clock_ = std::make_unique<time::SystemClock>(time::from_seconds(options_.clock_offset_s));
    return;
  }
  auto sim = std::make_unique<time::SimClock>();
  time::SimClock* clock = sim.get();
  clock_ = std::move(sim);
  clock_sub_ = create_subscription<rosgraph_msgs::msg::Clock>(
      "/clock", Qos::sensor(1),
      [clock](const rosgraph_msgs::msg::Clock& m, const SampleInfo&) { clock->set(time::to_ns(m.clock())); });
}

Node::~Node() {
  clock_sub_.reset();  // before the clock it sets and the participant it reads from
}

std::string Node::resolve(const std::string& name, const std::string& ns) const {
  const std::string& used = remapped(options_.remaps, name);
  if (ns.empty() || used.starts_with('/')) return used;
  return "/" + ns + "/" + used;
}

std::unique_ptr<EndpointMonitor> Node::make_monitor(const std::string& topic, const TypeSupport& type, const Qos& qos,
                                                    bool is_reader) const {
  return std::make_unique<EndpointMonitor>(options_.name, dds_topic_name(options_.ns, topic), type.name, qos,
                                           is_reader);
}

std::unique_ptr<RawPublisher> Node::create_raw_publisher(const std::string& topic, const TypeSupport& type,
                                                         const Qos& qos) {
  auto monitor = make_monitor(topic, type, qos, false);
  auto writer = backend_->create_writer(monitor->topic(), type, qos, monitor->events());
  return std::make_unique<RawPublisher>(std::move(monitor), std::move(writer));
}

std::unique_ptr<RawSubscription> Node::create_raw_subscription(const std::string& topic, const TypeSupport& type,
                                                               const Qos& qos, RawSubscription::Callback callback) {
  auto sub = std::make_unique<RawSubscription>(make_monitor(topic, type, qos, true), std::move(callback));
  RawSubscription* raw = sub.get();
  sub->attach(backend_->create_reader(raw->topic(), type, qos, raw->monitor().events([raw] { raw->on_data(); })));
  return sub;
}

}  // namespace aeroact::transport
