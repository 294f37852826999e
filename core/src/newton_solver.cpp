// The default per-step solver: a Newton-type method for the exact-penalty problem of planner.hpp,
//
//   min_u  phi(u) = f(u) + ||c(u)||,   lower <= u <= upper,   c = W e (6-vector), f separable.
//
// Each iteration picks one of two directions and globalises it with a projected, Armijo line search
// on phi itself (the exact-penalty merit function of SQP; Nocedal & Wright, Numerical Optimization,
// 2nd ed., §15.4, §18.3):
//  1. SQP: min 1/2 d^T H_f d + g_f^T d  s.t.  c + Jc d = 0, box, solved in closed form through the
//     6x6 system (Jc H_f^-1 Jc^T) y = c - Jc H_f^-1 g_f (H_f is diagonal), with a small primal
//     active-set loop for the box. Its multiplier y is exactly the subgradient of ||c|| at the
//     solution: if ||y|| <= 1 the step is a descent direction of phi and the iteration converges
//     (locally quadratically) to an exact solution, e(u) = 0. H is made positive definite on the
//     null space of Jc by the augmentation gamma Jc^T Jc (augment()), not by a shift.
//  2. Penalty Newton, when the linearised constraint cannot be met within the box or ||y|| > 1
//     and the SQP step does not descend phi (the exact penalty prefers a residual, e.g. the start
//     transient): projected Newton on f + ||c|| with c != 0 and the Hessian H_f + Jc^T (I - c^
//     c^T) Jc / ||c|| + the constraint curvature (its expansion about e = 0), which is replaced
//     by the exact Hessian of phi (penalty_direction()) after a penalty step inside the trust
//     region (the best-effort point's local regime; penalty_local_) or 16 consecutive penalty
//     iterations; it stops once the Newton decrease is below 1e-8 of phi (kStationarySlope; 1e-12
//     with the exact Hessian, kLocalStationarySlope). In that local regime, and after a
//     penalty step that the trust region clipped far from the goal (||c|| > kFarResidual), the
//     SQP direction is not tried again until ||c|| has halved (kSqpRetryResidual).
// A per-iteration trust region keeps each step on a descent path from the previous state (the
// linear model of a 1 m pose error is not valid over several radians), so the solution stays on the
// branch of the inverse kinematics that the robot is on. It bounds the configuration's move: a
// joint's step and a base velocity's step times dt, each by kTrustRadius.

#include <Eigen/Cholesky>

#include <cmath>

#include "sqp_common.hpp"

