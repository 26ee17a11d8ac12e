// aeroact-bench-transport: round-trip latency of our typed API, per backend pairing, for a
// policy-sized ActionChunk and a 640x480 rgb8 Image, next to the vendors' own: Cyclone's ddsperf
// and a bare Fast DDS ping-pong (bare_fastdds.hpp) at the same payload sizes. Ping and pong are
// separate processes, as in ddsperf, and the next ping is sent from the pong callback, as
// ddsperf does, so all measure the same loop.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/sensor_msgs.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/transport/node.hpp"
#include "bare_fastdds.hpp"
#include "round_trips.hpp"

namespace {

using namespace aeroact;
using transport::Implementation;

const char* kUsage = R"(usage: aeroact-bench-transport [options]

Ping-pong round trips over the AeroAct transport for every backend pairing, for a 1 KB
ActionChunk and a 640x480 rgb8 Image, next to each vendor's own loop at the same sizes:
Cyclone's ddsperf and a bare Fast DDS ping-pong (Fast DDS's API, a hand-written octet type, the
same QoS and transports, none of our layer). Prints p50/p90/p99 round-trip times and the ratio
of ours to the same vendor's reference (ddsperf prints half round trips; they are doubled here).

options:
  --samples N         round trips per pairing for the chunk (default 5000)
  --image-samples N   round trips per pairing for the image (default 200)
  --domain N          DDS domain id (default 77); traffic stays on 127.0.0.1
  --network MODE      loopback (default: Fast DDS over shared memory on one host) | unicast
                      (127.0.0.1 over UDP only: what two hosts would use, without the wire)
  --no-ddsperf        skip the ddsperf reference
  -h, --help          this text

exit codes: 0 done, 1 a pairing failed, 2 usage
)";

std::atomic<bool> g_stop{false};

// ddsperf ping/pong is reliable keep-last-1.
transport::Qos bench_qos() {
  return transport::Qos::control(1);
}

bool g_unicast = false;  // --network unicast: UDP on 127.0.0.1, no shared memory

transport::NodeOptions options_for(Implementation impl, uint32_t domain, const std::string& name) {
  transport::NodeOptions o;
  o.name = name;
  o.ns = "bench";
  o.implementation = impl;
  o.domain_id = domain;
  o.network = g_unicast ? transport::NetworkMode::Unicast : transport::NetworkMode::Loopback;
  if (g_unicast) o.interface_address = "127.0.0.1", o.peers = {"127.0.0.1"};
  return o;
}

aeroact_msgs::msg::ActionChunk make_chunk() {
  aeroact_msgs::msg::ActionChunk c;
  c.model_id("aeroact-wan2.1-1.3b");
  c.header().frame_id("local");
  for (size_t i = 0; i < c.actions().size(); ++i) c.actions()[i] = static_cast<float>(i) * 0.01f;
  return c;
}

sensor_msgs::msg::Image make_image() {
  sensor_msgs::msg::Image img;
  img.height(480);
  img.width(640);
  img.encoding("rgb8");
  img.step(640 * 3);
  img.data().assign(640 * 480 * 3, 0x5a);
  return img;
}

// Sequence numbers ride in header.stamp.nanosec (both types have a header).
template <class T>
int pong_main(Implementation impl, uint32_t domain) {
  transport::Node node(options_for(impl, domain, "bench-pong"));
  auto pub = node.create_publisher<T>("pong", bench_qos());
  auto sub = node.create_subscription<T>("ping", bench_qos(),
                                         [&](const T& m, const transport::SampleInfo&) { pub->publish(m); });
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return 0;
}

struct Stats {
  double p50 = NAN, p90 = NAN, p99 = NAN;
  size_t n = 0;
};

Stats percentiles(std::vector<double> us) {
  Stats s;
  s.n = us.size();
  if (us.empty()) return s;
  std::sort(us.begin(), us.end());
  auto at = [&](double q) {
    return us[std::min(us.size() - 1, static_cast<size_t>(q * static_cast<double>(us.size())))];
  };
  s.p50 = at(0.5);
  s.p90 = at(0.9);
  s.p99 = at(0.99);
  return s;
}

