// aeroact-bench-inference: the inference service's own overhead (newest frame received ->
// chunk published, minus model compute) with an in-process model and with a Python model
// worker, over real DDS on loopback, 320x240 JPEG frames, h = 9 history, 4 steps.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "aeroact/config/config.hpp"
#include "aeroact/inference/node.hpp"
#include "aeroact/learned/learned_model.hpp"
#include "aeroact/model/builtin.hpp"
#include "aeroact/msg/eigen.hpp"
#include "aeroact/process/child_process.hpp"
#include "aeroact/topics/topics.hpp"
#include "aeroact/worker/client.hpp"

namespace {

using namespace aeroact;
using Clock = std::chrono::steady_clock;

const char* kUsage = R"(usage: aeroact-bench-inference [--frames N] [--no-worker] [--fleet-only] [--checkpoint FILE]

Runs aeroact's inference service in this process (back to back: each frame starts an inference)
and feeds it 320x240 JPEG frames at 20 Hz and states at 100 Hz over DDS (loopback, domain 91).
Prints, per configuration, p50 / p99 of the service overhead (newest frame received -> chunk
published, minus the time in the model; target p99 <= 2 ms), the model time, and the end-to-end
frame publish -> chunk received latency. Configurations: in-process model (guidance self), Python
worker over ZeroMQ ipc (self), Python worker with RTC (VJP calls).
  --frames N   frames per configuration (default 200)
  --no-worker  skip the worker configurations
  --fleet-only only the batching figures: 1, 2 and 3 vehicles served by one service at 2 Hz
               (inference.batch on and off), a Python worker whose encoder takes 0.25 s per call
               (a GPU: a batch costs about one) and the in-process hover model; chunks per
               second in all and each vehicle's newest frame received -> chunk published
               (also printed after the other configurations)
  --checkpoint FILE  also the learned policy (aeroact-train's policy.pt) in process on libtorch,
               guidance self and rtc (its VJP through autograd); target model p99 <= 20 ms
)";

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

std::vector<uint8_t> test_jpeg(int seed) {
  cv::Mat img(240, 320, CV_8UC3);
  cv::randu(img, cv::Scalar(0, 0, 0), cv::Scalar(255, 255, 255));
  cv::Mat smooth;
  cv::resize(img(cv::Rect(0, 0, 40 + seed % 7, 30)), smooth, cv::Size(320, 240));  // camera-like, ~10 KB
  std::vector<uint8_t> out;
  cv::imencode(".jpg", smooth, out, {cv::IMWRITE_JPEG_QUALITY, 85});
  return out;
}

// A loopback participant of the bench's own domain (the service's and the vehicles' sides).
transport::NodeOptions bench_node(const std::string& name, uint32_t domain) {
  transport::NodeOptions o;
  o.name = name;
  o.ns = "drone0";
  o.domain_id = domain;
  o.network = transport::NetworkMode::Loopback;
  return o;
}

struct Figures {
  std::vector<double> overhead_ms, model_ms, end_to_end_ms;
  size_t chunks = 0;
};

// Where the overhead went: p50 / p99 of each stage, and the stages' means over the slowest 2 %
// of chunks (what makes the tail).
void print_stages(std::vector<inference::ChunkTiming> timings) {
  if (timings.empty()) return;
  struct Stage {
    const char* name;
    double (*of)(const inference::ChunkTiming&);
  };
  const Stage stages[] = {
      {"decode", [](const inference::ChunkTiming& t) { return t.decode_s; }},
      {"queued", [](const inference::ChunkTiming& t) { return t.queued_s; }},
      {"prepare", [](const inference::ChunkTiming& t) { return t.prepare_s; }},
      {"run - model + publish",
       [](const inference::ChunkTiming& t) { return t.start_to_publish_s - t.model_s - t.emulated_wait_s; }},
  };
  std::vector<size_t> order(timings.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return timings[a].overhead_s() > timings[b].overhead_s(); });
  const size_t tail = std::max<size_t>(1, timings.size() / 50);
  std::cout << "  overhead by stage, ms (p50 / p99 / mean of the slowest " << tail << "):";
  for (const auto& st : stages) {
    std::vector<double> v;
    double tail_sum = 0;
    for (size_t i = 0; i < timings.size(); ++i) {
      v.push_back(st.of(timings[order[i]]) * 1e3);
      if (i < tail) tail_sum += v.back();
    }
    std::cout << "  " << st.name << " " << percentile(v, 0.5) << " / " << percentile(v, 0.99) << " / "
              << tail_sum / static_cast<double>(tail);
  }
  std::cout << "\n  the slowest are chunks";  // in publishing order, from 0: warm-up or steady state
  for (size_t i = 0; i < tail; ++i) std::cout << " " << order[i];
  std::cout << " of " << timings.size() << "\n";
}

