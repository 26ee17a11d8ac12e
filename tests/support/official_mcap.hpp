#pragma once
// Our MCAP files read by the official reader: tests/mcap/check_mcap.mjs runs @mcap/core (streamed
// and indexed) and decodes every message with the IDL embedded in the file
// (@foxglove/omgidl-serialization). Needs Node.js and `npm ci --prefix tests/mcap` (.ci/run and
// deploy/test.sh install them).
#include <array>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace aeroact::test {

struct OfficialRead {
  int exit_code = -1;
  std::string output;
  std::map<std::string, std::string> schema_encoding;   // schema name -> encoding
  std::map<std::string, std::string> channel_schema;    // topic -> schema name
  std::map<std::string, std::string> channel_encoding;  // topic -> message encoding
  std::map<std::string, uint64_t> counts, streamed;     // topic -> messages (indexed / streamed)
  uint64_t decoded = 0;
  uint64_t statistics_messages = 0;
  std::map<std::string, std::string> values;  // "topic:path" -> JSON of the first message's field
};

inline OfficialRead read_with_official_reader(const std::string& path, const std::vector<std::string>& fields = {}) {
  std::string cmd = "node " AEROACT_SOURCE_DIR "/tests/mcap/check_mcap.mjs '" + path + "'";
  for (const auto& f : fields) cmd += " --field '" + f + "'";
  cmd += " 2>&1";
  OfficialRead r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  while (fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::istringstream in(r.output);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string kind;
    l >> kind;
    if (kind == "schema") {
      std::string id, enc, name;
      l >> id >> enc >> name;
      r.schema_encoding[name] = enc;
    } else if (kind == "channel") {
      std::string id, topic, schema, enc;
      l >> id >> topic >> schema >> enc;
      r.channel_schema[topic] = schema;
      r.channel_encoding[topic] = enc;
    } else if (kind == "count" || kind == "streamed") {
      std::string topic;
      uint64_t n = 0;
      l >> topic >> n;
      (kind == "count" ? r.counts : r.streamed)[topic] = n;
    } else if (kind == "decoded") {
      l >> r.decoded;
    } else if (kind == "statistics") {
      l >> r.statistics_messages;
    } else if (kind == "value") {
      std::string topic, field, value;
      l >> topic >> field;
      std::getline(l >> std::ws, value);
      r.values[topic + ":" + field] = value;
    }
  }
  return r;
}

}  // namespace aeroact::test
