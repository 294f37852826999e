#pragma once
// Private: what the two Newton-type step solvers (newton_solver.cpp, sl2qp_solver.cpp) share:
// the evaluation of c = W e and its Jacobian, the exact-penalty merit function and its line
// search with second-order correction, the constraint curvature, the positive-definite shift,
// the projected Newton step on the penalty's smooth branch, and the primal active-set loop of
// the equality-constrained QP step. Each solver supplies how that step's multiplier is found.

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "planner_problem.hpp"

namespace slithers::optim::detail {

inline constexpr double kArmijo = 1e-4;
inline constexpr int kMaxBacktracks = 20;
/// Trust region of one iteration, per variable (rad, m, rad/s, m/s; the greedy solver counts a
/// base velocity's step times dt, newton_solver.cpp).
inline constexpr double kTrustRadius = 0.2;
/// Below this step length a step is taken without line search: the merit's change is then below
/// its own rounding error, and convergence is quadratic, so the next step would be ~step^2.
inline constexpr double kNewtonRegion = 1e-7;
/// Smallest eigenvalue, as a fraction of min(hdiag), that projected_newton_direction's
/// `shift_free` leaves a free block's Hessian with.
inline constexpr double kShiftFloor = 1e-2;

/// Q = d (Jr^-1(a)^T m) / da (6 x 6; column k the derivative in a_k), by central differences
/// of Jr^-1 (twelve evaluations, error ~1e-10 relative): the part of the exact second derivative
/// of m^T e that comes from Jr^-1 changing with the pose error (SqpSolverBase::
/// add_exact_constraint_curvature).
inline lie::Mat6 inverse_right_jacobian_derivative(const lie::Vec6& a, const lie::Vec6& m) {
  lie::Mat6 Q;
  for (int k = 0; k < 6; ++k) {
    lie::Vec6 ap = a, am = a;
    ap(k) += 1e-5 * (1.0 + std::abs(a(k)));
    am(k) -= 1e-5 * (1.0 + std::abs(a(k)));
    Q.col(k) = (lie::se3_right_jacobian_inv(ap) - lie::se3_right_jacobian_inv(am)).transpose() * m / (ap(k) - am(k));
  }
  return Q;
}

class SqpSolverBase {
 protected:
  using Mask = Eigen::Array<bool, Eigen::Dynamic, 1, 0, model::kMaxVariables, 1>;

  SqpSolverBase(const StepProblem& p, const lie::Vec6& z0) : p_(p), n_(p.n()), z0_(z0) {}

  void evaluate(const VecN& u) {
    p_.error_and_jacobian(u, kin_, e_, J_);
    c_ = p_.weights.asDiagonal() * e_;
    Jc_ = p_.weights.asDiagonal() * J_;
  }

  /// The warm start of the multiplier: the previous step's, where it is a valid subgradient.
  lie::Vec6 initial_multiplier() const {
    return z0_.allFinite() && z0_.norm() <= 1.0 ? z0_ : lie::Vec6::Zero();
  }

  /// Evaluates at u; true when the iteration ends there, with out.status set: kFailed for a
  /// non-finite evaluation, kConverged for a pose error within tolerance.
  bool finished_at(const VecN& u, SolveOutcome& out) {
    evaluate(u);
    if (!c_.allFinite() || !Jc_.allFinite()) {
      out.status = StepStatus::kFailed;
      return true;
    }
    if (e_.lpNorm<Eigen::Infinity>() <= p_.tolerance) {
      out.status = StepStatus::kConverged;
      return true;
    }
    return false;
  }

  /// The merit f + nu ||c||: the exact penalty phi at nu = 1 (newton_solver.cpp raises nu only
  /// for an SQP step that the singularity margin alone would have turned down).
  double merit(const VecN& u, double nu = 1.0) const {
    return p_.f(u) + nu * (p_.weights.asDiagonal() * p_.error(u)).norm();
  }

