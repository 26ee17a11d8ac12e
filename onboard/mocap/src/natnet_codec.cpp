#include "aeroact/mocap/natnet_codec.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <sstream>

namespace aeroact::mocap::natnet {

static_assert(std::endian::native == std::endian::little, "NatNet is little-endian; so are x86-64 and arm64");

namespace {

constexpr size_t kNameLength = 256;  // MAX_NAMELENGTH of the fixed-size name fields

// Bounds-checked little-endian reads over one packet's payload.
class Reader {
 public:
  explicit Reader(std::span<const uint8_t> bytes) : bytes_(bytes) {}

  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  Position position(const char* what) { return {get<float>(what), get<float>(what), get<float>(what)}; }
  std::string string(const char* what) {
    const auto* start = bytes_.data() + pos_;
    const auto* end = static_cast<const uint8_t*>(std::memchr(start, 0, remaining()));
    if (end == nullptr) throw DecodeError(Reason::Truncated, std::string(what) + ": no terminating NUL");
    std::string s(reinterpret_cast<const char*>(start), static_cast<size_t>(end - start));
    pos_ += s.size() + 1;
    return s;
  }
  std::string fixed_string(size_t n, const char* what) {
    need(n, what);
    const auto* start = reinterpret_cast<const char*>(bytes_.data() + pos_);
    pos_ += n;
    return std::string(start, strnlen(start, n));
  }
  void skip(size_t n, const char* what) {
    need(n, what);
    pos_ += n;
  }
  // A count of elements of at least `min_bytes` each: refused when negative or when that many
  // cannot fit in what is left (a corrupted count would otherwise allocate gigabytes).
  int32_t count(const char* what, size_t min_bytes) {
    const auto n = get<int32_t>(what);
    if (n < 0 || static_cast<size_t>(n) * min_bytes > remaining())
      throw DecodeError(Reason::BadCount, std::string(what) + " count " + std::to_string(n) + " does not fit in the " +
                                              std::to_string(remaining()) + " bytes left");
    return n;
  }
  size_t remaining() const { return bytes_.size() - pos_; }
  size_t offset() const { return pos_; }

