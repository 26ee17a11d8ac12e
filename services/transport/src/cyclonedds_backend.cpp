// Cyclone DDS 0.10 backend. Cyclone lets an application bring its own serialization through
// the sertype/serdata interface (the way ROS 2's rmw_cyclonedds plugs its types in); ours
// carries the CDR bytes made by the shared encoder, so both backends put identical bytes on the
// wire and no message type needs code here.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>
#include <dds/ddsi/q_radmin.h>
#include <dds/ddsrt/md5.h>

#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <sstream>

#include "aeroact/log/log.hpp"
#include "aeroact/transport/backend.hpp"

namespace aeroact::transport {
namespace {

std::string nanos_text(double seconds) {
  return std::to_string(static_cast<long long>(seconds * 1e9)) + "ns";
}

struct ByteSertype : ddsi_sertype {
  TypeSupport support;
};

struct ByteSerdata : ddsi_serdata {
  Bytes cdr;
  KeyHash key{};
};

uint32_t fnv1a(const uint8_t* p, size_t n) {
  uint32_t h = 2166136261u;
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 16777619u;
  return h;
}

// Key and hash of a fresh serdata; Cyclone maps instances by them.
void finish_serdata(ByteSerdata* sd, const ByteSertype* type) {
  if (sd->kind == SDK_DATA && type->support.keyed && !type->support.key_hash(sd->cdr, sd->key)) sd->key.fill(0);
  sd->hash = fnv1a(sd->key.data(), sd->key.size()) ^ type->serdata_basehash;
}

ByteSerdata* new_serdata(const ddsi_sertype* type, ddsi_serdata_kind kind) {
  auto* sd = new ByteSerdata();
  ddsi_serdata_init(sd, type, kind);
  return sd;
}

// --- serdata operations -------------------------------------------------------------------

bool sd_eqkey(const ddsi_serdata* a, const ddsi_serdata* b) {
  return static_cast<const ByteSerdata*>(a)->key == static_cast<const ByteSerdata*>(b)->key;
}

uint32_t sd_get_size(const ddsi_serdata* d) {
  return static_cast<uint32_t>(static_cast<const ByteSerdata*>(d)->cdr.size());
}

ddsi_serdata* sd_from_ser(const ddsi_sertype* type, ddsi_serdata_kind kind, const nn_rdata* frag, size_t size) {
  auto* sd = new_serdata(type, kind);
  sd->cdr.resize(size);
  // Fragments arrive in order and may overlap; copy each new byte once.
  uint32_t off = 0;
  for (; frag != nullptr; frag = frag->nextfrag) {
    if (frag->maxp1 <= off) continue;
    const unsigned char* payload = NN_RMSG_PAYLOADOFF(frag->rmsg, NN_RDATA_PAYLOAD_OFF(frag));
    const uint32_t end = std::min<uint32_t>(frag->maxp1, static_cast<uint32_t>(size));
    if (end > off) std::memcpy(sd->cdr.data() + off, payload + (off - frag->min), end - off);
    off = frag->maxp1;
  }
  finish_serdata(sd, static_cast<const ByteSertype*>(type));
  return sd;
}

ddsi_serdata* sd_from_ser_iov(const ddsi_sertype* type, ddsi_serdata_kind kind, ddsrt_msg_iovlen_t niov,
                              const ddsrt_iovec_t* iov, size_t size) {
  auto* sd = new_serdata(type, kind);
  sd->cdr.reserve(size);
  for (ddsrt_msg_iovlen_t i = 0; i < niov; ++i) {
    const auto* base = static_cast<const uint8_t*>(iov[i].iov_base);
    sd->cdr.insert(sd->cdr.end(), base, base + iov[i].iov_len);
  }
  sd->cdr.resize(size);
  finish_serdata(sd, static_cast<const ByteSertype*>(type));
  return sd;
}

ddsi_serdata* sd_from_keyhash(const ddsi_sertype* type, const ddsi_keyhash* keyhash) {
  // A Fast DDS dispose/unregister carries only the key hash; keys are <= 16 bytes, so the hash
  // is the key itself and identifies the instance.
  auto* sd = new_serdata(type, SDK_KEY);
  std::memcpy(sd->key.data(), keyhash->value, 16);
  sd->hash = fnv1a(sd->key.data(), sd->key.size()) ^ type->serdata_basehash;
  return sd;
}

ddsi_serdata* sd_from_sample(const ddsi_sertype* type, ddsi_serdata_kind kind, const void* sample) {
  auto* sd = new_serdata(type, kind);
  sd->cdr = *static_cast<const Bytes*>(sample);
  finish_serdata(sd, static_cast<const ByteSertype*>(type));
  return sd;
}

void sd_to_ser(const ddsi_serdata* d, size_t off, size_t sz, void* buf) {
  const auto& cdr = static_cast<const ByteSerdata*>(d)->cdr;
  const size_t avail = off < cdr.size() ? std::min(sz, cdr.size() - off) : 0;
  if (avail) std::memcpy(buf, cdr.data() + off, avail);
  if (avail < sz) std::memset(static_cast<char*>(buf) + avail, 0, sz - avail);
}

ddsi_serdata* sd_to_ser_ref(const ddsi_serdata* d, size_t off, size_t sz, ddsrt_iovec_t* ref) {
  const auto& cdr = static_cast<const ByteSerdata*>(d)->cdr;
  ref->iov_base = const_cast<uint8_t*>(cdr.data()) + off;
  ref->iov_len = static_cast<ddsrt_iov_len_t>(sz);
  return ddsi_serdata_ref(d);
}

void sd_to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) {
  ddsi_serdata_unref(d);
}

bool sd_to_sample(const ddsi_serdata* d, void* sample, void**, void*) {
  *static_cast<Bytes*>(sample) = static_cast<const ByteSerdata*>(d)->cdr;
  return true;
}

ddsi_serdata* sd_to_untyped(const ddsi_serdata* d) {
  auto* sd = new_serdata(d->type, SDK_KEY);
  sd->key = static_cast<const ByteSerdata*>(d)->key;
  sd->hash = d->hash;
  return sd;
}

bool sd_untyped_to_sample(const ddsi_sertype*, const ddsi_serdata*, void* sample, void**, void*) {
  static_cast<Bytes*>(sample)->clear();
  return true;
}

void sd_free(ddsi_serdata* d) {
  delete static_cast<ByteSerdata*>(d);
}

size_t sd_print(const ddsi_sertype* type, const ddsi_serdata* d, char* buf, size_t size) {
  return static_cast<size_t>(std::snprintf(buf, size, "%s: %zu bytes of CDR", type->type_name,
                                           static_cast<const ByteSerdata*>(d)->cdr.size()));
}

void sd_get_keyhash(const ddsi_serdata* d, ddsi_keyhash* buf, bool force_md5) {
  const auto& key = static_cast<const ByteSerdata*>(d)->key;
  if (force_md5) {
    ddsrt_md5_state_t md5;
    ddsrt_md5_init(&md5);
    ddsrt_md5_append(&md5, key.data(), static_cast<uint32_t>(key.size()));
    ddsrt_md5_finish(&md5, buf->value);
  } else {
    std::memcpy(buf->value, key.data(), 16);
  }
}

// --- sertype operations -------------------------------------------------------------------

void st_free(ddsi_sertype* tp) {
  ddsi_sertype_fini(tp);
  delete static_cast<ByteSertype*>(tp);
}
void st_zero_samples(const ddsi_sertype*, void* samples, size_t count) {
  auto* s = static_cast<Bytes*>(samples);
  for (size_t i = 0; i < count; ++i) s[i].clear();
}
void st_realloc_samples(void** ptrs, const ddsi_sertype*, void* old, size_t oldcount, size_t count) {
  auto* fresh = new Bytes[count];
  auto* prev = static_cast<Bytes*>(old);
  for (size_t i = 0; i < std::min(oldcount, count); ++i) fresh[i] = std::move(prev[i]);
  delete[] prev;
  for (size_t i = 0; i < count; ++i) ptrs[i] = &fresh[i];
}
void st_free_samples(const ddsi_sertype*, void** ptrs, size_t count, dds_free_op_t op) {
  if (count == 0) return;
  auto* first = static_cast<Bytes*>(ptrs[0]);
  if (op & DDS_FREE_CONTENTS_BIT) {
    for (size_t i = 0; i < count; ++i) static_cast<Bytes*>(ptrs[i])->clear();
  }
  if (op & DDS_FREE_ALL_BIT) delete[] first;
}
bool st_equal(const ddsi_sertype* a, const ddsi_sertype* b) {
  const auto* x = static_cast<const ByteSertype*>(a);
  const auto* y = static_cast<const ByteSertype*>(b);
  return x->support.name == y->support.name && x->support.keyed == y->support.keyed;
}
uint32_t st_hash(const ddsi_sertype* tp) {
  const auto& name = static_cast<const ByteSertype*>(tp)->support.name;
  return fnv1a(reinterpret_cast<const uint8_t*>(name.data()), name.size());
}

const ddsi_serdata_ops* serdata_ops() {
  static const ddsi_serdata_ops ops = [] {
    ddsi_serdata_ops o{};
    o.eqkey = sd_eqkey;
    o.get_size = sd_get_size;
    o.from_ser = sd_from_ser;
    o.from_ser_iov = sd_from_ser_iov;
    o.from_keyhash = sd_from_keyhash;
    o.from_sample = sd_from_sample;
    o.to_ser = sd_to_ser;
    o.to_ser_ref = sd_to_ser_ref;
    o.to_ser_unref = sd_to_ser_unref;
    o.to_sample = sd_to_sample;
    o.to_untyped = sd_to_untyped;
    o.untyped_to_sample = sd_untyped_to_sample;
    o.free = sd_free;
    o.print = sd_print;
    o.get_keyhash = sd_get_keyhash;
    return o;
  }();
  return &ops;
}

const ddsi_sertype_ops* sertype_ops() {
  static const ddsi_sertype_ops ops = [] {
    ddsi_sertype_ops o{};
    o.version = ddsi_sertype_v0;
    o.free = st_free;
    o.zero_samples = st_zero_samples;
    o.realloc_samples = st_realloc_samples;
    o.free_samples = st_free_samples;
    o.equal = st_equal;
    o.hash = st_hash;
    return o;
  }();
  return &ops;
}

ByteSertype* make_sertype(const TypeSupport& support) {
  auto* st = new ByteSertype();
  st->support = support;
  ddsi_sertype_init(st, support.name.c_str(), sertype_ops(), serdata_ops(), !support.keyed);
  st->allowed_data_representation = DDS_DATA_REPRESENTATION_FLAG_XCDR1;
  return st;
}

// --- entities -----------------------------------------------------------------------------

dds_qos_t* make_qos(const Qos& q, bool keyed) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos,
                       q.reliability == Reliability::Reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_SECS(1));
  dds_qset_durability(
      qos, q.durability == Durability::TransientLocal ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, static_cast<int32_t>(q.depth));
  // Late joiners of a transient-local writer get durability_service history, not the writer's.
  dds_qset_durability_service(qos, 0, DDS_HISTORY_KEEP_LAST, static_cast<int32_t>(q.depth), DDS_LENGTH_UNLIMITED,
                              keyed ? DDS_LENGTH_UNLIMITED : 1, static_cast<int32_t>(q.depth));
  dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &xcdr1);
  return qos;
}