  /// Armijo backtracking on phi. For a full SQP step that phi rejects (the Maratos effect: the
  /// constraint's curvature raises ||c|| at second order), first tries the second-order
  /// correction d_soc = -H^-1 Jc^T M^-1 c(u + d) (Nocedal & Wright §15.6, Eq. (15.36)), with the
  /// last QP system (X_, ldlt_, free_). `alpha_out`, if given, receives the step fraction taken
  /// by backtracking (left unchanged when the full or the corrected step is accepted). `nu`: the
  /// merit's penalty parameter (merit()), the same in phi0 and slope.
  /// Tried and left (2026-12-24): up to two more corrections with the same system while each
  /// halves ||c|| (a chord Newton projection back onto c = 0). A random differential-drive step
  /// that crawled along a curved constraint (SQP steps of 0.15 rad leaving ||c|| at 0.17, the
  /// correction at 0.005-0.1, each step cut 64x) took 6 iterations instead of 54, random robots'
  /// slowest step 544 -> 372 us, everything else the same (step_stats paper, random); but the
  /// paper error model's steady steps on the differential-drive horizontal helix, which move with
  /// any change, reached 1.05e-5 m (Planner.PaperErrorModelTracksToo: 1e-6).
  bool line_search(VecN& u, const VecN& d, double slope, double phi0, bool sqp, double* alpha_out = nullptr,
                   double nu = 1.0) {
    if (sqp) {
      const VecN full = p_.clamp(u + d);
      const lie::Vec6 c_full = p_.weights.asDiagonal() * p_.error(full);
      const double phi_full = p_.f(full) + nu * c_full.norm();
      if (std::isfinite(phi_full) && phi_full <= phi0 + kArmijo * slope) {
        u = full;
        return true;
      }
      const VecN corr_f = -(X_ * ldlt_.solve(c_full));
      VecN corr = VecN::Zero(n_);
      for (int a = 0; a < nfree_; ++a) corr(free_[a]) = corr_f(a);
      const VecN soc = p_.clamp(u + d + corr);
      if (merit(soc, nu) <= phi0 + kArmijo * slope) {
        u = soc;
        return true;
      }
    }
    double alpha = 1.0;
    for (int k = 0; k < kMaxBacktracks; ++k, alpha *= 0.5) {
      const VecN trial = p_.clamp(u + alpha * d);
      const double phi = merit(trial, nu);
      if (std::isfinite(phi) && phi <= phi0 + kArmijo * alpha * slope) {
        u = trial;
        if (alpha_out != nullptr) *alpha_out = alpha;
        return true;
      }
    }
    return false;
  }

  /// Second-order term of y^T c(u): with the body columns b_i of the Jacobian, in the order of
  /// the product of exponentials (base first, then the joints), T(u + d) = T Exp(b_1 d_1) ...
  /// Exp(b_n d_n), so by Baker-Campbell-Hausdorff e(u + d) ~ e + J d + 1/2 sum_{i<j} [b_i, b_j]
  /// d_i d_j near e = 0. Hence K_ij = K_ji = 1/2 (W y)^T ad(b_i) b_j (i < j), K_ii = 0: the
  /// symmetrised 1/2 (W y)^T (d b_i / d u_j + d b_j / d u_i), as d b_i / d u_j = [b_i, b_j] for a
  /// joint j after i and 0 for j before i. [MR] §8.2 (Lie bracket of twists). The base
  /// velocities are not separate exponentials but one, Exp(V dt): between two base columns there
  /// is no bracket, and their own term is that symmetrised derivative, d b_j / d u_a through
  /// Jr(V dt) (kinematics::base_jacobian_derivative). With the bracket there instead (about 100x
  /// the true term on the holonomic vertical helix) and that term left out, the SQP iteration
  /// converged linearly in the null space of Jc, at a rate of ~0.06 per iteration on the
  /// holonomic vertical helix at dt 0.1: the feasibility test (|e| <= tolerance) ended its steps
  /// with the redundant motion optimal only to 1e-5 - 3e-3 rad (the plans at tolerance 1e-9 and
  /// 1e-12 that far apart; now <= 1e-7).
  void add_constraint_curvature(const VecN& u, const lie::Vec6& y, MatN& H) const {
    const lie::Vec6 wy = p_.weights.cwiseProduct(y);
    const Mat6N& B = kin_.J_body;
    const int nb = p_.model->num_base();
    for (int i = 0; i < n_; ++i) {
      const lie::Vec3 wi = B.col(i).head<3>(), vi = B.col(i).tail<3>();
      for (int j = std::max(i + 1, nb); j < n_; ++j) {
        const lie::Vec3 wj = B.col(j).head<3>(), vj = B.col(j).tail<3>();
        const double k = 0.5 * (wy.head<3>().dot(wi.cross(wj)) + wy.tail<3>().dot(wi.cross(vj) + vi.cross(wj)));
        H(i, j) += k;
        H(j, i) += k;
      }
    }
    if (nb == 0) return;
    const auto dB = kinematics::base_jacobian_derivative(*p_.model, u.head(nb), p_.dt, kin_.base_T_ee);
    for (int a = 0; a < nb; ++a)
      for (int b = 0; b < nb; ++b)
        H(a, b) += 0.5 * wy.dot(dB[static_cast<std::size_t>(a)].col(b) + dB[static_cast<std::size_t>(b)].col(a));
  }

