// aeroact-inference as a process over DDS: one service, two vehicles, camera frames, states and
// instructions in, ActionChunks and heartbeats out; bad frames refused with the reason; a model
// worker that is absent is reported on the heartbeat (error) and used once it comes up.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "aeroact/config/config.hpp"
#include "aeroact/model/builtin.hpp"
#include "aeroact/msg/aeroact_msgs.hpp"
#include "aeroact/msg/eigen.hpp"
#include "aeroact/msg/sensor_msgs.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/time/time.hpp"
#include "aeroact/trajectory/execution.hpp"
#include "aeroact/trajectory/settings.hpp"
#include "aeroact/trajectory/validity.hpp"
#include "support/dds.hpp"
#include "support/test_files.hpp"

namespace {

using namespace aeroact;
namespace fs = std::filesystem;
using std::chrono::milliseconds;
using transport::Qos;

std::vector<uint8_t> jpeg_of(int w, int h) {
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(40, 120, 200));
  std::vector<uint8_t> out;
  cv::imencode(".jpg", img, out);
  return out;
}

// A vehicle the test plays: publishes camera frames, states and the instruction.
struct FakeVehicle {
  FakeVehicle(transport::Node& node, const std::string& ns, uint32_t vehicle_id, Eigen::Vector3d p, Eigen::Vector3d v)
      : id(vehicle_id), position(p), velocity(v) {
    const std::string b = "/" + ns + "/";
    camera = node.create_publisher<sensor_msgs::msg::CompressedImage>(b + "camera/image/compressed", Qos::sensor(2));
    state = node.create_publisher<aeroact_msgs::msg::StateSnapshot>(b + "estimator/state", Qos::control());
    instruction = node.create_publisher<aeroact_msgs::msg::Instruction>(b + "instruction", Qos::latched());
    chunks = node.create_subscription<aeroact_msgs::msg::ActionChunk>(b + "policy/action_chunk", Qos::control(50));
    heartbeat = node.create_subscription<aeroact_msgs::msg::Heartbeat>(b + "offboard/heartbeat", Qos::control(50));
  }
  void instruct(const std::string& text) {
    aeroact_msgs::msg::Instruction m;
    m.vehicle_id(id);
    m.task_kind(aeroact_msgs::msg::Instruction_Constants::TASK_SEARCH);
    m.text(text);
    instruction->publish(m);
  }
  void publish_state(int64_t t) {
    aeroact_msgs::msg::StateSnapshot s;
    s.stamp(time::from_ns(t));
    s.position(msg::to_point(position));
    s.velocity(msg::to_vector3(velocity));
    s.orientation(msg::to_quaternion(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()))));
    state->publish(s);
  }
  void publish_frame(int64_t t, int w = 320, int h = 240) {
    sensor_msgs::msg::CompressedImage img;
    img.header().stamp(time::from_ns(t));
    img.header().frame_id("camera");
    img.format("jpeg");
    img.data(jpeg_of(w, h));
    camera->publish(img);
  }
  std::optional<aeroact_msgs::msg::Heartbeat> latest_heartbeat() {
    while (auto m = heartbeat->take()) last_heartbeat = m;
    return last_heartbeat;
  }
  uint32_t id;
  Eigen::Vector3d position, velocity;
  std::optional<aeroact_msgs::msg::Heartbeat> last_heartbeat;
  std::shared_ptr<transport::Publisher<sensor_msgs::msg::CompressedImage>> camera;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::StateSnapshot>> state;
  std::shared_ptr<transport::Publisher<aeroact_msgs::msg::Instruction>> instruction;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::ActionChunk>> chunks;
  std::shared_ptr<transport::Subscription<aeroact_msgs::msg::Heartbeat>> heartbeat;
};

// Streams states at 50 Hz and frames at 10 Hz (wall clock) for `duration`.
void stream(std::vector<FakeVehicle*> vehicles, milliseconds duration, bool frames = true) {
  const auto end = std::chrono::steady_clock::now() + duration;
  int tick = 0;
  while (std::chrono::steady_clock::now() < end) {
    const int64_t t = time::SystemClock().now_ns();
    for (auto* v : vehicles) {
      v->publish_state(t);
      if (frames && tick % 5 == 0) v->publish_frame(t);
    }
    ++tick;
    std::this_thread::sleep_for(milliseconds(20));
  }
}

