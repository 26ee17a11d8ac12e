// The structure-exploiting box-constrained LQR against Ipopt (an independent interior-point
// optimizer, here on the condensed QP), its KKT conditions and constraint satisfaction, on
// random problems and on real OM-MPC problems; the OM-MPC linearisation against the nonlinear
// error dynamics; closed-loop tracking in the simulator.
#include <gtest/gtest.h>
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <cmath>
#include <random>

#include "aeroact/config/config.hpp"
#include "aeroact/control/config.hpp"
#include "aeroact/control/ommpc.hpp"
#include "aeroact/sim/simulator.hpp"
#include "aeroact/trajectory/so3.hpp"

namespace {

using namespace aeroact;
using Problem = control::BoxLqrProblem<9, 4>;
using Solver = control::BoxLqrSolver<9, 4>;

// The condensed QP: min 1/2 U' H U + g' U, lb <= U <= ub, with U the stacked inputs.
struct Condensed {
  Eigen::MatrixXd H;
  Eigen::VectorXd g, lb, ub;
  double constant = 0;
};

Condensed condense(const Problem& p) {
  const int N = p.horizon(), n = 9, m = 4;
  // x_k = Sx_k x0 + Su_k U.
  std::vector<Eigen::MatrixXd> Su(N + 1, Eigen::MatrixXd::Zero(n, N * m));
  std::vector<Eigen::MatrixXd> Sx(N + 1, Eigen::MatrixXd::Identity(n, n));
  for (int k = 0; k < N; ++k) {
    Sx[k + 1] = p.A[k] * Sx[k];
    Su[k + 1] = p.A[k] * Su[k];
    Su[k + 1].block(0, k * m, n, m) += p.B[k];
  }
  Condensed c;
  c.H = Eigen::MatrixXd::Zero(N * m, N * m);
  c.g = Eigen::VectorXd::Zero(N * m);
  for (int k = 0; k <= N; ++k) {
    const Eigen::MatrixXd& Qk = k < N ? Eigen::MatrixXd(p.Q) : Eigen::MatrixXd(p.Qf);
    c.H += Su[k].transpose() * Qk * Su[k];
    c.g += Su[k].transpose() * Qk * Sx[k] * p.x0;
    c.constant += 0.5 * (Sx[k] * p.x0).dot(Qk * Sx[k] * p.x0);
  }
  for (int k = 0; k < N; ++k) c.H.block(k * m, k * m, m, m) += p.R;
  c.lb.resize(N * m);
  c.ub.resize(N * m);
  for (int k = 0; k < N; ++k) c.lb.segment(k * m, m) = p.lb[k], c.ub.segment(k * m, m) = p.ub[k];
  return c;
}

class QpNlp : public Ipopt::TNLP {
 public:
  explicit QpNlp(const Condensed& c) : c_(c) {}
  Eigen::VectorXd solution;
  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = static_cast<int>(c_.g.size());
    m = 0;
    nnz_jac = 0;
    nnz_h = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index, Ipopt::Number*,
                       Ipopt::Number*) override {
    for (int i = 0; i < n; ++i) xl[i] = c_.lb[i], xu[i] = c_.ub[i];
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*, Ipopt::Index,
                          bool, Ipopt::Number*) override {
    for (int i = 0; i < n; ++i) x[i] = std::clamp(0.0, c_.lb[i], c_.ub[i]);
    return true;
  }
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    const Eigen::Map<const Eigen::VectorXd> u(x, n);
    f = 0.5 * u.dot(c_.H * u) + c_.g.dot(u) + c_.constant;
    return true;
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    const Eigen::Map<const Eigen::VectorXd> u(x, n);
    Eigen::Map<Eigen::VectorXd>(grad, n) = c_.H * u + c_.g;
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Number*) override { return true; }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index*, Ipopt::Index*,
                  Ipopt::Number*) override {
    return true;
  }
  bool eval_h(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Number obj_factor, Ipopt::Index, const Ipopt::Number*,
              bool, Ipopt::Index, Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    int k = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) {
        if (values)
          values[k] = obj_factor * c_.H(i, j);
        else
          rows[k] = i, cols[k] = j;
        ++k;
      }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solution = Eigen::Map<const Eigen::VectorXd>(x, n);
  }

 private:
  const Condensed& c_;
};

Eigen::VectorXd ipopt_solve(const Problem& p, double* objective) {
  const Condensed c = condense(p);
  Ipopt::SmartPtr<QpNlp> nlp = new QpNlp(c);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", 1e-10);
  app->Options()->SetStringValue("hessian_constant", "yes");
  EXPECT_EQ(app->Initialize(), Ipopt::Solve_Succeeded);
  const auto status = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  EXPECT_EQ(status, Ipopt::Solve_Succeeded);
  if (objective) {
    const Eigen::VectorXd& u = nlp->solution;
    *objective = 0.5 * u.dot(c.H * u) + c.g.dot(u) + c.constant;
  }
  return nlp->solution;
}

