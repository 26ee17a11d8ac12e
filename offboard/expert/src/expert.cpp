#include "aeroact/expert/expert.hpp"

#include <algorithm>
#include <cmath>

#include "aeroact/config/config.hpp"
#include "aeroact/config/params.hpp"
#include "aeroact/model/builtin.hpp"
#include "aeroact/sampler/mixture.hpp"
#include "aeroact/trajectory/frames.hpp"
#include "aeroact/trajectory/settings.hpp"
#include "aeroact/world/scenario.hpp"
#include "planner.hpp"

namespace aeroact::expert {
namespace {

using trajectory::Vec3;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool has_word(const std::string& text, const std::string& word) {
  if (word.empty()) return false;
  for (size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) {
    const bool start = at == 0 || !std::isalnum(static_cast<unsigned char>(text[at - 1]));
    const size_t end = at + word.size();
    const bool stop = end >= text.size() || !std::isalnum(static_cast<unsigned char>(text[end])) || text[end] == 's';
    if (start && stop) return true;
  }
  return false;
}

// A polyline resampled every ds and smoothed (corners rounded), by arc length.
struct SmoothPath {
  std::vector<Vec3> p;
  double ds = 0.05;
  double length() const { return ds * static_cast<double>(p.size() - 1); }
  Vec3 at(double s) const {
    const double x = std::clamp(s / ds, 0.0, static_cast<double>(p.size() - 1));
    const size_t i = std::min(static_cast<size_t>(x), p.size() - 2);
    return p[i] + (x - static_cast<double>(i)) * (p[i + 1] - p[i]);
  }
  Vec3 tangent(double s) const {
    const double x = std::clamp(s / ds, 0.0, static_cast<double>(p.size() - 1));
    const size_t i = std::min(static_cast<size_t>(x), p.size() - 2);
    const Vec3 d = p[i + 1] - p[i];
    return d.norm() > 1e-9 ? Vec3(d.normalized()) : Vec3::Zero();
  }
};

SmoothPath smooth(const std::vector<Vec3>& pts, double window_m) {
  SmoothPath out;
  std::vector<Vec3> dense;
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const double L = (pts[i + 1] - pts[i]).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(L / out.ds)));
    for (int k = 0; k < n; ++k) dense.push_back(pts[i] + (pts[i + 1] - pts[i]) * (static_cast<double>(k) / n));
  }
  dense.push_back(pts.back());
  // Re-space exactly ds apart after smoothing: a moving average with a window that shrinks at
  // the ends (they stay where they are).
  const int half = static_cast<int>(window_m / out.ds / 2);
  std::vector<Vec3> sm(dense.size());
  for (int i = 0; i < static_cast<int>(dense.size()); ++i) {
    const int h = std::min({half, i, static_cast<int>(dense.size()) - 1 - i});
    Vec3 sum = Vec3::Zero();
    for (int k = -h; k <= h; ++k) sum += dense[static_cast<size_t>(i + k)];
    sm[static_cast<size_t>(i)] = sum / (2 * h + 1);
  }
  out.p.push_back(sm.front());
  double carry = 0;
  for (size_t i = 1; i < sm.size(); ++i) {
    Vec3 a = sm[i - 1];
    double seg = (sm[i] - a).norm();
    while (carry + seg >= out.ds) {
      const double f = (out.ds - carry) / seg;
      a = a + f * (sm[i] - a);
      out.p.push_back(a);
      seg = (sm[i] - a).norm();
      carry = 0;
    }
    carry += seg;
  }
  if ((out.p.back() - sm.back()).norm() > 1e-6) out.p.push_back(sm.back());
  if (out.p.size() < 2) out.p.push_back(out.p.back());
  return out;
}

// A trajectory sampled every dt from the observed state, following a carrot.
struct Flown {
  double dt = 0.005;
  std::vector<trajectory::TrajectoryPoint> q;
  trajectory::TrajectoryPoint at(double t) const {
    const double x = std::clamp(t / dt, 0.0, static_cast<double>(q.size() - 1));
    const size_t i = std::min(static_cast<size_t>(x), q.size() - 2);
    const double f = x - static_cast<double>(i);
    trajectory::TrajectoryPoint r = q[i];
    r.p += f * (q[i + 1].p - q[i].p);
    r.v += f * (q[i + 1].v - q[i].v);
    r.a += f * (q[i + 1].a - q[i].a);
    return r;
  }
};