Figures run(const std::string& label, model::ActionModel& model, sampler::GuidanceMode guidance, int frames) {
  auto cfg = config::Config::defaults();
  cfg.set("inference.rate_hz=0");
  auto settings = inference::InferenceSettings::from_config(cfg);
  settings.guidance = guidance;
  settings.guidance_latency_s = 0.3;  // guide 3 actions, as a real 0.3 s inference would
  transport::Node service_node(bench_node("bench_inference", 91));
  inference::InferenceNode service(settings, service_node, model);
  transport::Node vehicle(bench_node("bench_vehicle", 91));
  auto camera = vehicle.create_publisher(topics::kCameraImage);
  auto state = vehicle.create_publisher(topics::kState);
  auto instruction = vehicle.create_publisher(topics::kInstruction);
  std::mutex mutex;
  std::map<int64_t, Clock::time_point> sent;
  Figures f;
  auto chunks = vehicle.create_subscription(
      topics::kActionChunk.with_depth(50), [&](const aeroact_msgs::msg::ActionChunk& c, const transport::SampleInfo&) {
        const auto now = Clock::now();
        std::lock_guard lock(mutex);
        if (auto it = sent.find(time::to_ns(c.t_obs())); it != sent.end())
          f.end_to_end_ms.push_back(std::chrono::duration<double, std::milli>(now - it->second).count());
      });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // discovery
  aeroact_msgs::msg::Instruction in;
  in.text("fly to the yellow foam mat");
  instruction->publish(in);
  std::vector<std::vector<uint8_t>> jpegs;
  for (int i = 0; i < 8; ++i) jpegs.push_back(test_jpeg(i));
  std::cout << label << ": " << frames << " frames (" << jpegs[0].size() << " B JPEG) ..." << std::flush;
  time::SystemClock wall;
  for (int k = 0; k < frames * 5; ++k) {
    const int64_t t = wall.now_ns();
    aeroact_msgs::msg::StateSnapshot s;
    s.stamp(time::from_ns(t));
    s.position(msg::to_point(Eigen::Vector3d(0, 0, 1.5)));
    s.orientation(msg::to_quaternion(Eigen::Quaterniond::Identity()));
    s.velocity(msg::to_vector3(Eigen::Vector3d(0.5, 0, 0)));
    state->publish(s);
    if (k % 5 == 0) {
      sensor_msgs::msg::CompressedImage img;
      img.header().stamp(time::from_ns(t));
      img.format("jpeg");
      img.data(jpegs[static_cast<size_t>(k / 5) % jpegs.size()]);
      {
        std::lock_guard lock(mutex);
        sent[t] = Clock::now();
      }
      camera->publish(img);
      if (k / 5 % 50 == 0) std::cout << "." << std::flush;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(10'000));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  chunks.reset();
  const auto timings = service.timings(0);
  for (const auto& t : timings) {
    f.overhead_ms.push_back(t.overhead_s() * 1e3);
    f.model_ms.push_back(t.model_s * 1e3);
  }
  f.chunks = f.overhead_ms.size();
  std::cout << " " << f.chunks << " chunks\n"
            << "  service overhead (receive -> publish - model): p50 " << percentile(f.overhead_ms, 0.5) << " ms  p99 "
            << percentile(f.overhead_ms, 0.99) << " ms  (target p99 <= 2 ms)\n"
            << "  model compute:                               p50 " << percentile(f.model_ms, 0.5) << " ms  p99 "
            << percentile(f.model_ms, 0.99) << " ms\n"
            << "  frame publish -> chunk received (end to end): p50 " << percentile(f.end_to_end_ms, 0.5) << " ms  p99 "
            << percentile(f.end_to_end_ms, 0.99) << " ms\n";
  print_stages(timings);
  return f;
}

// Several vehicles at inference.rate_hz 2 for `seconds`, each fed 320x240 frames at 10 Hz and
// states at 100 Hz in its own namespace (their cameras out of phase, as on separate vehicles).
void run_fleet(const std::string& label, model::ActionModel& model, int vehicles, bool batch, double seconds) {
  auto cfg = config::Config::defaults();
  std::string list;
  for (int k = 0; k < vehicles; ++k)
    list += (k ? ", " : "") + std::string("{id: ") + std::to_string(k) + ", namespace: drone" + std::to_string(k) + "}";
  cfg.set("inference.vehicles=[" + list + "]");
  cfg.set("inference.rate_hz=2");
  cfg.set(std::string("inference.batch=") + (batch ? "true" : "false"));
  auto settings = inference::InferenceSettings::from_config(cfg);
  transport::Node service_node(bench_node("bench_fleet_service", 92));
  inference::InferenceNode service(settings, service_node, model);
  transport::Node node(bench_node("bench_fleet_vehicles", 92));
  struct Feed {
    std::shared_ptr<transport::Publisher<sensor_msgs::msg::CompressedImage>> camera;
    std::shared_ptr<transport::Publisher<aeroact_msgs::msg::StateSnapshot>> state;
    std::shared_ptr<transport::Publisher<aeroact_msgs::msg::Instruction>> instruction;
  };
  std::vector<Feed> feeds;
  for (int k = 0; k < vehicles; ++k) {
    const std::string ns = "drone" + std::to_string(k);
    feeds.push_back({node.create_publisher(topics::kCameraImage.in_namespace(ns)),
                     node.create_publisher(topics::kState.in_namespace(ns)),
                     node.create_publisher(topics::kInstruction.in_namespace(ns))});
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // discovery
  for (auto& f : feeds) {
    aeroact_msgs::msg::Instruction in;
    in.text("fly to the yellow foam mat");
    f.instruction->publish(in);
  }
  const auto jpeg = test_jpeg(1);
  time::SystemClock wall;
  const int ticks = static_cast<int>(seconds * 100);
  for (int k = 0; k < ticks; ++k) {
    const int64_t t = wall.now_ns();
    for (int v = 0; v < vehicles; ++v) {
      aeroact_msgs::msg::StateSnapshot st;
      st.stamp(time::from_ns(t));
      st.position(msg::to_point(Eigen::Vector3d(v, 0, 1.5)));
      st.orientation(msg::to_quaternion(Eigen::Quaterniond::Identity()));
      feeds[static_cast<size_t>(v)].state->publish(st);
      if ((k + 3 * v) % 10 == 0) {  // 10 Hz, 30 ms apart from one vehicle to the next
        sensor_msgs::msg::CompressedImage img;
        img.header().stamp(time::from_ns(t));
        img.format("jpeg");
        img.data(jpeg);
        feeds[static_cast<size_t>(v)].camera->publish(img);
      }
    }
    std::this_thread::sleep_for(std::chrono::microseconds(10'000));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  size_t total = 0;
  std::cout << "  " << label << ", " << vehicles << " vehicle(s), batch " << (batch ? "on " : "off") << ":";
  std::vector<double> all;
  for (int v = 0; v < vehicles; ++v) {
    std::vector<double> ms;
    size_t batched = 0;
    for (const auto& t : service.timings(static_cast<uint32_t>(v))) {
      ms.push_back(t.receive_to_publish_s * 1e3);
      batched += t.batch_size > 1;
    }
    total += ms.size();
    all.insert(all.end(), ms.begin(), ms.end());
    std::cout << "  drone" << v << " " << ms.size() << " chunks (" << batched << " batched) p50 " << percentile(ms, 0.5)
              << " p99 " << percentile(ms, 0.99) << " ms;";
  }
  std::cout << "  " << static_cast<double>(total) / seconds << " chunks/s in all (" << 2.0 * vehicles << " due)\n";
}

void batching_figures(model::ActionModel& in_process, model::ActionModel* slow_worker, double seconds) {
  std::cout << "batching (rate 2 Hz per vehicle; per vehicle: newest frame received -> chunk published):\n";
  for (int n = 1; n <= 3; ++n)
    for (bool batch : {false, true}) {
      if (n == 1 && batch) continue;  // one vehicle: nothing to batch
      if (slow_worker) run_fleet("worker, 0.25 s encoder", *slow_worker, n, batch, seconds);
      run_fleet("in-process hover", in_process, n, batch, seconds);
    }
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 200;
  bool with_worker = true, fleet_only = false;
  std::string checkpoint;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--frames" && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else if (a == "--no-worker") {
      with_worker = false;
    } else if (a == "--fleet-only") {
      fleet_only = true;
    } else if (a == "--checkpoint" && i + 1 < argc) {
      checkpoint = argv[++i];
    } else {
      std::cerr << "aeroact-bench-inference: unknown argument '" << a << "'\n" << kUsage;
      return 2;
    }
  }
  if (frames < 10) {
    std::cerr << "aeroact-bench-inference: --frames must be at least 10\n";
    return 2;
  }
  std::cout << std::fixed << std::setprecision(3);
  if (!std::getenv("AEROACT_BENCH_DEFAULT_MALLOC"))
    inference::keep_frame_buffers_in_heap();  // as aeroact-inference does
  try {
    model::HoverModel hover(trajectory::ChunkSpec{}, trajectory::YawRule{});
    if (!fleet_only) run("in-process model (hover), guidance self", hover, sampler::GuidanceMode::Self, frames);
    if (!checkpoint.empty()) {
      learned::LearnedModel m({checkpoint, 1, 9, 3});
      run("in-process learned model (" + m.info().id + ", 1 thread), guidance self", m, sampler::GuidanceMode::Self,
          frames);
      run("in-process learned model (" + m.info().id + ", 1 thread), guidance rtc (VJP)", m, sampler::GuidanceMode::Rtc,
          frames);
    }
    if (!with_worker) {
      batching_figures(hover, nullptr, 10);
      return 0;
    }
    const auto dir = std::filesystem::temp_directory_path() / ("aeroact-bench-inference-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    auto start_worker = [&](const std::string& name, std::vector<std::string> extra) {
      const std::string endpoint = "ipc://" + (dir / (name + ".sock")).string();
      std::vector<std::string> command = {AEROACT_WORKER_PYTHON, "-m", "aeroact_worker.example", "--endpoint",
                                          endpoint};
      command.insert(command.end(), extra.begin(), extra.end());
      auto p = std::make_unique<process::ChildProcess>(
          command, std::map<std::string, std::string>{{"PYTHONPATH", AEROACT_PYTHON_DIR}},
          (dir / (name + ".log")).string());
      if (!process::wait_for_text((dir / (name + ".log")).string(), "serving", std::chrono::seconds(10)))
        throw std::runtime_error("the Python worker did not start (see " + (dir / (name + ".log")).string() + ")");
      return std::make_pair(std::move(p), endpoint);
    };
    if (!fleet_only) {
      auto [worker, endpoint] = start_worker("w", {});
      worker::WorkerSettings ws;
      ws.endpoint = endpoint;
      worker::WorkerModel w(ws);
      run("Python worker (example two-way, ipc), guidance self", w, sampler::GuidanceMode::Self, frames);
      run("Python worker (example two-way, ipc), guidance rtc (VJP)", w, sampler::GuidanceMode::Rtc, frames);
      worker->stop();
    }
    {
      auto [worker, endpoint] = start_worker("slow", {"--delay", "0.25"});
      worker::WorkerSettings ws;
      ws.endpoint = endpoint;
      worker::WorkerModel w(ws);
      batching_figures(hover, &w, 10);
      worker->stop();
    }
    std::filesystem::remove_all(dir);
  } catch (const std::exception& e) {
    std::cerr << "aeroact-bench-inference: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
