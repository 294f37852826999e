// An alternative per-step solver (PlannerOptions::exact_penalty_subproblem; issue 13, part 1), built
// for the best-effort case: a Newton-type method for the exact-penalty problem of planner.hpp,
//
//   min_u  phi(u) = f(u) + ||c(u)||,   lower <= u <= upper,   c = W e (6-vector), f separable.
//
// Each iteration solves the exact-penalty SQP subproblem (Fletcher's Sl2QP; Nocedal & Wright,
// Numerical Optimization, 2nd ed., §18.5, Eq. (18.51) with the 2-norm)
//
//   min_d  q(d) = g_f^T d + 1/2 d^T H d + ||c + Jc d||   s.t.  lower <= u + d <= upper,
//
// and globalises its step with a projected Armijo line search on phi itself. H is the Hessian of
// the Lagrangian f + y^T c at the current multiplier estimate y (made positive definite). The
// subproblem has two regimes, which it moves between continuously:
//  1. Exact (the goal is reachable by the linearised step): the equality-constrained QP
//     c + Jc d = 0, solved in closed form through the 6x6 system M y = b, M = Jc H^-1 Jc^T,
//     b = c - Jc H^-1 g_f, whose multiplier y is the subgradient of ||c|| at the solution; valid
//     while ||y|| <= 1. Converges (locally quadratically up to the ignored y^T d2c term) to an
//     exact solution, e(u) = 0.
//  2. Best effort (the box makes the goal unreachable, or ||M^-1 b|| > 1: the exact penalty
//     prefers a residual, e.g. the start transient): the residual r = c + Jc d is nonzero and
//     y = r / ||r||, so (s I + M) y = b with s = ||r|| > 0 the root of ||(s I + M)^-1 b|| = 1, a
//     secular equation in one unknown (solved by the Moré-Sorensen Newton iteration on the
//     eigenvalues of M, as in a trust-region subproblem; N&W §4.3). This is Newton's method on the
//     smooth branch of ||c||, without its 1/||c|| Hessian, and it handles a rank-deficient M (no
//     free variables reach the goal) and multipliers near the unit sphere (the boundary between
//     the regimes) without switching methods.
// A primal active-set loop handles the box in both regimes. Far from the goal (pose error above
// kExactCurvatureError) the constraint curvature y^T d2c is taken by forward differences of the
// analytic Jc^T y (n extra Jacobians); near it by the Lie-bracket formula below.
// A per-iteration trust region keeps each step on a descent path from the previous state (the
// linear model of a 1 m pose error is not valid over several radians), so the solution stays on the
// branch of the inverse kinematics that the robot is on.

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>

#include "sqp_common.hpp"

namespace slithers::optim::detail {

namespace {

/// Largest trust region, reached by doubling after clipped steps that the merit accepts whole.
constexpr double kMaxTrustRadius = 0.8;
/// Pose error (max norm, rad and m) above which the constraint curvature is taken by finite
/// differences: the Lie-bracket formula is the expansion about e = 0 and misses the curvature of
/// Log at a large error.
constexpr double kExactCurvatureError = 1e-3;
/// Relative predicted decrease of phi below which a best-effort iterate is stationary (phi's own
/// rounding error is ~1e-16 relative; the line search cannot resolve less).
constexpr double kStationary = 1e-13;

class Solver : SqpSolverBase {
 public:
  Solver(const StepProblem& p, const lie::Vec6& z0) : SqpSolverBase(p, z0) {}

