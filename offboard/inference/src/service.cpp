#include "aeroact/inference/service.hpp"

#include <iostream>

#include "aeroact/config/checked.hpp"
#include "aeroact/inference/node.hpp"
#include "aeroact/learned/settings.hpp"
#include "aeroact/model/builtin.hpp"
#include "aeroact/runner/runner.hpp"
#include "aeroact/trajectory/settings.hpp"
#include "aeroact/worker/client.hpp"

namespace aeroact::inference {

void register_production_models(model::ModelRegistry& registry) {
  registry.add("hover", "brake to a hover where the chunk starts (no learned model; bring-up)",
               [](const model::ModelSite& site) -> std::unique_ptr<model::ActionModel> {
                 const auto traj = trajectory::TrajectorySettings::from_config(site.cfg);
                 return std::make_unique<model::HoverModel>(traj.spec, traj.yaw);
               });
  registry.add("worker", "a model worker process over ZeroMQ (inference.model.worker)",
               [](const model::ModelSite& site) -> std::unique_ptr<model::ActionModel> {
                 using config::Bound;
                 const auto& cfg = site.cfg;
                 const auto traj = trajectory::TrajectorySettings::from_config(cfg);
                 worker::WorkerSettings ws;
                 ws.endpoint = cfg.get<std::string>("inference.model.worker.endpoint");
                 ws.call_timeout = std::chrono::milliseconds(static_cast<int>(
                     config::get_number(cfg, "inference.model.worker.call_timeout_s", Bound::Positive) * 1000));
                 ws.encode_timeout = std::chrono::milliseconds(static_cast<int>(
                     config::get_number(cfg, "inference.model.worker.encode_timeout_s", Bound::Positive) * 1000));
                 ws.num_actions = static_cast<int>(traj.spec.num_actions);
                 auto model = std::make_unique<worker::WorkerModel>(ws);
                 // A worker that is not up yet is not fatal: the service reports it and keeps trying.
                 try {
                   const auto info = model->info();
                   std::cout << "aeroact-inference: worker " << ws.endpoint << " serves '" << info.id << "'"
                             << (info.supports_vjp ? " (with VJP)" : "") << std::endl;
                 } catch (const model::ModelError& e) {
                   std::cerr << "aeroact-inference: " << e.what() << " (will keep trying)\n";
                 }
                 return model;
               });
  registry.add("learned", "the learned policy, a TorchScript export of aeroact-train (inference.model.learned)",
               [](const model::ModelSite& site) -> std::unique_ptr<model::ActionModel> {
                 const auto& cfg = site.cfg;
                 const auto ls = learned::settings_of(cfg);
                 auto model = std::make_unique<learned::LearnedModel>(ls);
                 std::cout << "aeroact-inference: learned model " << model->info().id << " from " << ls.checkpoint
                           << std::endl;
                 return model;
               });
}

int run_service(const ServiceVariant& variant, int argc, char** argv) {
  runner::Program p;
  p.name = variant.program;
  p.node_name = "aeroact_inference";
  p.takes_vehicle_id = false;  // it serves the vehicles of inference.vehicles
  p.usage = "usage: " + variant.program + R"( [options]

Serves the policy to the vehicles listed in inference.vehicles: keeps each one's strided camera
history (inference.history), its state snapshots and instruction, samples an ActionChunk with the
flow-matching sampler (inference.sampler, guidance none | self | rtc | rtc_hard) at
inference.rate_hz (0: back to back) and publishes it on /<namespace>/policy/action_chunk, with a
heartbeat on /<namespace>/offboard/heartbeat (error, with the reason, while the model fails).

models (inference.model.kind):
)" + variant.registry.help() +
            R"(
options:
  --worker ENDPOINT      use the model worker at ENDPOINT (same as --set inference.model.kind=worker
                         --set inference.model.worker.endpoint=ENDPOINT), e.g. a worker started with
                         python3 -m aeroact_worker.example --endpoint tcp://127.0.0.1:5555
  --model KIND           inference.model.kind (the kinds above)
  --checkpoint FILE      the learned model's TorchScript file (same as --set inference.model.kind=learned
                         --set inference.model.learned.checkpoint=FILE), e.g. offboard/learned/checkpoints/h9/policy.pt
  --rate HZ              inference frequency per vehicle (0: back to back)
  --guidance MODE        none | self | rtc | rtc_hard
)" + variant.extra_usage;
  p.flag = [&variant](cli::Args& args, const std::string& a) {
    if (a == "--worker") {
      const std::string endpoint = args.value();
      args.set("inference.model.kind=worker");
      args.set("inference.model.worker.endpoint=" + endpoint);
      return true;
    }
    if (a == "--model") {
      args.set("inference.model.kind=" + args.value());
      return true;
    }
    if (a == "--checkpoint") {
      const std::string file = args.value();
      args.set("inference.model.kind=learned");
      args.set("inference.model.learned.checkpoint=" + file);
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
    return variant.flag && variant.flag(args, a);
  };
  p.start = [&variant](const config::Config& cfg, transport::Node& node) {
    keep_frame_buffers_in_heap();
    const auto settings = InferenceSettings::from_config(cfg);
    model::ModelSite site{cfg, &node, {}};
    for (const auto& v : settings.vehicles) site.vehicles.push_back({v.id, v.ns});
    std::shared_ptr<model::ActionModel> model = variant.registry.create(settings.model_kind, site);
    auto service = std::make_shared<InferenceNode>(settings, node, *model);
    // The service stops before the model it calls.
    auto keep = std::make_shared<std::pair<std::shared_ptr<model::ActionModel>, std::shared_ptr<InferenceNode>>>(
        model, service);
    runner::Running r;
    r.ready = std::to_string(settings.vehicles.size()) + " vehicle(s), model " + settings.model_kind + ", " +
              (settings.rate_hz > 0 ? std::to_string(settings.rate_hz) + " Hz" : std::string("back to back")) +
              ", guidance " + sampler::to_string(settings.guidance) + ", " + std::to_string(settings.sampler.steps) +
              " steps";
    r.summary = [service, settings] {
      std::string out;
      for (const auto& v : settings.vehicles) {
        const auto s = service->stats(v.id);
        out += (out.empty() ? "" : "; ") + v.ns + ": " + std::to_string(s.chunks) + " chunks (" +
               std::to_string(s.batched) + " batched), " + std::to_string(s.failures) + " failures, " +
               std::to_string(s.frames_refused) + " frames refused";
      }
      return out;
    };
    r.keep = std::shared_ptr<void>(keep, keep.get());
    return r;
  };
  return runner::run(p, argc, argv);
}

}  // namespace aeroact::inference
