// aeroact-fake-betaflight: a stand-in for a Betaflight flight controller's MSP port (tests, the
// bench without hardware). It answers MSP like Betaflight (SET_RAW_RC acks, RAW_IMU, ATTITUDE,
// ANALOG), applies Betaflight's arm-switch logic and its RC-loss failsafe, and logs every RC
// frame it receives to a CSV (receive time in system ns, then the channels in us).
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>

#include "aeroact/fc/msp.hpp"
#include "aeroact/link/stream.hpp"
#include "aeroact/time/time.hpp"

namespace {

using namespace aeroact;
namespace msp = fc::msp;

const char* kUsage = R"(usage: aeroact-fake-betaflight (--pty FILE | --tcp PORT) --log CSV [options]

  --pty FILE        open a pseudo-terminal and write its device path to FILE (the bridge's
                    --device); the FC's UART
  --tcp PORT        listen on 127.0.0.1:PORT (Betaflight SITL's MSP port)
  --log CSV         every RC frame received: receive time (system ns), channels (us)
  --arm-channel N   the arm switch's channel, 1-based (default 5), on above 1700 us
  --throttle-channel N   default 3 (AETR)
  --failsafe-channel N   Betaflight's FAILSAFE mode switch (default none), on above 1700 us
  --voltage V       the battery voltage reported (default 16.0)
  --duration S      stop after S seconds (default: until SIGINT/SIGTERM)

exit codes: 0 stopped, 2 usage, 3 device error
)";

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string pty_file, log_path;
  int tcp_port = -1, arm_channel = 5, throttle_channel = 3, failsafe_channel = 0;
  double voltage = 16.0, duration = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << a << " needs a value\n\n" << kUsage;
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    }
    try {
      if (a == "--pty")
        pty_file = value();
      else if (a == "--tcp")
        tcp_port = std::stoi(value());
      else if (a == "--log")
        log_path = value();
      else if (a == "--arm-channel")
        arm_channel = std::stoi(value());
      else if (a == "--throttle-channel")
        throttle_channel = std::stoi(value());
      else if (a == "--failsafe-channel")
        failsafe_channel = std::stoi(value());
      else if (a == "--voltage")
        voltage = std::stod(value());
      else if (a == "--duration")
        duration = std::stod(value());
      else {
        std::cerr << "unknown argument '" << a << "'\n\n" << kUsage;
        return 2;
      }
    } catch (const std::exception&) {
      std::cerr << a << " needs a number\n\n" << kUsage;
      return 2;
    }
  }
  if (pty_file.empty() == (tcp_port < 0) || log_path.empty()) {
    std::cerr << "give one of --pty and --tcp, and --log\n\n" << kUsage;
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::ofstream log(log_path);
  try {
    std::unique_ptr<link::ByteStream> port;
    std::unique_ptr<link::TcpListener> listener;
    if (!pty_file.empty()) {
      auto pty = link::open_pty();
      std::ofstream(pty_file) << pty.slave_path << "\n";
      port = std::move(pty.master);
      std::cout << "aeroact-fake-betaflight ready: " << pty_file << " -> " << port->describe() << std::endl;
    } else {
      listener = std::make_unique<link::TcpListener>(static_cast<uint16_t>(tcp_port));
      std::cout << "aeroact-fake-betaflight ready: tcp 127.0.0.1:" << listener->port() << std::endl;
    }
    bool armed = false, failsafe = false, failsafe_switch = false;
    int64_t last_rc = 0;
    uint64_t rc_frames = 0, arms = 0, failsafes = 0;
    std::vector<uint16_t> last;
    const auto started = std::chrono::steady_clock::now();
    msp::Version reply_version = msp::Version::V2;
    auto reply = [&](uint16_t command, std::vector<uint8_t> payload) {
      port->write(msp::encode({reply_version, '>', command, 0, std::move(payload)}));
    };
    msp::Parser parser([&](const msp::Frame& f) {
      if (f.direction != '<') return;
      reply_version = f.version;  // Betaflight answers in the version it was asked in
      switch (f.command) {
        case msp::kSetRawRc: {
          const int64_t t = time::system_now_ns();
          last.clear();
          log << t;
          for (size_t k = 0; k + 1 < f.payload.size(); k += 2) {
            last.push_back(msp::get_u16(f.payload, k));
            log << ',' << last.back();
          }
          log << '\n';
          log.flush();
          ++rc_frames;
          last_rc = t;
          const bool switch_on = last.size() >= static_cast<size_t>(arm_channel) && last[arm_channel - 1] > 1700;
          const bool throttle_low =
              last.size() >= static_cast<size_t>(throttle_channel) && last[throttle_channel - 1] < 1050;
          // Betaflight arms on the switch only with the throttle low, disarms on it at once.
          if (!armed && switch_on && throttle_low && !failsafe) {
            armed = true;
            ++arms;
            std::cout << "armed" << std::endl;
          } else if (armed && !switch_on) {
            armed = false;
            std::cout << "disarmed by the switch" << std::endl;
          }
          // The FAILSAFE mode switch (failsafe_switch_mode = STAGE2): Betaflight's procedure flies.
          const bool fs_on = failsafe_channel > 0 && last.size() >= static_cast<size_t>(failsafe_channel) &&
                             last[failsafe_channel - 1] > 1700;
          if (fs_on != failsafe_switch)
            std::cout << (fs_on ? "FAILSAFE switch on" : "FAILSAFE switch off") << (armed ? " (armed)" : "")
                      << std::endl;
          failsafe_switch = fs_on;
          failsafe = false;
          reply(msp::kSetRawRc, {});
          break;
        }
        case msp::kAttitude: {
          std::vector<uint8_t> p;
          for (int16_t v : {int16_t{0}, int16_t{0}, int16_t{90}}) msp::put_u16(p, static_cast<uint16_t>(v));
          reply(msp::kAttitude, p);
          break;
        }
        case msp::kRawImu: {
          std::vector<uint8_t> p;  // level and still: +1 g on z (512 units), no rotation
          for (int16_t v : {int16_t{0}, int16_t{0}, int16_t{512}, int16_t{0}, int16_t{0}, int16_t{0}, int16_t{0},
                            int16_t{0}, int16_t{0}})
            msp::put_u16(p, static_cast<uint16_t>(v));
          reply(msp::kRawImu, p);
          break;
        }
        case msp::kAnalog: {
          std::vector<uint8_t> p = {static_cast<uint8_t>(std::lround(voltage * 10))};
          msp::put_u16(p, 120);                         // mAh drawn
          msp::put_u16(p, 0);                           // rssi
          msp::put_u16(p, static_cast<uint16_t>(350));  // 3.5 A
          msp::put_u16(p, static_cast<uint16_t>(std::lround(voltage * 100)));
          reply(msp::kAnalog, p);
          break;
        }
        default:
          port->write(msp::encode({f.version, '!', f.command, 0, {}}));
      }
    });
    std::vector<uint8_t> buffer(512);
    while (!g_stop) {
      if (duration > 0 && std::chrono::steady_clock::now() - started > std::chrono::duration<double>(duration)) break;
      if (!port) {
        port = listener->accept(std::chrono::milliseconds(100));
        if (port) std::cout << "client connected" << std::endl;
        continue;
      }
      size_t n = 0;
      try {
        n = port->read(buffer, std::chrono::milliseconds(10));
      } catch (const link::LinkError& e) {
        if (listener) {  // the bridge went away: wait for the next one
          std::cout << "client gone: " << e.what() << std::endl;
          port.reset();
          continue;
        }
        // A pty master reads EIO while no one holds the slave open: wait for the bridge.
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      if (n > 0) parser.feed(std::span<const uint8_t>(buffer.data(), n));
      // Betaflight's RC-loss failsafe: no RC for 150 ms (then stage 2 after 1.5 s; here: one stage).
      if (armed && last_rc > 0 && time::system_now_ns() - last_rc > 150'000'000 && !failsafe) {
        failsafe = true;
        ++failsafes;
        std::cout << "RC lost: failsafe" << std::endl;
      }
    }
    const auto& s = parser.stats();
    std::cout << "aeroact-fake-betaflight: " << rc_frames << " RC frames, " << arms << " arms, " << failsafes
              << " RC-loss failsafes, armed at exit " << (armed ? "yes" : "no") << ", MSP frames " << s.frames
              << ", bad checksums " << s.bad_checksum << ", garbage bytes " << s.garbage_bytes << std::endl;
  } catch (const link::LinkError& e) {
    std::cerr << "aeroact-fake-betaflight: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