  /// The exact second-order term of y^T W e(u) at any pose error (add_constraint_curvature's is
  /// its expansion about e = 0). With de/du = Jr^-1(a) B (B the body Jacobian, a the argument of
  /// Log, StepProblem::log_argument) and m = W y,
  ///   d2 (m^T e) / du_i du_j = (Jr^-T(a) m)^T d b_i / d u_j + m^T (d Jr^-1(a) / d u_j) b_i,
  /// the first term the bracket of add_constraint_curvature (unsymmetrised, with Jr^-T m for m),
  /// the second through a: sum_k (de/du)_kj Q_k^T b_i, Q_k = (d Jr^-1 / d a_k)^T m, by central
  /// differences of Jr^-1 in a (twelve 6x6 evaluations, error ~1e-10 relative). At e = 0,
  /// Jr^-1(a) = I + 1/2 ad(a) + O(a^2) and the sum is add_constraint_curvature's. The whole
  /// matrix is symmetric; it is symmetrised against round-off.
  void add_exact_constraint_curvature(const VecN& u, const lie::Vec6& y, MatN& H) const {
    const lie::Vec6 m = p_.weights.cwiseProduct(y);
    const lie::Vec6 a = p_.log_argument(e_);
    const lie::Mat6 Jri = lie::se3_right_jacobian_inv(a);
    const lie::Vec6 psi = Jri.transpose() * m;
    const Mat6N& B = kin_.J_body;
    const Mat6N Je = Jri * B;
    MatN K(n_, n_);
    K.noalias() = B.transpose() * (inverse_right_jacobian_derivative(a, m) * Je);
    const int nb = p_.model->num_base();
    for (int i = 0; i < n_; ++i) {
      const lie::Vec3 wi = B.col(i).head<3>(), vi = B.col(i).tail<3>();
      for (int j = std::max(i + 1, nb); j < n_; ++j) {
        const lie::Vec3 wj = B.col(j).head<3>(), vj = B.col(j).tail<3>();
        K(i, j) += psi.head<3>().dot(wi.cross(wj)) + psi.tail<3>().dot(wi.cross(vj) + vi.cross(wj));
      }
    }
    if (nb > 0) {
      const auto dB = kinematics::base_jacobian_derivative(*p_.model, u.head(nb), p_.dt, kin_.base_T_ee);
      for (int i = 0; i < nb; ++i)
        for (int j = 0; j < nb; ++j) K(i, j) += psi.dot(dB[static_cast<std::size_t>(j)].col(i));
    }
    H += 0.5 * (K + K.transpose());
  }

  /// Makes H positive definite by adding tau I if needed (Nocedal & Wright Alg. 3.3). With
  /// `extra`, the test is on H + extra (a positive semidefinite part of the subproblem's Hessian
  /// that is not in H), and only the shift tau I goes into H.
  static void make_positive_definite(MatN& H, const VecN& hdiag, const MatN* extra = nullptr) {
    MatN with_extra;
    if (extra != nullptr) with_extra = H + *extra;
    const MatN& A = extra != nullptr ? with_extra : H;
    Eigen::LLT<MatN> llt(A);
    double tau = 0.0;
    const double base = hdiag.minCoeff();
    while (llt.info() != Eigen::Success) {
      tau = tau == 0.0 ? std::max(base, 1e-8) : 4.0 * tau;
      MatN At = A;
      At.diagonal().array() += tau;
      llt.compute(At);
      if (llt.info() == Eigen::Success) H.diagonal().array() += tau;
      if (tau > 1e12) break;
    }
  }