template <class T>
Stats ping(Implementation impl, uint32_t domain, T sample, size_t count, const std::string& self, Implementation peer) {
  const std::string type_arg = std::is_same_v<T, sensor_msgs::msg::Image> ? "image" : "chunk";
  process::ChildProcess pong({self, "--pong", type_arg, "--implementation", transport::to_string(peer), "--domain",
                              std::to_string(domain), "--network", g_unicast ? "unicast" : "loopback"});
  transport::Node node(options_for(impl, domain, "bench-ping"));
  auto pub = node.create_publisher<T>("ping", bench_qos());
  bench::RoundTrips trips(count, [&](uint32_t seq) {
    sample.header().stamp().nanosec(seq);
    pub->publish(sample);
  });
  auto sub = node.create_subscription<T>("pong", bench_qos(), [&](const T& m, const transport::SampleInfo&) {
    trips.on_echo(m.header().stamp().nanosec());
  });
  const auto rtts = trips.run([&] { return pub->status().matched >= 1 && sub->status().matched >= 1; });
  sub.reset();
  return percentiles(rtts);  // n 0: it did not finish
}

// Runs ddsperf pong + ping at `size` bytes and returns round-trip percentiles (2 x what it prints).
Stats ddsperf(uint32_t domain, size_t size, int seconds) {
  const std::string xml = transport::cyclonedds_network_xml(options_for(Implementation::CycloneDds, domain, "ddsperf"));
  const std::string log = "/tmp/aeroact-bench-ddsperf-" + std::to_string(getpid()) + ".log";
  std::map<std::string, std::string> env{{"CYCLONEDDS_URI", xml}};
  process::ChildProcess pong(
      {"/usr/bin/ddsperf", "-i", std::to_string(domain), "-D", std::to_string(seconds + 5), "pong"}, env, "/dev/null");
  process::ChildProcess ping({"/usr/bin/ddsperf", "-i", std::to_string(domain), "-D", std::to_string(seconds), "ping",
                              "size", std::to_string(size)},
                             env, log);
  ping.wait(std::chrono::seconds(seconds + 30));
  pong.stop();
  std::ifstream in(log);
  std::string line;
  std::regex re(R"(size (\d+) mean ([\d.]+)us min ([\d.]+)us 50% ([\d.]+)us 90% ([\d.]+)us 99% ([\d.]+)us)");
  std::vector<Stats> per_second;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, re)) {
      Stats s;
      s.p50 = 2 * std::stod(m[4]);
      s.p90 = 2 * std::stod(m[5]);
      s.p99 = 2 * std::stod(m[6]);
      s.n = 1;
      per_second.push_back(s);
    }
  }
  std::remove(log.c_str());
  if (per_second.size() > 1) per_second.erase(per_second.begin());  // first second: warm-up
  Stats avg;
  if (per_second.empty()) return avg;
  avg.p50 = avg.p90 = avg.p99 = 0;
  for (const auto& s : per_second) {
    avg.p50 += s.p50 / static_cast<double>(per_second.size());
    avg.p90 += s.p90 / static_cast<double>(per_second.size());
    avg.p99 += s.p99 / static_cast<double>(per_second.size());
  }
  avg.n = per_second.size();
  return avg;
}

}  // namespace

