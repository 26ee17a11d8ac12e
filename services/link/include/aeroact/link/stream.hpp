#pragma once
// A byte stream to a device: a serial port (termios, raw 8N1 at a standard baud rate up to
// 4 Mbaud), a TCP connection ("tcp:HOST:PORT": Betaflight's SITL and ser2net expose UARTs so), or
// a pseudo-terminal (tests stand a fake device on the master side).
#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "aeroact/link/udp.hpp"  // LinkError

namespace aeroact::link {

class ByteStream {
 public:
  virtual ~ByteStream() = default;
  // Writes all of `bytes` (blocking); throws LinkError when the device is gone.
  virtual void write(std::span<const uint8_t> bytes) = 0;
  // Reads what is there, waiting up to `timeout` for the first byte: 0 on timeout; throws
  // LinkError when the device closed.
  virtual size_t read(std::span<uint8_t> into, std::chrono::milliseconds timeout) = 0;
  virtual std::string describe() const = 0;
};

// "tcp:HOST:PORT" or a device path ("/dev/ttyACM0"); `baud` is ignored for TCP. Any rate from
// 1200 to 4000000 baud: the standard ones through termios, others (CRSF's 420000) termios2.
std::unique_ptr<ByteStream> open_stream(const std::string& spec, int baud,
                                        std::chrono::milliseconds connect_timeout = std::chrono::seconds(3));
bool is_supported_baud(int baud);  // a standard rate (termios has a constant for it)

// A fresh pseudo-terminal pair: the master as a stream (raw) and the slave's path.
struct Pty {
  std::unique_ptr<ByteStream> master;
  std::string slave_path;
};
Pty open_pty();

// A listening TCP socket on loopback (fake devices in tests and SITL).
class TcpListener {
 public:
  explicit TcpListener(uint16_t port = 0, const std::string& address = "127.0.0.1");
  ~TcpListener();
  TcpListener(const TcpListener&) = delete;
  TcpListener& operator=(const TcpListener&) = delete;
  uint16_t port() const { return port_; }
  // The next connection, or nullptr after `timeout`.
  std::unique_ptr<ByteStream> accept(std::chrono::milliseconds timeout);

 private:
  int fd_ = -1;
  uint16_t port_ = 0;
};

}  // namespace aeroact::link