  /// Projected Newton step on the smooth branch of phi with gradient g and Hessian H: no motion
  /// along variables held at a bound by their gradient (Bertsekas' projected Newton), a Newton
  /// step on the others. H must be positive definite, or, with `shift_free`, merely symmetric:
  /// then the free variables' block alone is shifted by the least multiple of I that makes its
  /// smallest eigenvalue 1e-2 min(hdiag) (kShiftFloor), so a negative curvature along a held
  /// variable costs nothing. A block that is already positive definite above that floor is left
  /// exact: with the floor at min(hdiag) itself, a free block whose smallest eigenvalue was 0.0146
  /// against a floor of 0.0909 (the holonomic vertical helix at dt 0.2, step 2) had its Newton
  /// step shortened by 0.0146 / 0.0909 along that direction, and the iteration converged
  /// linearly at 1 - 0.16 = 0.84 per iteration (51 iterations; now 25).
  void projected_newton_direction(const VecN& u, const VecN& g, const MatN& H, VecN& d,
                                  bool shift_free = false) const {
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
    if (shift_free) {
      const double floor = std::max(kShiftFloor * p_.hdiag.minCoeff(), 1e-8);
      // Hf - floor I positive definite means lmin > floor: one Cholesky decides that, and only a
      // block below the floor needs its smallest eigenvalue (the shift's size). On the paper runs'
      // start transients -12 % time (the holonomic vertical helix at dt 0.2, its first three
      // steps: 56 -> 49 us each), the same iterations and plans (step_stats paper --repeat 3).
      MatN below = Hf;
      below.diagonal().array() -= floor;
      if (Eigen::LLT<MatN>(below).info() != Eigen::Success) {
        const double lmin = Eigen::SelfAdjointEigenSolver<MatN>(Hf, Eigen::EigenvaluesOnly).eigenvalues()(0);
        if (lmin < floor) Hf.diagonal().array() += floor - lmin;
      }
    }
    const VecN df = Eigen::LLT<MatN>(Hf).solve(-gf);
    for (int a = 0; a < nf; ++a) d(idx[a]) = df(a);
  }

  /// The QP step  min 1/2 d^T H d + g^T d  with the linearised constraint c + Jc d, on the box,
  /// by a primal active set. Per pass, on the free variables F: X_ = H_F^-1 Jc_F^T, w = H_F^-1 g_F,
  /// M = Jc_F X_ (6x6) and b = c + Jc_fixed d_fixed - Jc_F w; `solve_multiplier(M, b, y)` gives
  /// the multiplier y (false: no step), and d_F = -w - X_ y. A free variable that would leave the
  /// box is fixed at its bound; a fixed one whose multiplier pulls it inside is released.
  /// `no_free(r)` decides the result when every variable is fixed, with r = c + Jc d.
  template <class SolveMultiplier, class NoFree>
  bool active_set_direction(const VecN& u, const VecN& g, const MatN& H, VecN& d, lie::Vec6& y,
                            SolveMultiplier&& solve_multiplier, NoFree&& no_free) {
    if ((warm_side_ != 0).any()) {
      const ActiveSet r = active_set_solve(u, g, H, d, y, solve_multiplier, true);
      if (r == ActiveSet::kStep) return true;
    }
    const ActiveSet r = active_set_solve(u, g, H, d, y, solve_multiplier, false);
    if (r == ActiveSet::kNoFree) return no_free(lie::Vec6(c_ + Jc_ * d));
    return r == ActiveSet::kStep;
  }

