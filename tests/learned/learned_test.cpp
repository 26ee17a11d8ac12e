// The learned policy's path: demonstrations written to HDF5 (read back by h5py), labels that
// reproduce the flown trajectory, a short training run, the TorchScript module in C++ against
// the Python model, and the served model in the closed loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "aeroact/config/config.hpp"
#include "aeroact/dataset/collect.hpp"
#include "aeroact/dataset/plan.hpp"
#include "aeroact/learned/learned_model.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/trajectory/settings.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;

const std::string kSource = AEROACT_SOURCE_DIR;
const std::string kBuild = AEROACT_BUILD_DIR;

// Runs a command, its output to `log`; the exit code.
int run(const std::vector<std::string>& argv, const fs::path& log, const std::map<std::string, std::string>& env = {}) {
  process::ChildProcess p(argv, env, log.string());
  const auto rc = p.wait(std::chrono::minutes(5));
  return rc ? *rc : -1;
}

std::map<std::string, std::string> python_env() {
  return {{"PYTHONPATH", kBuild + "/python"}};
}

// A shipped scenario shortened to `seconds` (the label window needs 4.3 s of the flight after a step).
fs::path short_scenario(const fs::path& dir, const std::string& name, double seconds) {
  std::string text = test::read_file(kSource + "/deploy/scenarios/" + name);
  const auto at = text.find("duration_s:");
  const auto end = text.find('\n', at);
  text.replace(at, end - at, "duration_s: " + std::to_string(seconds));
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path;
}

struct Collected {
  fs::path dir, file;
  std::vector<dataset::EpisodeRecord> records;
  dataset::CollectSettings settings;
};

// Two short episodes (search, track), collected once for the suite.
const Collected& collected() {
  static const Collected c = [] {
    Collected out;
    out.dir = test::temp_dir("learned");
    const auto cfg = config::Config::defaults();
    dataset::PlanSettings plans;
    plans.search_scenario = short_scenario(out.dir, "search_yellow_mat.yaml", 9).string();
    plans.track_scenario = short_scenario(out.dir, "track_corridor.yaml", 9).string();
    const auto traj = trajectory::TrajectorySettings::from_config(cfg);
    out.settings.spec = traj.spec, out.settings.yaw = traj.yaw;
    out.file = out.dir / "demos.h5";
    dataset::File file(out.file.string(), dataset::File::Mode::Truncate);
    dataset::start_dataset(file, out.settings, dataset::plan_json(plans));
    for (int k = 0; k < 2; ++k) {
      out.records.push_back(dataset::collect_episode(cfg, dataset::plan_episode(plans, cfg, k), out.settings));
      dataset::write_episode(file, k, out.records.back());
    }
    dataset::finish_dataset(file);
    return out;
  }();
  return c;
}

struct Stats {
  double sum = 0, first = 0, last = 0;
  std::string dtype, shape;
};

Stats stats_of(const std::vector<double>& v, const std::string& dtype, const std::string& shape) {
  Stats s;
  for (double x : v) s.sum += x;
  s.first = v.front(), s.last = v.back(), s.dtype = dtype, s.shape = shape;
  return s;
}

template <class T>
std::vector<double> as_doubles(const std::vector<T>& v) {
  return {v.begin(), v.end()};
}

