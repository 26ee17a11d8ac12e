#pragma once
// On-manifold MPC (Lu, Xu, Zhang, IEEE TIE 2023) for a rate-mode flight controller: the error
// state x = (dp, dv, dtheta) with R = R_d Exp(dtheta), inputs u = (collective acceleration,
// body rates) minus the reference's, linearised along the flat reference with step dt:
//   F_x = [[I, dt I, 0], [0, I, dt R_d hat(-a_T e3)], [0, 0, Exp(-w_d dt)]],
//   F_u = [[0, 0], [dt R_d e3, 0], [0, J_l(w_d dt)' dt]],
// a quadratic cost on x and u, and box limits on the absolute inputs. Solved by the
// structure-exploiting box-constrained LQR (box_lqr.hpp), warm-started from the last solve.
#include <chrono>
#include <functional>
#include <optional>

#include "aeroact/control/box_lqr.hpp"
#include "aeroact/control/geometric.hpp"

namespace aeroact::control {

struct OmMpcSettings {
  int horizon = 20;
  double dt = 0.01;
  Vec3 weight_position = Vec3::Constant(15000), weight_velocity = Vec3::Constant(40),
       weight_attitude = Vec3::Constant(80);
  double weight_thrust = 0.5;
  Vec3 weight_rates = Vec3::Constant(0.6);
  double terminal_scale = 1.0;         // Qf = terminal_scale * Q
  double min_collective_accel = 2.0;   // m/s^2
  double max_collective_accel = 30.0;  // m/s^2 (thrust / mass)
  Vec3 max_body_rate = Vec3(8, 8, 4);  // rad/s
  BoxLqrSettings solver;
  static OmMpcSettings from_config(const config::Config& cfg, double mass, double max_total_thrust);  // `tracker.mpc`
};

// A reference the MPC samples over its horizon: flat outputs at absolute time t (seconds).
using FlatReference = std::function<trajectory::FlatOutput(double t)>;

struct MpcOutput {
  RateSetpoint setpoint;
  bool converged = false;
  int iterations = 0;
  double solve_time_s = 0;
  BoxLqrProblem<9, 4> problem;  // the last problem (for tests and benchmarks)
};

class OmMpc {
 public:
  OmMpc(OmMpcSettings settings, double mass, double gravity);
  MpcOutput compute(const FlatReference& reference, double t, const MeasuredState& state);
  // The linearised problem at time t, without solving it.
  BoxLqrProblem<9, 4> build(const FlatReference& reference, double t, const MeasuredState& state,
                            std::vector<trajectory::FlatState>* flat = nullptr) const;
  const OmMpcSettings& settings() const { return settings_; }
  void reset() { warm_.reset(); }

 private:
  OmMpcSettings settings_;
  double mass_, gravity_;
  BoxLqrSolver<9, 4> solver_;
  std::optional<BoxLqrSolution<9, 4>> warm_;
};

}  // namespace aeroact::control
