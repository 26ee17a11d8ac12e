// aeroact-inference: the offboard inference service (observation history, flow-matching sampler
// with guidance, in-process model or a model worker over ZeroMQ).
#include <csignal>
#include <iostream>
#include <thread>

#include "aeroact/cli/args.hpp"
#include "aeroact/config/config.hpp"
#include "aeroact/expert/expert.hpp"
#include "aeroact/inference/node.hpp"
#include "aeroact/model/builtin.hpp"
#include "aeroact/trajectory/settings.hpp"
#include "aeroact/worker/client.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop = true;
}

const char* kUsage = R"(usage: aeroact-inference [options]

Serves the policy to the vehicles listed in inference.vehicles: keeps each one's strided camera
history (inference.history), its state snapshots and instruction, samples an ActionChunk with the
flow-matching sampler (inference.sampler, guidance none | self | rtc | rtc_hard) at
inference.rate_hz (0: back to back) and publishes it on /<namespace>/policy/action_chunk, with a
heartbeat on /<namespace>/offboard/heartbeat (error, with the reason, while the model fails).
The model is built in (inference.model.kind: hover) or a worker process (worker: a ZeroMQ
endpoint, e.g. python3 -m aeroact_worker.example --endpoint tcp://127.0.0.1:5555).

options:
  --worker ENDPOINT      use the model worker at ENDPOINT (same as --set inference.model.kind=worker
                         --set inference.model.worker.endpoint=ENDPOINT)
  --rate HZ              inference frequency per vehicle (0: back to back)
  --guidance MODE        none | self | rtc | rtc_hard
  --sim-time             run on /clock (lockstep SITL)
  --expert SCENARIO      serve the privileged SITL expert for the simulator's episode of SCENARIO
                         (same as --set inference.model.kind=expert --set expert.scenario=SCENARIO)
)";
const char* kExitCodes = "\nexit codes: 0 stopped by SIGINT/SIGTERM, 2 usage, 3 configuration/DDS error\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  cli::Args args("aeroact-inference", std::string(kUsage) + cli::kCommonHelp + kExitCodes, argc, argv);
  args.parse([&](const std::string& a) {
    if (a == "--worker") {
      const std::string endpoint = args.value();
      args.set("inference.model.kind=worker");
      args.set("inference.model.worker.endpoint=" + endpoint);
      return true;
    }
    if (a == "--rate") {
      args.set("inference.rate_hz=" + std::to_string(args.number()));
      return true;
    }
    if (a == "--guidance") {
      args.set("inference.guidance.mode=" + args.value());
      return true;
    }
    if (a == "--expert") {
      const std::string scenario = args.value();
      args.set("inference.model.kind=expert");
      args.set("expert.scenario=" + scenario);
      return true;
    }
    if (a == "--sim-time") {
      args.set("inference.use_sim_time=true");
      return true;
    }
    return false;
  });
  inference::keep_frame_buffers_in_heap();
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    const auto cfg = args.load();
    const auto settings = inference::InferenceSettings::from_config(cfg);
    const auto topics = inference::InferenceTopics::from_config(cfg);
    std::unique_ptr<model::ActionModel> model;
    trajectory::ChunkSpec spec;
    spec.num_actions = static_cast<size_t>(settings.num_actions);
    spec.t_data = settings.t_data;
    spec.segment_duration = settings.segment_duration;
    if (settings.model_kind == "worker") {
      worker::WorkerSettings ws;
      ws.endpoint = settings.worker_endpoint;
      ws.call_timeout = std::chrono::milliseconds(static_cast<int>(settings.worker_call_timeout_s * 1000));
      ws.encode_timeout = std::chrono::milliseconds(static_cast<int>(settings.worker_encode_timeout_s * 1000));
      ws.num_actions = settings.num_actions;
      ws.action_dim = settings.action_dim;
      model = std::make_unique<worker::WorkerModel>(ws);
      // A worker that is not up yet is not fatal: the service reports it and keeps trying.
      try {
        const auto info = model->info();
        std::cout << "aeroact-inference: worker " << ws.endpoint << " serves '" << info.id << "'"
                  << (info.supports_vjp ? " (with VJP)" : "") << std::endl;
      } catch (const model::ModelError& e) {
        std::cerr << "aeroact-inference: " << e.what() << " (will keep trying)\n";
      }
    } else if (settings.model_kind == "expert") {
      model = std::make_unique<expert::ExpertModel>(expert::ExpertSettings::from_config(cfg));
    } else {
      model = std::make_unique<model::HoverModel>(spec, trajectory::TrajectorySettings::from_config(cfg).yaw);
    }
    auto options = transport::NodeOptions::from_config(cfg, "aeroact_inference", transport::process_environment());
    transport::Node node(options);
    inference::InferenceNode service(settings, topics, *model, node);
    std::cout << "aeroact-inference ready: " << settings.vehicles.size() << " vehicle(s), "
              << (settings.rate_hz > 0 ? std::to_string(settings.rate_hz) + " Hz" : std::string("back to back"))
              << ", guidance " << sampler::to_string(settings.guidance) << ", " << settings.sampler.steps << " steps"
              << std::endl;
    while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    for (const auto& v : settings.vehicles) {
      const auto s = service.stats(v.id);
      std::cout << "aeroact-inference: " << v.ns << ": " << s.chunks << " chunks, " << s.failures << " failures, "
                << s.frames_refused << " frames refused" << std::endl;
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "aeroact-inference: " << e.what() << "\n";
    return 3;
  }
}