void on_data(dds_entity_t, void* arg) {
  auto* ev = static_cast<EndpointEvents*>(arg);
  if (ev->on_data) ev->on_data();
}
void on_sub_matched(dds_entity_t, const dds_subscription_matched_status_t s, void* arg) {
  auto* ev = static_cast<EndpointEvents*>(arg);
  if (ev->on_matched) ev->on_matched(static_cast<int>(s.current_count));
}
void on_pub_matched(dds_entity_t, const dds_publication_matched_status_t s, void* arg) {
  auto* ev = static_cast<EndpointEvents*>(arg);
  if (ev->on_matched) ev->on_matched(static_cast<int>(s.current_count));
}
void on_requested_incompatible(dds_entity_t, const dds_requested_incompatible_qos_status_t s, void* arg) {
  auto* ev = static_cast<EndpointEvents*>(arg);
  if (ev->on_incompatible_qos) ev->on_incompatible_qos(qos_policy_name(s.last_policy_id));
}
void on_offered_incompatible(dds_entity_t, const dds_offered_incompatible_qos_status_t s, void* arg) {
  auto* ev = static_cast<EndpointEvents*>(arg);
  if (ev->on_incompatible_qos) ev->on_incompatible_qos(qos_policy_name(s.last_policy_id));
}

std::string dds_error(dds_return_t rc) {
  return dds_strretcode(rc);
}