TEST(Dataset, H5pyReadsWhatTheWriterWroteShapesTypesAndValues) {
  const auto& c = collected();
  const auto log = c.dir / "h5py.txt";
  ASSERT_EQ(
      run({AEROACT_PYTHON_EXE, kSource + "/tests/learned/reference.py", "dataset", c.file.string()}, log, python_env()),
      0)
      << test::read_file(log);
  std::map<std::string, std::string> lines;
  std::istringstream in(test::read_file(log));
  for (std::string line; std::getline(in, line);) lines[line.substr(0, line.find(' '))] += line;
  long total = 0;
  for (size_t k = 0; k < c.records.size(); ++k) {
    const auto& r = c.records[k];
    const auto n = std::to_string(r.steps());
    total += static_cast<long>(r.steps());
    ASSERT_GT(r.steps(), 20u);
    const std::string demo = "demo_" + std::to_string(k);
    std::map<std::string, Stats> expect = {
        {"actions", stats_of(as_doubles(r.actions), "float32", n + ",24,9")},
        {"obs/camera_rgb", stats_of(as_doubles(r.image), "uint8", n + ",48,64,3")},
        {"obs/proprio", stats_of(r.proprioception, "float64", n + ",9")},
        {"obs/position", stats_of(r.position, "float64", n + ",3")},
        {"obs/orientation", stats_of(r.orientation, "float64", n + ",4")},
        {"obs/yaw", stats_of(r.yaw, "float64", n)},
        {"obs/t", stats_of(r.t, "float64", n)},
        {"obs/perturbed", stats_of(as_doubles(r.perturbed), "uint8", n)},
        {"obs/target_position", stats_of(r.target_position, "float64", n + ",3")},
        {"obs/target_image", stats_of(r.target_image, "float64", n + ",3")},
    };
    for (const auto& [key, e] : expect) {
      const auto& line = lines[demo + "/" + key];
      ASSERT_FALSE(line.empty()) << demo << "/" << key << " not read by h5py";
      std::istringstream l(line);
      std::string name, dtype, shape;
      double sum, first, last;
      l >> name >> dtype >> shape >> sum >> first >> last;
      EXPECT_EQ(dtype, e.dtype) << key;
      EXPECT_EQ(shape, e.shape) << key;
      EXPECT_NEAR(sum, e.sum, 1e-9 * std::max(1.0, std::abs(e.sum)) + (e.dtype == "float32" ? 1e-3 : 0)) << key;
      EXPECT_DOUBLE_EQ(first, e.dtype == "float32" ? static_cast<double>(static_cast<float>(e.first)) : e.first) << key;
      EXPECT_DOUBLE_EQ(last, e.dtype == "float32" ? static_cast<double>(static_cast<float>(e.last)) : e.last) << key;
    }
    // The JPEG frames: as many as steps, byte sums and the first and last lengths.
    std::istringstream l(lines[demo + "/obs/camera_jpeg"]);
    std::string name, dtype;
    size_t rows, len_first, len_last;
    double byte_sum;
    l >> name >> dtype >> rows >> byte_sum >> len_first >> len_last;
    double expect_sum = 0;
    for (const auto& j : r.jpeg)
      for (auto b : j) expect_sum += b;
    EXPECT_EQ(dtype, "vlen_uint8");
    EXPECT_EQ(rows, r.steps());
    EXPECT_EQ(byte_sum, expect_sum);
    EXPECT_EQ(len_first, r.jpeg.front().size());
    EXPECT_EQ(len_last, r.jpeg.back().size());
    EXPECT_NE(lines["@" + demo].find(r.instruction), std::string::npos) << lines["@" + demo];
  }
  EXPECT_NE(lines["@data"].find("total " + std::to_string(total)), std::string::npos) << lines["@data"];
  // The two tasks, each with its drawn phrasing.
  EXPECT_EQ(c.records[0].task, "search");
  EXPECT_EQ(c.records[1].task, "track");
}

