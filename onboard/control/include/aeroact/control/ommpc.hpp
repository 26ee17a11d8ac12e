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

// tracker.mpc, declared in ommpc.params (defaults, bounds, units); loaded by
// aeroact/control/config.hpp, which also sets the collective acceleration box of the vehicle.
struct OmMpcSettings {
#define AEROACT_PARAM(type, name, def, bound, unit, doc) type name = type def;
#include "aeroact/control/ommpc.params"
#undef AEROACT_PARAM
  // Derived from min/max_thrust_ratio and the vehicle (ratio * max total thrust / mass), m/s^2.
  double min_collective_accel = 0, max_collective_accel = 0;
  BoxLqrSettings solver() const {
    return {admm_rho, tolerance, max_iterations};
  }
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