  enum class ActiveSet { kStep, kNoStep, kNoFree };
  /// active_set_direction's passes, from no variable fixed (but those with an empty box) or, with
  /// `warm`, from the sides of the box the last QP ended on (warm_side_): a start-transient
  /// iteration usually keeps them, and then needs one pass instead of one per bound. A warm start
  /// that fixes too many (no free variables, or a 6 x 6 system without full rank) is no answer:
  /// the caller starts again cold. Measured against the cold start alone, the two alternated
  /// twice (step_stats paper --repeat 3, step_stats random): the same iterations everywhere, the
  /// differential-drive vertical helix at dt 0.2 p99 / median 10.2 -> 9.3 (its 12-iteration
  /// start-transient step 45 -> 40 us), random robots' median step 10.1 -> 9.2 us, p99 the same.
  template <class SolveMultiplier>
  ActiveSet active_set_solve(const VecN& u, const VecN& g, const MatN& H, VecN& d, lie::Vec6& y,
                             SolveMultiplier& solve_multiplier, bool warm) {
    Mask fixed(n_);
    d = VecN::Zero(n_);
    for (int i = 0; i < n_; ++i) fixed(i) = p_.upper(i) - p_.lower(i) <= 0.0;
    if (warm) {
      for (int i = 0; i < n_; ++i) {
        if (fixed(i) || warm_side_(i) == 0) continue;
        fixed(i) = true;
        d(i) = (warm_side_(i) > 0 ? p_.upper(i) : p_.lower(i)) - u(i);
      }
    }
    const auto remember = [&] {
      warm_side_.setZero(n_);
      for (int i = 0; i < n_; ++i)
        if (fixed(i) && p_.upper(i) - p_.lower(i) > 0.0) warm_side_(i) = u(i) + d(i) >= p_.upper(i) ? 1 : -1;
    };
    for (int pass = 0; pass <= n_; ++pass) {
      int nf = 0;
      for (int i = 0; i < n_; ++i)
        if (!fixed(i)) free_[nf++] = i;
      if (nf == 0) {
        nfree_ = 0;
        return ActiveSet::kNoFree;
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
      if (llt.info() != Eigen::Success) return ActiveSet::kNoStep;
      X_ = llt.solve(Jf.transpose());  // H_F^-1 Jc_F^T, nf x 6
      const VecN w = llt.solve(gf);
      const lie::Mat6 M = Jf * X_;
      if (!solve_multiplier(M, lie::Vec6(rhs - Jf * w), y) || !y.allFinite()) return ActiveSet::kNoStep;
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
      if (release < 0 || pass == n_) {
        remember();
        return ActiveSet::kStep;
      }
      fixed(release) = false;
    }
    // The last pass moved a variable to its bound and left no pass to re-solve the others, so d
    // no longer meets the linearised constraint, and g^T d - ||c|| (the SQP step's slope) is not
    // its slope: no direction (the solvers fall back to their penalty step). Taken as one, it was
    // an ascent direction of phi (slope +0.73 where -4.8 was assumed, linear residual 29 where 0
    // was) whose line search failed and ended a step best-effort 16 cm from a reachable goal:
    // the imported URDF Husky's second step on the horizontal helix, with the widening trust
    // region tried in newton_solver.cpp (now 23 iterations to the exact solution). With the
    // solvers as they are: the paper runs' RMSE the same to 5 digits (one step of the holonomic
    // horizontal helix at dt 0.2 takes 33 iterations, was 27), the random robots' convergence
    // the same (88.383 %), their slowest step 0.59 ms.
    return ActiveSet::kNoStep;
  }

  const StepProblem& p_;
  const int n_;
  const lie::Vec6 z0_;  // multiplier of the previous step
  kinematics::StepKinematics kin_;
  lie::Vec6 e_, c_;
  Mat6N J_, Jc_;
  // The last QP system, for the second-order correction.
  Eigen::LDLT<lie::Mat6> ldlt_;
  Eigen::Matrix<double, Eigen::Dynamic, 6, 0, model::kMaxVariables, 6> X_;
  int free_[model::kMaxVariables] = {};
  int nfree_ = 0;
  /// The sides of the box the last QP's fixed variables ended on (+1 upper, -1 lower, 0 free).
  Eigen::Array<signed char, Eigen::Dynamic, 1, 0, model::kMaxVariables, 1> warm_side_;
};

}  // namespace slithers::optim::detail
