// aeroact-chunk: the CSV it prints is the library's reference, and its exit codes say valid,
// invalid (with the reason), usage and unreadable input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "aeroact/chunk_tool/chunk_file.hpp"
#include "aeroact/config/config.hpp"
#include "aeroact/process/child_process.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out, err;
};

CliRun run_cli(std::vector<std::string> args) {
  static int counter = 0;
  const fs::path dir = test::temp_dir("chunk-cli");
  const fs::path log = dir / ("run" + std::to_string(counter++) + ".log");
  const fs::path csv = dir / "out.csv";
  fs::remove(csv);
  args.insert(args.begin(), AEROACT_CHUNK_CLI);
  bool wants_csv = true;
  for (const auto& a : args)
    if (a == "--check" || a == "--help" || a == "--dump-example") wants_csv = false;
  if (wants_csv) {
    args.push_back("--output");
    args.push_back(csv.string());
  }
  process::ChildProcess child(args, {}, log.string());
  CliRun r;
  r.code = child.wait(std::chrono::seconds(30)).value_or(-1);
  r.err = test::read_file(log);
  if (fs::exists(csv)) r.out = test::read_file(csv);
  return r;
}

fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path path = test::temp_dir("chunk-cli-inputs") / name;
  std::ofstream(path) << text;
  return path;
}

TEST(ChunkCli, ExampleIsValidAndCsvMatchesLibrary) {
  const CliRun r = run_cli({"--example", "--dt", "0.1"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("valid"), std::string::npos);
  std::istringstream lines(r.out);
  std::string header, line;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("t,segment,extrapolated,px,py,pz", 0), 0u);
  const auto settings = trajectory::TrajectorySettings::from_config(config::Config::defaults());
  const auto chunk = chunk_tool::example_chunk(settings.spec, settings.yaw);
  const auto reference = trajectory::ChunkReference::chained(trajectory::actions_from_rows(chunk.rows), chunk.start,
                                                             settings.spec, settings.yaw);
  int rows = 0;
  while (std::getline(lines, line)) {
    std::vector<double> v;
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 25u);
    const auto s = reference.sample(v[0]);
    EXPECT_NEAR(v[3], s.kin.p.x(), 1e-6);
    EXPECT_NEAR(v[4], s.kin.p.y(), 1e-6);
    EXPECT_NEAR(v[5], s.kin.p.z(), 1e-6);
    EXPECT_NEAR(v[6], s.kin.v.x(), 1e-6);
    // Hovering-class collective acceleration: about g plus the turn's centripetal demand.
    EXPECT_GT(v[21], 9.0);
    EXPECT_LT(v[21], 10.5);
    ++rows;
  }
  EXPECT_EQ(rows, 25);  // 0 .. 2.4 s every 0.1 s
}

TEST(ChunkCli, DumpedExampleReadsBackIdentically) {
  const CliRun dump = run_cli({"--dump-example"});
  ASSERT_EQ(dump.code, 0);
  const auto file = write_temp("example.yaml", dump.err);  // stdout and stderr share the log
  const CliRun from_file = run_cli({"--file", file.string(), "--dt", "0.1"});
  const CliRun from_builtin = run_cli({"--example", "--dt", "0.1"});
  ASSERT_EQ(from_file.code, 0) << from_file.err;
  // Written with 9 significant digits: positions agree to well under a millimetre.
  std::istringstream a(from_file.out), b(from_builtin.out);
  std::string la, lb;
  std::getline(a, la);
  std::getline(b, lb);
  while (std::getline(a, la) && std::getline(b, lb)) {
    std::stringstream ca(la), cb(lb);
    std::string xa, xb;
    while (std::getline(ca, xa, ',') && std::getline(cb, xb, ',')) EXPECT_NEAR(std::stod(xa), std::stod(xb), 1e-5);
  }
}

TEST(ChunkCli, InvalidChunksAreRefusedWithTheirReason) {
  const auto settings = trajectory::TrajectorySettings::from_config(config::Config::defaults());
  auto chunk = chunk_tool::example_chunk(settings.spec, settings.yaw);
  auto nan_chunk = chunk;
  nan_chunk.rows[5 * 9 + 4] = std::nanf("");
  CliRun r = run_cli({"--file", write_temp("nan.yaml", chunk_tool::to_yaml(nan_chunk)).string(), "--check"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("action 5"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("v_end"), std::string::npos) << r.err;

  auto fast = chunk;
  fast.rows[3 * 9 + 3] = 30.0f;  // v_end x far beyond max_v_end
  r = run_cli({"--file", write_temp("fast.yaml", chunk_tool::to_yaml(fast)).string(), "--check"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("action 3"), std::string::npos) << r.err;

  // The same chunk passes when the configured limit allows it.
  r = run_cli({"--file", write_temp("fast.yaml", chunk_tool::to_yaml(fast)).string(), "--check", "--set",
               "trajectory.limits.max_v_end=40", "--set", "trajectory.limits.max_speed=60", "--set",
               "trajectory.limits.max_accel=200", "--set", "trajectory.limits.max_jerk=2000"});
  EXPECT_EQ(r.code, 0) << r.err;

  auto short_chunk = chunk;
  short_chunk.rows.resize(20 * 9);
  r = run_cli({"--file", write_temp("short.yaml", chunk_tool::to_yaml(short_chunk)).string(), "--check"});
  EXPECT_EQ(r.code, 1);
}

TEST(ChunkCli, UsageAndUnreadableInput) {
  EXPECT_EQ(run_cli({"--help"}).code, 0);
  EXPECT_EQ(run_cli({}).code, 2);
  EXPECT_EQ(run_cli({"--example", "--dt", "zero"}).code, 2);
  EXPECT_EQ(run_cli({"--bogus"}).code, 2);
  CliRun r = run_cli({"--file", "/nonexistent/chunk.yaml"});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("cannot open"), std::string::npos);
  r = run_cli({"--file", write_temp("bad.yaml", "start: {position: [0, 0]}\nactions: []\n").string()});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("start.position"), std::string::npos) << r.err;
  r = run_cli({"--example", "--set", "trajectory.no_such_key=1"});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("no_such_key"), std::string::npos) << r.err;
}

}  // namespace