int main(int argc, char** argv) {
  size_t samples = 5000, image_samples = 200;
  uint32_t domain = 77;
  bool run_ddsperf = true;
  std::string pong_kind, impl_text;
  long bare_pong = -1;
  bool bare_shm = true;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "aeroact-bench-transport: " << a << " needs a value\n" << kUsage;
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--samples")
      samples = std::stoul(value());
    else if (a == "--image-samples")
      image_samples = std::stoul(value());
    else if (a == "--domain")
      domain = static_cast<uint32_t>(std::stoul(value()));
    else if (a == "--no-ddsperf")
      run_ddsperf = false;
    else if (a == "--network") {
      const std::string n = value();
      if (n != "loopback" && n != "unicast") {
        std::cerr << "aeroact-bench-transport: --network loopback | unicast, not '" << n << "'\n";
        return 2;
      }
      g_unicast = n == "unicast";
    } else if (a == "--bare-pong")
      bare_pong = std::stol(value());
    else if (a == "--shm" || a == "--no-shm")
      bare_shm = a == "--shm";
    else if (a == "--pong")
      pong_kind = value();
    else if (a == "--implementation")
      impl_text = value();
    else {
      std::cerr << "aeroact-bench-transport: unknown argument '" << a << "'\n" << kUsage;
      return 2;
    }
  }
  if (bare_pong >= 0) {  // child role: the bare Fast DDS reference's pong
    std::signal(SIGTERM, [](int) { g_stop = true; });
    return bench::bare_fastdds_pong({domain, static_cast<size_t>(bare_pong), bare_shm}, g_stop);
  }
  if (!pong_kind.empty()) {  // child role
    std::signal(SIGTERM, [](int) { g_stop = true; });
    Implementation impl{};
    if (!transport::parse_implementation(impl_text, impl)) return 2;
    return pong_kind == "image" ? pong_main<sensor_msgs::msg::Image>(impl, domain)
                                : pong_main<aeroact_msgs::msg::ActionChunk>(impl, domain);
  }

  const std::string self = process::executable_dir() + "/aeroact-bench-transport";
  const auto chunk = make_chunk();
  const auto image = make_image();
  const size_t chunk_bytes = transport::serialize(chunk).size();
  const size_t image_bytes = transport::serialize(image).size();
  // The vendors' own loops, per payload: Cyclone's ddsperf, Fast DDS bare.
  std::map<std::string, Stats> reference, bare;
  if (run_ddsperf) {
    std::cout << "ddsperf reference (Cyclone's own tool, same network configuration)...\n" << std::flush;
    reference["chunk"] = ddsperf(domain, chunk_bytes, 4);
    reference["image"] = ddsperf(domain, image_bytes, 4);
  }
  std::cout << "bare Fast DDS reference (" << (g_unicast ? "UDP on 127.0.0.1" : "shared memory") << ")...\n"
            << std::flush;
  // The payload less the 12 bytes of its own header: the same bytes on the wire as ours.
  bare["chunk"] = percentiles(bench::bare_fastdds_ping({domain, chunk_bytes - 12, !g_unicast}, samples, self));
  bare["image"] = percentiles(bench::bare_fastdds_ping({domain, image_bytes - 12, !g_unicast}, image_samples, self));
  const std::pair<Implementation, Implementation> pairings[] = {
      {Implementation::FastDds, Implementation::FastDds},
      {Implementation::CycloneDds, Implementation::CycloneDds},
      {Implementation::FastDds, Implementation::CycloneDds},
      {Implementation::CycloneDds, Implementation::FastDds}};
  std::cout << "\nround trip (microseconds), ping process -> pong process -> ping process\n";
  std::cout << std::left << std::setw(8) << "payload" << std::setw(9) << "bytes" << std::setw(26) << "ping -> pong"
            << std::right << std::setw(10) << "p50" << std::setw(10) << "p90" << std::setw(10) << "p99" << std::setw(8)
            << "n" << std::setw(14) << "vendor p50" << std::setw(9) << "ratio"
            << "\n";
  bool ok = true;
  // `ref`: the same vendor's own loop (ours on one vendor against its bare loop); none for the
  // references themselves and the mixed pairings.
  auto row = [&](const std::string& kind, size_t bytes, const std::string& label, const Stats& s, const Stats& ref) {
    std::cout << std::left << std::setw(8) << kind << std::setw(9) << bytes << std::setw(26) << label << std::right
              << std::fixed << std::setprecision(1) << std::setw(10) << s.p50 << std::setw(10) << s.p90 << std::setw(10)
              << s.p99 << std::setw(8) << s.n;
    if (ref.n > 0)
      std::cout << std::setw(14) << ref.p50 << std::setw(8) << std::setprecision(2) << s.p50 / ref.p50 << "x";
    std::cout << "\n" << std::flush;
    ok = ok && s.n > 0;
  };
  auto vendor = [&](const std::string& kind, Implementation a, Implementation b) {
    if (a != b) return Stats{};
    return a == Implementation::FastDds ? bare[kind] : reference.count(kind) ? reference[kind] : Stats{};
  };
  for (const std::string kind : {"chunk", "image"}) {
    const size_t bytes = kind == "chunk" ? chunk_bytes : image_bytes;
    if (run_ddsperf) row(kind, bytes, "ddsperf (cyclone)", reference[kind], {});
    row(kind, bytes, "bare fastdds", bare[kind], {});
    for (auto [a, b] : pairings) {
      const std::string label = transport::to_string(a) + " -> " + transport::to_string(b);
      const Stats s =
          kind == "chunk" ? ping(a, domain, chunk, samples, self, b) : ping(a, domain, image, image_samples, self, b);
      row(kind, bytes, label, s, vendor(kind, a, b));
    }
  }
  return ok ? 0 : 1;
}