namespace slithers::optim::detail {

namespace {

/// Multiplier norm above which an SQP step is not a descent direction of phi.
constexpr double kMaxMultiplier = 1.0 - 1e-9;
/// Relative decrease of phi below which a penalty (best-effort) iteration stops.
constexpr double kStationarySlope = 1e-8;
/// The same with the exact Hessian in the local regime (penalty_local_), where
/// Newton converges quadratically and the tighter test costs ~2 iterations: the end point of a
/// best-effort step is then determined to ~1e-8, not to the ~1e-6 that round-off in the input
/// moves it by at 1e-8 (two models equal to rounding, tests/python test_client.py: 3.0e-6 apart
/// at 1e-8 and 1e-10, within 1e-6 at 1e-12).
constexpr double kLocalStationarySlope = 1e-12;
/// Consecutive penalty iterations with the expansion's Hessian, before the exact one.
constexpr int kAnalyticPenaltyIterations = 16;
/// In the penalty iteration's local regime (penalty_local_) the SQP direction is tried again only
/// once ||c|| fell below this fraction of its value at the last try: towards a best-effort point
/// ||c|| settles at its residual and every SQP step there was rejected (the same iterations on
/// the twelve paper runs and the 60 random robots but one step, 807 -> 806 steps of 5-8), while
/// a goal that comes within reach (||c|| -> 0) gets its SQP step back. Measured against trying it
/// every iteration, the two alternated twice in one session: paper runs (step_stats paper
/// --repeat 3) p99 of the holonomic vertical helix 83 -> 60 us (dt 0.1), 140 -> 110 us (dt 0.2),
/// of the holonomic sine 85 -> 60 us (0.1), 106 -> 94 us (0.2), medians the same, RMSE the same
/// to 5 digits; random robots (step_stats random) p90 51 -> 40 us, p99 178-184 -> 149-150 us,
/// max 436-451 -> 348-379 us, converged after 1 s 88.556 % both.
constexpr double kSqpRetryResidual = 0.5;
/// ||c|| above which a penalty step that the trust region clipped puts the iteration in its far
/// regime (penalty_far_), where the SQP direction waits for kSqpRetryResidual as in the local
/// one: a start transient's first steps (||c|| = 12-55 on the paper runs) are clipped penalty
/// steps towards an unreachable goal, and every SQP direction tried between them was rejected.
/// Measured against trying it there, the two alternated twice in one session: paper runs
/// (step_stats paper --repeat 3) every p99 at or below 100 us (the holonomic vertical helix at
/// dt 0.2 109-111 -> 91-96 us, the one run above it), the slowest step of each run 72-162 ->
/// 64-107 us, RMSE, steady errors and steady jerks the same; random robots (step_stats random
/// --repeat 3) converged after 1 s 88.864 -> 88.938 %, p99 150-152 -> 143-150 us, but the
/// slowest step 314-315 -> 528-548 us (a differential-drive step that now starts from a
/// slightly different state and crawls 54 iterations along a curved constraint, its SQP steps
/// cut 64x by the line search; 21 before). The threshold is for the paper error model
/// (ErrorModel::kPaper), whose steady steps on the differential-drive horizontal helix are not
/// exact (102 of 200 end best-effort at 1e-9 - 1e-7 m) and move with any change of the start
/// transient: its largest steady error 6.8e-8 m here; 2.8e-7 m at 1, 1.5e-6 m at 0.1
/// (Planner.PaperErrorModelTracksToo: 1e-6), 1.9e-7 m at 10, where the paper runs' p99 is back
/// at 99 us. (Since that model's SQP steps take the exact curvature, run(): 18 of 200 steps
/// there end best-effort, its largest steady error 2.2e-8 m.)
constexpr double kFarResidual = 1.0;
/// Largest move (max norm, rad or m) over which the singularity margin's Hessian is reused.
constexpr double kMarginHessianLag = 0.05;
/// The singularity margin never outweighs a reachable pose. Near a singular configuration the
/// margin's gradient has a part that only a pose error can pay for: the QP's multiplier grows
/// past the unit ball, the SQP step no longer descends phi = f + ||c||, and the penalty iteration
/// then ended the step at a pose error where the margin was lower (measured at weight 1000: of
/// the 200 one-step goals within reach of SingularityMargin.NeverOutweighsAGoalWithinReach, 153
/// converged; step_stats random --singularity 1000: 72.4 % of the steps after 1 s converged
/// against 88.5 % without the margin). So where the SQP step passes the test without the
/// margin's share of the multiplier (reachable_without_margin), it is taken, on the merit
/// f + nu ||c|| with nu = kMarginPenaltyFactor ||y|| (never lowered within a step), along which
/// it descends (Nocedal & Wright §18.3: nu > ||y||). Measured with it: those 200 steps all
/// converge (the test now: 250 steps, 21 of which the solver before failed; the fixed arms since
/// have the margin off, options.hpp); random robots 79.9 % (6 steps at max_iterations, 5 before;
/// 83.5 % with the margin off for robots without redundancy; the rest are steps out of
/// reach, whose best effort the margin moves); the twelve paper runs with the same statuses and RMSE but the
/// differential-drive vertical helix at dt 0.1 (its steady jerk 13.2 -> 9.8 rad/s^3, RMSE
/// 0.0561 -> 0.0560), step times the same within the noise (step_stats paper --singularity
/// 1000). The descent test without the margin is used only within kFarResidual of the goal: in a
/// start transient it took steps of a raised merit between penalty steps on phi, and the
/// differential-drive sine at dt 0.2 ran its first step to the 200-iteration cap. Tried and
/// left: the penalty iteration without the margin as well (the best effort point as without
/// it): random robots 87.1 %, but the holonomic sine's plan then reaches wrist_2 = 0 in its start
/// transient as without the margin, where the hinge's gradient flips sign and the steps cross
/// it (9 steps at the cap, steady jerk 60 rad/s^3).
constexpr double kMarginPenaltyFactor = 1.01;

class Solver : SqpSolverBase {
 public:
  Solver(const StepProblem& p, const lie::Vec6& z0) : SqpSolverBase(p, z0) {}

