#pragma once
// A UDP socket (IPv4): bound to a local address and port, optionally in a multicast group.
// Errors throw LinkError naming the call and the address.
#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace aeroact::link {

struct LinkError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Endpoint {
  std::string address;  // dotted IPv4
  uint16_t port = 0;
  std::string to_string() const { return address + ":" + std::to_string(port); }
  bool operator==(const Endpoint&) const = default;
};

struct Datagram {
  std::vector<uint8_t> bytes;
  Endpoint from;
  int64_t arrival_ns = 0;  // CLOCK_REALTIME when the kernel handed it over (system time)
};

class UdpSocket {
 public:
  // Binds `address` ("0.0.0.0" for any) and `port` (0: the kernel picks). With `reuse`, other
  // sockets may bind the same port (several multicast listeners on one host).
  UdpSocket(const std::string& address, uint16_t port, bool reuse = false);
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  // Joins `group` on the interface with address `interface_address` ("0.0.0.0": the default).
  void join_multicast(const std::string& group, const std::string& interface_address);
  // For a sender: the interface multicast goes out on, and whether this host hears itself.
  void set_multicast_interface(const std::string& interface_address, bool loop = true);
  void send_to(std::span<const uint8_t> bytes, const Endpoint& to);
  // The next datagram, or nullopt after `timeout`. Datagrams larger than `max_bytes` are cut.
  std::optional<Datagram> receive(std::chrono::milliseconds timeout, size_t max_bytes = 65536);
  Endpoint local() const;
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
};

bool is_multicast(const std::string& address);

// Waits up to `timeout` until one of `sockets` has a datagram: bit i set when sockets[i] has.
unsigned wait_readable(std::span<const UdpSocket* const> sockets, std::chrono::milliseconds timeout);

}  // namespace aeroact::link
