// aeroact-natnet-server: a stand-in for OptiTrack Motive's NatNet streaming (tests, SITL).
#include <cmath>
#include <cstring>
#include <iostream>
#include <thread>

#include "aeroact/log/log.hpp"
#include "aeroact/mocap/axes.hpp"
#include "aeroact/mocap_sim/natnet_server.hpp"
#include "aeroact/msg/geometry_msgs.hpp"
#include "aeroact/runner/runner.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/topics/topics.hpp"

namespace {

using namespace aeroact;
namespace natnet = mocap::natnet;

const char* kUsage = R"(usage: aeroact-natnet-server [options] (--synthetic | --from-dds) --body NAME:ID[:NAMESPACE]...

Serves NatNet as OptiTrack Motive does (CONNECT/SERVERINFO, MODELDEF, echo clock exchange,
multicast or unicast frames), Y-up like Motive's default. The source of the poses:
  --synthetic            each body flies a known circle at --rate Hz (the tests' fake Motive)
  --from-dds             each body's PoseStamped on <NAMESPACE>/<--topic> (z-up, capture-stamped)
                         goes out as a frame when it arrives: the simulator's mocap as NatNet

options:
  --body NAME:ID[:NS]    a streamed rigid body (Motive's asset name, streaming id, DDS namespace)
  --topic NAME           --from-dds: the pose topic in each namespace (default sim/mocap_pose)
  --address A            command socket and multicast interface (default 127.0.0.1)
  --port P               command port (default 1510)
  --data-port P          data port (default 1511)
  --unicast              send frames to each connected client instead of the multicast group
  --group G              multicast group (default 239.255.42.99)
  --natnet-version V     the layout served: 2.0 .. 4.1 (default 3.0)
  --up-axis y|z          the frame streamed (default y, as Motive)
  --rate HZ              --synthetic: frames per second (default 120)
  --duration S           stop after S seconds (default: until SIGINT/SIGTERM)
  --clock-offset S       the server's clock is system time + S (a mocap PC's own clock)
  --fault-every N        every Nth frame goes out malformed, cycling: truncated, a corrupt
                         rigid-body count, a header that claims more bytes, a NaN position
)";

struct Flags {
  bool synthetic = false, from_dds = false;
  std::vector<std::pair<mocap_sim::StreamedBody, std::string>> bodies;
  std::string topic = "sim/mocap_pose";
  mocap_sim::ServerSettings server;
  mocap::UpAxis up = mocap::UpAxis::Y;
  double rate = 120, duration = 0;
  int fault_every = 0;
};
Flags g_flags;

bool flag(cli::Args& args, const std::string& a) {
  auto& f = g_flags;
  if (a == "--synthetic") {
    f.synthetic = true;
  } else if (a == "--from-dds") {
    f.from_dds = true;
  } else if (a == "--body") {
    const std::string v = args.value();
    const auto c1 = v.find(':');
    if (c1 == std::string::npos || c1 == 0) args.usage_error("--body '" + v + "': expected NAME:ID[:NAMESPACE]");
    const auto c2 = v.find(':', c1 + 1);
    mocap_sim::StreamedBody b{v.substr(0, c1), 0};
    try {
      b.id = std::stoi(v.substr(c1 + 1, c2 == std::string::npos ? std::string::npos : c2 - c1 - 1));
    } catch (const std::exception&) {
      args.usage_error("--body '" + v + "': the id is not a number");
    }
    f.bodies.push_back({b, c2 == std::string::npos ? "" : v.substr(c2 + 1)});
  } else if (a == "--topic") {
    f.topic = args.value();
  } else if (a == "--address") {
    f.server.address = args.value();
  } else if (a == "--port") {
    f.server.command_port = static_cast<uint16_t>(args.number());
  } else if (a == "--data-port") {
    f.server.data_port = static_cast<uint16_t>(args.number());
  } else if (a == "--unicast") {
    f.server.multicast = false;
  } else if (a == "--group") {
    f.server.multicast_group = args.value();
  } else if (a == "--natnet-version") {
    const std::string v = args.value();
    try {
      f.server.version = natnet::parse_version(v);
    } catch (const std::invalid_argument& e) {
      args.usage_error(e.what());
    }
    if (!natnet::is_supported(f.server.version)) args.usage_error("--natnet-version " + v + ": 2.0 .. 4.1");
  } else if (a == "--up-axis") {
    try {
      f.up = mocap::parse_up_axis(args.value());
    } catch (const std::invalid_argument& e) {
      args.usage_error(e.what());
    }
  } else if (a == "--rate") {
    f.rate = args.number();
    if (!(f.rate > 0 && f.rate <= 2000)) args.usage_error("--rate must be in (0, 2000]");
  } else if (a == "--duration") {
    f.duration = args.number();
  } else if (a == "--clock-offset") {
    f.server.clock_offset_s = args.number();
  } else if (a == "--fault-every") {
    f.fault_every = static_cast<int>(args.number());
  } else {
    return false;
  }
  return true;
}

// A z-up pose as Motive streams it (Y-up unless --up-axis z): the inverse of mocap::to_z_up.
natnet::RigidBody motive_body(int32_t id, const Eigen::Vector3d& p, const Eigen::Quaterniond& q, mocap::UpAxis up) {
  const Eigen::Quaterniond r = up == mocap::UpAxis::Y
                                   ? Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()))
                                   : Eigen::Quaterniond::Identity();
  const Eigen::Vector3d pm = r * p;
  const Eigen::Quaterniond qm = r * q * r.conjugate();
  natnet::RigidBody b;
  b.id = id;
  b.position = {static_cast<float>(pm.x()), static_cast<float>(pm.y()), static_cast<float>(pm.z())};
  b.orientation = {static_cast<float>(qm.x()), static_cast<float>(qm.y()), static_cast<float>(qm.z()),
                   static_cast<float>(qm.w())};
  b.mean_error = 0.0004f;
  return b;
}