  SolveOutcome run(const VecN& u0) {
    SolveOutcome out;
    VecN u = p_.clamp(u0);
    lie::Vec6 y = initial_multiplier();
    out.status = StepStatus::kMaxIterations;
    for (int it = 0; it < p_.max_iterations; ++it) {
      out.iterations = it + 1;
      if (finished_at(u, out)) break;
      GaussNewtonFactor gn;  // the singularity margin's Gauss-Newton factor (empty: its hinge is not active)
      const VecN g = p_.grad_f(u, &kin_.J_body, &gn);
      const VecN hf = p_.hess_f(u);
      const double cn = c_.norm();
      VecN d;
      double slope;  // directional derivative of phi along d
      // The SQP direction (its Hessian, augmentation and active-set solve), except in the
      // penalty iteration's local and far regimes, where the SQP step is rejected anyway, until
      // ||c|| has halved since it was last tried (kSqpRetryResidual, kFarResidual).
      lie::Vec6 y_qp;
      bool sqp = false;
      if (!((penalty_local_ || penalty_far_) && cn > kSqpRetryResidual * cn_at_sqp_)) {
        cn_at_sqp_ = cn;
        MatN H = MatN::Zero(n_, n_);
        H.diagonal() = hf;
        add_margin_hessian(u, gn, H);
        // The expansion about e = 0 is the curvature at a geodesic solution (e = Log(G^-1 T) -> 0);
        // the paper's error Log(T) - Log(G) has Log's argument at Log(G) there, where Jr^-1 is
        // not I, so its SQP steps take the exact term. Measured on the twelve paper runs with
        // ErrorModel::kPaper, against the expansion: the slowest step of each run 79-1127 ->
        // 51-1269 us, the most iterations of a step in a run 11-147 (20-200 before; the
        // differential-drive vertical helix at dt 0.1 no longer reaches the 200-iteration cap,
        // the holonomic one at dt 0.1 takes 11 instead of 160), converged steps on
        // the differential-drive horizontal helix at dt 0.1 106 -> 182 of 200, medians 1-2 us up
        // (12 evaluations of Jr^-1 an iteration). For the geodesic error in its start transients
        // (|e| > 1e-3) the exact term only cost time (medians +10 %, the same iterations).
        if (p_.error_model == ErrorModel::kPaper)
          add_exact_constraint_curvature(u, y, H);
        else
          add_constraint_curvature(u, y, H);
        const double gamma = augment(H);
        sqp = sqp_direction(u, g, H, d, y_qp);
        // The QP's multiplier for H + gamma Jc^T Jc is y + gamma Jc d = y - gamma c for H's.
        if (sqp) y_qp -= gamma * c_;
      }
      // With ||y|| > 1 the SQP step is still taken where it descends phi (slope g^T d - ||c||
      // < 0, as the constraint's linearisation is met): far from the solution, the linearised
      // QP's multiplier exceeds 1 transiently while the step itself is good.
      const bool descends = sqp && (y_qp.norm() <= kMaxMultiplier || g.dot(d) - cn < 0.0);
      // Else, with the singularity margin active, the same test without the margin's share
      // (kMarginPenaltyFactor): if that passes, the step is taken on the merit f + nu ||c||.
      double nu = 1.0;
      if (sqp && !descends && gn.size() > 0 && reachable_without_margin(u, g, d, y_qp, cn)) {
        nu_ = std::max(nu_, kMarginPenaltyFactor * y_qp.norm());
        if (g.dot(d) - nu_ * cn < 0.0) nu = nu_;
      }
      sqp = descends || nu > 1.0;
      if (sqp) {
        penalty_run_ = 0;
        y = y_qp;
        slope = g.dot(d) - nu * cn;
      } else {
        y = c_ / cn;  // the exact penalty's multiplier when c != 0
        exact_ = ++penalty_run_ > kAnalyticPenaltyIterations || penalty_local_;
        penalty_direction(u, g, hf, gn, cn, d, exact_);
        slope = (g + Jc_.transpose() * (c_ / cn)).dot(d);
      }
      const double len = d.lpNorm<Eigen::Infinity>();
      // Penalty regime: stationary once the Newton decrease (-slope = g^T H^-1 g on the free
      // variables, twice the model's predicted decrease) is below 1e-8 of phi. The tail of a
      // best-effort step could still be linear (rate ~0.84 per iteration on the holonomic vertical
      // helix at dt 0.2) and changes phi by less than that: 77 -> 51 iterations there, with the
      // RMSE of all twelve paper runs the same to 5 digits. That rate was the shift of the
      // finite-difference Hessian (projected_newton_direction's kShiftFloor): without it, 25.
      const double stationary_slope = penalty_local_ ? kLocalStationarySlope : kStationarySlope;
      const bool stationary = !sqp && -slope <= stationary_slope * (1.0 + p_.f(u) + cn);
      if (!(len > 1e-15 * (1.0 + u.lpNorm<Eigen::Infinity>())) || !(slope < 0.0) || stationary) {
        out.status = StepStatus::kBestEffort;  // stationary for phi with c != 0
        break;
      }
      if (len < kNewtonRegion) {
        u = p_.clamp(u + d);
        continue;
      }
      // A fixed radius. Tried and left (issue 13's p99 target; step_stats paper --repeat 3,
      // step_stats random, full ctest): a penalty-step radius that doubles after clipped steps
      // accepted whole (up to 0.8, sl2qp_solver.cpp's kMaxTrustRadius; SQP steps keep
      // kTrustRadius) with the finite-difference Hessian after 6 penalty iterations instead of 16.
      // On the paper runs the slowest step fell from 110-467 us to 76-194 us and the p99 misses
      // of 100 us from 4 to 3 (NH sine 0.2 233 -> 127, H vertical helix 0.2 254 -> 136, H sine
      // 0.2 210 -> 129 us), a holonomic start-transient step from 18-25 to 11-15 iterations, with
      // the same RMSE, steady errors and jerks; random robots: 88.40 % converged after 1 s (88.38),
      // 38 steps above 16 iterations (341). It also found the active-set defect that
      // active_set_direction() now reports (the imported URDF Husky's second step on the
      // horizontal helix ended best-effort 16 cm from a reachable goal; fixed, 23 iterations
      // instead of 44). Left because the start transients then take other branches where two
      // tests show what a branch costs: with the singularity margin (weight 1000) the holonomic
      // sine at dt 0.2 lands on wrist_2 > 0, where the margin's Gauss-Newton Hessian converged
      // linearly (rate 0.987: steady steps at the 200-iteration cap; with the margin's own
      // Hessian, add_margin_hessian() since, 3-4 iterations: to re-measure), and two UR5e models equal to
      // rounding diverge through a wrist spin at wrist_2 = 0 (tests/python; the fixed radius
      // keeps them within 4.4e-7 rad). Widening SQP steps too, a wide step into the constraint's
      // curved valley was then cut 256x by the line search for 180 iterations (NH vertical helix
      // 0.2); a cap of 0.4 or 0.6 put the NH horizontal helix at dt 0.2 on a branch with a steady
      // jerk of 145 rad/s^3; the Hessian switch at 6 alone, the H vertical helix at dt 0.2 on one
      // of 5.45 (limit 5).
      // The trust region bounds the move of the configuration: a joint's step, and a base
      // velocity's step times dt (the base moves by u dt, so a velocity step of 0.2 / dt is a
      // 0.2 m or rad move, like a joint's 0.2 rad). With 0.2 m/s per iteration instead, a base
      // that had to reach its top speed in one step took one iteration per 0.2 m/s (the
      // differential-drive sine at dt 0.2: 44 iterations, 25 of them to 5 m/s; now 22).
      const double move = std::max(d.tail(n_ - nb_).lpNorm<Eigen::Infinity>(),
                                   nb_ > 0 ? p_.dt * d.head(nb_).lpNorm<Eigen::Infinity>() : 0.0);
      const bool penalty = !sqp;
      const bool clipped = move > kTrustRadius;
      if (clipped) {
        d *= kTrustRadius / move;
        slope *= kTrustRadius / move;
        sqp = false;
      }
      double alpha = 1.0;
      const bool stepped = line_search(u, d, slope, p_.f(u) + nu * cn, sqp, &alpha, nu);
      if (penalty) {
        penalty_local_ = !clipped && (alpha == 1.0 || !exact_);
        penalty_far_ = clipped && cn > kFarResidual;
      } else {
        penalty_far_ = false;
      }
      if (!stepped) {
        out.status = StepStatus::kBestEffort;
        break;
      }
    }
    out.u = u;
    out.multiplier = y;
    return out;
  }

