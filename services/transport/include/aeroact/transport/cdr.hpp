#pragma once
// CDR encoding of generated message types, shared by both backends: the same bytes go on the
// wire whichever vendor sends them. Payloads are plain CDR (XCDR1) with the 4-byte RTPS
// encapsulation header, little endian, padded to 4 bytes with the padding count in the options.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <typeinfo>
#include <vector>

namespace aeroact::transport {

using Bytes = std::vector<uint8_t>;
using KeyHash = std::array<uint8_t, 16>;

// What a backend needs to know of a message type. Made from the generated class by
// type_support<T>(); raw publishers (replay) build one from a type name.
struct TypeSupport {
  std::string name;  // DDS type name, e.g. "geometry_msgs::msg::dds_::PoseStamped_"
  bool keyed = false;
  // Key hash of a CDR payload (key fields, big-endian CDR, zero-padded to 16 bytes).
  // Returns false if the payload cannot be decoded.
  bool (*key_hash)(std::span<const uint8_t> cdr, KeyHash& out) = nullptr;
};

// Encapsulation header: CDR_BE = 0x0000, CDR_LE = 0x0001 (RTPS 2.x, table 10.3).
inline constexpr size_t kEncapsulationSize = 4;

// Returns "" if the header is usable, else why not.
std::string check_encapsulation(std::span<const uint8_t> cdr);
// Marks the padding count and pads `cdr` to a multiple of 4 bytes.
void finish_payload(Bytes& cdr);

// DDS type name of a generated class: its scoped C++ name, which fastddsgen makes equal to the
// scoped IDL name (checked for every type in tests/transport).
std::string demangled_type_name(const char* mangled);

// Into `out`, replacing what it held; its capacity is reused (a publisher's buffer: a camera
// frame is not a fresh megabyte, zeroed and faulted in, per message).
template <class T>
void serialize_into(const T& msg, Bytes& out) {
  out.resize(kEncapsulationSize + T::getCdrSerializedSize(msg) + 3);
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(out.data()), out.size());
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::LITTLE_ENDIANNESS, eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  msg.serialize(cdr);
  out.resize(cdr.getSerializedDataLength());
  finish_payload(out);
}

template <class T>
Bytes serialize(const T& msg) {
  Bytes out;
  serialize_into(msg, out);
  return out;
}

// Decodes `cdr` into `msg`. Returns "" on success, else a reason a reader can act on.
template <class T>
std::string deserialize(std::span<const uint8_t> cdr, T& msg) {
  if (auto bad = check_encapsulation(cdr); !bad.empty()) return bad;
  // FastBuffer wants a mutable pointer but deserialization only reads.
  eprosima::fastcdr::FastBuffer buffer(const_cast<char*>(reinterpret_cast<const char*>(cdr.data())), cdr.size());
  eprosima::fastcdr::Cdr in(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  try {
    in.read_encapsulation();
    msg.deserialize(in);
  } catch (const eprosima::fastcdr::exception::Exception& e) {
    return "payload of " + std::to_string(cdr.size()) + " bytes ends before the message does (" + e.what() + ")";
  } catch (const std::exception& e) {
    return std::string("payload cannot be decoded: ") + e.what();
  }
  const size_t used = in.getSerializedDataLength();
  const size_t padding = cdr[3] & 0x3u;
  if (cdr.size() > used + std::max<size_t>(padding, 3)) {
    return std::to_string(cdr.size() - used) + " bytes left over after the message: the publisher's type differs";
  }
  return {};
}

template <class T>
bool key_hash_of(std::span<const uint8_t> cdr, KeyHash& out) {
  T msg;
  if (!deserialize(cdr, msg).empty()) return false;
  out.fill(0);
  static_assert(sizeof(KeyHash) == 16);
  if (T::getKeyMaxCdrSerializedSize() > 16) return false;  // ruled out by cmake/msggen.py
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(out.data()), out.size());
  eprosima::fastcdr::Cdr key(buffer, eprosima::fastcdr::Cdr::BIG_ENDIANNESS);
  msg.serializeKey(key);
  return true;
}

template <class T>
const TypeSupport& type_support() {
  static const TypeSupport support{demangled_type_name(typeid(T).name()), T::isKeyDefined(),
                                   T::isKeyDefined() ? &key_hash_of<T> : nullptr};
  return support;
}

// A generated class under another DDS type name: one of several per-release copies of a foreign
// type whose layouts differ (px4_msgs_v1_15::msg::dds_::VehicleStatus_ goes on the wire as
// px4_msgs::msg::dds_::VehicleStatus_, as PX4 1.15 names it).
template <class T>
TypeSupport type_support_as(std::string wire_name) {
  TypeSupport support = type_support<T>();
  support.name = std::move(wire_name);
  return support;
}

}  // namespace aeroact::transport
