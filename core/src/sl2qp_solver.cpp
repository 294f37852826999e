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

#include "planner_problem.hpp"

namespace slithers::optim::detail {

namespace {

constexpr double kArmijo = 1e-4;
constexpr int kMaxBacktracks = 20;
/// Trust region of one iteration, per variable (rad, m, rad/s, m/s).
constexpr double kTrustRadius = 0.2;
/// Largest trust region, reached by doubling after clipped steps that the merit accepts whole.
constexpr double kMaxTrustRadius = 0.8;
/// Below this step length a step is taken without line search: the merit's change is then below
/// its own rounding error, and convergence is quadratic, so the next step would be ~step^2.
constexpr double kNewtonRegion = 1e-7;
/// Pose error (max norm, rad and m) above which the constraint curvature is taken by finite
/// differences: the Lie-bracket formula is the expansion about e = 0 and misses the curvature of
/// Log at a large error.
constexpr double kExactCurvatureError = 1e-3;
/// Relative predicted decrease of phi below which a best-effort iterate is stationary (phi's own
/// rounding error is ~1e-16 relative; the line search cannot resolve less).
constexpr double kStationary = 1e-13;

using Mask = Eigen::Array<bool, Eigen::Dynamic, 1, 0, model::kMaxVariables, 1>;

class Solver {
 public:
  Solver(const StepProblem& p, const lie::Vec6& z0) : p_(p), n_(p.n()), z0_(z0) {}

