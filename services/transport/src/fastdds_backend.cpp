// Fast DDS 2.9 backend: moves CDR payloads through a byte-level TopicDataType, so every
// message type shares this one piece of code.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/utils/md5.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <filesystem>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <span>

#include "aeroact/log/log.hpp"
#include "aeroact/transport/backend.hpp"

namespace aeroact::transport {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

// The sample Fast DDS sees: the CDR bytes of a message, encapsulation included. Written from
// `view` (the caller's bytes, not copied), read into `storage` (its capacity kept between takes).
struct CdrSample {
  std::span<const uint8_t> view;
  Bytes storage;
};

class ByteTopicType : public fdds::TopicDataType {
 public:
  explicit ByteTopicType(const TypeSupport& type) : type_(type) {
    setName(type.name.c_str());
    m_typeSize = 4096;  // initial payload reservation; PREALLOCATED_WITH_REALLOC grows it
    m_isGetKeyDefined = type.keyed;
  }
  bool serialize(void* data, frtps::SerializedPayload_t* payload) override {
    const auto bytes = static_cast<const CdrSample*>(data)->view;
    if (payload->max_size < bytes.size()) payload->reserve(static_cast<uint32_t>(bytes.size()));
    std::memcpy(payload->data, bytes.data(), bytes.size());
    payload->length = static_cast<uint32_t>(bytes.size());
    payload->encapsulation = bytes.size() > 1 && bytes[1] == 0x01 ? CDR_LE : CDR_BE;
    return true;
  }
  bool deserialize(frtps::SerializedPayload_t* payload, void* data) override {
    auto* sample = static_cast<CdrSample*>(data);
    sample->storage.assign(payload->data, payload->data + payload->length);
    sample->view = sample->storage;
    return true;  // decoding (and refusing) happens in the typed layer, which names the topic
  }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<uint32_t>(static_cast<const CdrSample*>(data)->view.size()); };
  }
  void* createData() override { return new CdrSample(); }
  void deleteData(void* data) override { delete static_cast<CdrSample*>(data); }
  bool getKey(void* data, frtps::InstanceHandle_t* handle, bool force_md5) override {
    if (!type_.keyed) return false;
    KeyHash key{};
    if (!type_.key_hash(static_cast<const CdrSample*>(data)->view, key)) key.fill(0);  // malformed: instance 0
    if (force_md5) {
      MD5 md5;
      md5.init();
      md5.update(key.data(), static_cast<unsigned int>(key.size()));
      md5.finalize();
      std::memcpy(handle->value, md5.digest, 16);
    } else {
      std::memcpy(handle->value, key.data(), 16);
    }
    return true;
  }

 private:
  TypeSupport type_;
};

fdds::ReliabilityQosPolicyKind reliability(const Qos& q) {
  return q.reliability == Reliability::Reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
}
fdds::DurabilityQosPolicyKind durability(const Qos& q) {
  return q.durability == Durability::TransientLocal ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                    : fdds::VOLATILE_DURABILITY_QOS;
}

// The history depth is the real bound; the limits must agree with it (Fast DDS refuses
// max_samples < max_instances * max_samples_per_instance, and treats -1 inconsistently).
constexpr int32_t kMaxInstancesPerKeyedTopic = 256;
void set_resource_limits(fdds::ResourceLimitsQosPolicy& limits, const TypeSupport& type, const Qos& q) {
  const int32_t instances = type.keyed ? kMaxInstancesPerKeyedTopic : 1;
  const int32_t depth = static_cast<int32_t>(std::max<uint32_t>(q.depth, 1));
  limits.max_instances = instances;
  limits.max_samples_per_instance = depth;
  limits.max_samples = instances * depth;
  limits.allocated_samples = std::min(depth, 16);
}

frtps::Locator_t udp_locator(const std::string& address) {
  frtps::Locator_t loc;
  loc.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, address);
  loc.port = 0;  // 0: the well-known port of each participant id
  return loc;
}

