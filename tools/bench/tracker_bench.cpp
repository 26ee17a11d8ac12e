// aeroact-bench-tracker: OM-MPC solve time next to an unconstrained Riccati solve of the same
// problems; tracking RMSE of OM-MPC and the geometric baseline on a reference set; chunk
// delivery latency with and without compensation.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iomanip>
#include <iostream>

#include "aeroact/config/config.hpp"
#include "aeroact/sim/tracking_run.hpp"

namespace {

const char* kUsage = R"(usage: aeroact-bench-tracker [--quick]

Prints (1) OM-MPC solve time p50/p99 against an unconstrained Riccati solve of the same problems
(target: p99 within 3x), (2) tracking RMSE in the simulator for OM-MPC and the SE(3) baseline on
hover, circles, figure-8s and random paths (target: OM-MPC at most 0.7x), (3) chunk sequences
delivered with 0, 0.2 and 0.8 s latency with and without compensation: position error and the
peak acceleration / jerk jump of the reference at switches (compensated: observation-anchored
and planned at t_exec), (4) a command-delay sweep (0, 5, 10, 20, 40 ms between the tracker and
the flight controller) for OM-MPC with and without its delay model and for SE(3): RMSE, the
largest tilt beyond the reference's and the RMS roll/pitch rate (a limit cycle shows in both).
--quick: fewer cases.
)";

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

}  // namespace

