// aeroact-vrpn-server: a stand-in for a VRPN tracker server (Vicon Tracker, Motive) on loopback:
// the tests' fake server. Each connection: cookies, the server's sender and type descriptions,
// and Pos_Quat reports (z-up, the synthetic circle of aeroact-natnet-server) for the trackers
// the client announced back, stamped with the server's clock (system time + --clock-offset).
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <iostream>
#include <map>
#include <set>
#include <thread>

#include "aeroact/link/stream.hpp"
#include "aeroact/mocap/vrpn_codec.hpp"
#include "aeroact/mocap_sim/natnet_server.hpp"
#include "aeroact/time/time.hpp"

namespace {

using namespace aeroact;
namespace vrpn = mocap::vrpn;

const char* kUsage = R"(usage: aeroact-vrpn-server --tracker NAME... [options]

  --tracker NAME    a tracker served (repeat); tracker k flies the synthetic circle about (k, 0, 1.5)
  --port P          TCP port on 127.0.0.1 (default 3883)
  --rate HZ         reports per second per tracker (default 100)
  --clock-offset S  the server's clock is system time + S
  --fault-every N   every Nth report carries a NaN position
  --duration S      stop after S seconds (default: until SIGINT/SIGTERM)

exit codes: 0 stopped, 2 usage, 3 socket error
)";

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> trackers;
  int port = vrpn::kDefaultPort, fault_every = 0;
  double rate = 100, offset_s = 0, duration = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << a << " needs a value\n\n" << kUsage;
        std::exit(2);
      }
      return argv[++i];
    };
    try {
      if (a == "-h" || a == "--help") {
        std::cout << kUsage;
        return 0;
      } else if (a == "--tracker") {
        trackers.push_back(value());
      } else if (a == "--port") {
        port = std::stoi(value());
      } else if (a == "--rate") {
        rate = std::stod(value());
      } else if (a == "--clock-offset") {
        offset_s = std::stod(value());
      } else if (a == "--fault-every") {
        fault_every = std::stoi(value());
      } else if (a == "--duration") {
        duration = std::stod(value());
      } else {
        std::cerr << "unknown argument '" << a << "'\n\n" << kUsage;
        return 2;
      }
    } catch (const std::exception&) {
      std::cerr << a << " needs a number\n\n" << kUsage;
      return 2;
    }
  }
  if (trackers.empty() || !(rate > 0)) {
    std::cerr << "give --tracker NAME and a positive --rate\n\n" << kUsage;
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  const int64_t offset_ns = static_cast<int64_t>(offset_s * 1e9);
  uint64_t reports = 0, faults = 0, sessions = 0;
  try {
    link::TcpListener listener(static_cast<uint16_t>(port));
    std::cout << "aeroact-vrpn-server ready: tcp 127.0.0.1:" << listener.port() << std::endl;
    const auto started = std::chrono::steady_clock::now();
    auto over = [&] {
      return g_stop ||
             (duration > 0 && std::chrono::steady_clock::now() - started > std::chrono::duration<double>(duration));
    };
    while (!over()) {
      auto client = listener.accept(std::chrono::milliseconds(100));
      if (!client) continue;
      ++sessions;
      try {
        client->write(vrpn::cookie(7, 35));
        // Our ids: sender 0 the control sender, 1.. the trackers; a few types besides Pos_Quat.
        const std::vector<std::string> types = {"vrpn_Tracker Velocity", vrpn::kPosQuatType, "vrpn_Base ping"};
        auto now = [&] { return time::system_now_ns() + offset_ns; };
        client->write(
            vrpn::encode_message(0, vrpn::kSenderDescription, now(), vrpn::encode_description(vrpn::kControlSender)));
        for (size_t i = 0; i < trackers.size(); ++i)
          client->write(vrpn::encode_message(static_cast<int32_t>(i + 1), vrpn::kSenderDescription, now(),
                                             vrpn::encode_description(trackers[i])));
        for (size_t i = 0; i < types.size(); ++i)
          client->write(vrpn::encode_message(static_cast<int32_t>(i), vrpn::kTypeDescription, now(),
                                             vrpn::encode_description(types[i])));
        std::vector<uint8_t> cookie_in, buffer(4096);
        vrpn::StreamReader reader;
        std::set<std::string> wanted_senders, wanted_types;
        const auto period = std::chrono::duration<double>(1.0 / rate);
        auto next = std::chrono::steady_clock::now();
        while (!over()) {
          const size_t n = client->read(buffer, std::chrono::milliseconds(1));
          size_t used = 0;
          while (cookie_in.size() < vrpn::kCookieSize && used < n) cookie_in.push_back(buffer[used++]);
          if (used < n)
            reader.feed(std::span<const uint8_t>(buffer.data() + used, n - used), [&](const vrpn::Message& m) {
              // The client's announcements: which names it wants (as a VRPN server maps them).
              if (m.header.type == vrpn::kSenderDescription) wanted_senders.insert(vrpn::decode_description(m.payload));
              if (m.header.type == vrpn::kTypeDescription) wanted_types.insert(vrpn::decode_description(m.payload));
            });
          if (std::chrono::steady_clock::now() < next) continue;
          next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
          if (cookie_in.size() < vrpn::kCookieSize || !wanted_types.contains(vrpn::kPosQuatType)) continue;
          const int64_t t = time::system_now_ns();
          for (size_t i = 0; i < trackers.size(); ++i) {
            if (!wanted_senders.contains(trackers[i])) continue;
            const auto s = mocap_sim::synthetic_pose_z_up(static_cast<int>(i), t);
            vrpn::PosQuat p;
            p.position = {s.position[0], s.position[1], s.position[2]};
            p.orientation = {s.orientation[1], s.orientation[2], s.orientation[3], s.orientation[0]};
            if (fault_every > 0 && (reports + 1) % static_cast<uint64_t>(fault_every) == 0) {
              p.position[0] = std::nan("");
              ++faults;
            }
            client->write(
                vrpn::encode_message(static_cast<int32_t>(i + 1), 1, t + offset_ns, vrpn::encode_pos_quat(p)));
            ++reports;
          }
        }
      } catch (const std::exception& e) {
        std::cout << "client gone: " << e.what() << std::endl;
      }
    }
  } catch (const link::LinkError& e) {
    std::cerr << "aeroact-vrpn-server: " << e.what() << "\n";
    return 3;
  }
  std::cout << "aeroact-vrpn-server: " << reports << " reports (" << faults << " malformed) over " << sessions
            << " connections" << std::endl;
  return 0;
}