 private:
  void need(size_t n, const char* what) const {
    if (remaining() < n)
      throw DecodeError(Reason::Truncated, std::string(what) + ": needs " + std::to_string(n) + " bytes at offset " +
                                               std::to_string(pos_ + 4) + ", " + std::to_string(remaining()) + " left");
  }
  std::span<const uint8_t> bytes_;
  size_t pos_ = 0;
};

class Writer {
 public:
  template <class T>
  void put(T v) {
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  void position(const Position& p) {
    for (float f : p) put(f);
  }
  void string(const std::string& s) {
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
  }
  void fixed_string(const std::string& s, size_t n) {
    const size_t k = std::min(s.size(), n - 1);
    bytes_.insert(bytes_.end(), s.begin(), s.begin() + static_cast<std::ptrdiff_t>(k));
    bytes_.insert(bytes_.end(), n - k, 0);
  }
  void version(const Version& v) {
    for (int x : {v.major, v.minor, v.build, v.revision}) put(static_cast<uint8_t>(x));
  }
  size_t size() const { return bytes_.size(); }
  // Reserves an int32 to fill in later (4.1's section sizes).
  size_t placeholder() {
    put(int32_t{0});
    return bytes_.size() - 4;
  }
  void fill(size_t at, int32_t v) { std::memcpy(bytes_.data() + at, &v, 4); }
  // The packet: message id, payload size, payload.
  std::vector<uint8_t> packet(MessageId id) const {
    std::vector<uint8_t> out(4 + bytes_.size());
    const auto id16 = static_cast<uint16_t>(id);
    const auto size16 = static_cast<uint16_t>(bytes_.size());
    std::memcpy(out.data(), &id16, 2);
    std::memcpy(out.data() + 2, &size16, 2);
    std::memcpy(out.data() + 4, bytes_.data(), bytes_.size());
    return out;
  }

 private:
  std::vector<uint8_t> bytes_;
};

// The payload of a packet that must carry `expected`.
std::span<const uint8_t> payload_of(std::span<const uint8_t> packet, MessageId expected) {
  const MessageId id = message_id(packet);
  if (id != expected)
    throw DecodeError(Reason::WrongMessage,
                      "message id " + std::to_string(id) + " where " + std::to_string(expected) + " was expected");
  return packet.subspan(4);
}

Version read_version(Reader& r, const char* what) {
  Version v;
  v.major = r.get<uint8_t>(what), v.minor = r.get<uint8_t>(what);
  v.build = r.get<uint8_t>(what), v.revision = r.get<uint8_t>(what);
  return v;
}

void check_finite(const RigidBody& b) {
  for (float f : b.position)
    if (!std::isfinite(f)) throw DecodeError(Reason::NonFinite, "rigid body " + std::to_string(b.id) + ": position");
  for (float f : b.orientation)
    if (!std::isfinite(f)) throw DecodeError(Reason::NonFinite, "rigid body " + std::to_string(b.id) + ": orientation");
}

RigidBody read_rigid_body(Reader& r, const Version& v) {
  RigidBody b;
  b.id = r.get<int32_t>("rigid body id");
  b.position = r.position("rigid body position");
  for (auto& q : b.orientation) q = r.get<float>("rigid body orientation");
  if (v.major < 3) {  // 2.x carries the rigid body's markers inline
    const int32_t n = r.count("rigid body markers", 12);
    for (int32_t i = 0; i < n; ++i) b.markers.push_back(r.position("rigid body marker"));
    if (v.major >= 2) r.skip(static_cast<size_t>(n) * 8, "rigid body marker ids and sizes");
  }
  if (v.major >= 2) b.mean_error = r.get<float>("rigid body mean error");
  if (v.at_least(2, 6)) b.tracking_valid = (r.get<int16_t>("rigid body params") & 0x01) != 0;
  check_finite(b);
  return b;
}

void write_rigid_body(Writer& w, const RigidBody& b, const Version& v) {
  w.put(b.id);
  w.position(b.position);
  for (float q : b.orientation) w.put(q);
  if (v.major < 3) {
    w.put(static_cast<int32_t>(b.markers.size()));
    for (const auto& m : b.markers) w.position(m);
    if (v.major >= 2) {
      for (size_t i = 0; i < b.markers.size(); ++i) w.put(static_cast<int32_t>(i + 1));
      for (size_t i = 0; i < b.markers.size(); ++i) w.put(0.02f);
    }
  }
  if (v.major >= 2) w.put(b.mean_error);
  if (v.at_least(2, 6)) w.put(static_cast<int16_t>(b.tracking_valid ? 1 : 0));
}

// 4.1 puts the byte size of each section after its count; the decoder checks it.
bool sized_sections(const Version& v) {
  return v.at_least(4, 1);
}

struct Section {
  int32_t count = 0;
  int32_t bytes = -1;  // -1: the version has no size field
  size_t start = 0;
};

Section open_section(Reader& r, const Version& v, const char* what, size_t min_bytes) {
  Section s;
  s.count = r.count(what, min_bytes);
  if (sized_sections(v)) s.bytes = r.get<int32_t>(what);
  s.start = r.offset();
  return s;
}

void close_section(const Reader& r, const Section& s, const char* what) {
  if (s.bytes >= 0 && r.offset() - s.start != static_cast<size_t>(s.bytes))
    throw DecodeError(Reason::SizeMismatch, std::string(what) + ": section says " + std::to_string(s.bytes) +
                                                " bytes, its content took " + std::to_string(r.offset() - s.start));
}

// Writes a section's count (and, from 4.1, its size) around `body`; model descriptions put their
// type where a section puts its count.
template <class Body>
void write_section(Writer& w, const Version& v, int32_t count, Body&& body) {
  w.put(count);
  size_t at = 0;
  if (sized_sections(v)) at = w.placeholder();
  const size_t start = w.size();
  body();
  if (sized_sections(v)) w.fill(at, static_cast<int32_t>(w.size() - start));
}

void skip_channels(Reader& r, const char* what) {
  r.get<int32_t>(what);  // id
  const int32_t channels = r.count(what, 4);
  for (int32_t c = 0; c < channels; ++c) {
    const int32_t frames = r.count(what, 4);
    r.skip(static_cast<size_t>(frames) * 4, what);
  }
}

RigidBodyDescription read_rigid_body_description(Reader& r, const Version& v) {
  RigidBodyDescription d;
  if (v.major >= 2) d.name = r.string("rigid body name");
  d.id = r.get<int32_t>("rigid body id");
  d.parent_id = r.get<int32_t>("rigid body parent id");
  d.offset = r.position("rigid body offset");
  if (v.major >= 3) {
    const int32_t n = r.count("rigid body description markers", 16);
    for (int32_t i = 0; i < n; ++i) d.markers.push_back(r.position("rigid body description marker"));
    r.skip(static_cast<size_t>(n) * 4, "rigid body marker labels");
    if (v.major >= 4)
      for (int32_t i = 0; i < n; ++i) r.string("rigid body marker name");
  }
  return d;
}

void write_rigid_body_description(Writer& w, const RigidBodyDescription& d, const Version& v) {
  if (v.major >= 2) w.string(d.name);
  w.put(d.id);
  w.put(d.parent_id);
  w.position(d.offset);
  if (v.major >= 3) {
    w.put(static_cast<int32_t>(d.markers.size()));
    for (const auto& m : d.markers) w.position(m);
    for (size_t i = 0; i < d.markers.size(); ++i) w.put(int32_t{0});
    if (v.major >= 4)
      for (size_t i = 0; i < d.markers.size(); ++i) w.string("Marker" + std::to_string(i + 1));
  }
}

}  // namespace

std::string Version::to_string() const {
  std::ostringstream s;
  s << major << '.' << minor << '.' << build << '.' << revision;
  return s.str();
}

Version parse_version(const std::string& text) {
  Version v;
  int* parts[] = {&v.major, &v.minor, &v.build, &v.revision};
  std::istringstream s(text);
  int n = 0;
  for (; n < 4; ++n) {
    if (!(s >> *parts[n]) || *parts[n] < 0 || *parts[n] > 255)
      throw std::invalid_argument("not a NatNet version: '" + text + "' (expected e.g. 3.0 or 4.1.0.0)");
    if (s.peek() != '.') break;
    s.get();
  }
  if (s.peek() != EOF)
    throw std::invalid_argument("not a NatNet version: '" + text + "' (expected e.g. 3.0 or 4.1.0.0)");
  return v;
}

bool is_supported(const Version& v) {
  return v.at_least(2, 0) && !v.at_least(4, 2);
}

const char* to_string(Reason r) {
  switch (r) {
    case Reason::Truncated:
      return "truncated";
    case Reason::SizeMismatch:
      return "size mismatch";
    case Reason::WrongMessage:
      return "wrong message";
    case Reason::BadCount:
      return "bad count";
    case Reason::NonFinite:
      return "non-finite value";
    case Reason::UnsupportedVersion:
      return "unsupported version";
  }
  return "?";
}

MessageId message_id(std::span<const uint8_t> packet) {
  if (packet.size() < 4)
    throw DecodeError(Reason::Truncated, "packet of " + std::to_string(packet.size()) + " bytes has no header");
  uint16_t id = 0, size = 0;
  std::memcpy(&id, packet.data(), 2);
  std::memcpy(&size, packet.data() + 2, 2);
  if (packet.size() - 4 < size)
    throw DecodeError(Reason::Truncated, "header says " + std::to_string(size) + " payload bytes, " +
                                             std::to_string(packet.size() - 4) + " arrived");
  if (packet.size() - 4 > size)
    throw DecodeError(Reason::SizeMismatch, "header says " + std::to_string(size) + " payload bytes, " +
                                                std::to_string(packet.size() - 4) + " arrived");
  return static_cast<MessageId>(id);
}

ServerInfo decode_server_info(std::span<const uint8_t> packet) {
  Reader r(payload_of(packet, kServerInfo));
  ServerInfo info;
  info.app_name = r.fixed_string(kNameLength, "application name");
  info.app_version = read_version(r, "application version");
  info.natnet_version = read_version(r, "NatNet version");
  if (info.natnet_version.major >= 3 && r.remaining() >= 15) {
    info.has_connection_info = true;
    info.clock_frequency_hz = r.get<uint64_t>("clock frequency");
    info.data_port = r.get<uint16_t>("data port");
    info.multicast = r.get<uint8_t>("multicast") != 0;
    const auto a = r.get<uint8_t>("group"), b = r.get<uint8_t>("group"), c = r.get<uint8_t>("group"),
               d = r.get<uint8_t>("group");
    info.multicast_group =
        std::to_string(a) + "." + std::to_string(b) + "." + std::to_string(c) + "." + std::to_string(d);
  }
  return info;
}

ModelDefinitions decode_model_definitions(std::span<const uint8_t> packet, const Version& v) {
  if (!is_supported(v)) throw DecodeError(Reason::UnsupportedVersion, "NatNet " + v.to_string());
  Reader r(payload_of(packet, kModelDef));
  ModelDefinitions defs;
  const int32_t n = r.count("data descriptions", 4);
  for (int32_t i = 0; i < n; ++i) {
    const auto type = r.get<int32_t>("description type");
    int32_t size = -1;
    if (sized_sections(v)) size = r.get<int32_t>("description size");
    const size_t start = r.offset();
    switch (type) {
      case 0: {  // marker set: name and marker names
        defs.marker_sets.push_back(r.string("marker set name"));
        const int32_t markers = r.count("marker set markers", 1);
        for (int32_t m = 0; m < markers; ++m) r.string("marker name");
        break;
      }
      case 1:
        defs.rigid_bodies.push_back(read_rigid_body_description(r, v));
        break;
      case 2: {  // skeleton: its bones are rigid body descriptions
        r.string("skeleton name");
        r.get<int32_t>("skeleton id");
        const int32_t bones = r.count("skeleton bones", 20);
        for (int32_t b = 0; b < bones; ++b) read_rigid_body_description(r, v);
        ++defs.skipped;
        break;
      }
      default:
        if (size < 0) {
          // Before 4.1 nothing says how long an unknown description is: the rest cannot be read.
          defs.skipped += n - i;
          return defs;
        }
        r.skip(static_cast<size_t>(size), "description");
        ++defs.skipped;
    }
    if (size >= 0 && r.offset() - start != static_cast<size_t>(size))
      throw DecodeError(Reason::SizeMismatch, "description of type " + std::to_string(type) + " says " +
                                                  std::to_string(size) + " bytes, took " +
                                                  std::to_string(r.offset() - start));
  }
  return defs;
}

Frame decode_frame(std::span<const uint8_t> packet, const Version& v) {
  if (!is_supported(v)) throw DecodeError(Reason::UnsupportedVersion, "NatNet " + v.to_string());
  Reader r(payload_of(packet, kFrameOfData));
  Frame f;
  f.frame_number = r.get<int32_t>("frame number");

  auto s = open_section(r, v, "marker sets", 5);
  for (int32_t i = 0; i < s.count; ++i) {
    r.string("marker set name");
    const int32_t n = r.count("marker set markers", 12);
    r.skip(static_cast<size_t>(n) * 12, "marker set markers");
  }
  close_section(r, s, "marker sets");

  s = open_section(r, v, "other markers", 12);
  for (int32_t i = 0; i < s.count; ++i) f.other_markers.push_back(r.position("other marker"));
  close_section(r, s, "other markers");

  s = open_section(r, v, "rigid bodies", 32);
  for (int32_t i = 0; i < s.count; ++i) f.rigid_bodies.push_back(read_rigid_body(r, v));
  close_section(r, s, "rigid bodies");

  if (v.at_least(2, 1)) {
    s = open_section(r, v, "skeletons", 8);
    for (int32_t i = 0; i < s.count; ++i) {
      r.get<int32_t>("skeleton id");
      const int32_t bones = r.count("skeleton bones", 32);
      for (int32_t b = 0; b < bones; ++b) read_rigid_body(r, v);
    }
    f.skeletons = s.count;
    close_section(r, s, "skeletons");
  }
  if (v.at_least(4, 1)) {  // assets (trained markersets): skipped whole by their size
    s = open_section(r, v, "assets", 0);
    r.skip(static_cast<size_t>(s.bytes), "assets");
    f.assets = s.count;
  }
  if (v.at_least(2, 3)) {
    s = open_section(r, v, "labeled markers", 20);
    for (int32_t i = 0; i < s.count; ++i) {
      LabeledMarker m;
      m.id = r.get<int32_t>("labeled marker id");
      m.position = r.position("labeled marker position");
      m.size = r.get<float>("labeled marker size");
      if (v.at_least(2, 6)) m.params = r.get<int16_t>("labeled marker params");
      if (v.major >= 3) m.residual = r.get<float>("labeled marker residual");
      f.labeled_markers.push_back(m);
    }
    close_section(r, s, "labeled markers");
  }
  if (v.at_least(2, 9)) {
    s = open_section(r, v, "force plates", 8);
    for (int32_t i = 0; i < s.count; ++i) skip_channels(r, "force plate");
    f.force_plates = s.count;
    close_section(r, s, "force plates");
  }
  if (v.at_least(2, 11)) {
    s = open_section(r, v, "devices", 8);
    for (int32_t i = 0; i < s.count; ++i) skip_channels(r, "device");
    f.devices = s.count;
    close_section(r, s, "devices");
  }

  if (v.major < 3) f.latency_s = r.get<float>("latency");
  f.timecode = r.get<uint32_t>("timecode");
  f.timecode_subframe = r.get<uint32_t>("timecode subframe");
  f.timestamp_s = v.at_least(2, 7) ? r.get<double>("timestamp") : r.get<float>("timestamp");
  if (v.major >= 3) {
    f.has_tick_stamps = true;
    f.mid_exposure_ticks = r.get<uint64_t>("mid-exposure stamp");
    f.data_received_ticks = r.get<uint64_t>("data-received stamp");
    f.transmit_ticks = r.get<uint64_t>("transmit stamp");
  }
  if (v.at_least(4, 1)) {
    f.precision_seconds = r.get<uint32_t>("precision timestamp");
    f.precision_fraction = r.get<uint32_t>("precision timestamp fraction");
  }
  f.params = r.get<int16_t>("frame params");
  r.get<int32_t>("end of data");
  if (r.remaining() != 0)
    throw DecodeError(Reason::SizeMismatch, std::to_string(r.remaining()) +
                                                " bytes left after the frame: is the server's NatNet version " +
                                                v.to_string() + "?");
  return f;
}

EchoResponse decode_echo_response(std::span<const uint8_t> packet) {
  Reader r(payload_of(packet, kEchoResponse));
  EchoResponse e;
  e.request_stamp = r.get<uint64_t>("echoed stamp");
  e.server_ticks = r.get<uint64_t>("server stamp");
  return e;
}

uint64_t decode_echo_request(std::span<const uint8_t> packet) {
  Reader r(payload_of(packet, kEchoRequest));
  return r.get<uint64_t>("echo stamp");
}

std::vector<uint8_t> encode_connect(const std::string& client_name, const Version& natnet) {
  Writer w;
  w.fixed_string(client_name, kNameLength);
  w.version(natnet);  // the client's own version: NatNetLib sends its NatNet version twice
  w.version(natnet);
  return w.packet(kConnect);
}

std::vector<uint8_t> encode_request(MessageId id) {
  return Writer().packet(id);
}

std::vector<uint8_t> encode_echo_request(uint64_t stamp) {
  Writer w;
  w.put(stamp);
  return w.packet(kEchoRequest);
}

std::vector<uint8_t> encode_server_info(const ServerInfo& info) {
  Writer w;
  w.fixed_string(info.app_name, kNameLength);
  w.version(info.app_version);
  w.version(info.natnet_version);
  if (info.natnet_version.major >= 3) {
    w.put(info.clock_frequency_hz);
    w.put(info.data_port);
    w.put(static_cast<uint8_t>(info.multicast ? 1 : 0));
    unsigned a = 0, b = 0, c = 0, d = 0;
    if (std::sscanf(info.multicast_group.c_str(), "%u.%u.%u.%u", &a, &b, &c, &d) != 4) a = b = c = d = 0;
    for (unsigned x : {a, b, c, d}) w.put(static_cast<uint8_t>(x));
  }
  return w.packet(kServerInfo);
}

std::vector<uint8_t> encode_model_definitions(const ModelDefinitions& defs, const Version& v) {
  Writer w;
  w.put(static_cast<int32_t>(defs.rigid_bodies.size() + defs.marker_sets.size()));
  // A description is laid out as a section: its type, then (4.1+) its size, then its content.
  for (const auto& name : defs.marker_sets)
    write_section(w, v, 0, [&] {
      w.string(name);
      w.put(int32_t{0});
    });
  for (const auto& d : defs.rigid_bodies) write_section(w, v, 1, [&] { write_rigid_body_description(w, d, v); });
  return w.packet(kModelDef);
}

std::vector<uint8_t> encode_frame(const Frame& f, const Version& v) {
  if (!is_supported(v)) throw std::invalid_argument("cannot encode NatNet " + v.to_string());
  Writer w;
  w.put(f.frame_number);
  write_section(w, v, 0, [] {});  // marker sets
  write_section(w, v, static_cast<int32_t>(f.other_markers.size()), [&] {
    for (const auto& m : f.other_markers) w.position(m);
  });
  write_section(w, v, static_cast<int32_t>(f.rigid_bodies.size()), [&] {
    for (const auto& b : f.rigid_bodies) write_rigid_body(w, b, v);
  });
  if (v.at_least(2, 1)) write_section(w, v, 0, [] {});  // skeletons
  if (v.at_least(4, 1)) write_section(w, v, 0, [] {});  // assets
  if (v.at_least(2, 3))
    write_section(w, v, static_cast<int32_t>(f.labeled_markers.size()), [&] {
      for (const auto& m : f.labeled_markers) {
        w.put(m.id);
        w.position(m.position);
        w.put(m.size);
        if (v.at_least(2, 6)) w.put(m.params);
        if (v.major >= 3) w.put(m.residual);
      }
    });
  if (v.at_least(2, 9)) write_section(w, v, 0, [] {});   // force plates
  if (v.at_least(2, 11)) write_section(w, v, 0, [] {});  // devices
  if (v.major < 3) w.put(f.latency_s);
  w.put(f.timecode);
  w.put(f.timecode_subframe);
  if (v.at_least(2, 7))
    w.put(f.timestamp_s);
  else
    w.put(static_cast<float>(f.timestamp_s));
  if (v.major >= 3) {
    w.put(f.mid_exposure_ticks);
    w.put(f.data_received_ticks);
    w.put(f.transmit_ticks);
  }
  if (v.at_least(4, 1)) {
    w.put(f.precision_seconds);
    w.put(f.precision_fraction);
  }
  w.put(f.params);
  w.put(int32_t{0});
  return w.packet(kFrameOfData);
}

std::vector<uint8_t> encode_echo_response(const EchoResponse& echo) {
  Writer w;
  w.put(echo.request_stamp);
  w.put(echo.server_ticks);
  return w.packet(kEchoResponse);
}

}  // namespace aeroact::mocap::natnet