 private:
  /// Adds gamma Jc^T Jc to H and returns gamma. On Jc d = -c that term is constant, so it leaves
  /// the equality-constrained QP's solution unchanged, and for gamma large enough H becomes
  /// positive definite whenever the reduced Hessian Z^T H Z (Z: a null-space basis of Jc) is.
  /// gamma grows by 10x from 10 max|H| / min(w)^2 until H is; only if the reduced Hessian
  /// itself is not (gamma capped), H is shifted by tau I (make_positive_definite). A shift alone
  /// would add tau to every null-space direction: measured on the paper runs, H's smallest
  /// eigenvalue was -10 where the reduced Hessian's was +0.096, the shift was 58x the
  /// regularisers' curvature and the SQP iteration converged linearly (134 iterations).
  double augment(MatN& H) const {
    const double wmin = p_.weights.minCoeff();
    const MatN JtJ = Jc_.transpose() * Jc_;
    double gamma = 10.0 * H.cwiseAbs().maxCoeff() / (wmin * wmin);
    MatN A = H + gamma * JtJ;
    for (int k = 0; k < 8; ++k) {
      if (Eigen::LLT<MatN>(A).info() == Eigen::Success) {
        H = A;
        return gamma;
      }
      gamma *= 10.0;
      A = H + gamma * JtJ;
    }
    H = A;
    make_positive_definite(H, p_.hdiag);
    return gamma;
  }

