// The model-worker protocol against real Python worker processes: the example worker's field
// equals the C++ mixture field (an independent implementation), a whole sample through the
// worker equals the in-process one, and absent, dead, garbage-speaking, wrong-id and
// wrong-version workers are reported as ModelError with what happened.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "aeroact/model/builtin.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/worker/client.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;
using std::chrono::milliseconds;

std::map<std::string, std::string> python_env() {
  return {{"PYTHONPATH", AEROACT_PYTHON_DIR}, {"PYTHONUNBUFFERED", "1"}};
}

std::unique_ptr<process::ChildProcess> start_python(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv = {AEROACT_PYTHON_EXE};
  argv.insert(argv.end(), args.begin(), args.end());
  return std::make_unique<process::ChildProcess>(argv, python_env(), log.string());
}

std::unique_ptr<process::ChildProcess> start_example(const std::string& endpoint, const fs::path& log,
                                                     const std::string& model = "two-way") {
  auto p = start_python({"-m", "aeroact_worker.example", "--endpoint", endpoint, "--model", model}, log);
  EXPECT_TRUE(process::wait_for_text(log.string(), "serving", milliseconds(10000))) << test::read_file(log);
  return p;
}

// The example worker's two-way model, built here from its documented definition.
sampler::Chunk drift_chunk(double side) {
  const double psi = side * 0.35;
  sampler::Chunk c(24, 9);
  for (int i = 0; i < 24; ++i) c.row(i) << 2.0, 0.0, psi, std::cos(psi), std::sin(psi), 0, 0, 0, 0;
  return c;
}

observation::Observation some_observation() {
  observation::Observation o;
  o.vehicle_id = 3;
  o.t_obs_ns = 123'456'789;
  auto f = std::make_shared<observation::Frame>();
  f->stamp_ns = o.t_obs_ns, f->width = 2, f->height = 1, f->jpeg = {0xFF, 0xD8, 1, 2};
  o.frames = {f, f};
  o.instruction = "fly to the yellow foam mat";
  return o;
}

worker::WorkerSettings settings_for(const std::string& endpoint, int timeout_ms = 2000) {
  worker::WorkerSettings s;
  s.endpoint = endpoint;
  s.call_timeout = milliseconds(timeout_ms);
  s.encode_timeout = milliseconds(timeout_ms);
  return s;
}