// The privileged target label (an auxiliary training aid) against a pinhole camera written out
// here from the defaults (320 x 240, fx = 231, centred, 5 cm ahead of the body, no tilt): the
// image x of the target is -fx y / x of its body-frame position, over the image's half width.
TEST(Dataset, TheTargetsImagePositionIsWhereAPinholeCameraSeesIt) {
  const auto& c = collected();
  for (const auto& r : c.records) {
    size_t seen = 0;
    for (size_t j = 0; j < r.steps(); ++j) {
      const Eigen::Vector3d p(r.position[3 * j], r.position[3 * j + 1], r.position[3 * j + 2]);
      const Eigen::Quaterniond q(r.orientation[4 * j], r.orientation[4 * j + 1], r.orientation[4 * j + 2],
                                 r.orientation[4 * j + 3]);
      const Eigen::Vector3d target(r.target_position[3 * j], r.target_position[3 * j + 1],
                                   r.target_position[3 * j + 2]);
      const Eigen::Vector3d body = q.toRotationMatrix().transpose() * (target - p) - Eigen::Vector3d(0.05, 0, 0.02);
      const double x = -231.0 * body.y() / body.x() / 160.0, y = -231.0 * body.z() / body.x() / 120.0;
      const bool inside = body.x() > 0.05 && std::abs(x) <= 1 && std::abs(y) <= 1;
      const double flag = r.target_image[3 * j];
      if (std::abs(std::abs(x) - 1) < 1e-3 || std::abs(std::abs(y) - 1) < 1e-3) continue;  // on the edge
      ASSERT_EQ(flag > 0.5, inside) << r.task << " step " << j << ": image position " << x << ", " << y;
      if (!inside) continue;
      ++seen;
      EXPECT_NEAR(r.target_image[3 * j + 1], x, 1e-6) << r.task << " step " << j;
      EXPECT_NEAR(r.target_image[3 * j + 2], y, 1e-6) << r.task << " step " << j;
    }
    EXPECT_GT(seen, r.steps() / 10) << r.task << ": the target is never in view";
    if (r.task == "search") {  // a search target stands still, where the outcome says it is
      const Eigen::Vector3d first(r.target_position[0], r.target_position[1], r.target_position[2]);
      EXPECT_LT((first - r.outcome.target_position).norm(), 1e-12);
    }
  }
}

// Decoding a step's label from the flown state there reproduces the flown trajectory: segment k
// ends (after T) in the state flown at t + k t_data + T - compared with the recorded control
// ticks themselves, not with the interpolation the labelling used.
TEST(Dataset, LabelsDecodeBackToTheTrajectoryReallyFlown) {
  const auto& c = collected();
  const auto& spec = c.settings.spec;
  for (const auto& r : c.records) {
    auto tick_at = [&](double t) -> const dataset::FlownTick& {
      const dataset::FlownTick* best = &r.flown.front();
      for (const auto& f : r.flown)
        if (std::abs(f.t - t) < std::abs(best->t - t)) best = &f;
      EXPECT_NEAR(best->t, t, 1e-6) << "no control tick at " << t;
      return *best;
    };
    double worst_p = 0, worst_v = 0, worst_a = 0;
    for (size_t j = 0; j < r.steps(); j += 3) {
      const auto& start = tick_at(r.t[j]);
      std::vector<trajectory::Action> actions;
      for (size_t k = 0; k < spec.num_actions; ++k) {
        trajectory::Vec9 v;
        for (int i = 0; i < 9; ++i) v[i] = r.actions[(j * spec.num_actions + k) * 9 + static_cast<size_t>(i)];
        actions.push_back(trajectory::Action::from_vector(v));
      }
      trajectory::Anchor a0{0, start.p, start.v, start.a, trajectory::wrap_angle(start.yaw)};
      const auto ref = trajectory::ChunkReference::chained(actions, a0, spec, c.settings.yaw);
      for (size_t k = 0; k < spec.num_actions; ++k) {
        const auto end = ref.segments()[k].world(spec.segment_duration);
        const auto& f = tick_at(r.t[j] + static_cast<double>(k) * spec.t_data + spec.segment_duration);
        worst_p = std::max(worst_p, (end.p - f.p).norm());
        worst_v = std::max(worst_v, (end.v - f.v).norm());
        worst_a = std::max(worst_a, (end.a - f.a).norm());
      }
    }
    // float32 labels: ~1e-6 relative of a few metres.
    EXPECT_LT(worst_p, 2e-5) << r.task;
    EXPECT_LT(worst_v, 2e-5) << r.task;
    EXPECT_LT(worst_a, 5e-5) << r.task;
  }
}