  SolveOutcome run(const VecN& u0) {
    SolveOutcome out;
    VecN u = p_.clamp(u0);
    lie::Vec6 y = initial_multiplier();
    out.status = StepStatus::kMaxIterations;
    double radius = kTrustRadius;
    bool best_effort = false;  // the last subproblem was in the best-effort regime
    for (int it = 0; it < p_.max_iterations; ++it) {
      out.iterations = it + 1;
      if (finished_at(u, out)) break;
      GaussNewtonFactor gn;  // the singularity margin's Gauss-Newton factor: f's Hessian is diag(hf) + gn gn^T
      const VecN g = p_.grad_f(u, &kin_.J_body, &gn);
      const VecN hf = p_.hess_f(u);
      const double cn = c_.norm();
      const bool far = best_effort && e_.lpNorm<Eigen::Infinity>() > kExactCurvatureError;
      // Lagrangian Hessian at the current multiplier estimate.
      MatN H0 = MatN::Zero(n_, n_);
      H0.diagonal() = hf;
      if (gn.size() > 0) H0.noalias() += gn * gn.transpose();
      if (far) {
        add_constraint_curvature_fd(u, y, H0);
      } else {
        add_constraint_curvature(u, y, H0);
      }
      // Adding gamma Jc^T Jc leaves the equality-constrained QP's solution unchanged (Jc d = -c
      // fixes that term) and makes H positive definite whenever the reduced Hessian is. In the
      // best-effort regime it would penalise moving towards the goal, so it is dropped there.
      MatN H = H0;
      const double wmin = p_.weights.minCoeff();
      H.noalias() += (10.0 * H.cwiseAbs().maxCoeff() / (wmin * wmin)) * (Jc_.transpose() * Jc_);
      make_positive_definite(H, p_.hdiag);
      VecN d;
      lie::Vec6 y_qp;
      double s = 0.0;
      bool penalty_newton = false;
      // The exact regime first; s > 0 says the subproblem prefers a residual.
      const bool qp_ok = qp_direction(u, g, H, d, y_qp, s);
      if (!qp_ok || s > 0.0) {
        // Best-effort regime: the subproblem again without the gamma term, with H positive
        // definite together with the curvature of ||c + Jc d|| at d = 0,
        // G = Jc^T (I - c^ c^T) Jc / ||c||, which the subproblem carries in its norm term.
        const lie::Vec6 chat = c_ / cn;
        const MatN G = (Jc_.transpose() * ((lie::Mat6::Identity() - chat * chat.transpose()) * Jc_)) / cn;
        make_positive_definite(H0, p_.hdiag, &G);
        const bool closed_form = Eigen::LLT<MatN>(H0).info() == Eigen::Success && qp_direction(u, g, H0, d, y_qp, s);
        if (!closed_form) {
          // The closed form needs H itself positive definite (and a solvable system); where the
          // constraint curvature makes it indefinite, Newton on the smooth branch of phi
          // instead, whose Hessian H + G carries the norm's curvature.
          H0 += G;
          make_positive_definite(H0, p_.hdiag);
          y_qp = chat;
          s = cn;
          projected_newton_direction(u, g + Jc_.transpose() * chat, H0, d);
          penalty_newton = true;
        }
        if (!d.allFinite()) {
          out.status = StepStatus::kFailed;
          break;
        }
      }
      best_effort = s > 0.0;
      bool sqp = s == 0.0;  // an exact step: the second-order correction applies
      y = y_qp;
      // Predicted change of phi by the subproblem's linear part: g^T d + ||c + Jc d|| - ||c||
      // (the norm is convex, so this bounds the directional derivative of phi from above).
      double slope = penalty_newton ? (g + Jc_.transpose() * (c_ / cn)).dot(d) : g.dot(d) + (c_ + Jc_ * d).norm() - cn;
      const double len = d.lpNorm<Eigen::Infinity>();
      if (!(len > 1e-15 * (1.0 + u.lpNorm<Eigen::Infinity>())) || !(slope < 0.0)) {
        out.status = StepStatus::kBestEffort;  // stationary for phi with c != 0
        break;
      }
      if (s > 0.0 && -slope <= kStationary * (1.0 + p_.f(u) + cn)) {
        out.status = StepStatus::kBestEffort;  // the model predicts no further decrease
        break;
      }
      if (len < kNewtonRegion) {
        u = p_.clamp(u + d);
        continue;
      }
      const bool clipped = len > radius;
      if (clipped) {
        d *= radius / len;
        slope *= radius / len;
        sqp = false;
      }
      double alpha = 1.0;
      if (!line_search(u, d, slope, p_.f(u) + cn, sqp, &alpha)) {
        out.status = StepStatus::kBestEffort;
        break;
      }
      // A clipped step that the merit accepted whole: the model holds that far, widen the region
      // (up to kMaxTrustRadius); one that needed backtracking narrows it again.
      if (clipped && alpha == 1.0) radius = std::min(2.0 * radius, kMaxTrustRadius);
      if (alpha < 1.0) radius = std::max(0.5 * radius, kTrustRadius);
    }
    out.u = u;
    out.multiplier = y;
    return out;
  }

