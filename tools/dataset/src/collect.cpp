#include "aeroact/dataset/collect.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "aeroact/config/config.hpp"
#include "aeroact/observation/pixels.hpp"
#include "aeroact/trajectory/frames.hpp"

namespace aeroact::dataset {

std::vector<trajectory::Action> label_from_flight(const std::vector<FlownTick>& flown, double t0,
                                                  const trajectory::ChunkSpec& spec, const trajectory::YawRule& yaw) {
  const double need = t0 + static_cast<double>(spec.num_actions - 1) * spec.t_data + spec.segment_duration;
  if (flown.empty() || flown.front().t > t0 + 1e-9 || flown.back().t < need - 1e-9)
    throw std::invalid_argument("label_from_flight: the flight does not cover " + std::to_string(t0) + " .. " +
                                std::to_string(need) + " s");
  const trajectory::Trajectory at = [&](double tau) {
    const double t = t0 + tau;
    auto it = std::lower_bound(flown.begin(), flown.end(), t, [](const FlownTick& f, double x) { return f.t < x; });
    if (it == flown.begin()) it = std::next(it);
    if (it == flown.end()) it = std::prev(it);
    const auto& b = *it;
    const auto& a = *std::prev(it);
    const double s = b.t > a.t ? std::clamp((t - a.t) / (b.t - a.t), 0.0, 1.0) : 0.0;
    trajectory::TrajectoryPoint q;
    q.p = a.p + s * (b.p - a.p), q.v = a.v + s * (b.v - a.v), q.a = a.a + s * (b.a - a.a);
    q.yaw = trajectory::wrap_angle(a.yaw + s * (b.yaw - a.yaw));
    return q;
  };
  return trajectory::encode_chunk(at, spec, yaw);
}

EpisodeRecord collect_episode(const config::Config& cfg, const EpisodePlan& plan, const CollectSettings& settings) {
  EpisodeRecord rec;
  rec.plan = plan;
  eval::Cell cell;
  cell.scenario_file = plan.scenario_file;
  cell.rate_hz = plan.rate_hz;
  cell.latency_s = plan.latency_s;
  cell.compensate = true;
  cell.guidance = sampler::GuidanceMode::Self;
  eval::FlightOptions options;
  options.camera = true;
  options.target = plan.target;
  options.instruction = plan.instruction;
  options.start_offset = plan.start_offset;
  options.start_yaw_offset = plan.start_yaw_offset;
  options.chunk_noise = plan.chunk_noise;
  options.chunk_noise_std = plan.chunk_noise_std;
  options.noise_seed = plan.seed;
  if (settings.model && plan.expert_from_s >= 0) {
    options.model = settings.model;
    options.expert_from_s = plan.expert_from_s;
  }
  std::vector<eval::TickSample> steps;
  double previous_yaw = 0;
  options.on_tick = [&](const eval::TickSample& s) {
    FlownTick f;
    f.t = s.t, f.p = s.truth.position, f.v = s.truth.velocity, f.a = s.truth.acceleration;
    const double heading = trajectory::heading_of(s.truth.orientation.toRotationMatrix());
    f.yaw = rec.flown.empty() ? heading : previous_yaw + trajectory::wrap_angle(heading - previous_yaw);
    previous_yaw = f.yaw;
    rec.flown.push_back(f);
    if (s.frame) steps.push_back(s);
  };
  rec.outcome = eval::run_episode(cfg, cell, plan.seed, options);
  rec.task = world::to_string(rec.outcome.result.task);
  rec.scenario = rec.outcome.result.scenario;
  rec.instruction = rec.outcome.instruction;
  rec.target = rec.outcome.target;
  // Steps with a full label window, in the flight's own time (the ticks' clock).
  const double window =
      static_cast<double>(settings.spec.num_actions - 1) * settings.spec.t_data + settings.spec.segment_duration;
  const double last = rec.flown.empty() ? 0 : rec.flown.back().t;
  for (const auto& s : steps) {
    if (s.t + window > last + 1e-9) break;
    const auto& f = *s.frame;
    rec.t.push_back(s.t);
    rec.jpeg.push_back(f.jpeg);
    const auto small = observation::area_downsample(f.rgb, f.width, f.height, settings.downsample);
    rec.small_width = f.width / settings.downsample, rec.small_height = f.height / settings.downsample;
    rec.image.insert(rec.image.end(), small.begin(), small.end());
    const auto& x = s.truth;
    for (int i = 0; i < 3; ++i) {
      rec.position.push_back(x.position[i]);
      rec.velocity.push_back(x.velocity[i]);
      rec.acceleration.push_back(x.acceleration[i]);
    }
    for (double q : {x.orientation.w(), x.orientation.x(), x.orientation.y(), x.orientation.z()})
      rec.orientation.push_back(q);
    rec.yaw.push_back(trajectory::heading_of(x.orientation.toRotationMatrix()));
    rec.proprioception.insert(rec.proprioception.end(), x.proprioception.begin(), x.proprioception.end());
    rec.perturbed.push_back(s.perturbed ? 1 : 0);
    for (int i = 0; i < 3; ++i) rec.target_position.push_back(s.target_position[i]);
    rec.target_image.insert(rec.target_image.end(), {s.target_in_view ? 1.0 : 0.0, s.target_image_x, s.target_image_y});
    for (const auto& a : label_from_flight(rec.flown, s.t, settings.spec, settings.yaw)) {
      const auto v = a.to_vector();
      for (int i = 0; i < 9; ++i) rec.actions.push_back(static_cast<float>(v[i]));
    }
  }
  return rec;
}

void start_dataset(const File& file, const CollectSettings& settings, const std::string& env_args_json) {
  auto data = file.has("data") ? file.open_group("data") : file.create_group("data");
  data.attr("env_args", env_args_json);
  data.attr("aeroact_format", int64_t{1});
  data.attr("num_actions", static_cast<int64_t>(settings.spec.num_actions));
  data.attr("action_dim", int64_t{9});
  data.attr("t_data", settings.spec.t_data);
  data.attr("segment_duration", settings.spec.segment_duration);
  data.attr("downsample", static_cast<int64_t>(settings.downsample));
  data.attr("action_layout",
            std::string("r, theta, psi, v_end (3), a_end (3) in the yaw-aligned local frame of anchor k"));
  if (!data.has_attr("total")) data.attr("total", int64_t{0});
}

void finish_dataset(const File& file) {
  auto data = file.open_group("data");
  int64_t total = 0;
  for (const auto& name : data.children())
    if (name.rfind("demo_", 0) == 0 && name.find(".partial") == std::string::npos)
      total += data.open_group(name).attr_int("num_samples");
  data.attr("total", total);
}

void write_episode(const File& file, int index, const EpisodeRecord& r) {
  auto data = file.open_group("data");
  const std::string name = "demo_" + std::to_string(index), partial = name + ".partial";
  if (data.has(partial)) data.remove(partial);
  {
    auto demo = data.create_group(partial);
    const uint64_t n = r.steps();
    demo.attr("num_samples", static_cast<int64_t>(n));
    demo.attr("scenario", r.scenario);
    demo.attr("scenario_file", r.plan.scenario_file);
    demo.attr("task", r.task);
    demo.attr("seed", static_cast<int64_t>(r.plan.seed));
    demo.attr("instruction", r.instruction);
    demo.attr("target", r.target);
    demo.attr("rate_hz", r.plan.rate_hz);
    demo.attr("latency_s", r.plan.latency_s);
    demo.attr("chunk_noise", r.plan.chunk_noise);
    demo.attr("chunk_noise_std", r.plan.chunk_noise_std);
    demo.attr("expert_from_s", r.plan.expert_from_s);
    demo.attr("start_offset", std::vector<double>{r.plan.start_offset.x(), r.plan.start_offset.y(),
                                                  r.plan.start_offset.z(), r.plan.start_yaw_offset});
    const auto& res = r.outcome.result;
    demo.attr("success", static_cast<int64_t>(res.success));
    demo.attr("collided", static_cast<int64_t>(res.collided));
    demo.attr("in_view_rate", res.in_view_rate);
    demo.attr("centered_rate", res.centered_rate);
    demo.attr("final_distance", res.final_distance);
    demo.attr("chunks_refused", static_cast<int64_t>(r.outcome.chunks_refused));
    auto obs = demo.create_group("obs");
    obs.write_bytes("camera_jpeg", r.jpeg);
    obs.write("camera_rgb", {n, static_cast<uint64_t>(r.small_height), static_cast<uint64_t>(r.small_width), 3},
              r.image);
    obs.write("t", {n}, r.t);
    obs.write("position", {n, 3}, r.position);
    obs.write("velocity", {n, 3}, r.velocity);
    obs.write("acceleration", {n, 3}, r.acceleration);
    obs.write("orientation", {n, 4}, r.orientation);
    obs.write("yaw", {n}, r.yaw);
    obs.write("proprio", {n, 9}, r.proprioception);
    obs.write("perturbed", {n}, r.perturbed);
    obs.write("target_position", {n, 3}, r.target_position);
    obs.write("target_image", {n, 3}, r.target_image);
    const uint64_t p = n ? r.actions.size() / (n * 9) : 0;
    demo.write("actions", {n, p, 9}, r.actions);
  }
  data.rename(partial, name);
  file.flush();
}

}  // namespace aeroact::dataset
