#include "aeroact/control/box_lqr.hpp"

#include <cmath>

namespace aeroact::control {

template <int NX, int NU>
double BoxLqrProblem<NX, NU>::cost(const std::vector<VecU>& u) const {
  VecX x = x0;
  double J = 0;
  for (int k = 0; k < horizon(); ++k) {
    J += 0.5 * (x.dot(Q * x) + u[k].dot(R * u[k]));
    x = A[k] * x + B[k] * u[k];
  }
  return J + 0.5 * x.dot(Qf * x);
}

namespace {

// Riccati factorisation for R + rho I: gains K_k, the closed-loop transition, and H_k^-1 B_k'.
template <int NX, int NU>
struct Factorisation {
  std::vector<Eigen::Matrix<double, NU, NX>> K;
  std::vector<Eigen::LLT<Eigen::Matrix<double, NU, NU>>> H;
  std::vector<Eigen::Matrix<double, NX, NX>> closed_loop;  // A + B K

  Factorisation(const BoxLqrProblem<NX, NU>& p, double rho) {
    const int N = p.horizon();
    K.resize(N);
    H.resize(N);
    closed_loop.resize(N);
    Eigen::Matrix<double, NX, NX> P = p.Qf;
    for (int k = N - 1; k >= 0; --k) {
      const Eigen::Matrix<double, NU, NU> Hk =
          p.R + rho * Eigen::Matrix<double, NU, NU>::Identity() + p.B[k].transpose() * P * p.B[k];
      H[k].compute(Hk);
      const Eigen::Matrix<double, NU, NX> G = p.B[k].transpose() * P * p.A[k];
      K[k] = -H[k].solve(G);
      closed_loop[k] = p.A[k] + p.B[k] * K[k];
      P = p.Q + p.A[k].transpose() * P * closed_loop[k];
      P = 0.5 * (P + P.transpose());
    }
  }

  // One LQR with the linear input term r_k: u_k = K_k x_k + d_k.
  void solve(const BoxLqrProblem<NX, NU>& p, const std::vector<Eigen::Matrix<double, NU, 1>>& r,
             std::vector<Eigen::Matrix<double, NU, 1>>& u, std::vector<Eigen::Matrix<double, NX, 1>>& x) const {
    const int N = p.horizon();
    std::vector<Eigen::Matrix<double, NU, 1>> d(N);
    Eigen::Matrix<double, NX, 1> s = Eigen::Matrix<double, NX, 1>::Zero();  // linear cost-to-go term
    for (int k = N - 1; k >= 0; --k) {
      d[k] = -H[k].solve(r[k] + p.B[k].transpose() * s);
      s = closed_loop[k].transpose() * s + K[k].transpose() * r[k];
    }
    x.resize(N + 1);
    u.resize(N);
    x[0] = p.x0;
    for (int k = 0; k < N; ++k) {
      u[k] = K[k] * x[k] + d[k];
      x[k + 1] = p.A[k] * x[k] + p.B[k] * u[k];
    }
  }
};

}  // namespace

template <int NX, int NU>
typename BoxLqrSolver<NX, NU>::Solution BoxLqrSolver<NX, NU>::solve_unconstrained(const Problem& p) {
  Factorisation<NX, NU> f(p, 0.0);
  Solution s;
  std::vector<typename Problem::VecU> r(p.horizon(), Problem::VecU::Zero());
  f.solve(p, r, s.u, s.x);
  s.dual.assign(p.horizon(), Problem::VecU::Zero());
  s.converged = true;
  return s;
}

template <int NX, int NU>
typename BoxLqrSolver<NX, NU>::Solution BoxLqrSolver<NX, NU>::solve(const Problem& p, const Solution* warm) {
  const int N = p.horizon();
  const double rho = settings_.rho;
  Factorisation<NX, NU> f(p, rho);
  using VecU = typename Problem::VecU;
  std::vector<VecU> z(N, VecU::Zero()), y(N, VecU::Zero()), u, r(N);
  std::vector<typename Problem::VecX> x;
  if (warm && static_cast<int>(warm->u.size()) == N) {
    // Shift by one stage: the previous plan's tail starts where this one does.
    for (int k = 0; k < N; ++k) {
      const int j = std::min(k + 1, N - 1);
      z[k] = warm->u[j].cwiseMax(p.lb[k]).cwiseMin(p.ub[k]);
      y[k] = warm->dual[j] / rho;
    }
  }
  Solution s;
  for (s.iterations = 1; s.iterations <= settings_.max_iterations; ++s.iterations) {
    for (int k = 0; k < N; ++k) r[k] = -rho * (z[k] - y[k]);
    f.solve(p, r, u, x);
    double primal = 0, dual = 0;
    for (int k = 0; k < N; ++k) {
      const VecU z_new = (u[k] + y[k]).cwiseMax(p.lb[k]).cwiseMin(p.ub[k]);
      dual = std::max(dual, rho * (z_new - z[k]).cwiseAbs().maxCoeff());
      z[k] = z_new;
      y[k] += u[k] - z[k];
      primal = std::max(primal, (u[k] - z[k]).cwiseAbs().maxCoeff());
    }
    s.primal_residual = primal;
    s.dual_residual = dual;
    if (primal < settings_.tolerance && dual < settings_.tolerance) {
      s.converged = true;
      break;
    }
  }
  s.iterations = std::min(s.iterations, settings_.max_iterations);
  // Report the feasible iterate and the trajectory it produces.
  s.u = z;
  s.x.resize(N + 1);
  s.x[0] = p.x0;
  for (int k = 0; k < N; ++k) s.x[k + 1] = p.A[k] * s.x[k] + p.B[k] * s.u[k];
  s.dual.resize(N);
  for (int k = 0; k < N; ++k) s.dual[k] = rho * y[k];
  return s;
}

template struct BoxLqrProblem<9, 4>;
template class BoxLqrSolver<9, 4>;

}  // namespace aeroact::control