  /// Whether the SQP step d (multiplier y for the gradient g) would pass run()'s test if f had
  /// no singularity margin: the multiplier without the margin's share, y + M^-1 X^T g_margin
  /// (the QP's multiplier is linear in g: y = M^-1 (rhs - X^T g) on its free variables, with
  /// the last QP's M = Jc_F H_F^-1 Jc_F^T and X = H_F^-1 Jc_F^T), inside the unit ball, or,
  /// within kFarResidual of the goal, the step descending that f's phi.
  bool reachable_without_margin(const VecN& u, const VecN& g, const VecN& d, const lie::Vec6& y, double cn) {
    const VecN g_plain = p_.grad_separable(u);
    VecN gm(nfree_);
    for (int a = 0; a < nfree_; ++a) gm(a) = g(free_[a]) - g_plain(free_[a]);
    const lie::Vec6 y_plain = y + ldlt_.solve(X_.transpose() * gm);
    return y_plain.norm() <= kMaxMultiplier || (cn <= kFarResidual && g_plain.dot(d) - cn < 0.0);
  }

  int penalty_run_ = 0;  // consecutive penalty iterations
  double nu_ = 1.0;      // the merit's penalty parameter for steps the margin alone turned down
  bool exact_ = false;  // the last penalty direction used the exact Hessian
  double cn_at_sqp_ = 0.0;  // ||c|| where the SQP direction was last tried
  /// The last penalty step was inside the trust region and either whole (not cut by the line
  /// search) or an analytic-Hessian step: the iteration is in the best-effort point's local
  /// regime, where penalty_direction()'s analytic Hessian converges linearly (or, where the line
  /// search cuts its steps, zig-zags) and the exact one quadratically, so the next
  /// penalty iteration takes the latter. Kept only while the exact steps stay whole:
  /// near the norm's kink (|c| ~ 5e-4, a bound active) that Hessian can mislead, and held there
  /// it crept to the 200-iteration cap (one random robot's step). The analytic steps that the
  /// line search cut used to wait for kAnalyticPenaltyIterations: the holonomic vertical helix
  /// at dt 0.1 zig-zagged at |c| = 20.48-20.51 with steps cut to 1/8-1/4 for 9 iterations of
  /// its second step (19 -> 11 iterations now, the run's slowest step 186-189 -> 107-108 us,
  /// step_stats paper --repeat 3 with the two alternated twice; the other paper runs take the
  /// same iterations, RMSE the same to 4 digits; the random robots' step times the same within
  /// the noise).
  /// Random robots (step_stats random): converged after 1 s 88.56 -> 88.86 % (the
  /// differential-drive cases 71.2 -> 72.2 %), none above 32 iterations (1), lookahead 10 91.36
  /// -> 91.58 %; other seed sets (random_case(2000 + i), (3000 + i)) 86.69 -> 86.67 %, 92.88 ->
  /// 92.91 %.
  bool penalty_local_ = false;
  /// The last step was a penalty step that the trust region clipped, at ||c|| > kFarResidual.
  bool penalty_far_ = false;
  const int nb_ = p_.model->num_base();