template <class Carrot>
Flown follow(const trajectory::Anchor& start, double horizon, double max_accel, Carrot carrot) {
  // Critically damped follower: a = w^2 (c - x) + 2 w (c' - v), bounded. Its yaw is not used:
  // the chunk is encoded in the decoder's frames (trajectory::encode_chunk).
  const double w = 2.5;
  Flown f;
  Vec3 x = start.p, v = start.v;
  const int n = static_cast<int>(horizon / f.dt) + 2;
  for (int k = 0; k < n; ++k) {
    const double t = k * f.dt;
    const auto [c, cd] = carrot(t);
    Vec3 a = w * w * (c - x) + 2 * w * (cd - v);
    if (a.norm() > max_accel) a *= max_accel / a.norm();
    f.q.push_back({x, v, a, start.yaw});
    v += a * f.dt;
    x += v * f.dt;
  }
  // Acceleration as the derivative of the recorded velocity would add nothing here: the
  // integration is semi-implicit and the follower's a is continuous but for the bound.
  return f;
}

struct MixtureContext : model::ModelContext {
  explicit MixtureContext(std::vector<sampler::MixtureComponent> c) : field(std::move(c)) {}
  sampler::MixtureField field;
};

}  // namespace

ExpertSettings ExpertSettings::from_config(const config::Config& cfg) {
  ExpertSettings out;
  const std::string prefix = "expert.";
#define AEROACT_PARAM(...) AEROACT_PARAM_READ(__VA_ARGS__)
#include "aeroact/expert/expert.params"
#undef AEROACT_PARAM
  const auto traj = trajectory::TrajectorySettings::from_config(cfg);
  out.spec = traj.spec;
  out.yaw = traj.yaw;
  out.limits = traj.limits;
  return out;
}

const world::SceneObject* pick_target(const std::string& instruction, const world::Scene& scene) {
  const std::string text = lower(instruction);
  const world::SceneObject* best = nullptr;
  int best_score = 0;
  bool tie = false;
  for (const auto& o : scene.objects) {
    if (o.category == "wall") continue;
    int score = 0;
    if (has_word(text, lower(o.name)))
      score = 10;
    else
      score = (has_word(text, lower(o.colour_name)) ? 2 : 0) + (has_word(text, lower(o.category)) ? 3 : 0);
    if (score > best_score) {
      best = &o, best_score = score, tie = false;
    } else if (score == best_score && score > 0) {
      tie = true;
    }
  }
  return tie ? nullptr : best;
}

ExpertModel::ExpertModel(ExpertSettings settings) : settings_(std::move(settings)) {
  if (settings_.scenario.empty())
    throw model::ModelError("config key 'expert.scenario': the episode's scenario file is not set");
  (void)world::Scenario::load(settings_.scenario);  // refuse a bad file at start, with its reason
  seed_planner(settings_.planner_seed);
}

ExpertModel::~ExpertModel() = default;

model::ModelInfo ExpertModel::info() {
  model::ModelInfo i;
  i.id = "sitl-expert";
  i.supports_vjp = true;
  i.num_actions = static_cast<int>(settings_.spec.num_actions);
  return i;
}

void ExpertModel::on_truth(uint32_t vehicle_id, int64_t stamp_ns, const EpisodeTruth& truth) {
  std::lock_guard lock(truth_mutex_);
  auto& k = known_[vehicle_id];
  if (k.episode && (k.truth.seed != truth.seed || k.truth.scenario != truth.scenario)) k.episode.reset();
  k.truth = truth;
  k.stamp_ns = stamp_ns;
}

void ExpertModel::on_position(uint32_t vehicle_id, const trajectory::Vec3& position) {
  std::lock_guard lock(truth_mutex_);
  positions_[vehicle_id] = position;
}

std::pair<std::shared_ptr<const world::Episode>, double> ExpertModel::episode_for(const observation::Observation& obs) {
  std::lock_guard lock(truth_mutex_);
  auto it = known_.find(obs.vehicle_id);
  if (it == known_.end())
    throw model::ModelError("the expert needs the simulator's status (sim/status) of vehicle " +
                            std::to_string(obs.vehicle_id) + ": none received yet");
  auto& k = it->second;
  if (!k.episode) {
    auto scenario = world::Scenario::load(settings_.scenario);
    if (scenario.name != k.truth.scenario)
      throw model::ModelError("the expert was given scenario '" + scenario.name + "' (" + settings_.scenario +
                              ") but the simulator runs '" + k.truth.scenario + "'");
    k.episode = std::make_shared<const world::Episode>(scenario.make_episode(k.truth.seed));
  }
  // Advanced to t_obs: the simulator's clock runs with the stamps.
  return {k.episode, k.truth.episode_time_s + static_cast<double>(obs.t_obs_ns - k.stamp_ns) * 1e-9};
}

