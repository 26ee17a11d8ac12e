#pragma once
// Box-constrained linear-quadratic problems over a horizon, solved by exploiting their stage
// structure:
//   min  sum_{k<N} 1/2 (x_k' Q x_k + u_k' R u_k) + 1/2 x_N' Qf x_N
//   s.t. x_{k+1} = A_k x_k + B_k u_k,  x_0 given,  lb_k <= u_k <= ub_k.
// ADMM on the input splitting u = z (z in the box): each iteration is one LQR with R + rho I
// and a linear term, solved by a Riccati recursion whose gains depend only on rho and are
// computed once per solve, then a clip and a dual update (as in OSQP/TinyMPC-style MPC).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

namespace aeroact::control {

template <int NX, int NU>
struct BoxLqrProblem {
  using MatX = Eigen::Matrix<double, NX, NX>;
  using MatXU = Eigen::Matrix<double, NX, NU>;
  using MatU = Eigen::Matrix<double, NU, NU>;
  using VecX = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;
  std::vector<MatX> A;
  std::vector<MatXU> B;
  MatX Q = MatX::Identity(), Qf = MatX::Identity();
  MatU R = MatU::Identity();
  std::vector<VecU> lb, ub;  // per stage; +-inf for none
  VecX x0 = VecX::Zero();
  int horizon() const { return static_cast<int>(A.size()); }
  double cost(const std::vector<VecU>& u) const;  // simulates the dynamics from x0
};

struct BoxLqrSettings {
  double rho = 10.0;        // ADMM penalty (scaled to R)
  double tolerance = 1e-5;  // primal and dual residual, infinity norm
  int max_iterations = 200;
};

template <int NX, int NU>
struct BoxLqrSolution {
  std::vector<typename BoxLqrProblem<NX, NU>::VecU> u;     // feasible (in the box)
  std::vector<typename BoxLqrProblem<NX, NU>::VecX> x;     // x_0..x_N under u
  std::vector<typename BoxLqrProblem<NX, NU>::VecU> dual;  // bound multipliers (rho y)
  int iterations = 0;
  bool converged = false;
  double primal_residual = 0, dual_residual = 0;
};

template <int NX, int NU>
class BoxLqrSolver {
 public:
  using Problem = BoxLqrProblem<NX, NU>;
  using Solution = BoxLqrSolution<NX, NU>;
  explicit BoxLqrSolver(BoxLqrSettings settings = {}) : settings_(settings) {}
  // Warm start: a previous solution shifted by one stage (pass nullptr for a cold start).
  Solution solve(const Problem& p, const Solution* warm = nullptr);
  // The same problem without the box (plain Riccati), for comparison and benchmarks.
  static Solution solve_unconstrained(const Problem& p);
  const BoxLqrSettings& settings() const { return settings_; }

 private:
  BoxLqrSettings settings_;
};

extern template struct BoxLqrProblem<9, 4>;
extern template class BoxLqrSolver<9, 4>;

}  // namespace aeroact::control