  /// Adds the singularity margin's Hessian where its hinge is active (gn: grad_f's Gauss-Newton
  /// factor, empty where it is not). Not Gauss-Newton's R R^T: a hinge held active on a path
  /// (sigma pinned just below s0) balances w (s0 - sigma) grad sigma against the other terms, and
  /// R R^T leaves out its -w (s0 - sigma) d2 sigma, so SQP converged linearly there (rate 0.987;
  /// the holonomic sine at dt 0.2, weight 1000: steady steps at the 200-iteration cap). The
  /// margin's Hessian (SingularityMargin::hessian: in closed form since 2026-12-25, before by
  /// differences of the analytic gradient, one per joint) is kept while u stays within
  /// kMarginHessianLag of where it was taken. Measured
  /// on the twelve paper runs at weight 1000 against R R^T, same session (step_stats paper
  /// --singularity 1000 --repeat 3): most iterations of a step after 2 s 4-52 -> 3-12, iterations
  /// of all steps -10..-63 %, the differential-drive horizontal helix at dt 0.2 on a branch with
  /// a steady jerk of 1.7 rad/s^3 (60.8); but each step costs its Hessian: median step time
  /// 0.75-3x (medians 22-101 us -> 63-103 us). Taken at every iteration: the same iterations, slower.
  /// Switched to only after 3 (or 5) iterations of a step: the median back to R R^T's on 7 runs,
  /// but the helix at 60 rad/s^3 again (its branch is chosen in the start transient). With the
  /// closed-form Hessian (2026-12-25, step_stats paper --singularity 1000 --repeat 3, both
  /// binaries alternated twice): median step 28-47 -> 15-34 us, p99 86-366 -> 48-232 us, the
  /// same iterations; that helix at 1.69 rad/s^3 (on the branch the differences left at 60 by
  /// rounding), the holonomic horizontal helix at dt 0.1 RMSE 0.045 -> 0.029. Recomputed every
  /// iteration instead (lag 0): slower (medians +2..+14 us) and the differential-drive
  /// horizontal helix at dt 0.1 on a branch with a steady jerk of 288 rad/s^3.
  /// Used for SQP steps only: in penalty_direction()'s analytic Hessian too, it took the start
  /// transients elsewhere (the holonomic horizontal helix at dt 0.1 no longer exact from the
  /// start, RMSE 0 -> 0.045; the holonomic sine at dt 0.1 to the 200-iteration cap).
  void add_margin_hessian(const VecN& u, const GaussNewtonFactor& gn, MatN& H) {
    if (gn.size() == 0) return;
    if (margin_H_.size() == 0 || (u - margin_u_).lpNorm<Eigen::Infinity>() > kMarginHessianLag) {
      margin_H_ = p_.singularity.hessian(*p_.model, u);
      margin_u_ = u;
    }
    H += margin_H_;
  }
  MatN margin_H_;  // the margin's Hessian at margin_u_ (empty until the hinge is first active)
  VecN margin_u_;

  /// Equality-constrained QP step  min 1/2 d^T H d + g^T d  s.t.  c + Jc d = 0  with a primal
  /// active set on the box. Returns false when the linearised constraint cannot be met with the
  /// free variables (rank-deficient system).
  bool sqp_direction(const VecN& u, const VecN& g, const MatN& H, VecN& d, lie::Vec6& y) {
    const auto solve = [this](const lie::Mat6& M, const lie::Vec6& b, lie::Vec6& y_out) {
      ldlt_.compute(M);
      if (ldlt_.info() != Eigen::Success || ldlt_.isNegative() ||
          ldlt_.vectorD().minCoeff() <= 1e-12 * std::max(1.0, ldlt_.vectorD().maxCoeff()))
        return false;
      y_out = ldlt_.solve(b);
      return true;
    };
    return active_set_direction(u, g, H, d, y, solve, [](const lie::Vec6&) { return false; });
  }