class WriterListener : public fdds::DataWriterListener {
 public:
  explicit WriterListener(EndpointEvents ev) : ev_(std::move(ev)) {}
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    if (ev_.on_matched) ev_.on_matched(s.current_count);
  }
  void on_offered_incompatible_qos(fdds::DataWriter*, const fdds::OfferedIncompatibleQosStatus& s) override {
    if (ev_.on_incompatible_qos) ev_.on_incompatible_qos(qos_policy_name(s.last_policy_id));
  }

 private:
  EndpointEvents ev_;
};

class ReaderListener : public fdds::DataReaderListener {
 public:
  explicit ReaderListener(EndpointEvents ev) : ev_(std::move(ev)) {}
  void on_data_available(fdds::DataReader*) override {
    if (ev_.on_data) ev_.on_data();
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    if (ev_.on_matched) ev_.on_matched(s.current_count);
  }
  void on_requested_incompatible_qos(fdds::DataReader*, const fdds::RequestedIncompatibleQosStatus& s) override {
    if (ev_.on_incompatible_qos) ev_.on_incompatible_qos(qos_policy_name(s.last_policy_id));
  }

 private:
  EndpointEvents ev_;
};

class FastDdsBackend;

class FastDdsWriter : public RawWriter {
 public:
  FastDdsWriter(FastDdsBackend& owner, fdds::DataWriter* writer, std::unique_ptr<WriterListener> listener)
      : owner_(owner), writer_(writer), listener_(std::move(listener)) {}
  ~FastDdsWriter() override;
  bool write(std::span<const uint8_t> cdr, int64_t source_timestamp_ns) override {
    CdrSample bytes{cdr, {}};  // serialized by Fast DDS before write returns: no copy of our own
    if (source_timestamp_ns <= 0) return writer_->write(&bytes);
    eprosima::fastrtps::Time_t stamp(static_cast<int32_t>(source_timestamp_ns / 1000000000),
                                     static_cast<uint32_t>(source_timestamp_ns % 1000000000));
    return writer_->write_w_timestamp(&bytes, fdds::HANDLE_NIL, stamp) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  int matched() const override {
    fdds::PublicationMatchedStatus s;
    writer_->get_publication_matched_status(s);
    return s.current_count;
  }
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) override {
    const eprosima::fastrtps::Duration_t max_wait(static_cast<int32_t>(timeout.count() / 1000000000),
                                                  static_cast<uint32_t>(timeout.count() % 1000000000));
    return writer_->wait_for_acknowledgments(max_wait) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }

 private:
  FastDdsBackend& owner_;
  fdds::DataWriter* writer_;
  std::unique_ptr<WriterListener> listener_;
};

class FastDdsReader : public RawReader {
 public:
  FastDdsReader(FastDdsBackend& owner, fdds::DataReader* reader, std::unique_ptr<ReaderListener> listener)
      : owner_(owner), reader_(reader), listener_(std::move(listener)) {}
  ~FastDdsReader() override;
  bool take(RawSample& out) override {
    fdds::SampleInfo info;
    while (reader_->take_next_sample(&sample_, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;  // dispose / unregister
      out.cdr.swap(sample_.storage);   // the caller's old buffer is the next take's: no allocation
      sample_.view = {};
      out.info.source_timestamp_ns = info.source_timestamp.to_ns();
      out.info.reception_timestamp_ns = info.reception_timestamp.to_ns();
      std::memcpy(out.info.writer_guid.data(), info.sample_identity.writer_guid().guidPrefix.value, 12);
      std::memcpy(out.info.writer_guid.data() + 12, info.sample_identity.writer_guid().entityId.value, 4);
      return true;
    }
    return false;
  }
  int matched() const override {
    fdds::SubscriptionMatchedStatus s;
    reader_->get_subscription_matched_status(s);
    return s.current_count;
  }

 private:
  FastDdsBackend& owner_;
  fdds::DataReader* reader_;
  std::unique_ptr<ReaderListener> listener_;
  CdrSample sample_;  // take_next_sample's target (take is called under the subscription's lock)
};

class FastDdsBackend : public Backend {
 public:
  explicit FastDdsBackend(const NodeOptions& o) : options_(o) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos pqos;
    factory->load_profiles();  // FASTRTPS_DEFAULT_PROFILES_FILE / ./DEFAULT_FASTRTPS_PROFILES.xml
    factory->get_default_participant_qos(pqos);
    pqos.name(o.name);
    configure_network(pqos);
    if (o.security.enabled()) configure_security(pqos);
    participant_ = factory->create_participant(o.domain_id, pqos);
    if (!participant_) {
      throw TransportError("Fast DDS: cannot create a participant on domain " + std::to_string(o.domain_id) +
                           (o.security.enabled() ? " (DDS Security: the enclave's certificate, key, governance or "
                                                   "permissions were refused; see the log above)"
                                                 : ""));
    }
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (!publisher_ || !subscriber_) throw TransportError("Fast DDS: cannot create publisher/subscriber");
  }

