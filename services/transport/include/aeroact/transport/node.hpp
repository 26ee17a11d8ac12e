#pragma once
// The typed DDS API every process uses:
//
//   aeroact::transport::Node node(options);
//   auto pub = node.create_publisher<nav_msgs::msg::Odometry>("odom", Qos::sensor());
//   auto sub = node.create_subscription<nav_msgs::msg::Odometry>("odom", Qos::sensor(),
//       [](const nav_msgs::msg::Odometry& msg, const SampleInfo&) { ... });
//
// Callbacks run on the DDS vendor's receive thread: keep them short and hand heavy work off.
// Without a callback, samples are taken with take() / wait_for().
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "aeroact/time/time.hpp"
#include "aeroact/transport/backend.hpp"
#include "aeroact/transport/cdr.hpp"
#include "aeroact/transport/options.hpp"
#include "aeroact/transport/qos.hpp"
#include "aeroact/transport/topic.hpp"

namespace aeroact::transport {

// Counters of one endpoint, for tests, health reporting and the latency monitor.
struct EndpointStatus {
  int matched = 0;
  uint64_t samples = 0;           // written (publisher) or delivered (subscription)
  uint64_t incompatible_qos = 0;  // QoS mismatch events seen
  std::string last_incompatible_policy;
  uint64_t malformed = 0;  // samples refused because they could not be decoded
  std::string last_error;
};

// Shared bookkeeping of publishers and subscriptions: status counters and the log lines that
// name the topic when something goes wrong.
class EndpointMonitor {
 public:
  EndpointMonitor(std::string node, std::string topic, std::string type, Qos qos, bool is_reader);
  EndpointEvents events(std::function<void()> on_data = {});
  void count_sample();
  void refuse(const std::string& reason);  // malformed sample: count and log, never throw
  EndpointStatus status() const;
  const std::string& topic() const { return topic_; }

 private:
  std::string node_, topic_, type_;
  Qos qos_;
  bool is_reader_;
  mutable std::mutex mutex_;
  EndpointStatus status_;
};

template <class T>
class Publisher {
 public:
  Publisher(std::unique_ptr<EndpointMonitor> monitor, std::unique_ptr<RawWriter> writer)
      : monitor_(std::move(monitor)), writer_(std::move(writer)) {}

  // False if the vendor refused the sample (logged). source_timestamp_ns: see RawWriter::write
  // (a process on simulation time stamps its samples with it, so receivers can time stages).
  bool publish(const T& msg, int64_t source_timestamp_ns = 0) {
    // Per thread and type, kept: the vendors copy the payload before write returns.
    thread_local Bytes cdr;
    serialize_into(msg, cdr);
    if (!writer_->write(cdr, source_timestamp_ns)) return false;
    monitor_->count_sample();
    return true;
  }
  EndpointStatus status() const {
    auto s = monitor_->status();
    s.matched = writer_->matched();
    return s;
  }
  const std::string& topic() const { return monitor_->topic(); }
  // Reliable: until every matched reader has what was written (a last word before exiting).
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) { return writer_->wait_for_acknowledgments(timeout); }

 private:
  std::unique_ptr<EndpointMonitor> monitor_;
  std::unique_ptr<RawWriter> writer_;
};

// Publishes payloads that are already CDR (replay, fault injection) under a given type name.
class RawPublisher {
 public:
  RawPublisher(std::unique_ptr<EndpointMonitor> monitor, std::unique_ptr<RawWriter> writer)
      : monitor_(std::move(monitor)), writer_(std::move(writer)) {}
  bool publish(std::span<const uint8_t> cdr, int64_t source_timestamp_ns = 0) {
    if (!writer_->write(cdr, source_timestamp_ns)) return false;
    monitor_->count_sample();
    return true;
  }
  int matched() const { return writer_->matched(); }
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) { return writer_->wait_for_acknowledgments(timeout); }

 private:
  std::unique_ptr<EndpointMonitor> monitor_;
  std::unique_ptr<RawWriter> writer_;
};