 private:
  /// Constraint curvature y^T d2c by forward differences of the analytic Jc^T y (n Jacobians),
  /// symmetrised and added to H.
  void add_constraint_curvature_fd(const VecN& u, const lie::Vec6& y, MatN& H) {
    if (!(y.squaredNorm() > 0.0)) return;
    const VecN g0 = Jc_.transpose() * y;
    lie::Vec6 e;
    Mat6N J;
    MatN K(n_, n_);
    for (int j = 0; j < n_; ++j) {
      VecN up = u;
      up(j) += 1e-7 * (1.0 + std::abs(u(j)));
      const double h = up(j) - u(j);  // the representable step
      p_.error_and_jacobian_moved(u, kin_, j, h, kin_fd_, e, J);
      K.col(j) = ((p_.weights.asDiagonal() * J).transpose() * y - g0) / h;
    }
    H += 0.5 * (K + K.transpose());
  }

  /// The exact-penalty SQP subproblem (see the top of the file) with a primal active set on the
  /// box: d, the multiplier y, and s = ||c + Jc d|| (0 in the exact regime). Returns false when
  /// the system cannot be solved (non-finite data, or no free variable).
  bool qp_direction(const VecN& u, const VecN& g, const MatN& H, VecN& d, lie::Vec6& y, double& s) {
    const auto solve = [this, &s](const lie::Mat6& M_raw, const lie::Vec6& b, lie::Vec6& y_out) {
      const lie::Mat6 M = 0.5 * (M_raw + M_raw.transpose());
      if (!M.allFinite() || !b.allFinite()) return false;
      solve_multiplier(M, b, y_out, s);
      return true;
    };
    const auto no_free = [&s, &y](const lie::Vec6& r) {  // every variable at a bound: d = d_fixed
      s = std::max(r.norm(), std::numeric_limits<double>::min());
      y = r.norm() > 0.0 ? lie::Vec6(r / r.norm()) : lie::Vec6::Zero();
      return true;
    };
    return active_set_direction(u, g, H, d, y, solve, no_free);
  }

  /// Multiplier of the subproblem on the free variables: y = M^-1 b if M is nonsingular and
  /// ||M^-1 b|| <= 1 (exact regime, s = 0; also factors M for the second-order correction), else
  /// y = (s I + M)^-1 b with s > 0 the root of ||(s I + M)^-1 b|| = 1 (best-effort regime). The
  /// root is found by the Moré-Sorensen iteration s += (||y||^2 / y^T (sI+M)^-1 y)(||y|| - 1)
  /// on M's eigenvalues, which converges monotonically from the left of the root (N&W Alg. 4.3).
  void solve_multiplier(const lie::Mat6& M, const lie::Vec6& b, lie::Vec6& y, double& s) {
    ldlt_.compute(M);
    const bool regular = ldlt_.info() == Eigen::Success && !ldlt_.isNegative() &&
                         ldlt_.vectorD().minCoeff() > 1e-12 * std::max(1.0, ldlt_.vectorD().maxCoeff());
    if (regular) {
      y = ldlt_.solve(b);
      if (y.allFinite() && y.squaredNorm() <= 1.0) {
        s = 0.0;
        return;
      }
    }
    const Eigen::SelfAdjointEigenSolver<lie::Mat6> eig(M);
    const lie::Vec6 lambda = eig.eigenvalues().cwiseMax(0.0);
    const lie::Vec6 beta = eig.eigenvectors().transpose() * b;
    // Left of the root: ||y(s)|| > 1 at s = 0 unless M is singular, then just above 0.
    s = regular ? 0.0 : 1e-14 * (1.0 + lambda.maxCoeff());
    for (int k = 0; k < 60; ++k) {
      const lie::Vec6 inv = (lambda.array() + s).inverse().matrix();
      const double yy = (beta.array() * inv.array()).square().sum();
      const double yny = (beta.array().square() * inv.array().cube()).sum();
      const double ny = std::sqrt(yy);
      if (!(yny > 0.0) || std::abs(ny - 1.0) <= 1e-13) break;
      const double next = s + (yy / yny) * (ny - 1.0);
      if (!(next > 0.0)) break;
      s = next;
    }
    y = eig.eigenvectors() * (beta.array() / (lambda.array() + s)).matrix();
    if (!(s > 0.0)) s = std::numeric_limits<double>::min();  // mark the regime
  }

  kinematics::StepKinematics kin_fd_;  // for the finite-difference curvature
};

}  // namespace

SolveOutcome solve_sl2qp(const StepProblem& p, const VecN& u0, const lie::Vec6& z0) {
  return Solver(p, z0).run(u0);
}

}  // namespace slithers::optim::detail
