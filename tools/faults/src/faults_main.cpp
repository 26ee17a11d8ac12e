// aeroact-faults: the fault matrix (matrix.hpp) flown as SITL missions of the whole stack.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "aeroact/cli/args.hpp"
#include "aeroact/faults/runner.hpp"
#include "aeroact/process/child_process.hpp"

namespace {

const char* kUsage = R"(usage: aeroact-faults [--case NAME]... [options]

Flies the fault matrix: for each case a SITL mission of the whole stack (aeroact-launch,
deploy/launch/sitl_faults.yaml: simulator, estimator, safety monitor, tracker, inference
service) with one fault injected while the policy flies - processes killed or stopped, mocap
dropouts, hostile chunks from a stranger on the domain, operator commands in wrong states - and
checks what the stack did: the flight-mode sequence, the failsafe's reason and delay, the final
state (landed and disarmed), no collision, inside the fence, every bad input refused with the
rule it broke. Prints the matrix as a Markdown table. About 30 s per case.

options:
  --case NAME            run this case (repeatable; default: all)
  --list                 list the cases and exit
  --out DIR              where each case's process logs go (default build/faults)
  --table FILE           also write the table to FILE
  --domain N             DDS domain id of the flights (default: ROS_DOMAIN_ID, else 0)
  --source DIR           the source tree (default: the current directory)
  --keystore DIR         fly secured: every process on Fast DDS with DDS Security, identities
                         from DIR (deploy/security/make_keystore.sh)
  -h, --help             this text

exit codes: 0 every case passed, 1 a case failed, 2 usage, 3 the matrix could not run
)";

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  std::vector<std::string> names;
  std::string out = "build/faults", table_file, source = ".", keystore;
  bool list = false;
  long domain = std::getenv("ROS_DOMAIN_ID") ? std::atol(std::getenv("ROS_DOMAIN_ID")) : 0;
  cli::Args args("aeroact-faults", kUsage, argc, argv);
  args.parse([&](const std::string& a) {
    if (a == "--case")
      names.push_back(args.value());
    else if (a == "--list")
      list = true;
    else if (a == "--out")
      out = args.value();
    else if (a == "--table")
      table_file = args.value();
    else if (a == "--source")
      source = args.value();
    else if (a == "--keystore")
      keystore = args.value();
    else
      return false;
    return true;
  });
  try {
    // --domain is a common flag (a config key): read it back from there.
    const auto cfg = args.load();
    if (cfg.get<int>("transport.domain_id") != 0) domain = cfg.get<int>("transport.domain_id");
  } catch (const std::exception& e) {
    std::cerr << "aeroact-faults: " << e.what() << "\n";
    return 3;
  }
  const auto matrix = faults::default_matrix();
  if (list) {
    for (const auto& c : matrix) std::cout << c.name << "  " << c.description << "\n";
    return 0;
  }
  std::vector<faults::Case> cases;
  for (const auto& n : names) {
    const auto* c = faults::find_case(matrix, n);
    if (!c) {
      std::cerr << "aeroact-faults: no case '" << n << "' (--list shows them)\n";
      return 2;
    }
    cases.push_back(*c);
  }
  if (cases.empty()) cases = matrix;
  std::error_code ec;
  const auto out_abs = std::filesystem::absolute(out, ec);
  const std::string keystore_abs = keystore.empty() ? "" : std::filesystem::absolute(keystore, ec).string();
  if (chdir(source.c_str()) != 0 || !std::filesystem::exists("deploy/launch/sitl_faults.yaml")) {
    std::cerr << "aeroact-faults: " << source << " is not the source tree (no deploy/launch/sitl_faults.yaml)\n";
    return 3;
  }
  faults::RunnerOptions options;
  options.build_dir = std::filesystem::path(process::executable_dir()).parent_path().parent_path().string();
  options.out_dir = out_abs.string();
  options.domain_id = static_cast<uint32_t>(domain);
  options.keystore = keystore_abs;
  options.progress = [](const std::string& line) { std::cout << line << std::endl; };
  std::vector<faults::FlightRecord> records;
  std::vector<std::vector<std::string>> misses;
  bool all_pass = true;
  for (size_t i = 0; i < cases.size(); ++i) {
    std::cout << "[" << i + 1 << "/" << cases.size() << "] " << cases[i].name << ": " << cases[i].description
              << std::endl;
    try {
      records.push_back(faults::run_case(cases[i], options));
    } catch (const std::exception& e) {
      faults::FlightRecord failed;
      failed.error = e.what();
      records.push_back(failed);
    }
    misses.push_back(faults::judge(cases[i], records.back()));
    for (const auto& r : records.back().refusals)
      std::cout << "  " << r.what << ": "
                << (!r.answered  ? "no answer"
                    : r.accepted ? "ACCEPTED"
                                 : "refused: " + r.reason)
                << "\n";
    for (const auto& m : misses.back()) std::cout << "  MISS " << m << "\n";
    std::cout << "  " << (misses.back().empty() ? "pass" : "FAIL") << std::endl;
    all_pass = all_pass && misses.back().empty();
  }
  const auto table = faults::format_table(cases, records, misses);
  std::cout << "\n" << table;
  if (!table_file.empty()) std::ofstream(table_file) << table;
  return all_pass ? 0 : 1;
}