std::vector<Candidate> ExpertModel::candidates(const observation::Observation& obs) {
  std::lock_guard lock(mutex_);  // one planning at a time: OMPL's random generator is the process's
  const auto [episode, episode_time_s] = episode_for(obs);
  const world::Episode& ep = *episode;
  // Planned from where the chunk will start (the service's plan start at t_exec), else the
  // observed state; `lead` is how far t_exec lies after t_obs.
  const trajectory::Anchor start = model::planning_start(obs);
  const double lead = obs.plan.valid ? static_cast<double>(obs.plan.t_exec_ns - obs.t_obs_ns) * 1e-9 : 0.0;
  const double horizon =
      static_cast<double>(settings_.spec.num_actions) * settings_.spec.t_data + settings_.spec.segment_duration + 0.1;
  // Obstacles: everything solid but the target itself (it moves, or is what we fly to).
  world::Scene obstacles = ep.scene;
  const world::SceneObject* target = nullptr;
  std::string target_name = ep.target;
  if (ep.task == world::Task::Search) {
    target = pick_target(obs.instruction, ep.scene);
    if (!target)
      throw model::ModelError("instruction '" + obs.instruction + "' names no single object of the scene (" +
                              ep.scene.object_names() + ")");
    target_name = target->name;
  }
  std::erase_if(obstacles.objects, [&](const world::SceneObject& o) { return o.name == target_name; });
  if (settings_.fleet_keepout_m > 0) {
    // The other vehicles this service flies: where they are now (replanned every chunk), and
    // the paths of those planned before this one (lower ids): a fleet plans in priority order,
    // so two vehicles never both swerve into each other.
    std::lock_guard truth_lock(truth_mutex_);
    auto keep_out = [&](uint32_t id, const Vec3& p) {
      world::SceneObject o;
      o.name = "vehicle " + std::to_string(id);
      o.category = "vehicle";
      o.shape.kind = world::Shape::Kind::Cylinder;
      o.shape.centre = p;
      o.shape.size = Vec3(2 * settings_.fleet_keepout_m, 2 * settings_.fleet_keepout_m, 1.0);
      obstacles.objects.push_back(o);
    };
    for (const auto& [id, p] : positions_)
      if (id != obs.vehicle_id) keep_out(id, p);
    for (const auto& [id, plan] : planned_)
      if (id < obs.vehicle_id && std::llabs(plan.t_obs_ns - obs.t_obs_ns) < 2'000'000'000LL)
        for (const auto& p : plan.points) keep_out(id, p);
  }

  std::vector<std::pair<std::vector<Vec3>, Flown>> flown;
  if (ep.task == world::Task::Search) {
    const Vec3 centre = target->shape.centre;
    Vec3 away = start.p - centre;
    away.z() = 0;
    if (away.norm() < 1e-3) away = Vec3(-1, 0, 0);
    away.normalize();
    PlanRequest req;
    req.start = start.p;
    req.lower = Vec3(-obstacles.floor_size / 2, -obstacles.floor_size / 2, 0.3);
    req.upper = Vec3(obstacles.floor_size / 2, obstacles.floor_size / 2, 2.5);
    req.clearance = settings_.clearance;
    req.time_s = settings_.planning_time_s;
    req.runs = settings_.candidates;
    bool found_goal = false;
    for (int k = 0; k < 12 && !found_goal; ++k) {  // the standoff on the vehicle's side, else around
      const double a = (k % 2 ? 1 : -1) * ((k + 1) / 2) * M_PI / 6;
      const Vec3 dir(std::cos(a) * away.x() - std::sin(a) * away.y(), std::sin(a) * away.x() + std::cos(a) * away.y(),
                     0);
      req.goal = centre + settings_.search_standoff * dir;
      req.goal.z() = settings_.search_altitude;
      found_goal = !obstacles.touching(req.goal, settings_.clearance).touching;
    }
    for (int i = 0; i < 3; ++i) req.start[i] = std::clamp(req.start[i], req.lower[i] + 0.01, req.upper[i] - 0.01);
    if (found_goal && obstacles.touching(req.start, settings_.clearance).touching) {
      // Already closer to something than the clearance (e.g. a low pass): plan from just above.
      req.start.z() = std::min(req.start.z() + settings_.clearance, 2.4);
    }
    const auto paths = found_goal ? plan_paths(obstacles, req) : std::vector<std::vector<Vec3>>{};
    for (auto path : paths) {
      path.front() = start.p;
      const SmoothPath sp = smooth(path, 0.8);
      const double L = sp.length(), v = settings_.cruise_speed;
      flown.emplace_back(path, follow(start, horizon, 0.7 * settings_.limits.max_accel, [&](double t) {
                           const double arc = std::min(L, v * t);
                           return std::make_pair(sp.at(arc), arc < L ? Vec3(v * sp.tangent(arc)) : Vec3::Zero());
                         }));
    }
  } else {
    // Behind the target along its path, centred and at +- track_lateral.
    const double t0 = episode_time_s + lead;
    const double speed = std::max(0.1, ep.target_path.velocity(t0).norm());
    const double delay = settings_.track_standoff / speed;
    for (double side : {0.0, 1.0, -1.0}) {
      if (side != 0 && settings_.track_lateral <= 0) continue;
      auto carrot = [&](double t) {
        const double tt = std::max(0.0, t0 + t - delay);
        const Vec3 tv = ep.target_path.velocity(tt);
        Vec3 n(-tv.y(), tv.x(), 0);
        n = n.norm() > 1e-6 ? Vec3(n.normalized()) : Vec3::Zero();
        return std::make_pair(Vec3(ep.target_path.position(tt) + side * settings_.track_lateral * n), tv);
      };
      std::vector<Vec3> path;
      for (double t = 0; t <= horizon; t += 0.5) path.push_back(carrot(t).first);
      flown.emplace_back(path, follow(start, horizon, 0.7 * settings_.limits.max_accel, carrot));
    }
  }

  std::vector<Candidate> out;
  std::vector<Vec3> fleet_points;
  for (auto& [path, f] : flown) {
    // The flown trajectory must keep (most of) the clearance: the follower rounds corners.
    bool clear = true;
    for (size_t k = 20; k < f.q.size() && clear; k += 20)
      clear = !obstacles.swept(f.q[k - 20].p, f.q[k].p, 0.6 * settings_.clearance).touching;
    if (!clear) continue;
    const auto labels =
        trajectory::encode_chunk([&](double t) { return f.at(t); }, start, settings_.spec, settings_.yaw);
    const auto rows = trajectory::actions_to_rows(labels);
    if (!trajectory::validate_chunk(rows, start, settings_.spec, settings_.yaw, settings_.limits).ok) continue;
    Candidate c;
    c.path = path;
    for (size_t i = 1; i < path.size(); ++i) c.length += (path[i] - path[i - 1]).norm();
    c.chunk = model::chunk_from_rows(rows);
    // Near-duplicates (two runs that found the same way) are one candidate.
    bool duplicate = false;
    for (const auto& o : out) duplicate |= (o.chunk - c.chunk).norm() < 0.05 * std::sqrt(216.0);
    if (!duplicate) out.push_back(std::move(c));
    // Where this candidate flies next, for the vehicles planned after this one.
    if (settings_.fleet_path_horizon_s > 0)
      for (double t = 0; t <= settings_.fleet_path_horizon_s; t += 0.2) fleet_points.push_back(f.at(t).p);
  }
  if (settings_.fleet_keepout_m > 0) {
    std::lock_guard truth_lock(truth_mutex_);
    planned_[obs.vehicle_id] = {obs.t_obs_ns, std::move(fleet_points)};
  }
  return out;
}

std::vector<Candidate> ExpertModel::last_candidates() const {
  std::lock_guard lock(mutex_);
  return last_;
}

std::unique_ptr<model::ModelContext> ExpertModel::encode(const observation::Observation& obs) {
  auto cands = candidates(obs);
  {
    std::lock_guard lock(mutex_);
    last_ = cands;
  }
  std::vector<sampler::MixtureComponent> comps;
  if (cands.empty()) {
    // Nothing valid: brake to a hover where we are (one component, the safe choice).
    comps.push_back(
        {model::brake_to_hover(model::planning_start(obs), settings_.spec, settings_.yaw), settings_.chunk_std, 1.0});
  } else {
    double shortest = INFINITY;
    for (const auto& c : cands) shortest = std::min(shortest, c.length);
    for (const auto& c : cands)
      comps.push_back(
          {c.chunk, settings_.chunk_std, std::exp(-(c.length - shortest) / settings_.length_temperature_m)});
  }
  return std::make_unique<MixtureContext>(std::move(comps));
}

model::Chunk ExpertModel::velocity(model::ModelContext& ctx, const model::Chunk& x, double sigma) {
  return static_cast<MixtureContext&>(ctx).field.velocity(x, sigma);
}

model::Chunk ExpertModel::vjp(model::ModelContext& ctx, const model::Chunk& x, double sigma, const model::Chunk& e) {
  return static_cast<MixtureContext&>(ctx).field.vjp(x, sigma, e);
}

}  // namespace aeroact::expert