class CycloneWriter : public RawWriter {
 public:
  CycloneWriter(EndpointEvents ev) : events_(std::make_unique<EndpointEvents>(std::move(ev))) {}
  ~CycloneWriter() override {
    if (writer_ > 0) dds_delete(writer_);
    if (topic_ > 0) dds_delete(topic_);
  }
  bool write(std::span<const uint8_t> cdr, int64_t source_timestamp_ns) override {
    auto* sd = new_serdata(sertype_, SDK_DATA);
    sd->cdr.assign(cdr.begin(), cdr.end());
    finish_serdata(sd, static_cast<const ByteSertype*>(sertype_));
    dds_return_t rc;
    if (source_timestamp_ns > 0) {
      // dds_forwardcdr sends the serdata's own timestamp (dds_writecdr overwrites it with now).
      sd->statusinfo = 0;
      sd->timestamp.v = source_timestamp_ns;
      rc = dds_forwardcdr(writer_, sd);  // takes the reference, as dds_writecdr does
    } else {
      rc = dds_writecdr(writer_, sd);  // takes the reference
    }
    if (rc != DDS_RETCODE_OK) {
      log::error("transport", "Cyclone DDS: write failed: ", dds_error(rc));
      return false;
    }
    return true;
  }
  int matched() const override {
    dds_publication_matched_status_t s{};
    dds_get_publication_matched_status(writer_, &s);
    return static_cast<int>(s.current_count);
  }
  bool wait_for_acknowledgments(std::chrono::nanoseconds timeout) override {
    return dds_wait_for_acks(writer_, timeout.count()) == DDS_RETCODE_OK;
  }