TEST(Worker, PythonExampleRoundTripMatchesTheCppField) {
  const fs::path dir = test::temp_dir("worker_roundtrip");
  const std::string endpoint = "ipc://" + (dir / "w.sock").string();
  auto proc = start_example(endpoint, dir / "worker.log");
  worker::WorkerModel w(settings_for(endpoint));
  const auto info = w.info();
  EXPECT_EQ(info.id, "example-two-way");
  EXPECT_TRUE(info.supports_vjp);

  sampler::MixtureField reference({{drift_chunk(+1), 0.02, 0.5}, {drift_chunk(-1), 0.02, 0.5}});
  auto ctx = w.encode(some_observation());
  std::mt19937_64 rng(2);
  for (double sigma : {0.0, 0.25, 0.5, 0.75}) {
    const auto x = sampler::gaussian_noise(24, 9, rng);
    const auto e = sampler::gaussian_noise(24, 9, rng);
    EXPECT_LT((w.velocity(*ctx, x, sigma) - reference.velocity(x, sigma)).cwiseAbs().maxCoeff(), 1e-9) << sigma;
    EXPECT_LT((w.vjp(*ctx, x, sigma, e) - reference.vjp(x, sigma, e)).cwiseAbs().maxCoeff(), 1e-8) << sigma;
  }
  // A whole guided sample through the worker equals the in-process one from the same noise.
  model::MixtureModel local("local", {{drift_chunk(+1), 0.02, 0.5}, {drift_chunk(-1), 0.02, 0.5}});
  auto local_ctx = local.encode(some_observation());
  const auto x0 = sampler::gaussian_noise(24, 9, rng);
  const sampler::Chunk prev = drift_chunk(-1);
  sampler::Guidance g{sampler::GuidanceMode::Rtc, &prev, sampler::rtc_overlap(0.3, 0.5, 0.1, 24)};
  const auto a = sampler::sample(model::bind(w, *ctx, true), x0, g, {});
  const auto b = sampler::sample(model::bind(local, *local_ctx, true), x0, g, {});
  EXPECT_LT((a.chunk - b.chunk).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(a.vjp_evaluations, 4);
}

TEST(Worker, AbsentAndDeadWorkersAreReportedAndARestartedOneIsUsedAgain) {
  const fs::path dir = test::temp_dir("worker_death");
  const std::string endpoint = "ipc://" + (dir / "w.sock").string();
  worker::WorkerModel w(settings_for(endpoint, 400));
  // Nobody there yet.
  const auto t0 = std::chrono::steady_clock::now();
  try {
    w.info();
    FAIL() << "answered without a worker";
  } catch (const model::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find(endpoint), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no answer"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, milliseconds(2000));

  auto proc = start_example(endpoint, dir / "worker1.log");
  EXPECT_EQ(w.info().id, "example-two-way");
  auto ctx = w.encode(some_observation());
  const sampler::Chunk x = sampler::Chunk::Zero(24, 9);
  EXPECT_NO_THROW(w.velocity(*ctx, x, 0.5));
  proc->stop(milliseconds(500));  // the worker dies
  EXPECT_THROW(w.velocity(*ctx, x, 0.5), model::ModelError);

  // A new worker on the same endpoint: the client reconnects, greets it again, and a context
  // from the dead one is refused by the new one with a reason.
  auto again = start_example(endpoint, dir / "worker2.log");
  EXPECT_EQ(w.info().id, "example-two-way");
  try {
    w.velocity(*ctx, x, 0.5);
    FAIL() << "a context of the dead worker was accepted";
  } catch (const model::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown context"), std::string::npos) << e.what();
  }
  auto fresh = w.encode(some_observation());
  EXPECT_NO_THROW(w.velocity(*fresh, x, 0.5));

  // Replaced between two calls, unnoticed by the client: the new worker does not hold the frames
  // the client sent the old one, says so, and the client sends them again in the same call.
  again->stop(milliseconds(500));
  auto third = start_example(endpoint, dir / "worker3.log");
  auto resent = w.encode(some_observation());
  EXPECT_NO_THROW(w.velocity(*resent, x, 0.5));
}

TEST(Worker, GarbageWrongIdsAndOtherVersionsAreRefusedWithTheReason) {
  const fs::path dir = test::temp_dir("worker_garbage");
  struct Case {
    std::string name, script, expect;
  };
  const std::vector<Case> cases = {
      {"garbage",
       "import zmq,sys\ns=zmq.Context().socket(zmq.REP); s.bind(sys.argv[1]); print('serving', flush=True)\n"
       "while True:\n  s.recv(); s.send(b'\\xff\\xff\\xffnot protobuf')\n",
       "not an aeroact.worker.Reply"},
      {"wrong_id",
       "import zmq,sys\nfrom aeroact_worker import aeroact_worker_pb2 as pb\n"
       "s=zmq.Context().socket(zmq.REP); s.bind(sys.argv[1]); print('serving', flush=True)\n"
       "while True:\n  r=pb.Request(); r.ParseFromString(s.recv()); s.send(pb.Reply(id=r.id+7).SerializeToString())\n",
       "answered id"},
      {"version",
       "import zmq,sys\nfrom aeroact_worker import aeroact_worker_pb2 as pb\n"
       "s=zmq.Context().socket(zmq.REP); s.bind(sys.argv[1]); print('serving', flush=True)\n"
       "while True:\n  r=pb.Request(); r.ParseFromString(s.recv()); rep=pb.Reply(id=r.id)\n"
       "  rep.hello.protocol_version=99; rep.hello.model_id='future'; rep.hello.num_actions=24; "
       "rep.hello.action_dim=9\n"
       "  s.send(rep.SerializeToString())\n",
       "speaks protocol 99"},
      {"shape",
       "import zmq,sys\nfrom aeroact_worker import aeroact_worker_pb2 as pb\n"
       "s=zmq.Context().socket(zmq.REP); s.bind(sys.argv[1]); print('serving', flush=True)\n"
       "while True:\n  r=pb.Request(); r.ParseFromString(s.recv()); rep=pb.Reply(id=r.id)\n"
       "  rep.hello.protocol_version=1; rep.hello.model_id='short'; rep.hello.num_actions=16; rep.hello.action_dim=9\n"
       "  s.send(rep.SerializeToString())\n",
       "predicts 16x9"},
  };
  for (const auto& c : cases) {
    const std::string endpoint = "ipc://" + (dir / (c.name + ".sock")).string();
    const fs::path log = dir / (c.name + ".log");
    auto proc = start_python({"-c", c.script, endpoint}, log);
    ASSERT_TRUE(process::wait_for_text(log.string(), "serving", milliseconds(10000))) << test::read_file(log);
    worker::WorkerModel w(settings_for(endpoint, 1000));
    try {
      w.info();
      FAIL() << c.name << ": accepted";
    } catch (const model::ModelError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << c.name << ": " << e.what();
    }
  }
}

TEST(Worker, ModelExceptionsComeBackAsErrorsAndTheWorkerKeepsServing) {
  const fs::path dir = test::temp_dir("worker_exception");
  const std::string endpoint = "ipc://" + (dir / "w.sock").string();
  auto proc = start_example(endpoint, dir / "worker.log", "hover");
  worker::WorkerModel w(settings_for(endpoint));
  auto ctx = w.encode(some_observation());
  try {
    // Wrong size on purpose: the worker's model raises, the reply carries it.
    w.velocity(*ctx, sampler::Chunk::Zero(24, 8), 0.5);
    FAIL() << "accepted a 24x8 chunk";
  } catch (const model::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("216"), std::string::npos) << e.what();
  }
  const auto v = w.velocity(*ctx, sampler::Chunk::Constant(24, 9, 1.0), 0.5);
  EXPECT_LT((v - sampler::Chunk::Constant(24, 9, -2.0)).cwiseAbs().maxCoeff(), 1e-12);  // (0 - 1) / (1 - 0.5)
}

// Several vehicles' calls in one Batch request each: the answers equal the C++ mixture field
// item by item, the worker's (emulated, 0.3 s) encoder runs once for the batch instead of once
// per vehicle, and a bad item fails the call with its position named.
TEST(Worker, BatchedCallsAnswerAllVehiclesInOneRequest) {
  const fs::path dir = test::temp_dir("worker_batch");
  const std::string endpoint = "ipc://" + (dir / "w.sock").string();
  const fs::path log = dir / "worker.log";
  auto proc = start_python({"-m", "aeroact_worker.example", "--endpoint", endpoint, "--delay", "0.3"}, log);
  ASSERT_TRUE(process::wait_for_text(log.string(), "serving", milliseconds(10000))) << test::read_file(log);
  worker::WorkerModel w(settings_for(endpoint));
  std::vector<observation::Observation> obs;
  for (uint32_t id = 0; id < 3; ++id) {
    auto o = some_observation();
    o.vehicle_id = id;
    auto f = std::make_shared<observation::Frame>(*o.frames[0]);
    f->stamp_ns += id;
    o.frames = {f, f};
    obs.push_back(o);
  }
  (void)w.info();
  double before = w.remote_compute_s();
  auto ctxs = w.encode_batch(obs);
  ASSERT_EQ(ctxs.size(), 3u);
  const double batch_encode = w.remote_compute_s() - before;
  before = w.remote_compute_s();
  for (const auto& o : obs) (void)w.encode(o);
  const double single_encodes = w.remote_compute_s() - before;
  EXPECT_GE(batch_encode, 0.3);
  EXPECT_LT(batch_encode, 0.6) << "the batch ran the encoder more than once";
  EXPECT_GE(single_encodes, 0.9);

  sampler::MixtureField reference({{drift_chunk(+1), 0.02, 0.5}, {drift_chunk(-1), 0.02, 0.5}});
  std::vector<model::ModelContext*> raw;
  for (auto& c : ctxs) raw.push_back(c.get());
  std::mt19937_64 rng(5);
  std::vector<sampler::Chunk> xs, es;
  for (int i = 0; i < 3; ++i)
    xs.push_back(sampler::gaussian_noise(24, 9, rng)), es.push_back(sampler::gaussian_noise(24, 9, rng));
  const auto v = w.velocity_batch(raw, xs, 0.25);
  const auto j = w.vjp_batch(raw, xs, 0.25, es);
  ASSERT_EQ(v.size(), 3u);
  ASSERT_EQ(j.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT((v[i] - reference.velocity(xs[i], 0.25)).cwiseAbs().maxCoeff(), 1e-9) << i;
    EXPECT_LT((j[i] - reference.vjp(xs[i], 0.25, es[i])).cwiseAbs().maxCoeff(), 1e-8) << i;
  }
  // A whole batched sample through the worker equals the in-process one.
  model::MixtureModel local("local", {{drift_chunk(+1), 0.02, 0.5}, {drift_chunk(-1), 0.02, 0.5}});
  auto local_ctxs = local.encode_batch(obs);
  std::vector<model::ModelContext*> local_raw;
  for (auto& c : local_ctxs) local_raw.push_back(c.get());
  const sampler::Chunk prev = drift_chunk(-1);
  std::vector<sampler::BatchItem> items;
  for (int i = 0; i < 3; ++i)
    items.push_back({sampler::gaussian_noise(24, 9, rng),
                     sampler::Guidance{i == 1 ? sampler::GuidanceMode::None : sampler::GuidanceMode::Rtc, &prev,
                                       sampler::rtc_overlap(0.3, 0.5, 0.1, 24)}});
  const auto a = sampler::sample_batch(model::bind_batch(w, raw, true), items, {});
  const auto b = sampler::sample_batch(model::bind_batch(local, local_raw, true), items, {});
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(a[i].error.empty()) << a[i].error;
    EXPECT_LT((a[i].result.chunk - b[i].result.chunk).cwiseAbs().maxCoeff(), 1e-9) << i;
  }
  try {
    (void)w.velocity_batch(raw, {xs[0], sampler::Chunk::Zero(24, 8), xs[2]}, 0.5);
    FAIL() << "accepted a 24x8 chunk in a batch";
  } catch (const model::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("216"), std::string::npos) << e.what();
  }
  // The worker serves on after it.
  EXPECT_EQ(w.velocity_batch(raw, xs, 0.25).size(), 3u);
}

}  // namespace