// Fault injection: the k-th malformed frame of the cycle, from a good one (no markers, so the
// offsets are fixed: frame number, marker sets, other markers, then the rigid bodies; 4.1 puts a
// size after each count).
std::vector<uint8_t> malformed(std::vector<uint8_t> packet, uint64_t k, const natnet::Version& v) {
  const size_t count_field = v.at_least(4, 1) ? 8 : 4;
  const size_t rigid_body_count = 4 + 4 + 2 * count_field;
  switch (k % 4) {
    case 0:  // truncated (a lost IP fragment)
      packet.resize(packet.size() / 2);
      break;
    case 1: {  // a corrupt rigid-body count
      const int32_t huge = 50'000'000;
      std::memcpy(packet.data() + rigid_body_count, &huge, 4);
      break;
    }
    case 2: {  // the header claims more than arrived
      const auto more = static_cast<uint16_t>(packet.size());
      std::memcpy(packet.data() + 2, &more, 2);
      break;
    }
    default: {  // a NaN x of the first rigid body (after its id)
      const float nan = std::nanf("");
      std::memcpy(packet.data() + rigid_body_count + count_field + 4, &nan, 4);
    }
  }
  return packet;
}

runner::Running start(const config::Config&, transport::Node& node) {
  const auto& f = g_flags;
  if (f.synthetic == f.from_dds) throw std::invalid_argument("give one of --synthetic and --from-dds");
  if (f.bodies.empty()) throw std::invalid_argument("no --body NAME:ID");
  std::vector<mocap_sim::StreamedBody> bodies;
  for (const auto& b : f.bodies) bodies.push_back(b.first);
  auto server = std::make_shared<mocap_sim::NatNetServer>(f.server, bodies);
  auto faults = std::make_shared<std::atomic<uint64_t>>(0);
  auto send = [server, faults](std::vector<natnet::RigidBody> frame_bodies, int64_t capture_ns) {
    const auto& fl = g_flags;
    if (fl.fault_every > 0 && (server->frames_sent() + 1) % static_cast<uint64_t>(fl.fault_every) == 0) {
      natnet::Frame fr;
      fr.rigid_bodies = frame_bodies;
      server->send_raw(malformed(natnet::encode_frame(fr, fl.server.version), (*faults)++, fl.server.version));
    }
    server->send_frame(std::move(frame_bodies), capture_ns);
  };
  struct Kept {
    std::shared_ptr<mocap_sim::NatNetServer> server;
    std::vector<std::shared_ptr<void>> subscriptions;
  };
  auto kept = std::make_shared<Kept>();
  kept->server = server;
  const std::string where = (f.server.multicast ? "multicast " + f.server.multicast_group : std::string("unicast")) +
                            " data port " + std::to_string(f.server.data_port) + ", command port " +
                            std::to_string(f.server.command_port) + ", NatNet " + f.server.version.to_string();
  const auto started = std::chrono::steady_clock::now();
  auto over = [started](const std::atomic<bool>& stop) {
    return stop || (g_flags.duration > 0 &&
                    std::chrono::steady_clock::now() - started > std::chrono::duration<double>(g_flags.duration));
  };
  auto summary = [server, faults] {
    return std::to_string(server->frames_sent()) + " frames sent, " + std::to_string(faults->load()) + " malformed, " +
           std::to_string(server->clients()) + " clients";
  };
  if (f.synthetic) {
    auto run = [send, over](const std::atomic<bool>& stop) {
      const auto period = std::chrono::duration<double>(1.0 / g_flags.rate);
      auto next = std::chrono::steady_clock::now();
      while (!over(stop)) {
        next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
        std::this_thread::sleep_until(next);
        const int64_t capture = time::system_now_ns() - 5'000'000;  // exposure ~5 ms before sending
        std::vector<natnet::RigidBody> frame;
        for (size_t i = 0; i < g_flags.bodies.size(); ++i) {
          const auto s = mocap_sim::synthetic_pose_z_up(static_cast<int>(i), capture);
          frame.push_back(motive_body(g_flags.bodies[i].first.id, {s.position[0], s.position[1], s.position[2]},
                                      {s.orientation[0], s.orientation[1], s.orientation[2], s.orientation[3]},
                                      g_flags.up));
        }
        send(std::move(frame), capture);
      }
    };
    return {.keep = kept, .ready = "synthetic, " + where, .run = run, .summary = summary};
  }
  for (const auto& [body, ns] : f.bodies) {
    const int32_t id = body.id;
    transport::Topic<geometry_msgs::msg::PoseStamped> topic{f.topic, transport::Qos::sensor(20), ns};
    auto sub = node.create_subscription(
        topic, [send, id](const geometry_msgs::msg::PoseStamped& m, const transport::SampleInfo&) {
          const auto& p = m.pose().position();
          const auto& q = m.pose().orientation();
          send({motive_body(id, {p.x(), p.y(), p.z()}, {q.w(), q.x(), q.y(), q.z()}, g_flags.up)},
               time::to_ns(m.header().stamp()));
        });
    kept->subscriptions.push_back(std::shared_ptr<void>(std::move(sub)));
  }
  auto run = [over](const std::atomic<bool>& stop) {
    while (!over(stop)) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  };
  return {.keep = kept, .ready = "from DDS " + f.topic + ", " + where, .run = run, .summary = summary};
}

}  // namespace

int main(int argc, char** argv) {
  return runner::run({.name = "aeroact-natnet-server",
                      .node_name = "aeroact_natnet_server",
                      .usage = kUsage,
                      .takes_vehicle_id = false,
                      .takes_sim_time = false,
                      .flag = flag,
                      .start = start},
                     argc, argv);
}
