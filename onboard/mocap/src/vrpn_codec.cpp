#include "aeroact/mocap/vrpn_codec.hpp"

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace aeroact::mocap::vrpn {
namespace {

constexpr size_t kAlign = 8;

size_t padded(size_t n) {
  return (n + kAlign - 1) / kAlign * kAlign;
}

void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<uint8_t>(v >> s));
}
uint32_t get_u32(std::span<const uint8_t> p, size_t at) {
  return (uint32_t{p[at]} << 24) | (uint32_t{p[at + 1]} << 16) | (uint32_t{p[at + 2]} << 8) | p[at + 3];
}
void put_f64(std::vector<uint8_t>& out, double v) {
  const auto bits = std::bit_cast<uint64_t>(v);
  for (int s = 56; s >= 0; s -= 8) out.push_back(static_cast<uint8_t>(bits >> s));
}
double get_f64(std::span<const uint8_t> p, size_t at) {
  uint64_t bits = 0;
  for (size_t i = 0; i < 8; ++i) bits = (bits << 8) | p[at + i];
  return std::bit_cast<double>(bits);
}

}  // namespace

std::array<uint8_t, kCookieSize> cookie(int major, int minor) {
  std::array<uint8_t, kCookieSize> c{};
  char text[32];
  // The magic, two spaces and the remote-logging mode ('0': none).
  std::snprintf(text, sizeof text, "vrpn: ver. %02d.%02d  0", major, minor);
  std::memcpy(c.data(), text, std::strlen(text));
  return c;
}

std::pair<int, int> check_cookie(std::span<const uint8_t> bytes) {
  if (bytes.size() < kCookieSize) throw ProtocolError("VRPN cookie of " + std::to_string(bytes.size()) + " bytes");
  const std::string text(reinterpret_cast<const char*>(bytes.data()), 16);
  int major = 0, minor = 0;
  if (text.rfind("vrpn: ver. ", 0) != 0 || std::sscanf(text.c_str() + 11, "%2d.%2d", &major, &minor) != 2)
    throw ProtocolError("not a VRPN server (its first bytes: '" + text + "')");
  if (major != kMajorVersion)
    throw ProtocolError("VRPN " + std::to_string(major) + "." + std::to_string(minor) + " (this client speaks 7.x)");
  return {major, minor};
}

std::vector<uint8_t> encode_message(int32_t sender, int32_t type, int64_t time_ns, std::span<const uint8_t> payload) {
  std::vector<uint8_t> out;
  out.reserve(kHeaderSize + padded(payload.size()));
  put_u32(out, static_cast<uint32_t>(kHeaderSize + payload.size()));
  put_u32(out, static_cast<uint32_t>(time_ns / 1'000'000'000));
  put_u32(out, static_cast<uint32_t>((time_ns % 1'000'000'000) / 1000));
  put_u32(out, static_cast<uint32_t>(sender));
  put_u32(out, static_cast<uint32_t>(type));
  out.resize(kHeaderSize, 0);
  out.insert(out.end(), payload.begin(), payload.end());
  out.resize(kHeaderSize + padded(payload.size()), 0);
  return out;
}

std::vector<uint8_t> encode_description(const std::string& name) {
  std::vector<uint8_t> out;
  put_u32(out, static_cast<uint32_t>(name.size() + 1));  // the length counts the NUL
  out.insert(out.end(), name.begin(), name.end());
  out.push_back(0);
  return out;
}

std::string decode_description(std::span<const uint8_t> payload) {
  if (payload.size() < 4) throw ProtocolError("description of " + std::to_string(payload.size()) + " bytes");
  const uint32_t n = get_u32(payload, 0);
  if (n == 0 || n > payload.size() - 4) throw ProtocolError("description name of " + std::to_string(n) + " bytes");
  const auto* start = reinterpret_cast<const char*>(payload.data() + 4);
  return std::string(start, strnlen(start, n));
}

std::vector<uint8_t> encode_pos_quat(const PosQuat& p) {
  std::vector<uint8_t> out;
  put_u32(out, static_cast<uint32_t>(p.sensor));
  put_u32(out, 0);  // alignment of the doubles
  for (double v : p.position) put_f64(out, v);
  for (double v : p.orientation) put_f64(out, v);
  return out;
}

PosQuat decode_pos_quat(std::span<const uint8_t> payload) {
  if (payload.size() < 64) throw ProtocolError("Pos_Quat of " + std::to_string(payload.size()) + " bytes (64)");
  PosQuat p;
  p.sensor = static_cast<int32_t>(get_u32(payload, 0));
  for (size_t i = 0; i < 3; ++i) p.position[i] = get_f64(payload, 8 + 8 * i);
  for (size_t i = 0; i < 4; ++i) p.orientation[i] = get_f64(payload, 32 + 8 * i);
  for (double v : p.position)
    if (!std::isfinite(v)) throw ProtocolError("Pos_Quat with a non-finite position");
  for (double v : p.orientation)
    if (!std::isfinite(v)) throw ProtocolError("Pos_Quat with a non-finite orientation");
  return p;
}

void StreamReader::feed(std::span<const uint8_t> bytes, const std::function<void(const Message&)>& on_message) {
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
  size_t at = 0;
  while (buffer_.size() - at >= kHeaderSize) {
    const std::span<const uint8_t> b(buffer_.data() + at, buffer_.size() - at);
    Message m;
    m.header.length = get_u32(b, 0);
    if (m.header.length < kHeaderSize || m.header.length > max_)
      throw ProtocolError("message length " + std::to_string(m.header.length) + ": the stream lost its framing");
    const size_t whole = kHeaderSize + padded(m.header.payload_bytes());
    if (b.size() < whole) break;  // the rest is on its way
    m.header.time_ns = int64_t{get_u32(b, 4)} * 1'000'000'000 + int64_t{get_u32(b, 8)} * 1000;
    m.header.sender = static_cast<int32_t>(get_u32(b, 12));
    m.header.type = static_cast<int32_t>(get_u32(b, 16));
    m.payload.assign(b.begin() + kHeaderSize,
                     b.begin() + static_cast<std::ptrdiff_t>(kHeaderSize + m.header.payload_bytes()));
    at += whole;
    on_message(m);
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(at));
}

}  // namespace aeroact::mocap::vrpn