TEST(InferenceProcess, ServesTwoVehiclesWithGuidedChunksAndRefusesBadFrames) {
  const fs::path dir = test::temp_dir("inference");
  const uint32_t domain = test::kInferenceProcess;
  const fs::path cfg = dir / "inference.yaml";
  std::ofstream(cfg) << "inference:\n  vehicles:\n    - {id: 0, namespace: drone0}\n"
                        "    - {id: 7, namespace: drone7}\n  rate_hz: 5.0\n"
                        "  guidance: {mode: self, latency_s: 0.3, max_prefix_actions: 0}\n"
                        "  execution: {latency_s: 0.3}\n";
  process::ChildProcess service(
      {AEROACT_INFERENCE_BIN, "--config", cfg.string(), "--network", "loopback", "--domain", std::to_string(domain)},
      {}, (dir / "inference.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "inference.log").string(), "ready", milliseconds(10000)))
      << test::read_file(dir / "inference.log");
  auto opts = test::loopback_options("vehicles", transport::Implementation::CycloneDds, domain);
  transport::Node node(opts);
  FakeVehicle a(node, "drone0", 0, {1.0, 2.0, 1.5}, {0.8, 0.0, 0.0}),
      b(node, "drone7", 7, {-3.0, 0.5, 2.0}, {0.0, -0.5, 0.2});

  // Without an instruction the service waits and says so.
  stream({&a}, milliseconds(1500));
  ASSERT_TRUE(test::eventually([&] {
    auto hb = a.latest_heartbeat();
    return hb && hb->detail().find("no instruction") != std::string::npos;
  })) << test::read_file(dir / "inference.log");
  EXPECT_EQ(a.latest_heartbeat()->health(), aeroact_msgs::msg::Heartbeat_Constants::HEALTH_DEGRADED);
  EXPECT_FALSE(a.chunks->take().has_value());
  auto hb_b = b.latest_heartbeat();
  ASSERT_TRUE(hb_b.has_value());
  EXPECT_NE(hb_b->detail().find("no camera frame"), std::string::npos) << hb_b->detail();

  a.instruct("fly to the yellow foam mat");
  b.instruct("follow the person");
  stream({&a, &b}, milliseconds(3000));

  const trajectory::ChunkSpec spec;
  const auto settings = trajectory::TrajectorySettings::from_config(config::Config::defaults());
  model::HoverModel hover(spec, settings.yaw);
  for (FakeVehicle* v : {&a, &b}) {
    std::vector<aeroact_msgs::msg::ActionChunk> got;
    while (auto c = v->chunks->take()) got.push_back(*c);
    // 5 Hz for up to 3 s (frames at 10 Hz): about 15 chunks.
    ASSERT_GE(got.size(), 8u) << test::read_file(dir / "inference.log");
    uint64_t seq = 0;
    for (size_t i = 0; i < got.size(); ++i) {
      const auto& c = got[i];
      EXPECT_EQ(c.vehicle_id(), v->id);
      EXPECT_EQ(c.model_id(), "hover-builtin");
      EXPECT_GT(c.sequence_number(), seq);
      seq = c.sequence_number();
      const int64_t t_obs = time::to_ns(c.t_obs()), t_state = time::to_ns(c.state().stamp());
      EXPECT_LE(std::llabs(t_state - t_obs), 100'000'000LL);
      EXPECT_LE(t_obs, time::to_ns(c.inference_start()));
      EXPECT_LE(time::to_ns(c.inference_start()), time::to_ns(c.inference_end()));
      EXPECT_NEAR(msg::from_msg(c.state().position()).x(), v->position.x(), 1e-12);
      if (i > 0) {
        // t_infer fixed at 0.3 s, no cap: d = 3 actions from the previous chunk.
        EXPECT_EQ(c.guidance_mode(), aeroact_msgs::msg::ActionChunk_Constants::GUIDANCE_SELF);
        EXPECT_EQ(c.guided_prefix(), 3);
      }
      // Planned from where the vehicle will be: t_exec = t_obs + 0.3 s (the fixed expected
      // latency), at least t_data after the previous chunk's; from the observed state carried
      // over the lead (the first chunk), else from the previous chunk decoded at t_exec.
      std::optional<trajectory::SentChunk> previous;
      if (i > 0)
        previous = trajectory::SentChunk{
            std::vector<float>(got[i - 1].actions().begin(), got[i - 1].actions().end()),
            time::to_ns(got[i - 1].t_exec()),
            trajectory::Anchor{0, msg::from_msg(got[i - 1].anchor().position()),
                               msg::from_msg(got[i - 1].anchor().velocity()),
                               msg::from_msg(got[i - 1].anchor().acceleration()), got[i - 1].anchor().yaw()}};
      const trajectory::Anchor observed{
          0, v->position, v->velocity, Eigen::Vector3d::Zero(),
          trajectory::heading_of(msg::from_msg(c.state().orientation()).toRotationMatrix())};
      const auto planned = trajectory::plan_start(t_obs, observed, 0.3, previous, spec, settings.yaw);
      EXPECT_EQ(time::to_ns(c.t_exec()), planned.t_exec_ns) << "chunk " << i;
      EXPECT_GE(planned.t_exec_ns, t_obs + 300'000'000LL);
      EXPECT_LT((msg::from_msg(c.anchor().position()) - planned.start.p).norm(), 1e-9) << "chunk " << i;
      EXPECT_LT((msg::from_msg(c.anchor().velocity()) - planned.start.v).norm(), 1e-9) << "chunk " << i;
      if (i == 0) {
        EXPECT_LT((planned.start.p - (v->position + 0.3 * v->velocity)).norm(), 1e-9);
      }
      // The built-in model's flow carries every sample to its target (exactly: one point
      // target, braking from the plan start); self-guidance replaces rows 0..d-1 by the
      // previous chunk's rows s..s+d-1, s the previous chunk's whole actions started by t_exec.
      observation::Observation o;
      o.t_obs_ns = t_obs;
      o.state.position = v->position;
      o.state.velocity = v->velocity;
      o.state.orientation = msg::from_msg(c.state().orientation());
      o.plan = {true, planned.t_exec_ns, planned.start.p, planned.start.v, planned.start.a, planned.start.yaw};
      auto target = hover.target(o);
      for (int k = 0; k < 24; ++k)  // published in canonical ranges (the same endpoints)
        target.row(k) = trajectory::Action::from_vector(target.row(k).transpose()).canonical().to_vector().transpose();
      const int s = i > 0 ? planned.shift : 0;
      if (i > 0) {
        EXPECT_GE(s, 1);
      }
      double worst = 0;
      for (int k = 0; k < 24; ++k)
        for (int d = 0; d < 9; ++d) {
          const double expected = (i > 0 && k < 3 && s + k < 24) ? got[i - 1].actions()[(s + k) * 9 + d] : target(k, d);
          worst = std::max(worst, std::abs(c.actions()[k * 9 + d] - expected));
        }
      EXPECT_LT(worst, 1e-5) << "chunk " << i << ", s " << s;
      EXPECT_GT(target.cwiseAbs().maxCoeff(), 0.1);  // a real braking chunk, not zeros
      // And the onboard side would accept it.
      const auto verdict = trajectory::validate_chunk(std::vector<float>(c.actions().begin(), c.actions().end()),
                                                      planned.start, spec, settings.yaw, settings.limits);
      EXPECT_TRUE(verdict.ok) << verdict.field << ": " << verdict.reason;
    }
    auto hb = v->latest_heartbeat();
    ASSERT_TRUE(hb.has_value());
    EXPECT_EQ(hb->health(), aeroact_msgs::msg::Heartbeat_Constants::HEALTH_OK) << hb->detail();
    EXPECT_EQ(hb->node_name(), "aeroact_inference");
  }

  // A frame of the wrong size is refused with the reason, and the service keeps serving.
  a.publish_frame(time::SystemClock().now_ns(), 160, 120);
  ASSERT_TRUE(test::eventually([&] {
    return test::read_file(dir / "inference.log").find("size 160x120, expected 320x240") != std::string::npos;
  }));
  while (a.chunks->take()) {
  }
  stream({&a}, milliseconds(800));
  EXPECT_TRUE(a.chunks->take().has_value());
  EXPECT_EQ(service.stop(), 0);
  // Both vehicles' slots fell on one grid: most of their chunks came from shared model calls.
  const std::string log = test::read_file(dir / "inference.log");
  for (const char* ns : {"drone0", "drone7"}) {
    const std::smatch m = [&] {
      std::smatch out;
      std::regex_search(log, out, std::regex(std::string(ns) + R"(: (\d+) chunks \((\d+) batched\))"));
      return out;
    }();
    ASSERT_EQ(m.size(), 3u) << log;
    EXPECT_GE(std::stoi(m[2]), 5) << ns << ": " << m[0];
  }
}

// The production service with the shipped learned policy (libtorch, in process): chunks for the
// vehicle's frames and instruction, named after the checkpoint, finite, 24 x 9, planned ahead.
TEST(InferenceProcess, ServesTheShippedLearnedPolicyFromItsCheckpoint) {
  const fs::path dir = test::temp_dir("inference_learned");
  const uint32_t domain = test::kInferenceLearned;
  const std::string checkpoint = std::string(AEROACT_SOURCE_DIR) + "/offboard/learned/checkpoints/h9/policy.pt";
  process::ChildProcess service({AEROACT_INFERENCE_BIN, "--checkpoint", checkpoint, "--rate", "5", "--network",
                                 "loopback", "--domain", std::to_string(domain)},
                                {}, (dir / "inference.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "inference.log").string(), "ready", milliseconds(20000)))
      << test::read_file(dir / "inference.log");
  auto opts = test::loopback_options("vehicles", transport::Implementation::CycloneDds, domain);
  transport::Node node(opts);
  FakeVehicle a(node, "drone0", 0, {1.0, 2.0, 1.2}, {0.5, 0.0, 0.0});
  a.instruct("fly to the red cube");
  stream({&a}, milliseconds(3500));
  std::vector<aeroact_msgs::msg::ActionChunk> got;
  while (auto c = a.chunks->take()) got.push_back(*c);
  // 5 Hz once the history has a frame: about 15 chunks.
  ASSERT_GE(got.size(), 8u) << test::read_file(dir / "inference.log");
  uint64_t seq = 0;
  for (const auto& c : got) {
    EXPECT_EQ(c.model_id(), "learned:policy.pt (h=9)");
    EXPECT_GT(c.sequence_number(), seq);
    seq = c.sequence_number();
    ASSERT_EQ(c.actions().size(), 24u * 9u);
    for (float x : c.actions()) EXPECT_TRUE(std::isfinite(x));
    EXPECT_GT(time::to_ns(c.t_exec()), time::to_ns(c.t_obs()));
  }
  const auto hb = a.latest_heartbeat();
  ASSERT_TRUE(hb.has_value());
  EXPECT_EQ(hb->health(), aeroact_msgs::msg::Heartbeat_Constants::HEALTH_OK) << hb->detail();
  EXPECT_EQ(service.stop(), 0) << test::read_file(dir / "inference.log");
}

TEST(InferenceProcess, ReportsAnAbsentWorkerAndUsesItOnceItIsUp) {
  const fs::path dir = test::temp_dir("inference_worker");
  const uint32_t domain = test::kInferenceWorkerProcess;
  const std::string endpoint = "ipc://" + (dir / "w.sock").string();
  process::ChildProcess service(
      {AEROACT_INFERENCE_BIN, "--worker", endpoint, "--rate", "5", "--set", "inference.model.worker.call_timeout_s=0.3",
       "--network", "loopback", "--domain", std::to_string(domain)},
      {}, (dir / "inference.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "inference.log").string(), "ready", milliseconds(10000)))
      << test::read_file(dir / "inference.log");
  auto opts = test::loopback_options("vehicle", transport::Implementation::FastDds, domain);
  transport::Node node(opts);
  FakeVehicle v(node, "drone0", 0, {0.0, 0.0, 1.0}, {0.0, 0.0, 0.0});
  v.instruct("fly to the yellow foam mat");
  stream({&v}, milliseconds(2000));
  auto hb = v.latest_heartbeat();
  ASSERT_TRUE(hb.has_value());
  EXPECT_EQ(hb->health(), aeroact_msgs::msg::Heartbeat_Constants::HEALTH_ERROR) << hb->detail();
  EXPECT_NE(hb->detail().find("no answer"), std::string::npos) << hb->detail();
  EXPECT_NE(hb->detail().find(endpoint), std::string::npos) << hb->detail();
  EXPECT_FALSE(v.chunks->take().has_value());

  process::ChildProcess worker(
      {AEROACT_PYTHON_EXE, "-m", "aeroact_worker.example", "--endpoint", endpoint, "--model", "hover"},
      {{"PYTHONPATH", AEROACT_PYTHON_DIR}, {"PYTHONUNBUFFERED", "1"}}, (dir / "worker.log").string());
  ASSERT_TRUE(process::wait_for_text((dir / "worker.log").string(), "serving", milliseconds(10000)));
  stream({&v}, milliseconds(2500));
  std::optional<aeroact_msgs::msg::ActionChunk> chunk;
  while (auto c = v.chunks->take()) chunk = c;
  ASSERT_TRUE(chunk.has_value()) << test::read_file(dir / "inference.log");
  EXPECT_EQ(chunk->model_id(), "example-hover");
  for (float x : chunk->actions()) EXPECT_NEAR(x, 0.0f, 1e-6f);  // the hover worker's single target
  hb = v.latest_heartbeat();
  EXPECT_EQ(hb->health(), aeroact_msgs::msg::Heartbeat_Constants::HEALTH_OK) << hb->detail();
  EXPECT_NE(test::read_file(dir / "inference.log").find("model answers again"), std::string::npos);
  EXPECT_EQ(service.stop(), 0);
}

}  // namespace
