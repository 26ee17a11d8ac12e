#include "aeroact/sim/simulator.hpp"

#include "aeroact/config/checked.hpp"

#include <cmath>

#include "aeroact/config/config.hpp"
#include "aeroact/trajectory/frames.hpp"
#include "aeroact/trajectory/so3.hpp"

namespace aeroact::sim {

SimSettings SimSettings::from_config(const config::Config& cfg) {
  SimSettings s;
  s.physics_rate_hz = cfg.get<double>("sim.physics_rate_hz");
  if (s.physics_rate_hz < 500 || s.physics_rate_hz > 20000)
    throw config::ConfigError("config key 'sim.physics_rate_hz': must be 500..20000 (RK4 step of at most 2 ms)");
  s.gravity = config::get_number(cfg, "vehicle.gravity", config::Bound::Positive);
  s.seed = cfg.get<uint64_t>("sim.seed");
  s.ground_truth_rate_hz = cfg.get<double>("sim.ground_truth_rate_hz");
  if (!(s.ground_truth_rate_hz > 0))
    throw config::ConfigError("config key 'sim.ground_truth_rate_hz': must be positive");
  s.vehicle = VehicleParams::from_config(cfg);
  s.fc = FcParams::from_config(cfg);
  s.mocap = MocapParams::from_config(cfg);
  s.imu = ImuParams::from_config(cfg);
  s.camera = CameraModel::from_config(cfg);
  s.metrics = MetricParams::from_config(cfg);
  if (s.imu.rate_hz > s.physics_rate_hz || s.mocap.rate_hz > s.physics_rate_hz)
    throw config::ConfigError("config keys 'sim.imu.rate_hz' / 'sim.mocap.rate_hz': at most sim.physics_rate_hz");
  return s;
}

Simulator::Simulator(const SimSettings& settings, world::Episode episode)
    : settings_(settings),
      episode_(std::move(episode)),
      scene_(episode_.scene),
      vehicle_(settings.vehicle, settings.gravity),
      fc_(settings.fc, vehicle_),
      mocap_(settings.mocap, settings.seed * 7919 + episode_.seed),
      imu_(settings.imu, settings.seed * 104729 + episode_.seed),
      dt_(1.0 / settings.physics_rate_hz) {
  for (size_t i = 0; i < scene_.objects.size(); ++i)
    if (scene_.objects[i].name == episode_.target) target_index_ = i;
  auto& s = vehicle_.state();
  s.p = episode_.start_position;
  s.q = Quat(Eigen::AngleAxisd(episode_.start_yaw, Vec3::UnitZ()));
  const double hover_speed =
      std::sqrt(settings_.vehicle.hover_thrust(settings_.gravity) / 4 / settings_.vehicle.thrust_coefficient());
  if (episode_.airborne) {
    // Hovering and armed, as the Isaac episodes start: the FC holds a hover setpoint until the
    // first command arrives (and times out to its failsafe if none does).
    s.motor_speed = Vec4::Constant(hover_speed);
    fc_.start_armed({0, settings_.vehicle.hover_thrust(settings_.gravity), Vec3::Zero(), true});
  } else {
    s.p.z() = settings_.vehicle.ground_clearance;
    events_.on_ground = true;
  }
  metric_every_ =
      std::max(1, static_cast<int>(std::lround(settings_.physics_rate_hz / settings_.metrics.sample_rate_hz)));
  if (target_index_ < scene_.objects.size()) scene_.objects[target_index_].shape.centre = episode_.target_position(0);
  sample_metrics();
}

void Simulator::command(double collective_thrust_n, const Vec3& body_rates, bool arm) {
  if (events_.terminated) return;
  fc_.command({t_, collective_thrust_n, body_rates, arm}, vehicle_.state());
}

CameraModel::Projection Simulator::target_projection() const {
  return settings_.camera.project(target_position(), truth().p, truth().q);
}

void Simulator::step() {
  if (events_.terminated) {
    t_ += dt_;  // a crashed vehicle lies still; time goes on
    ++step_count_;
    return;
  }
  const Vec3 previous = vehicle_.state().p;
  velocity_before_step_ = vehicle_.state().v;
  const Vec4 motors = fc_.update(t_, vehicle_.state(), dt_);
  vehicle_.step(motors, dt_, disturbance_force_, disturbance_torque_);
  t_ += dt_;
  ++step_count_;
  if (target_index_ < scene_.objects.size())
    scene_.objects[target_index_].shape.centre = episode_.target_position(episode_time());
  const bool collided_before = events_.collided;
  handle_contacts(previous);
  // A contact is scored on the physics step it happens, not on the next metric tick (after a
  // crash no further step samples anything).
  const bool contact_now = events_.collided && !collided_before;
  mocap_.update(t_, vehicle_.state());
  // Resting on the floor, the contact force cancels gravity: the accelerometer reads +g up.
  const Vec3 specific_force =
      events_.on_ground ? Vec3(truth().q.conjugate() * (Vec3(0, 0, settings_.gravity) - touchdown_velocity_ / dt_))
                        : vehicle_.specific_force_body();
  touchdown_velocity_.setZero();
  imu_.update(t_, specific_force, vehicle_.state().w);
  if ((contact_now || step_count_ % metric_every_ == 0) && !waiting_for_mission_ && scoring_) sample_metrics();
}

void Simulator::place_other_vehicle(const std::string& name, const Vec3& position, double yaw, const Vec3& size) {
  for (auto& o : scene_.objects)
    if (o.name == name && o.category == "vehicle") {
      o.shape.centre = position;
      o.shape.yaw = yaw;
      return;
    }
  world::SceneObject o;
  o.name = name;
  o.category = "vehicle";
  o.colour_name = "black";
  o.colour = *world::colour_by_name(o.colour_name);
  o.shape.kind = world::Shape::Kind::Box;
  o.shape.centre = position;
  o.shape.size = size;
  o.shape.yaw = yaw;
  scene_.objects.push_back(o);
  // The target's index is unchanged: objects are only ever appended.
}

void Simulator::start_mission() {
  if (!waiting_for_mission_) return;
  waiting_for_mission_ = false;
  episode_start_ = t_;
  samples_.clear();  // scored from here
  sample_metrics();
}

void Simulator::advance_to(double t) {
  while (t_ + dt_ / 2 < t) step();
}

void Simulator::handle_contacts(const Vec3& previous_position) {
  auto& s = vehicle_.state();
  const auto& vp = settings_.vehicle;
  // Obstacles and objects: swept sphere test over the step, so nothing is passed through.
  const world::Contact hit = scene_.swept(previous_position, s.p, vp.radius);
  if (hit.touching) {
    events_.collided = true;
    events_.collision_with = hit.with;
    events_.collision_t = t_;
    events_.terminated = true;
    s.v.setZero();
    s.w.setZero();
    return;
  }
  // The floor: a gentle touch is a landing (the vehicle rests, level), a hard one a crash.
  if (s.p.z() < vp.ground_clearance) {
    const double tilt = trajectory::so3::tilt(s.q.toRotationMatrix()) * 180 / M_PI;
    if (-s.v.z() > settings_.crash_speed || tilt > settings_.crash_tilt_deg) {
      events_.collided = true;
      events_.collision_with = "ground";
      events_.collision_t = t_;
      events_.terminated = true;
    }
    s.p.z() = vp.ground_clearance;
    // The floor stops what velocity the vehicle had within this step: the IMU sees that (what
    // gravity added during the step is balanced by the contact force, hence the +g reading).
    touchdown_velocity_ = velocity_before_step_;
    s.v.setZero();
    s.w.setZero();
    const double yaw = trajectory::heading_of(s.q.toRotationMatrix());
    s.q = Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ()));
    events_.on_ground = true;
  } else {
    events_.on_ground = false;
  }
}

void Simulator::sample_metrics() {
  MetricSample m;
  m.t = episode_time();
  const Vec3 g = target_position();
  m.distance = (truth().p - g).norm();
  const auto proj = target_projection();
  m.in_view = in_view(proj);
  m.centered = centered(proj, settings_.metrics.centered_threshold);
  m.collision = events_.collided;
  m.terminated = events_.terminated;
  m.env_success = episode_.task == world::Task::Search && m.distance <= episode_.env_success_radius &&
                  truth().v.norm() <= episode_.env_success_speed;
  samples_.push_back(m);
}

EpisodeResult Simulator::result() const {
  // Scored over the whole episode: an early end (a crash) counts its remaining time out of view.
  EpisodeResult r = score_episode(samples_, episode_.task, settings_.metrics, episode_.duration_s);
  r.scenario = episode_.scenario;
  r.seed = episode_.seed;
  return r;
}

}  // namespace aeroact::sim
