// aeroact-chunk: a chunk's world-frame reference samples (CSV) and its validity.
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "aeroact/chunk_tool/chunk_file.hpp"
#include "aeroact/config/config.hpp"

namespace {

const char* kUsage = R"(usage: aeroact-chunk (--file CHUNK.yaml | --example) [options]

Builds the time-indexed world-frame reference of one action chunk (the same code the tracker
uses), prints its samples as CSV and says whether the chunk is valid for the configured vehicle.

chunk file (YAML; timing and limits come from the configuration's 'trajectory' section):
  start: {position: [x, y, z], velocity: [x, y, z], acceleration: [x, y, z], yaw: rad}
  actions: [[r, theta, psi, vx, vy, vz, ax, ay, az], ...]   # p rows, local frame

options:
  --file FILE          the chunk to read ('-' for standard input)
  --example            use a built-in valid example chunk (a climbing left turn)
  --dump-example       print the example chunk as YAML and exit
  --dt S               sample spacing in seconds (default 0.02)
  --from S, --to S     sample window in seconds after t_obs (default 0 .. p * t_data)
  --output FILE        write the CSV here instead of standard output
  --check              only report validity, no CSV
  --config FILE        YAML configuration over deploy/config/defaults.yaml
  --set KEY=VALUE      override one configuration key (repeatable), e.g. trajectory.yaw_rule=endpoint
  -h, --help           this text

The verdict goes to standard error: "valid" or "invalid: <action k> <field>: <reason>".
exit codes: 0 valid, 1 invalid (refused, with its reason), 2 usage, 3 unreadable chunk or configuration
)";

int usage_error(const std::string& message) {
  std::cerr << "aeroact-chunk: " << message << "\n\n" << kUsage;
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  std::string file, output, config_file;
  std::vector<std::string> sets;
  bool example = false, dump_example = false, check_only = false;
  double dt = 0.02, t_from = 0, t_to = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    auto number = [&](double& out) {
      std::string text;
      if (!value(text)) return false;
      try {
        size_t used = 0;
        out = std::stod(text, &used);
        return used == text.size();
      } catch (const std::exception&) {
        return false;
      }
    };
    std::string s;
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--file") {
      if (!value(file)) return usage_error("--file needs a path");
    } else if (a == "--example") {
      example = true;
    } else if (a == "--dump-example") {
      dump_example = true;
    } else if (a == "--check") {
      check_only = true;
    } else if (a == "--dt") {
      if (!number(dt) || !(dt > 0)) return usage_error("--dt needs a positive number of seconds");
    } else if (a == "--from") {
      if (!number(t_from)) return usage_error("--from needs a number of seconds");
    } else if (a == "--to") {
      if (!number(t_to)) return usage_error("--to needs a number of seconds");
    } else if (a == "--output") {
      if (!value(output)) return usage_error("--output needs a path");
    } else if (a == "--config") {
      if (!value(config_file)) return usage_error("--config needs a path");
    } else if (a == "--set") {
      if (!value(s)) return usage_error("--set needs KEY=VALUE");
      sets.push_back(s);
    } else {
      return usage_error("unknown argument '" + a + "'");
    }
  }
  if (!dump_example && example == !file.empty()) return usage_error("give exactly one of --file and --example");

  trajectory::TrajectorySettings settings;
  chunk_tool::ChunkFile chunk;
  try {
    auto cfg = config_file.empty() ? config::Config::defaults() : config::Config::load(config_file);
    for (const auto& assignment : sets) cfg.set(assignment);
    settings = trajectory::TrajectorySettings::from_config(cfg);
    if (dump_example) {
      std::cout << chunk_tool::to_yaml(chunk_tool::example_chunk(settings.spec, settings.yaw));
      return 0;
    }
    if (example) {
      chunk = chunk_tool::example_chunk(settings.spec, settings.yaw);
    } else {
      std::stringstream text;
      if (file == "-") {
        text << std::cin.rdbuf();
      } else {
        std::ifstream in(file);
        if (!in) throw chunk_tool::ChunkFileError(file + ": cannot open");
        text << in.rdbuf();
      }
      chunk = chunk_tool::parse_chunk_yaml(text.str(), file == "-" ? "<stdin>" : file);
    }
  } catch (const std::exception& e) {
    std::cerr << "aeroact-chunk: " << e.what() << "\n";
    return 3;
  }

  const auto verdict =
      trajectory::validate_chunk(chunk.rows, chunk.start, settings.spec, settings.yaw, settings.limits);
  // Rows that fail the shape/finiteness check cannot be sampled meaningfully; others are, so
  // that an infeasible chunk can be inspected where it breaks the limits.
  const bool rows_ok =
      trajectory::check_rows(chunk.rows, settings.spec, settings.limits).ok || (verdict.field.rfind("peak_", 0) == 0);
  if (!check_only && rows_ok && chunk.rows.size() == settings.spec.num_actions * 9) {
    const auto reference = trajectory::ChunkReference::chained(trajectory::actions_from_rows(chunk.rows), chunk.start,
                                                               settings.spec, settings.yaw);
    const double to = t_to >= 0 ? t_to : reference.horizon();
    if (output.empty()) {
      chunk_tool::write_reference_csv(std::cout, reference, t_from, to, dt, settings.gravity);
    } else {
      std::ofstream out(output);
      if (!out) {
        std::cerr << "aeroact-chunk: " << output << ": cannot write\n";
        return 3;
      }
      chunk_tool::write_reference_csv(out, reference, t_from, to, dt, settings.gravity);
    }
  }
  if (verdict.ok) {
    std::cerr << "valid\n";
    return 0;
  }
  std::cerr << "invalid: ";
  if (verdict.action >= 0) std::cerr << "action " << verdict.action << " ";
  std::cerr << verdict.field << ": " << verdict.reason << "\n";
  return 1;
}
