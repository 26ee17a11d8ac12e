// aeroact-mcap-info: what is in a recording (topics, types, counts, rates, gaps).
#include <iostream>

#include "aeroact/cli/args.hpp"
#include "aeroact/recording/replay.hpp"

namespace {

const char* kUsage = R"(usage: aeroact-mcap-info FILE.mcap [--gap-factor K]

Prints the recording's profile, duration and, per topic: type, messages, rate, median interval,
the longest gap and how many intervals exceeded K times the median (default 3). Reads every
record and checks the CRCs; a truncated file (a recorder that was killed) is reported as such.

options:
  --gap-factor K         an interval longer than K x the topic's median counts as a gap
)";
const char* kExitCodes = "\nexit codes: 0 read, 1 the file is truncated, 2 usage, 3 not readable / damaged\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  std::string path;
  double gap_factor = 3;
  cli::Args args("aeroact-mcap-info", std::string(kUsage) + kExitCodes, argc, argv);
  args.parse([&](const std::string& a) {
    if (a == "--gap-factor")
      gap_factor = args.number();
    else if (!a.empty() && a[0] != '-' && path.empty())
      path = a;
    else
      return false;
    return true;
  });
  if (path.empty()) args.usage_error("which recording? (FILE.mcap)");
  if (gap_factor <= 1) args.usage_error("--gap-factor must be > 1");
  try {
    const auto summary = recording::summarize(recording::read_mcap(path), gap_factor);
    std::cout << recording::format_summary(summary);
    return summary.truncated ? 1 : 0;
  } catch (const std::exception& e) {
    std::cerr << "aeroact-mcap-info: " << e.what() << "\n";
    return 3;
  }
}
