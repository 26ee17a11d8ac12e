#include "aeroact/sim/tracking_run.hpp"

#include "aeroact/trajectory/execution.hpp"

#include "aeroact/tracker/delivery.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <random>

namespace aeroact::sim {
namespace {

trajectory::TrajectoryPoint heading_from_velocity(trajectory::TrajectoryPoint q, double fallback_yaw) {
  q.yaw = std::hypot(q.v.x(), q.v.y()) > 0.3 ? std::atan2(q.v.y(), q.v.x()) : fallback_yaw;
  return q;
}

}  // namespace

PathCase hover_case(double duration) {
  return {"hover",
          [](double) {
            trajectory::TrajectoryPoint q;
            q.p = Vec3(0, 0, 1.5);
            return q;
          },
          duration};
}

PathCase circle_case(double speed, double radius, double duration) {
  const double w = speed / radius;
  return {"circle " + std::to_string(speed).substr(0, 3) + " m/s",
          [=](double t) {
            trajectory::TrajectoryPoint q;
            q.p = Vec3(radius * std::sin(w * t), radius * (1 - std::cos(w * t)), 1.5);
            q.v = Vec3(radius * w * std::cos(w * t), radius * w * std::sin(w * t), 0);
            q.a = Vec3(-radius * w * w * std::sin(w * t), radius * w * w * std::cos(w * t), 0);
            return heading_from_velocity(q, 0);
          },
          duration};
}

PathCase line_case(double speed, double duration) {
  return {"line " + std::to_string(speed).substr(0, 3) + " m/s",
          [=](double t) {
            trajectory::TrajectoryPoint q;
            q.p = Vec3(speed * t, 0, 1.5);
            q.v = Vec3(speed, 0, 0);
            return q;
          },
          duration};
}

PathCase figure8_case(double speed, double duration) {
  const double a = 3.0, w = speed / (a * 1.2);  // mean speed ~ speed
  return {"figure-8 " + std::to_string(speed).substr(0, 3) + " m/s",
          [=](double t) {
            trajectory::TrajectoryPoint q;
            q.p = Vec3(a * std::sin(w * t), 0.5 * a * std::sin(2 * w * t), 1.5 + 0.3 * std::sin(w * t));
            q.v = Vec3(a * w * std::cos(w * t), a * w * std::cos(2 * w * t), 0.3 * w * std::cos(w * t));
            q.a = Vec3(-a * w * w * std::sin(w * t), -2 * a * w * w * std::sin(2 * w * t),
                       -0.3 * w * w * std::sin(w * t));
            return heading_from_velocity(q, 0);
          },
          duration};
}

PathCase random_case(double speed, uint64_t seed, double duration) {
  // Sum of three sinusoids per horizontal axis (random amplitudes, frequencies, phases), scaled
  // so the mean speed is about `speed`.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> amp(0.5, 2.0), freq(0.1, 0.4), phase(0, 2 * M_PI);
  struct Wave {
    double a, w, ph;
  };
  std::vector<Wave> x(3), y(3), z(1);
  for (auto* axis : {&x, &y, &z})
    for (auto& wv : *axis) wv = {amp(rng), freq(rng), phase(rng)};
  z[0].a *= 0.2;
  double mean = 0;
  for (const auto* axis : {&x, &y})
    for (const auto& wv : *axis) mean += wv.a * wv.w * wv.a * wv.w;
  const double scale = speed / std::sqrt(std::max(mean, 1e-9));
  return {"random " + std::to_string(speed).substr(0, 3) + " m/s #" + std::to_string(seed),
          [=](double t) {
            trajectory::TrajectoryPoint q;
            q.p = Vec3(0, 0, 1.5);
            auto add = [&](const std::vector<Wave>& waves, int i, double s) {
              for (const auto& wv : waves) {
                const double th = scale * wv.w * t + wv.ph;
                q.p[i] += s * wv.a * (std::sin(th) - std::sin(wv.ph));
                q.v[i] += s * wv.a * scale * wv.w * std::cos(th);
                q.a[i] -= s * wv.a * scale * scale * wv.w * wv.w * std::sin(th);
              }
            };
            add(x, 0, 1), add(y, 1, 1), add(z, 2, 1);
            return heading_from_velocity(q, 0);
          },
          duration};
}

TrackingResult run_tracking(const SimSettings& sim_settings, const tracker::TrackerSettings& tracker_settings,
                            const PathCase& path, const Delivery& delivery, const Vec3& start_offset) {
  world::Episode e;
  e.scenario = path.name;
  e.duration_s = path.duration;
  const auto p0 = path.path(0);
  e.start_position = p0.p + start_offset;
  e.start_yaw = p0.yaw;
  world::SceneObject far;
  far.name = "far";
  far.shape.centre = Vec3(200, 0, 0);
  e.scene.objects.push_back(far);
  e.target = "far";
  Simulator sim(sim_settings, e);
  if (!delivery.start_at_rest) sim.mutable_truth().v = p0.v;  // moving along the path: a hand-over mid-flight
  tracker::Tracker tracker(tracker_settings);
  // The tracker takes over where the vehicle is, braking it to rest until the first chunk.
  tracker.manager().hold(0, e.start_position, p0.yaw, sim.truth().v);
  tracker::DelayedDelivery delivered;
  std::optional<trajectory::SentChunk> last_sent;
  const auto& spec = tracker_settings.handoff.spec;
  TrackingResult r;
  double next_observation = 0, sum2 = 0, ref2 = 0, rate2 = 0;
  struct Pending {
    double at, thrust;
    Vec3 rates;
  };
  std::deque<Pending> commands;
  int n = 0;
  long tick = 0;
  uint64_t sent = 0;
  const double dt = 1.0 / tracker_settings.rate_hz;
  while (sim.time() < path.duration - 1e-9 && !sim.events().terminated) {
    const double t = sim.time();
    if (delivery.period > 0 && t + 1e-9 >= next_observation) {
      // The stand-in policy: the path's plan from now, in the frame of the observed vehicle.
      tracker::ChunkInput c;
      c.sequence = ++sent;
      c.t_obs = t;
      const double yaw = trajectory::heading_of(sim.truth().q.toRotationMatrix());
      // Like a closed-loop policy it plans from where it sees the vehicle: the path plus the
      // observed offset (position and velocity), faded out over `fade` seconds.
      const Vec3 dp = delivery.correct_offset ? Vec3(sim.truth().p - path.path(t).p) : Vec3::Zero();
      const Vec3 dv = delivery.correct_offset ? Vec3(sim.truth().v - path.path(t).v) : Vec3::Zero();
      const double fade = 1.0;
      const trajectory::Anchor observed{0, sim.truth().p, sim.truth().v, sim.acceleration(), yaw};
      const bool ahead = delivery.compensate && delivery.plan_ahead;
      const auto planned = trajectory::plan_start(static_cast<int64_t>(std::llround(t * 1e9)), observed,
                                                  ahead ? delivery.latency + delivery.plan_margin_s : 0.0, last_sent,
                                                  spec, tracker_settings.handoff.yaw);
      const double lead = ahead ? static_cast<double>(planned.t_exec_ns) * 1e-9 - t : 0.0;
      const auto trajectory_from = [&](double tau) {
        auto q = path.path(t + lead + tau);
        // Offset e(tau) = (dp + dv tau) s(tau) with s a C2 smoothstep from 1 to 0.
        const double x = std::clamp(tau / fade, 0.0, 1.0);
        const double s0 = 1 - x * x * x * (10 - 15 * x + 6 * x * x);
        const double s1 = tau < fade ? -30 * x * x * (1 - x) * (1 - x) / fade : 0;
        const double s2 = tau < fade ? -60 * x * (1 - x) * (1 - 2 * x) / (fade * fade) : 0;
        const Vec3 off = dp + dv * tau;
        q.p += s0 * off;
        q.v += s1 * off + s0 * dv;
        q.a += s2 * off + 2 * s1 * dv;
        if (tau == 0) q.yaw = yaw;
        return q;
      };
      const auto labels =
          ahead ? trajectory::encode_chunk(trajectory_from, planned.start, spec, tracker_settings.handoff.yaw)
                : trajectory::encode_chunk(trajectory_from, spec, tracker_settings.handoff.yaw);
      c.rows = trajectory::actions_to_rows(labels);
      if (ahead) {
        c.t_exec = static_cast<double>(planned.t_exec_ns) * 1e-9;
        c.planned = planned.start;
        last_sent = trajectory::SentChunk{c.rows, planned.t_exec_ns, planned.start};
      }
      c.observed.p = sim.truth().p, c.observed.v = sim.truth().v, c.observed.a = sim.acceleration();
      c.observed.yaw = yaw;
      if (sent > static_cast<uint64_t>(delivery.lose_first)) delivered.send(t + delivery.latency, c);
      next_observation += delivery.period;
    }
    delivered.deliver(t, tracker.manager(), delivery.compensate);
    control::MeasuredState s{sim.truth().p, sim.truth().v, sim.truth().q.toRotationMatrix(), sim.truth().w};
    // period 0: the path itself is the reference (the tracker alone, no chunks).
    const auto direct = [&](double tau) {
      const auto q = path.path(tau);
      const auto q1 = path.path(tau + 1e-3);
      return trajectory::FlatOutput{
          q.p, q.v, q.a, (q1.a - q.a) / 1e-3, q.yaw, trajectory::wrap_angle(q1.yaw - q.yaw) / 1e-3};
    };
    const auto out = delivery.period > 0 ? tracker.compute(t, s) : tracker.compute_on(direct, t, s);
    if (std::getenv("AEROACT_TRACKING_DEBUG") && tick % 10 == 0)
      std::fprintf(stderr, "t=%.2f p=(%.3f %.3f %.3f) ref=(%.3f %.3f %.3f) state=%s thrust=%.2f\n", t, s.p.x(), s.p.y(),
                   s.p.z(), out.reference.p.x(), out.reference.p.y(), out.reference.p.z(),
                   tracker::to_string(out.reference_state), out.setpoint.collective_thrust_n);
    r.solve_times.push_back(out.solve_time_s);
    commands.push_back({t + delivery.command_delay_s, out.setpoint.collective_thrust_n, out.setpoint.body_rates});
    tracker.command_sent(t, out.setpoint);
    ++tick;
    // Commands reach the flight controller after their delay, within a tick or later.
    while (!commands.empty() && commands.front().at < tick * dt - 1e-9) {
      sim.advance_to(commands.front().at);
      sim.command(commands.front().thrust, commands.front().rates, true);
      commands.pop_front();
    }
    sim.advance_to(tick * dt);
    const double tilt_now = std::acos(std::clamp((sim.truth().q * Vec3::UnitZ()).z(), -1.0, 1.0));
    r.max_tilt_deg = std::max(r.max_tilt_deg, tilt_now * 180 / M_PI);
    if (sim.time() >= 1.0) {
      const auto ref = tracker.manager().sample(sim.time());
      const Vec3 thrust_dir = (delivery.period > 0 ? ref.a : direct(sim.time()).a) + Vec3(0, 0, sim_settings.gravity);
      const double tilt_ref = std::acos(std::clamp(thrust_dir.normalized().z(), -1.0, 1.0));
      const Vec3 body_z = sim.truth().q * Vec3::UnitZ();
      const double tilt = std::acos(std::clamp(body_z.z(), -1.0, 1.0));
      r.max_tilt_excess_deg = std::max(r.max_tilt_excess_deg, (tilt - tilt_ref) * 180 / M_PI);
      rate2 += sim.truth().w.head<2>().squaredNorm();
      const double err = (sim.truth().p - path.path(sim.time()).p).norm();
      sum2 += err * err;
      r.max_error = std::max(r.max_error, err);
      const double ref_err = (sim.truth().p - tracker.manager().sample(sim.time()).p).norm();
      ref2 += ref_err * ref_err;
      ++n;
    }
  }
  r.rmse = n ? std::sqrt(sum2 / n) : 0;
  r.reference_rmse = n ? std::sqrt(ref2 / n) : 0;
  r.rms_roll_pitch_rate = n ? std::sqrt(rate2 / n) : 0;
  r.fallbacks = tracker.fallbacks();
  r.accepted = delivered.accepted, r.refused = delivered.refused, r.first_refusal = delivered.first_refusal;
  r.peak_accel_jump = delivered.peak.a, r.peak_jerk_jump = delivered.peak.j;
  r.collided = sim.events().collided;
  return r;
}

}  // namespace aeroact::sim
