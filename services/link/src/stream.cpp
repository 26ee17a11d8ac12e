#include "aeroact/link/stream.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <map>
#include <optional>

namespace aeroact::link {
namespace detail {
int set_custom_baud(int fd, int baud);  // custom_baud.cpp; 0 or errno
}

namespace {

constexpr int kMinCustomBaud = 1200, kMaxCustomBaud = 4000000;

[[noreturn]] void fail(const std::string& what) {
  throw LinkError(what + ": " + std::strerror(errno));
}

const std::map<int, speed_t>& baud_rates() {
  static const std::map<int, speed_t> rates = {
      {9600, B9600},       {19200, B19200},     {38400, B38400},     {57600, B57600},    {115200, B115200},
      {230400, B230400},   {460800, B460800},   {500000, B500000},   {921600, B921600},  {1000000, B1000000},
      {1500000, B1500000}, {2000000, B2000000}, {3000000, B3000000}, {4000000, B4000000}};
  return rates;
}

// Raw 8N1, no flow control, no echo, no line discipline: bytes as they come.
void make_raw(int fd, std::optional<speed_t> speed) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) fail("tcgetattr");
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~(CRTSCTS | CSTOPB | PARENB);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  if (speed && (cfsetispeed(&t, *speed) != 0 || cfsetospeed(&t, *speed) != 0)) fail("cfsetspeed");
  if (tcsetattr(fd, TCSANOW, &t) != 0) fail("tcsetattr");
}

// One file descriptor: a serial port, a pty master or a TCP socket.
class FdStream final : public ByteStream {
 public:
  FdStream(int fd, std::string what, bool socket = false) : fd_(fd), what_(std::move(what)), socket_(socket) {}
  ~FdStream() override { ::close(fd_); }

  void write(std::span<const uint8_t> bytes) override {
    size_t done = 0;
    while (done < bytes.size()) {
      // A socket whose peer closed would raise SIGPIPE on write(), killing the process: send()
      // with MSG_NOSIGNAL reports EPIPE instead.
      const ssize_t n = socket_ ? ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL)
                                : ::write(fd_, bytes.data() + done, bytes.size() - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        if (errno == EAGAIN) {
          pollfd p{fd_, POLLOUT, 0};
          ::poll(&p, 1, 100);
          continue;
        }
        fail("write to " + what_);
      }
      done += static_cast<size_t>(n);
    }
  }

  size_t read(std::span<uint8_t> into, std::chrono::milliseconds timeout) override {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
    if (r < 0) {
      if (errno == EINTR) return 0;
      fail("poll " + what_);
    }
    if (r == 0) return 0;
    const ssize_t n = ::read(fd_, into.data(), into.size());
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) return 0;
      fail("read from " + what_);
    }
    if (n == 0 || (p.revents & (POLLHUP | POLLERR)) != 0) {
      if (n > 0) return static_cast<size_t>(n);
      errno = ECONNRESET;
      fail(what_ + " closed");
    }
    return static_cast<size_t>(n);
  }

  std::string describe() const override { return what_; }

 private:
  int fd_;
  std::string what_;
  bool socket_;
};

std::unique_ptr<ByteStream> connect_tcp(const std::string& host, const std::string& port,
                                        std::chrono::milliseconds timeout) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (const int e = getaddrinfo(host.c_str(), port.c_str(), &hints, &found); e != 0)
    throw LinkError("tcp:" + host + ":" + port + ": " + gai_strerror(e));
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    freeaddrinfo(found);
    fail("socket");
  }
  // Non-blocking, so an unreachable host costs the timeout, not the kernel's two minutes.
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
  int r = ::connect(fd, found->ai_addr, found->ai_addrlen);
  freeaddrinfo(found);
  if (r != 0 && errno == EINPROGRESS) {
    pollfd p{fd, POLLOUT, 0};
    r = ::poll(&p, 1, static_cast<int>(timeout.count()));
    if (r == 0) {
      ::close(fd);
      errno = ETIMEDOUT;
      fail("connect tcp:" + host + ":" + port);
    }
    int error = 0;
    socklen_t len = sizeof error;
    getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &len);
    errno = error;
    r = error == 0 ? 0 : -1;
  }
  if (r != 0) {
    const int e = errno;
    ::close(fd);
    errno = e;
    fail("connect tcp:" + host + ":" + port);
  }
  const int one = 1;  // small frames at 100 Hz: no Nagle delay
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return std::make_unique<FdStream>(fd, "tcp:" + host + ":" + port, true);
}

}  // namespace

bool is_supported_baud(int baud) {
  return baud_rates().contains(baud);
}

std::unique_ptr<ByteStream> open_stream(const std::string& spec, int baud, std::chrono::milliseconds connect_timeout) {
  if (spec.rfind("tcp:", 0) == 0) {
    const auto colon = spec.rfind(':');
    if (colon <= 4) throw LinkError("'" + spec + "': expected tcp:HOST:PORT");
    return connect_tcp(spec.substr(4, colon - 4), spec.substr(colon + 1), connect_timeout);
  }
  const auto rate = baud_rates().find(baud);
  if (rate == baud_rates().end() && (baud < kMinCustomBaud || baud > kMaxCustomBaud))
    throw LinkError("unsupported baud rate " + std::to_string(baud) + " for " + spec);
  const int fd = ::open(spec.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) fail("open " + spec);
  try {
    make_raw(fd, rate != baud_rates().end() ? std::optional<speed_t>(rate->second) : std::nullopt);
    if (rate == baud_rates().end()) {
      if (const int err = detail::set_custom_baud(fd, baud); err != 0) {
        errno = err;
        fail("baud rate " + std::to_string(baud) + " on " + spec);
      }
    }
  } catch (...) {
    ::close(fd);
    throw;
  }
  return std::make_unique<FdStream>(fd, spec);
}

Pty open_pty() {
  const int fd = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) fail("posix_openpt");
  if (grantpt(fd) != 0 || unlockpt(fd) != 0) {
    ::close(fd);
    fail("grantpt");
  }
  const char* name = ptsname(fd);
  if (name == nullptr) {
    ::close(fd);
    fail("ptsname");
  }
  std::string path = name;
  make_raw(fd, std::nullopt);
  return {std::make_unique<FdStream>(fd, "pty master of " + path), path};
}

TcpListener::TcpListener(uint16_t port, const std::string& address) {
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) fail("socket");
  const int one = 1;
  setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in s{};
  s.sin_family = AF_INET;
  s.sin_port = htons(port);
  if (inet_pton(AF_INET, address.c_str(), &s.sin_addr) != 1) throw LinkError("not an IPv4 address: " + address);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&s), sizeof s) != 0 || ::listen(fd_, 4) != 0) {
    const int e = errno;
    ::close(fd_);
    errno = e;
    fail("listen on " + address + ":" + std::to_string(port));
  }
  socklen_t len = sizeof s;
  getsockname(fd_, reinterpret_cast<sockaddr*>(&s), &len);
  port_ = ntohs(s.sin_port);
}

TcpListener::~TcpListener() {
  if (fd_ >= 0) ::close(fd_);
}

std::unique_ptr<ByteStream> TcpListener::accept(std::chrono::milliseconds timeout) {
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return nullptr;
  const int fd = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
  if (fd < 0) return nullptr;
  const int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return std::make_unique<FdStream>(fd, "tcp client on port " + std::to_string(port_), true);
}

}  // namespace aeroact::link