  std::unique_ptr<EndpointEvents> events_;
  dds_entity_t topic_ = 0;
  dds_entity_t writer_ = 0;
  ddsi_sertype* sertype_ = nullptr;
};

class CycloneReader : public RawReader {
 public:
  CycloneReader(EndpointEvents ev) : events_(std::make_unique<EndpointEvents>(std::move(ev))) {}
  ~CycloneReader() override {
    if (reader_ > 0) dds_delete(reader_);
    if (topic_ > 0) dds_delete(topic_);
  }
  bool take(RawSample& out) override {
    for (;;) {
      ddsi_serdata* sd = nullptr;
      dds_sample_info_t si{};
      dds_return_t n = dds_takecdr(reader_, &sd, 1, &si, DDS_ANY_STATE);
      if (n <= 0) return false;
      if (!si.valid_data) {  // dispose / unregister
        ddsi_serdata_unref(sd);
        continue;
      }
      const uint32_t size = ddsi_serdata_size(sd);
      out.cdr.resize(size);
      ddsi_serdata_to_ser(sd, 0, size, out.cdr.data());
      ddsi_serdata_unref(sd);
      out.info.source_timestamp_ns = si.source_timestamp;
      out.info.reception_timestamp_ns = 0;  // not reported by Cyclone 0.10
      out.info.writer_guid.fill(0);
      std::memcpy(out.info.writer_guid.data(), &si.publication_handle, sizeof si.publication_handle);
      return true;
    }
  }
  int matched() const override {
    dds_subscription_matched_status_t s{};
    dds_get_subscription_matched_status(reader_, &s);
    return static_cast<int>(s.current_count);
  }

  std::unique_ptr<EndpointEvents> events_;
  dds_entity_t topic_ = 0;
  dds_entity_t reader_ = 0;
};

// Explicit domains (made when we bring a network configuration) are shared by all nodes of the
// process on that domain id and deleted with the last of them.
std::mutex g_domains_mutex;
std::map<uint32_t, std::pair<dds_entity_t, int>> g_domains;

class CycloneBackend : public Backend {
 public:
  explicit CycloneBackend(const NodeOptions& o) : options_(o) {
    if (o.network != NetworkMode::Default) acquire_domain();
    dds_qos_t* qos = dds_create_qos();
    dds_qset_entity_name(qos, o.name.c_str());
    participant_ = dds_create_participant(o.domain_id, qos, nullptr);
    dds_delete_qos(qos);
    if (participant_ < 0) {
      release_domain();
      throw TransportError("Cyclone DDS: cannot create a participant on domain " + std::to_string(o.domain_id) + ": " +
                           dds_error(participant_));
    }
  }
  ~CycloneBackend() override {
    dds_delete(participant_);
    release_domain();
  }
  Implementation implementation() const override { return Implementation::CycloneDds; }

  std::unique_ptr<RawWriter> create_writer(const std::string& topic, const TypeSupport& type, const Qos& q,
                                           EndpointEvents events) override {
    auto w = std::make_unique<CycloneWriter>(std::move(events));
    w->topic_ = make_topic(topic, type, w->sertype_);
    dds_qos_t* qos = make_qos(q, type.keyed);
    dds_listener_t* l = dds_create_listener(w->events_.get());
    dds_lset_publication_matched(l, on_pub_matched);
    dds_lset_offered_incompatible_qos(l, on_offered_incompatible);
    w->writer_ = dds_create_writer(participant_, w->topic_, qos, l);
    dds_delete_listener(l);
    dds_delete_qos(qos);
    if (w->writer_ < 0)
      throw TransportError("Cyclone DDS: cannot create a writer on " + topic + ": " + dds_error(w->writer_));
    return w;
  }

