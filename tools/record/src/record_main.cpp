// aeroact-record: records DDS topics of the stack to an MCAP file.
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <thread>

#include "aeroact/cli/args.hpp"
#include "aeroact/recording/recorder.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

const char* kUsage = R"(usage: aeroact-record -o FILE.mcap [options] [TOPIC ...]

Records topics to MCAP: CDR payloads as they came off the wire, each type's IDL embedded as its
schema (encoding omgidl), so Foxglove Studio and the MCAP tools open the file without our code.
TOPIC is one of the stack's topics (--list shows them, with their types; its table constant such as
kActionChunk works too) or topic:Type[:qos] for another topic of one of our types
(qos: sensor | control | latched; default sensor, which hears every publisher). Without TOPIC:
every topic of the stack. Topics without a publisher yet start recording when one appears.
Relative names are under this node's namespace (transport.namespace); "/x" is absolute.

options:
  -o, --output FILE      the MCAP file to write (required unless --list)
  --duration S           stop after S seconds (default: until SIGINT/SIGTERM)
  --chunk-kb N           chunk size before it is written out (default 1024); a crash loses at
                         most the open chunk
  --list                 print the stack's topics and types, then exit
  --quiet                no progress line
  --namespace NS         record the stack's topics of vehicle NS (repeatable: a fleet; default
                         transport.namespace); with TOPICs, relative ones are taken in each
)";
const char* kExitCodes =
    "\nexit codes: 0 recorded (stopped by the duration or a signal), 2 usage, 3 configuration/DDS/file error\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  std::string output;
  double duration = 0;
  double chunk_kb = 1024;
  bool list = false, quiet = false;
  std::vector<std::string> specs, namespaces;
  cli::Args args("aeroact-record", std::string(kUsage) + cli::kCommonHelp + kExitCodes, argc, argv);
  args.parse([&](const std::string& a) {
    if (a == "-o" || a == "--output")
      output = args.value();
    else if (a == "--duration")
      duration = args.number();
    else if (a == "--chunk-kb")
      chunk_kb = args.number();
    else if (a == "--list")
      list = true;
    else if (a == "--quiet")
      quiet = true;
    else if (a == "--namespace")
      namespaces.push_back(args.value());
    else if (!a.empty() && a[0] != '-')
      specs.push_back(a);
    else
      return false;
    return true;
  });
  if (!list && output.empty()) args.usage_error("-o FILE.mcap is required");
  if (duration < 0 || chunk_kb <= 0) args.usage_error("--duration and --chunk-kb must be positive");
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const auto cfg = args.load();
    const auto catalog = recording::stack_topics(cfg);
    if (list) {
      for (const auto& t : catalog)
        std::printf("%-26s %-45s %-8s %-19s %s\n", t.topic.c_str(), t.type.c_str(), t.qos.c_str(), t.constant.c_str(),
                    t.publisher.c_str());
      return 0;
    }
    std::vector<recording::CatalogTopic> topics;
    if (specs.empty()) topics = catalog;
    for (const auto& s : specs) topics.push_back(recording::parse_topic_spec(s, catalog));
    if (!namespaces.empty()) {
      // Each relative topic once per vehicle, as an absolute name; absolute ones (/clock) once.
      std::vector<recording::CatalogTopic> per_vehicle;
      for (const auto& t : topics) {
        if (!t.topic.empty() && t.topic[0] == '/') {
          per_vehicle.push_back(t);
          continue;
        }
        for (const auto& ns : namespaces) {
          auto copy = t;
          copy.topic = "/" + ns + "/" + t.topic;
          per_vehicle.push_back(copy);
        }
      }
      topics = per_vehicle;
    }
    auto options = transport::NodeOptions::from_config(cfg, "aeroact_record", transport::process_environment());
    transport::Node node(options);
    recording::McapWriterOptions wo;
    wo.chunk_size = static_cast<size_t>(chunk_kb * 1024);
    recording::McapWriter writer(output, wo);
    writer.add_metadata("aeroact", {{"namespace", namespaces.empty() ? options.ns : [&] {
                                      std::string names;
                                      for (const auto& ns : namespaces) names += (names.empty() ? "" : " ") + ns;
                                      return names;
                                    }()},
                                    {"domain_id", std::to_string(options.domain_id)},
                                    {"implementation", transport::to_string(options.implementation)}});
    uint64_t total = 0;
    {
      recording::Recorder recorder(node, writer, topics);
      std::cout << "aeroact-record ready: " << topics.size() << " topics to " << output << std::endl;
      const auto start = std::chrono::steady_clock::now();
      auto last = start;
      while (!g_stop) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        const auto now = std::chrono::steady_clock::now();
        const double elapsed = std::chrono::duration<double>(now - start).count();
        if (duration > 0 && elapsed >= duration) break;
        if (!quiet && now - last >= std::chrono::seconds(1)) {
          last = now;
          std::fprintf(stderr, "\r%.0f s  %llu messages  %.1f MB", elapsed,
                       static_cast<unsigned long long>(recorder.messages()), writer.bytes_written() / 1e6);
        }
      }
      if (!quiet) std::fprintf(stderr, "\n");
      total = recorder.messages();
      for (const auto& c : recorder.counts())
        if (c.messages) std::cout << "  " << c.topic << ": " << c.messages << " messages\n";
    }  // the recorder unsubscribes before the file is closed
    writer.close();
    std::cout << "aeroact-record: " << total << " messages to " << output << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "aeroact-record: " << e.what() << "\n";
    return 3;
  }
}
