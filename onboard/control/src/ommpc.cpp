#include "aeroact/control/ommpc.hpp"

#include <cmath>

#include "aeroact/trajectory/so3.hpp"

namespace aeroact::control {

namespace so3 = trajectory::so3;
OmMpc::OmMpc(OmMpcSettings settings, double mass, double gravity)
    : settings_(std::move(settings)), mass_(mass), gravity_(gravity), solver_(settings_.solver()) {}

BoxLqrProblem<9, 4> OmMpc::build(const FlatReference& reference, double t, const MeasuredState& state,
                                 std::vector<trajectory::FlatState>* flat_out) const {
  using P = BoxLqrProblem<9, 4>;
  const int N = settings_.horizon;
  const double dt = settings_.dt;
  P p;
  p.A.resize(N);
  p.B.resize(N);
  p.lb.resize(N);
  p.ub.resize(N);
  P::VecX q;
  q << settings_.weight_position, settings_.weight_velocity, settings_.weight_attitude;
  p.Q = q.asDiagonal();
  p.Qf = settings_.terminal_scale * p.Q;
  P::VecU r;
  r << settings_.weight_thrust, settings_.weight_rates;
  p.R = r.asDiagonal();
  std::vector<trajectory::FlatState> flat(N + 1);
  std::vector<trajectory::FlatOutput> outputs(N + 1);
  for (int k = 0; k <= N; ++k) {
    outputs[k] = reference(t + k * dt);
    flat[k] = trajectory::flat_to_state(outputs[k], gravity_);
  }
  const Vec3 e3 = Vec3::UnitZ();
  for (int k = 0; k < N; ++k) {
    const Mat3& Rd = flat[k].R;
    const double aT = flat[k].collective_accel;
    const Vec3 wd = flat[k].body_rates;
    P::MatX A = P::MatX::Identity();
    A.block<3, 3>(0, 3) = dt * Mat3::Identity();
    A.block<3, 3>(3, 6) = dt * Rd * so3::hat(-aT * e3);
    A.block<3, 3>(6, 6) = so3::exp_matrix(-wd * dt);
    P::MatXU B = P::MatXU::Zero();
    B.block<3, 1>(3, 0) = dt * Rd * e3;
    B.block<3, 3>(6, 1) = so3::left_jacobian(wd * dt).transpose() * dt;
    p.A[k] = A;
    p.B[k] = B;
    // Absolute limits, as deviations from the reference input of this stage.
    P::VecU lo, hi;
    lo << settings_.min_collective_accel, -settings_.max_body_rate;
    hi << settings_.max_collective_accel, settings_.max_body_rate;
    P::VecU ref_u;
    ref_u << aT, wd;
    p.lb[k] = lo - ref_u;
    p.ub[k] = hi - ref_u;
  }
  p.x0.segment<3>(0) = state.p - outputs[0].p;
  p.x0.segment<3>(3) = state.v - outputs[0].v;
  p.x0.segment<3>(6) = so3::log(flat[0].R.transpose() * state.R);
  if (flat_out) *flat_out = flat;
  return p;
}

MpcOutput OmMpc::compute(const FlatReference& reference, double t, const MeasuredState& state) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<trajectory::FlatState> flat;
  MpcOutput out;
  out.problem = build(reference, t, state, &flat);
  const auto solution = solver_.solve(out.problem, warm_ ? &*warm_ : nullptr);
  out.converged = solution.converged;
  out.iterations = solution.iterations;
  if (solution.converged)
    warm_ = solution;
  else
    warm_.reset();
  const auto& u0 = solution.u[0];
  out.setpoint.collective_thrust_n = mass_ * (flat[0].collective_accel + u0[0]);
  out.setpoint.body_rates = flat[0].body_rates + u0.tail<3>();
  out.setpoint.R_desired = flat[0].R;
  out.setpoint.attitude_error_rad = out.problem.x0.segment<3>(6).norm();
  out.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace aeroact::control