  std::unique_ptr<RawReader> create_reader(const std::string& topic, const TypeSupport& type, const Qos& q,
                                           EndpointEvents events) override {
    auto r = std::make_unique<CycloneReader>(std::move(events));
    ddsi_sertype* st = nullptr;
    r->topic_ = make_topic(topic, type, st);
    dds_qos_t* qos = make_qos(q, type.keyed);
    dds_listener_t* l = dds_create_listener(r->events_.get());
    dds_lset_data_available(l, on_data);
    dds_lset_subscription_matched(l, on_sub_matched);
    dds_lset_requested_incompatible_qos(l, on_requested_incompatible);
    r->reader_ = dds_create_reader(participant_, r->topic_, qos, l);
    dds_delete_listener(l);
    dds_delete_qos(qos);
    if (r->reader_ < 0)
      throw TransportError("Cyclone DDS: cannot create a reader on " + topic + ": " + dds_error(r->reader_));
    return r;
  }

 private:
  dds_entity_t make_topic(const std::string& name, const TypeSupport& type, ddsi_sertype*& used) {
    ddsi_sertype* st = make_sertype(type);
    dds_entity_t topic = dds_create_topic_sertype(participant_, name.c_str(), &st, nullptr, nullptr, nullptr);
    if (topic < 0) {
      ddsi_sertype_unref(st);
      throw TransportError("Cyclone DDS: cannot create topic " + name + " with type " + type.name + ": " +
                           dds_error(topic));
    }
    used = st;  // Cyclone may have swapped in an equal, already registered sertype
    return topic;
  }

  void acquire_domain() {
    std::lock_guard lock(g_domains_mutex);
    auto it = g_domains.find(options_.domain_id);
    if (it != g_domains.end()) {
      ++it->second.second;
      owns_domain_ = true;
      return;
    }
    // Keep the user's own Cyclone XML (CYCLONEDDS_URI) and lay the network settings over it.
    std::string config = cyclonedds_network_xml(options_);
    if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri && *uri) config = std::string(uri) + "," + config;
    dds_entity_t domain = dds_create_domain(options_.domain_id, config.c_str());
    if (domain < 0) {
      throw TransportError("Cyclone DDS: cannot create domain " + std::to_string(options_.domain_id) + ": " +
                           dds_error(domain));
    }
    g_domains[options_.domain_id] = {domain, 1};
    owns_domain_ = true;
  }

  void release_domain() {
    if (!owns_domain_) return;
    owns_domain_ = false;
    std::lock_guard lock(g_domains_mutex);
    auto it = g_domains.find(options_.domain_id);
    if (it != g_domains.end() && --it->second.second == 0) {
      dds_delete(it->second.first);
      g_domains.erase(it);
    }
  }

  NodeOptions options_;
  dds_entity_t participant_ = 0;
  bool owns_domain_ = false;
};

}  // namespace

std::string cyclonedds_network_xml(const NodeOptions& options) {
  const bool loopback = options.network == NetworkMode::Loopback;
  const std::string address = loopback ? "127.0.0.1" : options.interface_address;
  std::vector<std::string> peers = loopback ? std::vector<std::string>{"127.0.0.1"} : options.peers;
  std::ostringstream x;
  x << "<CycloneDDS><Domain id=\"any\"><General>";
  if (!address.empty()) x << "<Interfaces><NetworkInterface address=\"" << address << "\"/></Interfaces>";
  x << "<AllowMulticast>false</AllowMulticast><MaxMessageSize>65500B</MaxMessageSize></General>"
    << "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>"
    << options.max_participants_per_host << "</MaxAutoParticipantIndex><Peers>";
  for (const auto& p : peers) x << "<Peer address=\"" << p << "\"/>";
  x << "</Peers></Discovery><Internal><HeartbeatInterval>" << nanos_text(options.heartbeat_period_s)
    << "</HeartbeatInterval><SocketReceiveBufferSize min=\"default\" max=\"4MB\"/>"
    << "<SocketSendBufferSize min=\"default\" max=\"4MB\"/></Internal></Domain></CycloneDDS>";
  return x.str();
}

std::unique_ptr<Backend> make_cyclonedds_backend(const NodeOptions& options) {
  return std::make_unique<CycloneBackend>(options);
}

}  // namespace aeroact::transport