// A resumed collection keeps the complete episodes and drops a half-written one.
TEST(Dataset, AnInterruptedEpisodeIsNotKept) {
  const auto& c = collected();
  const auto copy = c.dir / "interrupted.h5";
  fs::copy_file(c.file, copy, fs::copy_options::overwrite_existing);
  {
    dataset::File file(copy.string(), dataset::File::Mode::ReadWrite);
    auto partial = file.open_group("data").create_group("demo_2.partial");
    partial.attr("num_samples", int64_t{5});
  }
  dataset::File file(copy.string(), dataset::File::Mode::ReadOnly);
  const auto names = file.open_group("data").children();
  EXPECT_EQ(names, (std::vector<std::string>{"demo_0", "demo_1", "demo_2.partial"}));
  // The reader (aeroact_learned.data) and finish_dataset count complete demos only.
  EXPECT_EQ(file.open_group("data").attr_int("total"),
            static_cast<int64_t>(c.records[0].steps() + c.records[1].steps()));
}

// aeroact-dataset records the configuration it flew with (--set) and refuses to --resume a
// file with other settings (the episodes would mix two experts); with the same ones it goes on.
TEST(Dataset, AResumeWithOtherSettingsIsRefusedAndWithTheSameItContinues) {
  const auto dir = test::temp_dir("dataset-resume");
  const auto file = dir / "demos.h5";
  const std::vector<std::string> base = {kBuild + "/tools/dataset/aeroact-dataset",
                                         "--out",
                                         file.string(),
                                         "--tasks",
                                         "track",
                                         "--track-scenario",
                                         short_scenario(dir, "track_corridor.yaml", 9).string(),
                                         "--noise",
                                         "0",
                                         "--seed",
                                         "11"};
  auto with = [&](std::vector<std::string> extra) {
    auto argv = base;
    argv.insert(argv.end(), extra.begin(), extra.end());
    return argv;
  };
  const std::string standoff = "expert.search_standoff=1.0";
  ASSERT_EQ(run(with({"--episodes", "1", "--set", standoff}), dir / "first.log"), 0)
      << test::read_file(dir / "first.log");
  auto demos = [&] {
    dataset::File f(file.string(), dataset::File::Mode::ReadOnly);
    return f.open_group("data").children();
  };
  {
    dataset::File f(file.string(), dataset::File::Mode::ReadOnly);
    EXPECT_NE(f.open_group("data").attr_string("env_args").find("\"set\": [\"" + standoff + "\"]"), std::string::npos)
        << f.open_group("data").attr_string("env_args");
  }
  EXPECT_EQ(run(with({"--episodes", "2", "--resume"}), dir / "other.log"), 3);
  EXPECT_NE(test::read_file(dir / "other.log").find("collected with other settings"), std::string::npos)
      << test::read_file(dir / "other.log");
  EXPECT_EQ(demos(), (std::vector<std::string>{"demo_0"}));
  ASSERT_EQ(run(with({"--episodes", "2", "--resume", "--set", standoff}), dir / "same.log"), 0)
      << test::read_file(dir / "same.log");
  EXPECT_EQ(demos(), (std::vector<std::string>{"demo_0", "demo_1"}));
}

