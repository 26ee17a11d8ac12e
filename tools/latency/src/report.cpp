#include "aeroact/latency/report.hpp"

#include <filesystem>
#include <fstream>

#include "aeroact/latency/plot.hpp"
#include "aeroact/recording/catalog.hpp"
#include "aeroact/transport/cdr.hpp"

namespace aeroact::latency {

LoadedReports load_reports(const recording::McapFile& file) {
  const std::string type = transport::type_support<aeroact_msgs::msg::LatencyReport>().name;
  LoadedReports out;
  std::map<uint16_t, bool> wanted;
  for (const auto& [id, ch] : file.channels) {
    wanted[id] = recording::channel_type(file, ch) == type && ch.message_encoding == "cdr";
    if (wanted[id]) out.topics.push_back(ch.topic);
  }
  for (const auto& m : file.messages) {
    if (!wanted[m.channel_id]) continue;
    aeroact_msgs::msg::LatencyReport r;
    if (!transport::deserialize(m.data, r).empty()) {
      ++out.undecodable;
      continue;
    }
    out.chunks.push_back(from_report(r));
  }
  return out;
}

std::vector<std::string> write_report(const std::string& dir, const LatencyAccumulator& acc,
                                      const std::string& source) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> written;
  const auto summaries = acc.summarize();
  {
    const std::string path = dir + "/latency.md";
    std::ofstream md(path);
    md << "# Latency report\n\nSource: " << source << "\n\n"
       << "Stages between consecutive stamps of each chunk, on the onboard time base (the offboard ones "
          "converted with the clock offset the tracker had); end to end = capture -> first command, "
          "accepted chunks only.\n\n"
       << format_markdown(summaries);
    if (!md) throw std::runtime_error("cannot write " + path);
    written.push_back(path);
  }
  {
    const std::string path = dir + "/latency.csv";
    std::ofstream csv(path);
    csv << "vehicle_id,chunk_sequence,capture_s,accepted,refusal,clock_offset_s,clock_offset_uncertainty_s";
    for (const char* n : kStageNames) csv << ",\"" << n << " s\"";
    csv << ",out_of_order\n";
    for (uint32_t id : acc.vehicles())
      for (const auto& c : acc.chunks(id)) {
        csv << c.vehicle_id << "," << c.sequence << "," << static_cast<double>(c.capture_ns) * 1e-9 << ","
            << (c.accepted ? 1 : 0) << ",\"" << c.refusal << "\"," << c.clock_offset_s << ","
            << c.clock_offset_uncertainty_s;
        for (const auto& s : c.stage_s) {
          csv << ",";
          if (s) csv << *s;
        }
        csv << ",\"" << c.out_of_order << "\"\n";
      }
    if (!csv) throw std::runtime_error("cannot write " + path);
    written.push_back(path);
  }
  for (uint32_t id : acc.vehicles()) {
    const std::string tag = "vehicle " + std::to_string(id);
    const std::string h = dir + "/histograms_" + std::to_string(id) + ".png";
    const std::string t = dir + "/time_series_" + std::to_string(id) + ".png";
    write_histograms(h, acc.chunks(id), "Latency stages, " + tag);
    write_time_series(t, acc.chunks(id), "Latency stages over time, " + tag);
    written.push_back(h);
    written.push_back(t);
  }
  return written;
}

}  // namespace aeroact::latency