// A subscription's counters with its reader's match count. matched() is asked outside `mutex`:
// the vendor may hold its reader lock while it calls on_data() (which takes `mutex`), and
// matched() takes that same vendor lock. The reader is set once, by attach(), before any other
// thread can see the subscription.
inline EndpointStatus reader_status(const EndpointMonitor& monitor, const std::unique_ptr<RawReader>& reader_slot,
                                    std::recursive_mutex& mutex) {
  auto s = monitor.status();
  const RawReader* reader = nullptr;
  {
    std::lock_guard lock(mutex);
    reader = reader_slot.get();
  }
  s.matched = reader ? reader->matched() : 0;
  return s;
}

// Delivers payloads as they came off the wire, undecoded (the recorder). The callback runs on
// the vendor's receive thread.
class RawSubscription {
 public:
  using Callback = std::function<void(const RawSample&)>;
  RawSubscription(std::unique_ptr<EndpointMonitor> monitor, Callback callback)
      : monitor_(std::move(monitor)), callback_(std::move(callback)) {}
  ~RawSubscription() { reader_.reset(); }
  void attach(std::unique_ptr<RawReader> reader) {
    std::lock_guard lock(mutex_);
    reader_ = std::move(reader);
    drain();
  }
  void on_data() {
    std::lock_guard lock(mutex_);
    drain();
  }
  EndpointStatus status() const { return reader_status(*monitor_, reader_, mutex_); }
  const std::string& topic() const { return monitor_->topic(); }
  EndpointMonitor& monitor() { return *monitor_; }

 private:
  void drain() {
    if (!reader_) return;
    while (reader_->take(raw_)) {
      monitor_->count_sample();
      callback_(raw_);
    }
  }
  std::unique_ptr<EndpointMonitor> monitor_;
  Callback callback_;
  mutable std::recursive_mutex mutex_;
  std::unique_ptr<RawReader> reader_;
  RawSample raw_;
};

template <class T>
class Subscription {
 public:
  using Callback = std::function<void(const T&, const SampleInfo&)>;

  // The reader is attached after construction (it needs this object's event handlers).
  Subscription(std::unique_ptr<EndpointMonitor> monitor, Callback callback)
      : monitor_(std::move(monitor)), callback_(std::move(callback)) {}
  ~Subscription() { reader_.reset(); }  // stops callbacks before members go away

  void attach(std::unique_ptr<RawReader> reader) {
    std::lock_guard lock(take_mutex_);
    reader_ = std::move(reader);
    if (callback_) drain();
  }

  // The oldest pending sample, skipping (and reporting) any that cannot be decoded.
  std::optional<T> take(SampleInfo* info = nullptr) {
    std::lock_guard lock(take_mutex_);
    return take_locked(info);
  }

  // Waits until a sample can be taken or the timeout passes.
  std::optional<T> wait_for(std::chrono::nanoseconds timeout, SampleInfo* info = nullptr) {
    auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      if (auto msg = take(info)) return msg;
      std::unique_lock lock(signal_mutex_);
      if (!signal_cv_.wait_until(lock, deadline, [&] { return pending_; })) return std::nullopt;
      pending_ = false;
    }
  }

  EndpointStatus status() const { return reader_status(*monitor_, reader_, take_mutex_); }
  const std::string& topic() const { return monitor_->topic(); }

  // Vendor thread: new data. Delivers to the callback, or wakes wait_for().
  void on_data() {
    if (callback_) {
      std::lock_guard lock(take_mutex_);
      drain();
      return;
    }
    {
      std::lock_guard lock(signal_mutex_);
      pending_ = true;
    }
    signal_cv_.notify_all();
  }

  EndpointMonitor& monitor() { return *monitor_; }

 private:
  std::optional<T> take_locked(SampleInfo* info) {
    T msg;
    if (!take_into(msg, info)) return std::nullopt;
    return msg;
  }
  // Decodes the next good sample into `msg` (every field overwritten; its sequences' capacity
  // reused), skipping (and reporting) any that cannot be decoded.
  bool take_into(T& msg, SampleInfo* info) {
    if (!reader_) return false;
    while (reader_->take(raw_)) {
      if (auto error = deserialize(raw_.cdr, msg); !error.empty()) {
        monitor_->refuse(error);
        continue;
      }
      monitor_->count_sample();
      if (info) *info = raw_.info;
      return true;
    }
    return false;
  }
  // Callbacks get one message object, decoded into again and again (no allocation per sample
  // once its sequences have grown to size).
  void drain() {
    SampleInfo info;
    while (take_into(scratch_, &info)) callback_(scratch_, info);
  }

  std::unique_ptr<EndpointMonitor> monitor_;
  Callback callback_;
  mutable std::recursive_mutex take_mutex_;  // recursive: a callback may ask status()
  T scratch_;                                // the message the callback sees (drain)
  std::unique_ptr<RawReader> reader_;
  RawSample raw_;
  std::mutex signal_mutex_;
  std::condition_variable signal_cv_;
  bool pending_ = false;
};