// env_args is JSON that Python's json reads back to the very settings text, whatever it holds
// (a --set value may carry quotes, backslashes or a newline).
TEST(Dataset, TheEnvArgsAreJsonThatKeepTheSettingsText) {
  dataset::PlanSettings s;
  s.config_file = "my \"lab\" \\ config.yaml";
  s.config_sets = {"expert.search_standoff=1.0", "mission.note=\"two\nlines\tand a \x01\""};
  s.dagger_checkpoint = "runs/h9 \u00e9/policy.pt";
  const auto dir = test::temp_dir("dataset-env-args");
  std::ofstream(dir / "env_args.json") << dataset::plan_json(s);
  const auto log = dir / "decoded.txt";
  ASSERT_EQ(run({AEROACT_PYTHON_EXE, "-c",
                 "import json,sys; d=json.load(open(sys.argv[1],encoding='utf-8')); "
                 "print('\\n'.join([d['config'], *d['set'], d['dagger_checkpoint'], str(d['seed'])]).encode().hex())",
                 (dir / "env_args.json").string()},
                log),
            0)
      << test::read_file(log) << test::read_file(dir / "env_args.json");
  std::string expect;
  for (const auto& part :
       {s.config_file, s.config_sets[0], s.config_sets[1], s.dagger_checkpoint, std::to_string(s.seed)})
    expect += (expect.empty() ? "" : "\n") + part;
  std::string hex;
  char b[3];
  for (unsigned char c : expect) std::snprintf(b, sizeof b, "%02x", c), hex += b;
  EXPECT_EQ(test::read_file(log), hex + "\n");
}