  ~FastDdsBackend() override {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  Implementation implementation() const override { return Implementation::FastDds; }

  std::unique_ptr<RawWriter> create_writer(const std::string& topic, const TypeSupport& type, const Qos& qos,
                                           EndpointEvents events) override {
    std::lock_guard lock(mutex_);
    fdds::Topic* t = topic_for(topic, type);
    fdds::DataWriterQos wq = publisher_->get_default_datawriter_qos();
    wq.reliability().kind = reliability(qos);
    wq.durability().kind = durability(qos);
    wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    wq.history().depth = static_cast<int32_t>(qos.depth);
    set_resource_limits(wq.resource_limits(), type, qos);
    wq.endpoint().history_memory_policy = frtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    wq.data_sharing().off();
    wq.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
    const double hb = options_.heartbeat_period_s;
    wq.reliable_writer_qos().times.heartbeatPeriod.seconds = static_cast<int32_t>(hb);
    wq.reliable_writer_qos().times.heartbeatPeriod.nanosec = static_cast<uint32_t>((hb - std::floor(hb)) * 1e9);
    auto listener = std::make_unique<WriterListener>(std::move(events));
    fdds::DataWriter* w = publisher_->create_datawriter(t, wq, listener.get(), fdds::StatusMask::all());
    if (!w)
      throw TransportError("Fast DDS: cannot create a writer on " + topic + " (" + qos.describe() + ")" +
                           (options_.security.enabled()
                                ? ": not permitted to enclave '" + options_.security.enclave_dir(options_.name) + "'?"
                                : std::string()));
    return std::make_unique<FastDdsWriter>(*this, w, std::move(listener));
  }

  std::unique_ptr<RawReader> create_reader(const std::string& topic, const TypeSupport& type, const Qos& qos,
                                           EndpointEvents events) override {
    std::lock_guard lock(mutex_);
    fdds::Topic* t = topic_for(topic, type);
    fdds::DataReaderQos rq = subscriber_->get_default_datareader_qos();
    rq.reliability().kind = reliability(qos);
    rq.durability().kind = durability(qos);
    rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    rq.history().depth = static_cast<int32_t>(qos.depth);
    set_resource_limits(rq.resource_limits(), type, qos);
    rq.endpoint().history_memory_policy = frtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    rq.data_sharing().off();
    auto listener = std::make_unique<ReaderListener>(std::move(events));
    fdds::DataReader* r = subscriber_->create_datareader(t, rq, listener.get(), fdds::StatusMask::all());
    if (!r) throw TransportError("Fast DDS: cannot create a reader on " + topic + " (" + qos.describe() + ")");
    return std::make_unique<FastDdsReader>(*this, r, std::move(listener));
  }

  void destroy(fdds::DataWriter* w) {
    std::lock_guard lock(mutex_);
    w->set_listener(nullptr);
    publisher_->delete_datawriter(w);
  }
  void destroy(fdds::DataReader* r) {
    std::lock_guard lock(mutex_);
    r->set_listener(nullptr);
    subscriber_->delete_datareader(r);
  }

 private:
  // The builtin plugins on this node's enclave (options.hpp). Writers and readers the
  // permissions do not allow are refused by create_datawriter / create_datareader.
  void configure_security(fdds::DomainParticipantQos& pqos) {
    std::error_code ec;
    const auto dir = std::filesystem::absolute(options_.security.enclave_dir(options_.name), ec).string();
    auto file = [&](const char* f) { return "file://" + dir + "/" + f; };
    auto& props = pqos.properties().properties();
    const std::string auth = "dds.sec.auth.builtin.PKI-DH.", access = "dds.sec.access.builtin.Access-Permissions.";
    props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    props.emplace_back(auth + "identity_ca", file("identity_ca.cert.pem"));
    props.emplace_back(auth + "identity_certificate", file("cert.pem"));
    props.emplace_back(auth + "private_key", file("key.pem"));
    props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    props.emplace_back(access + "permissions_ca", file("permissions_ca.cert.pem"));
    props.emplace_back(access + "governance", file("governance.p7s"));
    props.emplace_back(access + "permissions", file("permissions.p7s"));
    props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }

  void configure_network(fdds::DomainParticipantQos& pqos) {
    auto& builtin = pqos.wire_protocol().builtin;
    builtin.discovery_config.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(1, 0);
    if (options_.network == NetworkMode::Default) return;
    const std::string address = options_.network == NetworkMode::Loopback ? "127.0.0.1" : options_.interface_address;
    std::vector<std::string> peers =
        options_.network == NetworkMode::Loopback ? std::vector<std::string>{"127.0.0.1"} : options_.peers;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    if (!address.empty()) udp->interfaceWhiteList.push_back(address);
    udp->maxInitialPeersRange = options_.max_participants_per_host;
    udp->sendBufferSize = 4 * 1024 * 1024;
    udp->receiveBufferSize = 4 * 1024 * 1024;
    pqos.transport().use_builtin_transports = false;
    pqos.transport().user_transports.push_back(udp);
    if (options_.network == NetworkMode::Loopback) {
      // Same host: shared memory, with a segment that holds camera frames.
      auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
      shm->segment_size(8 * 1024 * 1024);
      pqos.transport().user_transports.push_back(shm);
    }
    // Unicast discovery only: a custom metatraffic unicast list replaces the multicast defaults.
    builtin.initialPeersList.clear();
    for (const auto& peer : peers) builtin.initialPeersList.push_back(udp_locator(peer));
    builtin.metatrafficUnicastLocatorList.clear();
    builtin.metatrafficMulticastLocatorList.clear();
    builtin.metatrafficUnicastLocatorList.push_back(udp_locator(address.empty() ? "0.0.0.0" : address));
    pqos.wire_protocol().default_unicast_locator_list.clear();
    pqos.wire_protocol().default_unicast_locator_list.push_back(udp_locator(address.empty() ? "0.0.0.0" : address));
  }

  fdds::Topic* topic_for(const std::string& name, const TypeSupport& type) {
    if (!registered_.count(type.name)) {
      fdds::TypeSupport ts(new ByteTopicType(type));
      if (ts.register_type(participant_) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        throw TransportError("Fast DDS: cannot register type " + type.name);
      }
      registered_.insert(type.name);
    }
    auto it = topics_.find(name);
    if (it != topics_.end()) {
      if (it->second->get_type_name() != type.name) {
        throw TransportError("topic " + name + " is already used with type " + it->second->get_type_name() + ", not " +
                             type.name);
      }
      return it->second;
    }
    fdds::Topic* t = participant_->create_topic(name, type.name, fdds::TOPIC_QOS_DEFAULT);
    if (!t) throw TransportError("Fast DDS: cannot create topic " + name);
    topics_[name] = t;
    return t;
  }

  NodeOptions options_;
  std::mutex mutex_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::set<std::string> registered_;
  std::map<std::string, fdds::Topic*> topics_;
};

FastDdsWriter::~FastDdsWriter() {
  owner_.destroy(writer_);
}
FastDdsReader::~FastDdsReader() {
  owner_.destroy(reader_);
}

}  // namespace

std::unique_ptr<Backend> make_fastdds_backend(const NodeOptions& options) {
  return std::make_unique<FastDdsBackend>(options);
}

}  // namespace aeroact::transport