  /// Projected Newton step on f + ||c|| (c != 0). Its Hessian is H_f (diag(hf) + gn gn^T) + Jc^T (I - c^ c^T) Jc /
  /// ||c|| + sum_i c^_i d2c_i; the last term is add_constraint_curvature()'s, which is exact only
  /// near e = 0 (it leaves out the derivative of Jr^-1(e)).
  /// Far from it, in a start transient with a pose error of 0.2-1 m, that model made the
  /// iteration converge linearly (up to the 200-iteration cap on the paper runs), while Newton
  /// with the exact Hessian converges in 17-25 iterations. With `exact`, the constraint
  /// curvature is add_exact_constraint_curvature()'s (exact at any e: the derivative of Jr^-1(a)
  /// by differences of that 6x6 matrix in a, the rest in closed form), and the margin's is its
  /// own (SingularityMargin::hessian). Until 2026-12-24 it was the forward difference of the
  /// analytic gradient of phi (n more Jacobian evaluations; Nocedal & Wright §8.1): the same
  /// iterations and RMSE (5 digits) on the twelve paper runs, each exact Hessian ~2x cheaper
  /// (the holonomic vertical helix at dt 0.2, its three start-transient steps: 49 -> 40.5 us each;
  /// its p99 / median 10.1 -> 8.7), random robots p90 32 -> 25 us, p99 125-134 -> 108-110 us,
  /// converged after 1 s 88.79 -> 88.89 % (step_stats paper --repeat 3, step_stats random, the
  /// two binaries alternated twice). It is used in the local regime (penalty_local_), or after
  /// kAnalyticPenaltyIterations consecutive penalty iterations. Switched on from the
  /// first iteration, it lands the holonomic vertical helix at dt 0.2 on a different arm
  /// configuration whose steady joint jerk is 5.45 rad/s^3 (limit 5): far from the best-effort
  /// point the analytic model leads, near it the exact one converges. With the switch after a
  /// whole penalty step (and the base's trust region in its own units, run()), on the twelve
  /// paper runs (step_stats paper --repeat 3, both binaries in one session): the slowest step
  /// 110-443 us -> 84-220 us, at most 30 iterations (45), p99 above 100 us on 2 runs (4: the
  /// holonomic vertical helix and sine at dt 0.2, 250 -> 141 and 207 -> 107 us; NH sine 0.2 228
  /// -> 98, H sine 0.1 139 -> 85), the same RMSE to 5 digits and steady errors (<= 1.2e-9), the
  /// same steady jerks but on the differential-drive horizontal helix at dt 0.2 (its transient
  /// ends on another arm configuration: 1.62 -> 2.57 rad/s^3, limit 5); on the
  /// random robots (step_stats random, the binaries alternated twice) p90 37 -> 50 us (the
  /// tighter local stationarity test: ~2 more iterations a best-effort step), p99 229 -> 175 us,
  /// max 574-591 -> 429 us, steps above 16 iterations 302 -> 33, converged after 1 s 89.10 ->
  /// 88.56 % (seed sets 2000 and 3000: 86.95 -> 86.69 %, 92.81 -> 92.88 %; the differences all
  /// in differential-drive cases, which take other branches). That Hessian is made positive
  /// definite on the free variables only, by the least shift
  /// (projected_newton_direction): a shift of the whole H by the 4x-growing tau of
  /// make_positive_definite left it converging linearly (65 steps at the cap on the random
  /// robots).
  void penalty_direction(const VecN& u, const VecN& g0, const VecN& hf, const GaussNewtonFactor& gn, double cn, VecN& d,
                         bool exact) {
    const lie::Vec6 chat = c_ / cn;
    VecN g = g0;
    g.noalias() += Jc_.transpose() * chat;
    const Mat6N P = (lie::Mat6::Identity() - chat * chat.transpose()) * Jc_;
    MatN H(n_, n_);
    H.noalias() = (Jc_.transpose() * P) / cn;
    H.diagonal() += hf;
    if (exact) {
      if (gn.size() > 0) H += p_.singularity.hessian(*p_.model, u);
      add_exact_constraint_curvature(u, chat, H);
    } else {
      if (gn.size() > 0) H.noalias() += gn * gn.transpose();  // (add_margin_hessian: see there)
      add_constraint_curvature(u, chat, H);
    }
    if (!exact) make_positive_definite(H, p_.hdiag);
    projected_newton_direction(u, g, H, d, /*shift_free=*/exact);
  }
};

}  // namespace

SolveOutcome solve_newton(const StepProblem& p, const VecN& u0, const lie::Vec6& z0) {
  return Solver(p, z0).run(u0);
}

}  // namespace slithers::optim::detail