TEST(Training, ThirtyStepsLowerTheLossAndWriteACheckpoint) {
  const auto& c = collected();
  const auto out = c.dir / "trained";
  const auto log = c.dir / "train.log";
  ASSERT_EQ(run({kBuild + "/bin/aeroact-train", "--data", c.file.string(), "--out", out.string(), "--steps", "30",
                 "--batch", "16", "--eval-every", "10", "--threads", "2", "--seed", "3"},
                log),
            0)
      << test::read_file(log);
  for (const char* f : {"policy.pt", "checkpoint.pt", "loss.png", "loss.csv", "train.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::istringstream csv(test::read_file(out / "loss.csv"));
  std::string line;
  std::getline(csv, line);  // header
  std::vector<std::string> header;
  {
    std::stringstream s(line);
    for (std::string x; std::getline(s, x, ',');) header.push_back(x);
  }
  const auto probe = static_cast<size_t>(std::find(header.begin(), header.end(), "train_probe_loss") - header.begin());
  ASSERT_LT(probe, header.size()) << "no train_probe_loss in loss.csv's header: " << line;
  std::vector<std::vector<double>> rows;
  while (std::getline(csv, line)) {
    std::vector<double> row;
    std::stringstream s(line);
    for (std::string x; std::getline(s, x, ',');) row.push_back(std::stod(x));
    rows.push_back(row);
  }
  ASSERT_GE(rows.size(), 3u);
  for (const auto& row : rows) ASSERT_EQ(row.size(), header.size());
  EXPECT_EQ(rows.back()[0], 30);
  // The flow loss on fixed training samples (the same samples, noise and sigmas at every
  // evaluation) falls. Not the validation loss: with two demos the split leaves one episode on
  // each side, of different tasks, whose labels lie outside the other's standardisation.
  EXPECT_LT(rows.back()[probe], 0.8 * rows.front()[probe]) << test::read_file(out / "loss.csv");
  // The dataset has the target's image position, so the target term is trained and scored.
  auto column = [&](const char* name) {
    const auto i = static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
    EXPECT_LT(i, header.size()) << "no " << name << " in loss.csv";
    return i < header.size() ? rows.back()[i] : std::nan("");
  };
  EXPECT_GT(column("train_target_loss"), 0.0);
  const double accuracy = column("val_target_in_view_accuracy");
  EXPECT_TRUE(accuracy >= 0.0 && accuracy <= 1.0) << accuracy;
}

// --feature-cache: the frozen encoder's features of a data file are written once, named by the
// file's content and the encoder's weights; a copy of the file hits, a damaged cache file or
// another encoder misses; and a run on cached features trains exactly as one that encodes.
TEST(Training, AFrozenEncodersFeaturesAreCachedAndTrainAsEncodedOnes) {
  const auto& c = collected();
  const auto dir = test::temp_dir("feature-cache");
  const auto cache = dir / "cache";
  auto train = [&](const std::string& name, std::vector<std::string> extra) {
    std::vector<std::string> argv = {kBuild + "/bin/aeroact-train",
                                     "--out",
                                     (dir / name).string(),
                                     "--batch",
                                     "16",
                                     "--eval-every",
                                     "5",
                                     "--threads",
                                     "1",
                                     "--aux-weight",
                                     "0"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    const auto log = dir / (name + ".log");
    EXPECT_EQ(run(argv, log), 0) << test::read_file(log);
    return test::read_file(log);
  };
  auto encoder = [&](const std::string& name, const std::string& seed) {
    train(name, {"--data", c.file.string(), "--history", "1", "--steps", "2", "--seed", seed});
    return (dir / name / "checkpoint.pt").string();
  };
  auto cache_files = [&] {
    std::vector<fs::path> out;
    if (fs::exists(cache))
      for (const auto& e : fs::directory_iterator(cache)) out.push_back(e.path());
    return out;
  };
  const auto enc = encoder("encoder", "3");
  auto head = [&](const std::string& name, const fs::path& data, const std::string& from, bool cached) {
    std::vector<std::string> a = {"--data", data.string(), "--history",      "9",  "--steps",         "10",
                                  "--seed", "2",           "--encoder-from", from, "--freeze-encoder"};
    if (cached) a.insert(a.end(), {"--feature-cache", cache.string()});
    return train(name, a);
  };
  head("plain", c.file, enc, false);
  const auto encoded_loss = test::read_file(dir / "plain" / "loss.csv");
  ASSERT_FALSE(encoded_loss.empty());

  auto log = head("first", c.file, enc, true);
  EXPECT_NE(log.find("encoding its frames (no cache file)"), std::string::npos) << log;
  ASSERT_EQ(cache_files().size(), 1u);
  EXPECT_EQ(test::read_file(dir / "first" / "loss.csv"), encoded_loss);

  const auto copy = dir / "copy.h5";
  fs::copy_file(c.file, copy);
  log = head("hit", copy, enc, true);
  EXPECT_NE(log.find("features from " + cache_files().front().string()), std::string::npos) << log;
  EXPECT_EQ(log.find("encoding"), std::string::npos) << log;
  EXPECT_EQ(test::read_file(dir / "hit" / "loss.csv"), encoded_loss) << "cached features train as encoded ones";

  const auto damaged = cache_files().front();
  fs::resize_file(damaged, fs::file_size(damaged) / 2);
  log = head("damaged", c.file, enc, true);
  EXPECT_NE(log.find("does not read"), std::string::npos) << log;
  EXPECT_EQ(test::read_file(dir / "damaged" / "loss.csv"), encoded_loss);
  EXPECT_GT(fs::file_size(damaged), fs::file_size(c.file) / 1000) << "written anew, whole";

  log = head("other-encoder", c.file, encoder("encoder2", "4"), true);
  EXPECT_NE(log.find("encoding its frames (no cache file)"), std::string::npos) << log;
  EXPECT_EQ(cache_files().size(), 2u);
  EXPECT_NE(test::read_file(dir / "other-encoder" / "loss.csv"), encoded_loss);
}

// --task-balance: with the search demo three times over, uniform draws give search its share of
// the usable labels (~3/4); balanced, each task half.
TEST(Training, TaskBalanceDrawsEachTaskAsOften) {
  const auto& c = collected();
  const auto log = c.dir / "draws.txt";
  ASSERT_EQ(run({AEROACT_PYTHON_EXE, kSource + "/tests/learned/reference.py", "draws", c.file.string(), "20000"}, log,
                python_env()),
            0)
      << test::read_file(log);
  std::map<std::string, double> v;
  std::istringstream in(test::read_file(log));
  for (std::string key; in >> key;) in >> v[key];
  ASSERT_GT(v["usable_search"], 0) << test::read_file(log);
  ASSERT_GT(v["usable_track"], 0) << test::read_file(log);
  const double share = v["usable_search"] / (v["usable_search"] + v["usable_track"]);
  EXPECT_GT(share, 0.6);  // the fixture is unbalanced, or the test shows nothing
  EXPECT_NEAR(v["uniform"], share, 0.02) << test::read_file(log);
  EXPECT_NEAR(v["balanced"], 0.5, 0.02) << test::read_file(log);
}

// An untrained policy exported as aeroact-train exports one (the comparisons need no training).
fs::path fresh_policy(int history) {
  const auto dir = test::temp_dir("learned-policy");
  const auto out = dir / ("policy_h" + std::to_string(history) + ".pt");
  const auto log = dir / "export.log";
  EXPECT_EQ(run({AEROACT_PYTHON_EXE, kSource + "/tests/learned/reference.py", "export", out.string(),
                 std::to_string(history)},
                log, python_env()),
            0)
      << test::read_file(log);
  return out;
}

std::map<std::string, std::vector<double>> read_reference(const fs::path& path) {
  std::map<std::string, std::vector<double>> out;
  std::istringstream in(test::read_file(path));
  for (std::string line; std::getline(in, line);) {
    std::istringstream l(line);
    std::string key;
    l >> key;
    if (key == "text") continue;
    for (double x; l >> x;) out[key].push_back(x);
  }
  return out;
}

TEST(Serving, TheTorchScriptModuleInCppGivesThePythonModelsVelocityAndVjp) {
  const auto policy = fresh_policy(9);
  const auto ref_file = policy.parent_path() / "reference.txt", log = policy.parent_path() / "reference.log";
  ASSERT_EQ(
      run({AEROACT_PYTHON_EXE, kSource + "/tests/learned/reference.py", "model", policy.string(), ref_file.string()},
          log, python_env()),
      0)
      << test::read_file(log);
  auto ref = read_reference(ref_file);
  learned::LearnedModel m({policy.string(), 1, 9, 3});
  EXPECT_EQ(m.features().history, 9);
  learned::Inputs in;
  for (double x : ref["frames"]) in.frames.push_back(static_cast<uint8_t>(x));
  for (int i = 0; i < 9; ++i)
    in.proprio[static_cast<size_t>(i)] = static_cast<float>(ref["proprio"][static_cast<size_t>(i)]);
  // The features: plan start and tokens as features.py computes them.
  const auto& p = ref["plan_in"];
  in.plan = learned::plan_features(p[0], {p[1], p[2], p[3]}, p[4], {p[5], p[6], p[7]}, p[8], {p[9], p[10], p[11]},
                                   {p[12], p[13], p[14]});
  for (int i = 0; i < 11; ++i)
    EXPECT_NEAR(in.plan[static_cast<size_t>(i)], ref["plan"][static_cast<size_t>(i)], 1e-6) << i;
  in.tokens =
      learned::tokenize("Keep the ORANGE cube in view, please", m.features().vocabulary, m.features().max_tokens);
  ASSERT_EQ(in.tokens.size(), ref["tokens"].size());
  for (size_t i = 0; i < in.tokens.size(); ++i) EXPECT_EQ(in.tokens[i], static_cast<int64_t>(ref["tokens"][i])) << i;
  EXPECT_EQ(in.tokens[6], 1);  // "please" is not in the vocabulary
  model::Chunk x(24, 9), e(24, 9);
  for (int i = 0; i < 24 * 9; ++i)
    x(i / 9, i % 9) = ref["x"][static_cast<size_t>(i)], e(i / 9, i % 9) = ref["e"][static_cast<size_t>(i)];
  auto ctx = m.encode_inputs({in});
  const auto v = m.velocity(*ctx.front(), x, ref["sigma"][0]);
  const auto g = m.vjp(*ctx.front(), x, ref["sigma"][0], e);
  double worst_v = 0, worst_g = 0;
  for (int i = 0; i < 24 * 9; ++i) {
    worst_v = std::max(worst_v, std::abs(v(i / 9, i % 9) - ref["v"][static_cast<size_t>(i)]));
    worst_g = std::max(worst_g, std::abs(g(i / 9, i % 9) - ref["vjp"][static_cast<size_t>(i)]));
  }
  EXPECT_LT(worst_v, 1e-5);
  EXPECT_LT(worst_g, 1e-5);
  // A batch of two gives each item what it gives alone.
  auto x2 = x;
  x2.array() += 0.5;
  auto ctx2 = m.encode_inputs({in, in});
  const auto vb = m.velocity_batch({ctx2[0].get(), ctx2[1].get()}, {x, x2}, ref["sigma"][0]);
  EXPECT_LT((vb[0] - v).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((vb[1] - m.velocity(*ctx.front(), x2, ref["sigma"][0])).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(Serving, AModuleThatIsNotAnExportIsRefusedByName) {
  const auto policy = fresh_policy(9);
  const auto dir = policy.parent_path();
  EXPECT_THROW(learned::LearnedModel({(dir / "missing.pt").string(), 1, 9, 3}), model::ModelError);
  std::ofstream(dir / "garbage.pt") << "not a TorchScript archive";
  try {
    learned::LearnedModel m({(dir / "garbage.pt").string(), 1, 9, 3});
    FAIL() << "garbage accepted";
  } catch (const model::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("garbage.pt"), std::string::npos) << e.what();
  }
  // A 9-frame model in a service that keeps 1 frame, or another stride.
  EXPECT_THROW(learned::LearnedModel({policy.string(), 1, 1, 3}), model::ModelError);
  EXPECT_THROW(learned::LearnedModel({policy.string(), 1, 9, 2}), model::ModelError);
}

// The shipped checkpoint in the batch closed loop (camera, strided history, sampler, hand-off,
// OM-MPC): every inference is accounted for (accepted, refused by the service or the tracker,
// or in flight at the end), the chunks it sends are valid (the tracker accepts most), and the
// same seed flies the same episode.
TEST(Serving, TheShippedPolicyFliesAnEpisodeEveryChunkCountedAndTheSameSeedRepeats) {
  const std::string policy = kSource + "/offboard/learned/checkpoints/h9/policy.pt";
  ASSERT_TRUE(fs::exists(policy)) << policy;
  learned::LearnedModel m({policy, 1, 9, 3});
  const auto dir = test::temp_dir("learned-loop");
  auto cfg = config::Config::defaults();
  eval::Cell cell;
  cell.scenario_file = short_scenario(dir, "track_corridor.yaml", 10).string();
  cell.rate_hz = 2;
  eval::FlightOptions options;
  options.model = &m;
  options.camera = true;
  const auto a = eval::run_episode(cfg, cell, 3, options);
  const auto b = eval::run_episode(cfg, cell, 3, options);
  // 2 Hz over what was flown (the whole 10 s, or up to a collision).
  const double flown = a.result.ended_early ? a.result.end_time_s : 10.0;
  EXPECT_GE(a.inferences, static_cast<int>(flown * 2) - 1) << flown;
  EXPECT_GT(flown, 3.0);
  EXPECT_LE(a.chunks_accepted + a.chunks_refused, a.inferences);
  EXPECT_GE(a.chunks_accepted + a.chunks_refused, a.inferences - 2);  // at most the last two still in flight
  EXPECT_GE(a.chunks_accepted, a.inferences * 3 / 4) << a.first_refusal;
  EXPECT_EQ(a.chunks_accepted, b.chunks_accepted);
  EXPECT_EQ(a.chunks_refused, b.chunks_refused);
  EXPECT_EQ(a.result.in_view_rate, b.result.in_view_rate);
  EXPECT_EQ(a.result.final_distance, b.result.final_distance);
}

}  // namespace