class Node {
 public:
  explicit Node(NodeOptions options);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  template <class T>
  std::unique_ptr<Publisher<T>> create_publisher(const std::string& topic, const Qos& qos) {
    return create_publisher<T>(topic, qos, type_support<T>());
  }
  // With the DDS type named by `type` (type_support_as: a foreign type's per-release copy).
  template <class T>
  std::unique_ptr<Publisher<T>> create_publisher(const std::string& topic, const Qos& qos, const TypeSupport& type) {
    auto monitor = make_monitor(topic, type, qos, false);
    auto writer = backend_->create_writer(monitor->topic(), type, qos, monitor->events());
    return std::make_unique<Publisher<T>>(std::move(monitor), std::move(writer));
  }

  template <class T>
  std::unique_ptr<Subscription<T>> create_subscription(const std::string& topic, const Qos& qos,
                                                       typename Subscription<T>::Callback callback = {}) {
    return create_subscription<T>(topic, qos, type_support<T>(), std::move(callback));
  }
  template <class T>
  std::unique_ptr<Subscription<T>> create_subscription(const std::string& topic, const Qos& qos,
                                                       const TypeSupport& type,
                                                       typename Subscription<T>::Callback callback) {
    auto sub = std::make_unique<Subscription<T>>(make_monitor(topic, type, qos, true), std::move(callback));
    Subscription<T>* raw = sub.get();
    sub->attach(backend_->create_reader(raw->topic(), type, qos, raw->monitor().events([raw] { raw->on_data(); })));
    return sub;
  }

  // A topic of the table (aeroact/topics/topics.hpp): its remapped name, its type, the QoS its
  // publisher offers (a subscriber may keep its own depth, topic.with_depth(n), or listen best
  // effort, topic.best_effort()).
  template <class T>
  std::unique_ptr<Publisher<T>> create_publisher(const Topic<T>& topic) {
    return create_publisher<T>(resolve(topic.name, topic.ns), topic.qos);
  }
  template <class T>
  std::unique_ptr<Subscription<T>> create_subscription(const Topic<T>& topic,
                                                       typename Subscription<T>::Callback callback = {}) {
    return create_subscription<T>(resolve(topic.name, topic.ns), topic.qos, std::move(callback));
  }
  // A topic name as this process uses it: remapped (options.remaps), and in `ns` if given.
  std::string resolve(const std::string& name, const std::string& ns = "") const;

  // For payloads that are already CDR: `type` names the DDS type (e.g. from a recording).
  std::unique_ptr<RawPublisher> create_raw_publisher(const std::string& topic, const TypeSupport& type, const Qos& qos);
  std::unique_ptr<RawSubscription> create_raw_subscription(const std::string& topic, const TypeSupport& type,
                                                           const Qos& qos, RawSubscription::Callback callback);

  const NodeOptions& options() const { return options_; }
  Implementation implementation() const { return options_.implementation; }
  uint32_t vehicle_id() const { return options_.vehicle_id; }
  // The node's time: system time, or with options.use_sim_time the simulator's /clock, which
  // the node subscribes itself. Components take "now" from here, never from the wall clock.
  time::Clock& clock() { return *clock_; }
  const time::Clock& clock() const { return *clock_; }

 private:
  std::unique_ptr<EndpointMonitor> make_monitor(const std::string& topic, const TypeSupport& type, const Qos& qos,
                                                bool is_reader) const;
  NodeOptions options_;
  std::unique_ptr<Backend> backend_;
  std::unique_ptr<time::Clock> clock_;
  std::shared_ptr<void> clock_sub_;  // the /clock subscription, on use_sim_time
};

}  // namespace aeroact::transport