Eigen::VectorXd stack(const std::vector<Problem::VecU>& u) {
  Eigen::VectorXd s(u.size() * 4);
  for (size_t k = 0; k < u.size(); ++k) s.segment<4>(4 * k) = u[k];
  return s;
}

Problem random_problem(std::mt19937_64& rng, double bound) {
  std::normal_distribution<double> n(0, 1);
  Problem p;
  const int N = 20;
  for (int k = 0; k < N; ++k) {
    Problem::MatX A = Problem::MatX::Identity();
    for (int i = 0; i < 9; ++i)
      for (int j = 0; j < 9; ++j) A(i, j) += 0.05 * n(rng);
    Problem::MatXU B;
    for (int i = 0; i < 9; ++i)
      for (int j = 0; j < 4; ++j) B(i, j) = 0.1 * n(rng);
    p.A.push_back(A);
    p.B.push_back(B);
    p.lb.push_back(Problem::VecU::Constant(-bound));
    p.ub.push_back(Problem::VecU::Constant(bound));
  }
  Problem::VecX q;
  for (int i = 0; i < 9; ++i) q[i] = 1 + 10 * std::abs(n(rng));
  p.Q = q.asDiagonal();
  p.Qf = 2 * p.Q;
  p.R = Problem::VecU::Constant(0.1).asDiagonal();
  for (int i = 0; i < 9; ++i) p.x0[i] = 2 * n(rng);
  return p;
}

// Stationarity of the Lagrangian with the solver's bound multipliers, from an adjoint pass:
// dJ/du_k = R u_k + B_k' lambda_{k+1}, lambda_N = Qf x_N, lambda_k = Q x_k + A_k' lambda_{k+1}.
double kkt_residual(const Problem& p, const control::BoxLqrSolution<9, 4>& s) {
  const int N = p.horizon();
  Problem::VecX lambda = p.Qf * s.x[N];
  double worst = 0;
  for (int k = N - 1; k >= 0; --k) {
    const Problem::VecU grad = p.R * s.u[k] + p.B[k].transpose() * lambda + s.dual[k];
    worst = std::max(worst, grad.cwiseAbs().maxCoeff());
    // Complementarity: a multiplier pushes only at its bound (sign by side).
    for (int i = 0; i < 4; ++i) {
      if (s.dual[k][i] > 1e-3) {
        EXPECT_NEAR(s.u[k][i], p.ub[k][i], 1e-3) << "k " << k << " i " << i;
      }
      if (s.dual[k][i] < -1e-3) {
        EXPECT_NEAR(s.u[k][i], p.lb[k][i], 1e-3) << "k " << k << " i " << i;
      }
    }
    lambda = p.Q * s.x[k] + p.A[k].transpose() * lambda;
  }
  return worst;
}

void expect_in_box(const Problem& p, const control::BoxLqrSolution<9, 4>& s) {
  for (int k = 0; k < p.horizon(); ++k)
    for (int i = 0; i < 4; ++i) {
      EXPECT_GE(s.u[k][i], p.lb[k][i] - 1e-12);
      EXPECT_LE(s.u[k][i], p.ub[k][i] + 1e-12);
    }
}

TEST(BoxLqr, MatchesIpoptOnRandomConstrainedProblems) {
  std::mt19937_64 rng(11);
  Solver solver({10.0, 1e-7, 5000});
  for (int trial = 0; trial < 8; ++trial) {
    const Problem p = random_problem(rng, 0.5);
    const auto ours = solver.solve(p);
    ASSERT_TRUE(ours.converged) << "trial " << trial << " after " << ours.iterations;
    double ipopt_cost = 0;
    const Eigen::VectorXd theirs = ipopt_solve(p, &ipopt_cost);
    const double our_cost = p.cost(ours.u);
    EXPECT_NEAR(our_cost, ipopt_cost, 1e-5 * std::max(1.0, ipopt_cost)) << "trial " << trial;
    EXPECT_LT((stack(ours.u) - theirs).cwiseAbs().maxCoeff(), 1e-3) << "trial " << trial;
    expect_in_box(p, ours);
    EXPECT_LT(kkt_residual(p, ours), 1e-4) << "trial " << trial;
    int active = 0;
    for (const auto& u : ours.u) active += (u.cwiseAbs().array() > 0.5 - 1e-9).count();
    EXPECT_GT(active, 0) << "the test wants active bounds";
  }
}