  SolveOutcome run(const VecN& u0) {
    SolveOutcome out;
    VecN u = p_.clamp(u0);
    lie::Vec6 y = z0_.allFinite() && z0_.norm() <= 1.0 ? z0_ : lie::Vec6::Zero();
    out.status = StepStatus::kMaxIterations;
    double radius = kTrustRadius;
    bool best_effort = false;  // the last subproblem was in the best-effort regime
    for (int it = 0; it < p_.max_iterations; ++it) {
      out.iterations = it + 1;
      evaluate(u);
      if (!c_.allFinite() || !Jc_.allFinite()) {
        out.status = StepStatus::kFailed;
        break;
      }
      if (e_.lpNorm<Eigen::Infinity>() <= p_.tolerance) {
        out.status = StepStatus::kConverged;
        break;
      }
      const VecN g = p_.grad_f(u);
      const VecN hf = p_.hess_f(u);
      const double cn = c_.norm();
      const bool far = best_effort && e_.lpNorm<Eigen::Infinity>() > kExactCurvatureError;
      // Lagrangian Hessian at the current multiplier estimate.
      MatN H0 = MatN::Zero(n_, n_);
      H0.diagonal() = hf;
      if (far) {
        add_constraint_curvature_fd(u, y, H0);
      } else {
        add_constraint_curvature(y, H0);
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
          penalty_direction(u, g + Jc_.transpose() * chat, H0, d);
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
      if (!line_search(u, d, slope, p_.f(u) + cn, sqp, alpha)) {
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
  void evaluate(const VecN& u) {
    p_.error_and_jacobian(u, kin_, e_, J_);
    c_ = p_.weights.asDiagonal() * e_;
    Jc_ = p_.weights.asDiagonal() * J_;
  }

  double merit(const VecN& u) const { return p_.f(u) + (p_.weights.asDiagonal() * p_.error(u)).norm(); }

  /// Armijo backtracking on phi. For a full SQP step that phi rejects (the Maratos effect: the
  /// constraint's curvature raises ||c|| at second order), first tries the second-order
  /// correction d_soc = -H^-1 Jc^T M^-1 c(u + d) (Nocedal & Wright §15.6, Eq. (15.36)).
  bool line_search(VecN& u, const VecN& d, double slope, double phi0, bool sqp, double& alpha_out) {
    if (sqp) {
      const VecN full = p_.clamp(u + d);
      const lie::Vec6 c_full = p_.weights.asDiagonal() * p_.error(full);
      const double phi_full = p_.f(full) + c_full.norm();
      if (std::isfinite(phi_full) && phi_full <= phi0 + kArmijo * slope) {
        u = full;
        return true;
      }
      const VecN corr_f = -(X_ * ldlt_.solve(c_full));
      VecN corr = VecN::Zero(n_);
      for (int a = 0; a < nfree_; ++a) corr(free_[a]) = corr_f(a);
      const VecN soc = p_.clamp(u + d + corr);
      if (merit(soc) <= phi0 + kArmijo * slope) {
        u = soc;
        return true;
      }
    }
    double alpha = 1.0;
    for (int k = 0; k < kMaxBacktracks; ++k, alpha *= 0.5) {
      const VecN trial = p_.clamp(u + alpha * d);
      const double phi = merit(trial);
      if (std::isfinite(phi) && phi <= phi0 + kArmijo * alpha * slope) {
        u = trial;
        alpha_out = alpha;
        return true;
      }
    }
    return false;
  }

  /// Second-order term of y^T c(u): with the body columns b_i of the Jacobian, in the order of
  /// the product of exponentials (base first, then the joints), T(u + d) = T Exp(b_1 d_1) ...
  /// Exp(b_n d_n), so by Baker-Campbell-Hausdorff e(u + d) ~ e + J d + 1/2 sum_{i<j} [b_i, b_j]
  /// d_i d_j near e = 0. Hence K_ij = K_ji = 1/2 (W y)^T ad(b_i) b_j (i < j), K_ii = 0. The base's
  /// own second-order term (O(|V dt| dt^2)) is left out. [MR] §8.2 (Lie bracket of twists).
  void add_constraint_curvature(const lie::Vec6& y, MatN& H) const {
    const lie::Vec6 wy = p_.weights.cwiseProduct(y);
    const Mat6N& B = kin_.J_body;
    for (int i = 0; i < n_; ++i) {
      const lie::Vec3 wi = B.col(i).head<3>(), vi = B.col(i).tail<3>();
      for (int j = i + 1; j < n_; ++j) {
        const lie::Vec3 wj = B.col(j).head<3>(), vj = B.col(j).tail<3>();
        const double k = 0.5 * (wy.head<3>().dot(wi.cross(wj)) + wy.tail<3>().dot(wi.cross(vj) + vi.cross(wj)));
        H(i, j) += k;
        H(j, i) += k;
      }
    }
  }

  /// Makes H positive definite by adding tau I if needed (Nocedal & Wright Alg. 3.3).
  /// With `extra`, the test is on H + extra (a positive semidefinite part of the subproblem's
  /// Hessian that is not in H), and only the shift tau I goes into H.
  static void make_positive_definite(MatN& H, const VecN& hdiag, const MatN* extra = nullptr) {
    MatN Ht = extra != nullptr ? MatN(H + *extra) : H;
    Eigen::LLT<MatN> llt(Ht);
    double tau = 0.0;
    const double base = hdiag.minCoeff();
    while (llt.info() != Eigen::Success) {
      tau = tau == 0.0 ? std::max(base, 1e-8) : 4.0 * tau;
      Ht.diagonal().array() += tau == std::max(base, 1e-8) ? tau : 0.75 * tau;  // to H + extra + tau I
      llt.compute(Ht);
      if (tau > 1e12) break;
    }
    if (tau > 0.0) H.diagonal().array() += tau;
  }

  /// Projected Newton step on the smooth branch of phi with gradient g and positive definite
  /// Hessian H: no motion along variables held at a bound by their gradient (Bertsekas'
  /// projected Newton), a Newton step on the others.
  void penalty_direction(const VecN& u, const VecN& g, const MatN& H, VecN& d) const {
    int idx[model::kMaxVariables];
    int nf = 0;
    for (int i = 0; i < n_; ++i) {
      const double tol = 1e-12 * (1.0 + std::abs(u(i)));
      const bool held = (u(i) <= p_.lower(i) + tol && g(i) > 0.0) || (u(i) >= p_.upper(i) - tol && g(i) < 0.0) ||
                        p_.upper(i) - p_.lower(i) <= 0.0;
      if (!held) idx[nf++] = i;
    }
    d = VecN::Zero(n_);
    if (nf == 0) return;
    MatN Hf(nf, nf);
    VecN gf(nf);
    for (int a = 0; a < nf; ++a) {
      gf(a) = g(idx[a]);
      for (int b = 0; b < nf; ++b) Hf(a, b) = H(idx[a], idx[b]);
    }
    const VecN df = Eigen::LLT<MatN>(Hf).solve(-gf);
    for (int a = 0; a < nf; ++a) d(idx[a]) = df(a);
  }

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
      p_.error_and_jacobian(up, kin_fd_, e, J);
      K.col(j) = ((p_.weights.asDiagonal() * J).transpose() * y - g0) / h;
    }
    H += 0.5 * (K + K.transpose());
  }

  /// The exact-penalty SQP subproblem (see the top of the file) with a primal active set on the
  /// box: d, the multiplier y, and s = ||c + Jc d|| (0 in the exact regime). Returns false when
  /// the system cannot be solved (non-finite data, or no free variable).
  bool qp_direction(const VecN& u, const VecN& g, const MatN& H, VecN& d, lie::Vec6& y, double& s) {
    Mask fixed(n_);
    d = VecN::Zero(n_);
    for (int i = 0; i < n_; ++i) fixed(i) = p_.upper(i) - p_.lower(i) <= 0.0;
    for (int pass = 0; pass <= n_; ++pass) {
      int nf = 0;
      for (int i = 0; i < n_; ++i)
        if (!fixed(i)) free_[nf++] = i;
      if (nf == 0) {
        const lie::Vec6 r = c_ + Jc_ * d;
        s = std::max(r.norm(), std::numeric_limits<double>::min());
        y = r.norm() > 0.0 ? lie::Vec6(r / r.norm()) : lie::Vec6::Zero();
        nfree_ = 0;
        return true;  // every variable at a bound: d = d_fixed
      }
      MatN Hf(nf, nf);
      VecN gf(nf);
      Mat6N Jf(6, nf);
      lie::Vec6 rhs = c_;
      for (int i = 0; i < n_; ++i)
        if (fixed(i)) rhs += Jc_.col(i) * d(i);
      for (int a = 0; a < nf; ++a) {
        const int i = free_[a];
        gf(a) = g(i);
        for (int k = 0; k < n_; ++k)
          if (fixed(k)) gf(a) += H(i, k) * d(k);
        for (int b = 0; b < nf; ++b) Hf(a, b) = H(i, free_[b]);
        Jf.col(a) = Jc_.col(i);
      }
      Eigen::LLT<MatN> llt(Hf);
      if (llt.info() != Eigen::Success) return false;
      X_ = llt.solve(Jf.transpose());  // H_F^-1 Jc_F^T, nf x 6
      const VecN w = llt.solve(gf);
      lie::Mat6 M = Jf * X_;
      M = 0.5 * (M + M.transpose());
      const lie::Vec6 b = rhs - Jf * w;
      if (!M.allFinite() || !b.allFinite()) return false;
      solve_multiplier(M, b, y, s);
      if (!y.allFinite()) return false;
      nfree_ = nf;
      const VecN df = -w - X_ * y;
      int worst = -1;
      double worst_frac = 1.0;
      for (int a = 0; a < nf; ++a) {
        const int i = free_[a];
        d(i) = df(a);
        const double target = u(i) + d(i);
        double frac = 1.0;
        if (target > p_.upper(i)) frac = (p_.upper(i) - u(i)) / d(i);
        if (target < p_.lower(i)) frac = (p_.lower(i) - u(i)) / d(i);
        if (frac < worst_frac) {
          worst_frac = frac;
          worst = i;
        }
      }
      if (worst >= 0) {
        fixed(worst) = true;
        d(worst) = (u(worst) + d(worst) > p_.upper(worst) ? p_.upper(worst) : p_.lower(worst)) - u(worst);
        continue;
      }
      // Release a fixed variable whose multiplier pulls it back inside.
      int release = -1;
      for (int i = 0; i < n_ && release < 0; ++i) {
        if (!fixed(i) || p_.upper(i) - p_.lower(i) <= 0.0) continue;
        const double grad = g(i) + H.row(i).dot(d) + Jc_.col(i).dot(y);
        const bool at_lower = u(i) + d(i) <= p_.lower(i);
        if ((at_lower && grad < 0.0) || (!at_lower && grad > 0.0)) release = i;
      }
      if (release < 0 || pass == n_) return true;
      fixed(release) = false;
    }
    return true;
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

  const StepProblem& p_;
  const int n_;
  const lie::Vec6 z0_;  // multiplier of the previous step
  kinematics::StepKinematics kin_, kin_fd_;
  lie::Vec6 e_, c_;
  Mat6N J_, Jc_;
  // The last SQP system, for the second-order correction.
  Eigen::LDLT<lie::Mat6> ldlt_;
  Eigen::Matrix<double, Eigen::Dynamic, 6, 0, model::kMaxVariables, 6> X_;
  int free_[model::kMaxVariables] = {};
  int nfree_ = 0;
};

}  // namespace

SolveOutcome solve_sl2qp(const StepProblem& p, const VecN& u0, const lie::Vec6& z0) {
  return Solver(p, z0).run(u0);
}

}  // namespace slithers::optim::detail