int main(int argc, char** argv) {
  using namespace aeroact;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--quick") {
      quick = true;
    } else {
      std::cerr << "aeroact-bench-tracker: unknown argument '" << a << "'\n" << kUsage;
      return 2;
    }
  }
  auto cfg = config::Config::defaults();
  // Overrides for tuning, ';'-separated: AEROACT_BENCH_SET="tracker.mpc.dt=0.05;tracker.mpc.horizon=20"
  if (const char* extra = std::getenv("AEROACT_BENCH_SET")) {
    std::string list = extra;
    for (size_t start = 0; start < list.size();) {
      const size_t end = std::min(list.find(';', start), list.size());
      if (end > start) cfg.set(list.substr(start, end - start));
      start = end + 1;
    }
  }
  const auto sim_settings = sim::SimSettings::from_config(cfg);
  auto mpc_settings = tracker::TrackerSettings::from_config(cfg);
  auto se3_settings = mpc_settings;
  se3_settings.controller = tracker::TrackerSettings::Controller::Se3;
  std::cout << std::fixed << std::setprecision(3);

  // (1) Solve times on the problems of a figure-8 flight, then Riccati on the same problems.
  {
    const auto path = sim::figure8_case(3.0, quick ? 6 : 16);
    control::OmMpc mpc(mpc_settings.mpc, mpc_settings.mass, mpc_settings.gravity);
    std::vector<double> ours, riccati;
    std::vector<int> iterations;
    const int reps = 5;
    for (double t = 0; t < path.duration; t += 0.01) {
      auto q = path.path(t);
      trajectory::FlatOutput ref{q.p, q.v, q.a, Eigen::Vector3d::Zero(), q.yaw, 0};
      const control::FlatReference reference = [&](double tau) {
        const auto r = path.path(tau);
        return trajectory::FlatOutput{r.p, r.v, r.a, Eigen::Vector3d::Zero(), r.yaw, 0};
      };
      control::MeasuredState s;
      s.p = ref.p + Eigen::Vector3d(0.3 * std::sin(t), 0.2, -0.1);  // off the reference: the box matters
      s.v = ref.v;
      s.R = trajectory::flat_to_state(ref, 9.81).R;
      const auto out = mpc.compute(reference, t, s);
      ours.push_back(out.solve_time_s * 1e6);
      iterations.push_back(out.iterations);
      const auto start = std::chrono::steady_clock::now();
      for (int k = 0; k < reps; ++k) (void)control::BoxLqrSolver<9, 4>::solve_unconstrained(out.problem);
      riccati.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count() /
                        reps);
    }
    std::vector<double> it(iterations.begin(), iterations.end());
    std::cout << "MPC solve (" << mpc_settings.mpc.horizon << " x " << mpc_settings.mpc.dt
              << " s, 9 states, 4 inputs), " << ours.size() << " solves on a 3 m/s figure-8, incl. linearisation:\n"
              << "  OM-MPC (ADMM + Riccati, box): p50 " << percentile(ours, 0.5) << " us  p99 "
              << percentile(ours, 0.99) << " us  (iterations p50 " << percentile(it, 0.5) << ", p99 "
              << percentile(it, 0.99) << ")\n"
              << "  unconstrained Riccati:         p50 " << percentile(riccati, 0.5) << " us  p99 "
              << percentile(riccati, 0.99) << " us\n"
              << "  ratio p99: " << percentile(ours, 0.99) / percentile(riccati, 0.99) << " (target <= 3)\n\n";
  }

  // (2) Tracking RMSE, chunks every 0.2 s with 0.2 s compensated latency.
  std::vector<sim::PathCase> cases = {sim::hover_case(),      sim::circle_case(1.0),    sim::circle_case(3.0),
                                      sim::figure8_case(2.0), sim::random_case(1.0, 1), sim::random_case(2.5, 2)};
  if (!quick) {
    cases.push_back(sim::figure8_case(4.0));
    cases.push_back(sim::random_case(4.0, 3));
  }
  // The reference set itself (no chunks): the tracker alone.
  sim::Delivery delivery{0.0, 0.0, true};
  std::cout << "tracking RMSE (m) in the simulator, ground-truth state, on the reference set (start 0.37 m off):\n";
  std::cout << "  case                    OM-MPC    SE(3)    ratio   (MPC max err, SE3 max err)\n";
  double worst_ratio = 0;
  for (const auto& c : cases) {
    const auto a = sim::run_tracking(sim_settings, mpc_settings, c, delivery, Eigen::Vector3d(0.3, -0.2, 0.1));
    const auto b = sim::run_tracking(sim_settings, se3_settings, c, delivery, Eigen::Vector3d(0.3, -0.2, 0.1));
    const double ratio = a.rmse / std::max(b.rmse, 1e-9);
    worst_ratio = std::max(worst_ratio, ratio);
    std::cout << "  " << std::left << std::setw(22) << c.name << std::right << std::setw(8) << a.rmse << std::setw(9)
              << b.rmse << std::setw(9) << ratio << "   (" << a.max_error << ", " << b.max_error << ")"
              << (a.collided ? "  MPC run CRASHED" : "") << (b.collided ? "  SE3 run CRASHED" : "")
              << (a.fallbacks ? "  MPC fallbacks: " + std::to_string(a.fallbacks) : "")
              << (a.refused ? "  refused: " + a.first_refusal : "") << "\n";
  }
  std::cout << "  worst ratio " << worst_ratio << " (target <= 0.7)\n\n";

  // (3) Latency with and without compensation (OM-MPC), 2 m/s figure-8, chunks at 2 Hz. Two
  // stand-in policies: open loop (re-states the path: isolates the hand-off) and closed loop
  // (also corrects the offset it observes, on observations as old as the latency).
  std::cout << "chunk delivery latency, 2 m/s figure-8, a chunk every 0.5 s (OM-MPC):\n"
            << "  policy       latency  compensated  RMSE (m)  max (m)  peak accel jump  peak jerk jump\n";
  for (bool closed_loop : {false, true}) {
    for (double latency : {0.0, 0.2, 0.8}) {
      for (int mode : {0, 1, 2}) {  // planned at t_exec, observation-anchored, uncompensated
        const bool compensate = mode < 2;
        if (latency == 0.0 && !compensate) continue;
        sim::Delivery d{0.5, latency, compensate};
        d.correct_offset = closed_loop;
        d.plan_ahead = mode == 0;
        const auto r = sim::run_tracking(sim_settings, mpc_settings, sim::figure8_case(2.0), d);
        std::cout << "  " << (closed_loop ? "closed loop" : "open loop  ") << "  " << std::setw(5) << latency << "    "
                  << (mode == 0   ? "t_exec"
                      : mode == 1 ? "t_obs "
                                  : "no    ")
                  << "       " << std::setw(7) << r.rmse << "  " << std::setw(7) << r.max_error << "  " << std::setw(9)
                  << r.peak_accel_jump << "        " << std::setw(9) << r.peak_jerk_jump
                  << (r.refused ? "   (" + std::to_string(r.refused) + " refused, first: " + r.first_refusal + ")" : "")
                  << (r.collided ? "   CRASHED" : "") << "\n";
      }
    }
  }

  // (4) Command delay: the tracker's commands reach the flight controller late.
  std::cout << "\ncommand delay, 2 m/s figure-8, the path as the reference (tilt+: largest tilt beyond the "
               "reference's, deg; rate: RMS roll/pitch rate, rad/s):\n"
            << "  delay ms   OM-MPC (model " << std::setprecision(0) << mpc_settings.delay.command_delay_s * 1e3
            << std::setprecision(3)
            << " ms): RMSE tilt+ rate   OM-MPC (no model): RMSE tilt+ rate   SE(3): RMSE tilt+ rate\n";
  auto unmodelled = mpc_settings;
  unmodelled.delay.command_delay_s = 0;
  for (double delay : {0.0, 0.005, 0.01, 0.02, 0.04}) {
    sim::Delivery d{0.0, 0.0, true};
    d.command_delay_s = delay;
    std::cout << "  " << std::setw(6) << std::setprecision(0) << delay * 1e3 << std::setprecision(3);
    for (const auto* s : {&mpc_settings, &unmodelled, &se3_settings}) {
      const auto r = sim::run_tracking(sim_settings, *s, sim::figure8_case(2.0), d);
      std::cout << "      " << std::setw(7) << r.rmse << " " << std::setw(6) << std::setprecision(1)
                << r.max_tilt_excess_deg << " " << std::setw(5) << std::setprecision(2) << r.rms_roll_pitch_rate
                << std::setprecision(3) << (r.collided ? " CRASHED" : "");
    }
    std::cout << "\n";
  }
  return 0;
}