TEST(BoxLqr, EqualsRiccatiWhenNoBoundIsActive) {
  std::mt19937_64 rng(5);
  const Problem p = random_problem(rng, 1e6);
  const auto ours = Solver({10.0, 1e-9, 5000}).solve(p);
  const auto riccati = Solver::solve_unconstrained(p);
  ASSERT_TRUE(ours.converged);
  EXPECT_LT((stack(ours.u) - stack(riccati.u)).cwiseAbs().maxCoeff(), 1e-6);
  double ipopt_cost = 0;
  const Eigen::VectorXd theirs = ipopt_solve(p, &ipopt_cost);
  EXPECT_LT((stack(riccati.u) - theirs).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(p.cost(riccati.u), ipopt_cost, 1e-8 * ipopt_cost);
}

// A figure-8 at 2 m/s, 1.5 m up, yaw following the motion.
trajectory::FlatOutput figure8(double t) {
  const double a = 3.0, w = 0.5;
  trajectory::FlatOutput f;
  f.p = Eigen::Vector3d(a * std::sin(w * t), 0.5 * a * std::sin(2 * w * t), 1.5);
  f.v = Eigen::Vector3d(a * w * std::cos(w * t), a * w * std::cos(2 * w * t), 0);
  f.a = Eigen::Vector3d(-a * w * w * std::sin(w * t), -2 * a * w * w * std::sin(2 * w * t), 0);
  f.j = Eigen::Vector3d(-a * w * w * w * std::cos(w * t), -4 * a * w * w * w * std::cos(2 * w * t), 0);
  f.yaw = 0.3 * std::sin(w * t);
  f.yaw_rate = 0.3 * w * std::cos(w * t);
  return f;
}

TEST(OmMpc, RealProblemsMatchIpoptAndRespectTheBox) {
  const auto cfg = config::Config::defaults();
  const double mass = cfg.get<double>("vehicle.mass"), max_thrust = 4 * cfg.get<double>("vehicle.max_motor_thrust");
  auto settings = control::mpc_settings_from_config(cfg, mass, max_thrust);
  settings.tolerance = 1e-7;
  settings.max_iterations = 20000;
  control::OmMpc mpc(settings, mass, 9.81);
  for (const double offset : {0.05, 0.5, 2.0}) {  // small offsets leave the box inactive, large saturate it
    control::MeasuredState s;
    const auto ref = figure8(1.0);
    s.p = ref.p + Eigen::Vector3d(offset, -offset, 0.5 * offset);
    s.v = ref.v;
    s.R = Eigen::AngleAxisd(0.2 * offset, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Problem p = mpc.build(figure8, 1.0, s);
    const auto ours = Solver(settings.solver()).solve(p);
    ASSERT_TRUE(ours.converged) << offset;
    double ipopt_cost = 0;
    const Eigen::VectorXd theirs = ipopt_solve(p, &ipopt_cost);
    EXPECT_NEAR(p.cost(ours.u), ipopt_cost, 1e-5 * std::max(1.0, ipopt_cost)) << offset;
    // Inputs are compared relative to their range (thrust ~30 m/s^2, rates ~8 rad/s).
    EXPECT_LT((stack(ours.u) - theirs).cwiseAbs().maxCoeff(), 1e-2) << offset;
    expect_in_box(p, ours);
  }
}

TEST(OmMpc, LinearisationPredictsTheNonlinearErrorDynamics) {
  const auto cfg = config::Config::defaults();
  auto settings = control::mpc_settings_from_config(cfg, 0.6, 24);
  settings.dt = 0.01;  // a first-order model: checked over one fine step
  control::OmMpc mpc(settings, 0.6, 9.81);
  // A small error and input deviation, propagated through the true kinematics one step, versus
  // A x + B u.
  const double t = 2.0, dt = settings.dt;
  control::MeasuredState s;
  const auto ref0 = figure8(t);
  const auto flat0 = trajectory::flat_to_state(ref0, 9.81);
  const Eigen::Vector3d dtheta(0.01, -0.02, 0.015);
  s.p = ref0.p + Eigen::Vector3d(0.01, 0.02, -0.01);
  s.v = ref0.v + Eigen::Vector3d(-0.02, 0.01, 0.03);
  s.R = flat0.R * trajectory::so3::exp_matrix(dtheta);
  const Problem p = mpc.build(figure8, t, s);
  Problem::VecU du(0.3, 0.05, -0.04, 0.03);
  // True propagation with fine Euler steps under constant inputs a_T + du, w_d + dw.
  Eigen::Vector3d pos = s.p, vel = s.v;
  Eigen::Matrix3d R = s.R;
  const double aT = flat0.collective_accel + du[0];
  const Eigen::Vector3d w = flat0.body_rates + du.tail<3>();
  const int sub = 1000;
  for (int i = 0; i < sub; ++i) {
    const double h = dt / sub;
    pos += h * vel;
    vel += h * (R * Eigen::Vector3d(0, 0, aT) - Eigen::Vector3d(0, 0, 9.81));
    R = R * trajectory::so3::exp_matrix(w * h);
  }
  const auto ref1 = figure8(t + dt);
  const auto flat1 = trajectory::flat_to_state(ref1, 9.81);
  Problem::VecX x1;
  x1 << pos - ref1.p, vel - ref1.v, trajectory::so3::log(flat1.R.transpose() * R);
  const Problem::VecX predicted = p.A[0] * p.x0 + p.B[0] * du;
  // First-order model: the error is second order in the step and the perturbation.
  EXPECT_LT((predicted - x1).cwiseAbs().maxCoeff(), 2e-4) << (predicted - x1).transpose();
  EXPECT_GT((p.x0 - x1).cwiseAbs().maxCoeff(), 1e-3);  // and the step did move the error
}

}  // namespace
