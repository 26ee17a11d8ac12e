#include "aeroact/link/udp.hpp"

#include "aeroact/time/time.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace aeroact::link {
namespace {

[[noreturn]] void fail(const std::string& what) {
  throw LinkError(what + ": " + std::strerror(errno));
}

in_addr parse_address(const std::string& address) {
  in_addr a{};
  if (inet_pton(AF_INET, address.c_str(), &a) != 1) throw LinkError("not an IPv4 address: '" + address + "'");
  return a;
}

sockaddr_in socket_address(const std::string& address, uint16_t port) {
  sockaddr_in s{};
  s.sin_family = AF_INET;
  s.sin_port = htons(port);
  s.sin_addr = parse_address(address);
  return s;
}

Endpoint endpoint_of(const sockaddr_in& s) {
  char text[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &s.sin_addr, text, sizeof text);
  return {text, ntohs(s.sin_port)};
}

}  // namespace

bool is_multicast(const std::string& address) {
  return IN_MULTICAST(ntohl(parse_address(address).s_addr));
}

UdpSocket::UdpSocket(const std::string& address, uint16_t port, bool reuse) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) fail("socket");
  const int one = 1;
  if (reuse && (setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0 ||
                setsockopt(fd_, SOL_SOCKET, SO_REUSEPORT, &one, sizeof one) != 0)) {
    ::close(fd_);
    fail("SO_REUSEADDR");
  }
  // Motive's frames burst (one per camera frame, several rigid bodies): a roomy buffer.
  const int buffer = 1 << 20;
  setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);
  const auto local = socket_address(address, port);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
    const int e = errno;
    ::close(fd_);
    errno = e;
    fail("bind " + address + ":" + std::to_string(port));
  }
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpSocket::join_multicast(const std::string& group, const std::string& interface_address) {
  ip_mreq m{};
  m.imr_multiaddr = parse_address(group);
  m.imr_interface = parse_address(interface_address);
  if (setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &m, sizeof m) != 0)
    fail("join multicast group " + group + " on " + interface_address);
}

void UdpSocket::set_multicast_interface(const std::string& interface_address, bool loop) {
  const in_addr a = parse_address(interface_address);
  if (setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_IF, &a, sizeof a) != 0) fail("multicast interface " + interface_address);
  const unsigned char l = loop ? 1 : 0;
  setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_LOOP, &l, sizeof l);
}

void UdpSocket::send_to(std::span<const uint8_t> bytes, const Endpoint& to) {
  const auto s = socket_address(to.address, to.port);
  if (::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&s), sizeof s) < 0)
    fail("sendto " + to.to_string());
}

std::optional<Datagram> UdpSocket::receive(std::chrono::milliseconds timeout, size_t max_bytes) {
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (r < 0) {
    if (errno == EINTR) return std::nullopt;
    fail("poll");
  }
  if (r == 0) return std::nullopt;
  Datagram d;
  d.bytes.resize(max_bytes);
  sockaddr_in from{};
  socklen_t len = sizeof from;
  const ssize_t n = ::recvfrom(fd_, d.bytes.data(), d.bytes.size(), 0, reinterpret_cast<sockaddr*>(&from), &len);
  if (n < 0) {
    if (errno == EINTR || errno == EAGAIN) return std::nullopt;
    fail("recvfrom");
  }
  d.arrival_ns = time::system_now_ns();
  d.bytes.resize(static_cast<size_t>(n));
  d.from = endpoint_of(from);
  return d;
}

unsigned wait_readable(std::span<const UdpSocket* const> sockets, std::chrono::milliseconds timeout) {
  std::vector<pollfd> fds;
  for (const auto* s : sockets) fds.push_back({s->fd(), POLLIN, 0});
  const int r = ::poll(fds.data(), fds.size(), static_cast<int>(timeout.count()));
  if (r < 0 && errno != EINTR) fail("poll");
  unsigned ready = 0;
  for (size_t i = 0; r > 0 && i < fds.size(); ++i)
    if ((fds[i].revents & POLLIN) != 0) ready |= 1u << i;
  return ready;
}

Endpoint UdpSocket::local() const {
  sockaddr_in s{};
  socklen_t len = sizeof s;
  if (getsockname(fd_, reinterpret_cast<sockaddr*>(&s), &len) != 0) fail("getsockname");
  return endpoint_of(s);
}

}  // namespace aeroact::link
