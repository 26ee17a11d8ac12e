#include "bare_fastdds.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <chrono>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <functional>
#include <thread>

#include "aeroact/process/child_process.hpp"
#include "round_trips.hpp"

namespace aeroact::bench {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

struct Ping {
  uint32_t seq = 0;
  std::vector<uint8_t> payload;
};

// CDR little endian of {uint32 seq; sequence<octet> payload}, written by hand.
class PingType : public fdds::TopicDataType {
 public:
  explicit PingType(size_t payload_bytes) {
    setName("aeroact_bench::Ping");
    m_typeSize = static_cast<uint32_t>(payload_bytes + 16);
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, frtps::SerializedPayload_t* out) override {
    const auto* p = static_cast<const Ping*>(data);
    const uint32_t n = static_cast<uint32_t>(p->payload.size());
    if (out->max_size < n + 12) out->reserve(n + 12);
    const uint8_t header[4] = {0x00, 0x01, 0x00, 0x00};
    std::memcpy(out->data, header, 4);
    std::memcpy(out->data + 4, &p->seq, 4);
    std::memcpy(out->data + 8, &n, 4);
    std::memcpy(out->data + 12, p->payload.data(), n);
    out->length = n + 12;
    out->encapsulation = CDR_LE;
    return true;
  }
  bool deserialize(frtps::SerializedPayload_t* in, void* data) override {
    auto* p = static_cast<Ping*>(data);
    if (in->length < 12) return false;
    uint32_t n = 0;
    std::memcpy(&p->seq, in->data + 4, 4);
    std::memcpy(&n, in->data + 8, 4);
    if (n > in->length - 12) return false;
    p->payload.assign(in->data + 12, in->data + 12 + n);
    return true;
  }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<uint32_t>(static_cast<const Ping*>(data)->payload.size() + 12); };
  }
  void* createData() override { return new Ping(); }
  void deleteData(void* data) override { delete static_cast<Ping*>(data); }
  bool getKey(void*, frtps::InstanceHandle_t*, bool) override { return false; }
};

frtps::Locator_t loopback_locator() {
  frtps::Locator_t loc;
  loc.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, "127.0.0.1");
  loc.port = 0;
  return loc;
}

class Listener : public fdds::DataReaderListener {
 public:
  explicit Listener(std::function<void(fdds::DataReader*)> f) : f_(std::move(f)) {}
  void on_data_available(fdds::DataReader* r) override { f_(r); }

 private:
  std::function<void(fdds::DataReader*)> f_;
};

// One participant with a writer on `out` and a reader on `in` (reliable, keep last 1, the
// writer synchronous with a 0.1 s heartbeat, data sharing off, 4 MB socket buffers: as our
// backend for the bench's QoS).
class Endpoint {
 public:
  Endpoint(const BareOptions& o, const std::string& out, const std::string& in,
           std::function<void(fdds::DataReader*)> on_data)
      : listener_(std::move(on_data)) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos pqos;
    factory->get_default_participant_qos(pqos);
    pqos.name("bare-fastdds");
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.push_back("127.0.0.1");
    udp->sendBufferSize = 4 * 1024 * 1024;  // as our backend's: a camera frame's fragments fit
    udp->receiveBufferSize = 4 * 1024 * 1024;
    pqos.transport().use_builtin_transports = false;
    pqos.transport().user_transports.push_back(udp);
    if (o.shared_memory) {
      auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
      shm->segment_size(8 * 1024 * 1024);
      pqos.transport().user_transports.push_back(shm);
    }
    auto& builtin = pqos.wire_protocol().builtin;
    builtin.initialPeersList.push_back(loopback_locator());
    builtin.metatrafficMulticastLocatorList.clear();
    builtin.metatrafficUnicastLocatorList.push_back(loopback_locator());
    pqos.wire_protocol().default_unicast_locator_list.push_back(loopback_locator());
    participant_ = factory->create_participant(o.domain, pqos);
    fdds::TypeSupport type(new PingType(o.payload_bytes));
    type.register_type(participant_);
    auto* t_out = participant_->create_topic(out, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* t_in = participant_->create_topic(in, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* pub = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    auto* sub = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::DataWriterQos wq = pub->get_default_datawriter_qos();
    wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    wq.history().depth = 1;
    wq.endpoint().history_memory_policy = frtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    wq.data_sharing().off();
    wq.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
    wq.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000);  // ours: 0.1 s
    writer_ = pub->create_datawriter(t_out, wq);
    fdds::DataReaderQos rq = sub->get_default_datareader_qos();
    rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    rq.history().depth = 1;
    rq.endpoint().history_memory_policy = frtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    rq.data_sharing().off();
    reader_ = sub->create_datareader(t_in, rq, &listener_);
  }
  ~Endpoint() {
    if (reader_) reader_->set_listener(nullptr);
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  bool ok() const { return writer_ && reader_; }
  bool matched() const {
    fdds::PublicationMatchedStatus w;
    fdds::SubscriptionMatchedStatus r;
    writer_->get_publication_matched_status(w);
    reader_->get_subscription_matched_status(r);
    return w.current_count > 0 && r.current_count > 0;
  }
  fdds::DataWriter* writer() { return writer_; }

 private:
  Listener listener_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

}  // namespace

int bare_fastdds_pong(const BareOptions& o, const std::atomic<bool>& stop) {
  Endpoint* self = nullptr;
  Ping sample;
  Endpoint e(o, "bare_pong", "bare_ping", [&](fdds::DataReader* r) {
    fdds::SampleInfo info;
    while (r->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      if (info.valid_data && self) self->writer()->write(&sample);
  });
  if (!e.ok()) return 3;
  self = &e;
  while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  self = nullptr;
  return 0;
}

std::vector<double> bare_fastdds_ping(const BareOptions& o, size_t count, const std::string& self) {
  process::ChildProcess pong({self, "--bare-pong", std::to_string(o.payload_bytes), "--domain",
                              std::to_string(o.domain), o.shared_memory ? "--shm" : "--no-shm"});
  Ping ping;
  ping.payload.assign(o.payload_bytes, 0x5a);
  Endpoint* endpoint = nullptr;  // set before the first send (RoundTrips::run)
  RoundTrips trips(count, [&](uint32_t seq) {
    ping.seq = seq;
    endpoint->writer()->write(&ping);
  });
  Ping echo;
  Endpoint e(o, "bare_ping", "bare_pong", [&](fdds::DataReader* r) {
    fdds::SampleInfo info;
    while (r->take_next_sample(&echo, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      if (info.valid_data) trips.on_echo(echo.seq);
  });
  if (!e.ok()) return {};
  endpoint = &e;
  return trips.run([&] { return e.matched(); });
}

}  // namespace aeroact::bench
