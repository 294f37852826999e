// The lookahead solver (horizon_solver.hpp): min over U = (u_0, ..., u_{M-1}) of
//
//   Phi(U) = sum_i  f_i(u_i, u_{i-1}, u_{i-2}, u_{i-3}) + ||c_i|| + mu/2 ||c_i||^2,   c_i = W e_i(u_i, base_{i-1}),
//   u_i in box_i(u_{i-1}, u_{i-2})   (the greedy step's box, chained through the stages).
//
// Method.
//  * Exact penalty: an augmented Lagrangian of each stage's ||c_i|| (the proximal method of
//    multipliers for a norm; Rockafellar 1976): with y_i in the unit ball,
//      ||c|| ~ Huber_rho(c + y/rho) = rho/2 ||z||^2 if ||z|| <= 1/rho, ||z|| - 1/(2 rho) else,
//    whose gradient in c is proj_ball(y + rho c); the update y <- proj_ball(y + rho c) converges
//    to the exact penalty's minimiser: where a goal is reachable y stays inside the ball and c -> 0
//    (the regime where the greedy step is exact), where it is not y -> c/||c|| and the stage keeps
//    its best trade-off. The inner problems are smooth (C1), so one Newton method serves both
//    regimes and no stage has to choose between an SQP and a penalty branch.
//  * SQP first where every stage is within reach (sqp()): where every warm multiplier is inside
//    the unit ball, the exact penalty's optimum is most likely the one with every c_i = 0, i.e.
//    the equality-constrained problem's (its stationarity with ||y_i|| <= 1 is the penalty's
//    subgradient condition). Newton steps on the Lagrangian f + y^T c + mu/2 |c|^2, with each
//    stage's linearised pose constraint eliminated in the recursion's free block by a Schur
//    complement (add_pose_constraint, which also gives the step's multipliers), converge
//    quadratically from the shifted plan: 1-3 iterations a steady step where the multiplier
//    method takes 4-9. A solve whose multipliers leave the ball, whose step is cut to the trust
//    radius (the goals far from the warm start), that finds no descent, or in which a stage's
//    free inputs cannot meet its constraint (fewer than 6, or rank < 6 at a singularity or with
//    too many held) goes back to its warm start and the multiplier method. The line search's
//    merit is the augmented Lagrangian f + ybar^T c + mu/2 |c|^2 at the step's multipliers ybar,
//    not Phi: near the solution Phi's nonsmooth ||c|| rejects the full step, whose second-order
//    rise of ||c|| outweighs f's fall (the Maratos effect; the sprint path's steady steps were
//    cut 8x and took 8 iterations, now 2). The second-order terms (add_curvature) take y alone
//    and are tried every iteration (Newton's quadratic phase needs them; the stage Hessians'
//    mu C^T C makes a free block positive definite where the Lagrangian's Hessian is on the
//    constraint's null space). Measured (step_stats lookahead --repeat 3, N = 10, the multiplier
//    method alone against SQP first, both binaries in one session): median step time ratio to
//    greedy over the runs 38.4 -> 16.4 (8.4-30.0 per paper run: the horizontal helices and the
//    sines at dt 0.2 take 2-4 iterations, the others 1), the paper runs' RMSE to 5 digits the
//    same, steady errors <= 4.4e-10 m, the jump path's RMSE ratio to greedy 0.486 -> 0.470
//    (differential drive) and 0.598 -> 0.496 (holonomic), the sprint's 0.083 / 0.014 unchanged,
//    their slowest steps 14.0 -> 4.7 ms and 7.2 -> 5.7 ms; on the random robots at N = 10
//    (step_stats random --lookahead 10) 91.32 % of the steps after 1 s converged (91.48 %),
//    median step 355 -> 254 us, p99 5.2 -> 4.5 ms, steps at max_iterations 20 -> 11. At N = 3
//    and 5 the median ratio is 6.6 and 11.1 (11.5 and 18.3 before). A later SQP iteration ends
//    the solve once two full Newton steps on the same held sets show quadratic convergence and
//    predict a next step below plan_tolerance (kSqpContraction): on the horizontal helices a
//    steady step's steps run ~1.8e-3, 2.7e-5, 6e-9, and the third only confirmed the second.
//    Measured (the same A/B, 2026-12-25, with kMaxFlatUpdates): median ratio 17.1-17.4 -> 15.0-15.3
//    (8.6-23.2 per paper run), 6.8 -> 4.7 at N = 3, 11.3 -> 7.9 at N = 5; paper RMSE to 5 digits
//    the same, the differential-drive jump's RMSE ratio 0.470 -> 0.441; random robots at N = 10
//    91.32 -> 91.12 % converged after 1 s, median step 260 -> 185 us, steps at max_iterations
//    11 -> 8. Tried and left: a larger
//    augmentation (rho C^T C with rho = 10, 100 in place of mu = 1; the QP's solution is the
//    same, but more iterations: median ratio 24.1, 30.2); the exact Phi with an SQP slope (the
//    Maratos rejections above); after a failed SQP solve, the multiplier method from the SQP's
//    iterate instead of the warm start (no faster; the differential-drive jump's largest error
//    0.478 -> 0.510); a new stage's warm start from its own one-stage solve (median ratio 96: the stage's
//    goal alone pulls it away from where the horizon puts it).
//  * Chained bounds: projection on the stage variables. project() clamps u_0 into its box, then
//    u_1 into the box its (clamped) history gives, and so on, so every iterate satisfies every
//    stage's position, velocity and acceleration bounds exactly (the greedy step's box, its
//    relaxation of a history outside the bounds included): stage 0, the step that is applied, is
//    never outside its box, and no penalty parameter trades feasibility for conditioning. A
//    variable held at a side of its box (Bertsekas' projected Newton: at the side with the
//    gradient pushing outward) is pinned to that side, which is an affine function of the same
//    variable at the two stages before (StepBox's derivatives): in the Newton system it becomes
//    state feedback du_i(j) = G x_i, so the pinned step follows the moving bound.
//  * Newton system: the stage terms' Gauss-Newton Hessians plus the Lagrangian's second-order
//    terms by Baker-Campbell-Hausdorff (add_curvature: within a stage's pose chain as in the greedy
//    solver, and through the base integration; dropped for an iteration where they make a stage's
//    reduced Hessian indefinite), solved by a Riccati recursion over the
//    stages with state x_i = [xi_{i-1}; du_{i-1}; du_{i-2} (; du_{i-3} of the joints, with jerk:
//    only a joint's jerk reads u_{i-3})]: xi the base pose perturbation (right, body; planar,
//    its 3 se(2) components, none with a fixed base: Horizon::kXi0), so nx = 3 + 3 n - nb = 27 on
//    the holonomic robot with jerk (it was 6 + 3 n = 33); only the blocks some term reads
//    (Horizon::history_blocks): without jerk and joint acceleration limits, as on the paper's
//    robots, 3 + n = 12 (it was 3 + 2 n = 21: median step time ratio to greedy over the runs
//    51 -> 41, step_stats lookahead, the two binaries alternated twice), propagated by
//    xi_i = Ad(Exp(-V_i h_i)) xi_{i-1} + Jr(V_i h_i) h_i S du_i^base ([SOLA] Eq. (179)), the others the history the motion, jerk and acceleration
//    terms need. Cost O(M (nx^2 n + n^3)); a dense Newton over M n variables would be O(M^3 n^3).
//    The step is globalised by an Armijo search along the projection arc of the augmented merit,
//    with the greedy solver's per-variable trust radius.
//
// Why these choices.
//  * Chained bounds by projection, not by a penalty or an augmented Lagrangian on the coupled
//    rows: such a term converges to feasibility only as fast as its weight dominates the other
//    curvature along the bound, here the pose term's rho W^2 |J|^2 ~ 6e5, so exact feasibility
//    would need a weight ~1e8 and Newton systems conditioned ~1e10, or else a plan that violates
//    its bounds by ~1e-5 rad; the projection costs one clamp per stage, keeps the applied step
//    exactly in the greedy step's box, and each held bound is one pinned input in the recursion.
//  * Exact penalty by a multiplier method as the general solver, SQP only as a first try: in a
//    Riccati recursion a stage-wise equality constraint must be eliminated stage by stage (its rank
//    in the free inputs changes with the held set and is lost at a singularity), and each stage
//    would switch to a penalty branch where its goal is out of reach, with no common merit. The
//    multiplier method's price is linear convergence in the multipliers and in the directions the
//    Gauss-Newton model gets wrong (the base velocities' own O(h^2) second-order terms are left
//    out), which is what SQP first buys back where every stage is within reach.
//  * One Newton step per multiplier update, not an inner solve to 1e-11 per update: the update
//    y <- proj_ball(y + rho c) after every step is the proximal method of multipliers with an
//    inexact (one-step) inner solve; its fixed points are the same (a step below kInnerStep and
//    multipliers that no longer move), and no Newton step is spent polishing a primal point for
//    multipliers that are about to change. The stages after the first stop at
//    HorizonProblem::plan_tolerance (they are the next step's warm start), stage 0 at `tolerance`.
//    The multipliers are updated with c linearised along the step (run()), and a step whose
//    stage-0 part is below plan_tolerance ends the iteration once the multipliers have settled.
//    Measured (step_stats lookahead --repeat 3, N = 10, median Newton iterations per step): 5-18
//    on the paper paths, 7-9 on the jump path, against 2-4 for the greedy step (the nested
//    scheme, one inner solve per update: 14-24, and 70 on the differential-drive sine at the
//    UR5e's wrist singularity, now 7). Tried and left: rho = 1e4 (more iterations on every
//    path), rho = 3e2 (-10 % on most paths, worse on the wrist-singular sine and the jump path),
//    a per-stage fallback to Gauss-Newton where the second-order terms make one stage
//    indefinite (no fewer iterations; in a steady step the first ~7 iterations are Gauss-Newton
//    for that reason, and converge linearly, the rest with the second-order terms quadratically),
//    a cap of 30 or 60 iterations (p99 down to 2-3 ms, but the start transients' RMSE up to
//    1.2x). The remaining cost is also the Riccati recursion's state (6 + 3 n = 33 for the
//    holonomic robot with jerk, now 27): ~70-80 us per Newton step at N = 10, seven times a whole
//    greedy step (before the state was cut to 27: ~10 % less per step). Profile (manual timers,
//    step_stats lookahead, N = 10, before that): backward() 62 % of the solver's time (11 % of it
//    in passes that failed), linearize() 17 %, the line search 15 %, gradient() 4 %, forward() 2 %.
//    Since the planner's second warm start (planner.cpp, the shifted plan plus the last solve's
//    own correction): median 4-9 iterations per steady step, ~55-60 us each (step_stats lookahead,
//    N = 10: median step time 50-52x greedy's, largest 70x). Where a steady step's iterations go
//    now: 2-4 Gauss-Newton iterations, as the pass with the second-order terms fails (after a
//    multiplier update that moved a later stage's y by ~0.1-0.5, or at a stage in the norm's
//    linear region, where the costate's bracket term has |gc| = 1), converging linearly (step
//    length ~0.75x per iteration), then 2-3 quadratic ones; stage 0's pose error is below
//    `tolerance` after ~5, the rest bring its step below plan_tolerance. Tried and left there:
//    a second-order correction of the full step with the same factorisations (one vector pass
//    each way; tried always or only where the full step fails Armijo): more time, no fewer
//    iterations, and steady errors up by orders of magnitude on the horizontal helices; a
//    shift of the Hessian with the second-order terms before dropping them (1/16 .. 1, 10 x the
//    input Hessian's diagonal): no fewer iterations, slower; a per-stage fallback (continue the
//    failed pass without the terms from the failing stage down): -3 % time, but the H lim jump
//    RMSE ratio 0.475 -> 0.522 and NH horizontal helix dt 0.2 0.017 -> 0.046. Profile (perf,
//    the same benchmark): backward() 52 % (SYRK, TRSM of the free block's solve and the cost-to-
//    go update the most of it), the merit's rollouts 23 % (start transients' line searches
//    included), linearize() 15 %. (Since, 2026-12-24: in steady steps, callgrind, backward()
//    52 % of the instructions, a third of it in Eigen's blocked TRSM and SYRK packing for the
//    nf x nx free block; the substitutions and the rank update as column loops over V^T: median
//    step time ratio to greedy over the runs 42.0-43.4 -> 38.3-38.6, every paper run 10-14 %
//    faster with the same RMSE and steady errors, the limit paths' RMSE ratios within +-0.004
//    (round-off moves their near-cap solves), random robots at N = 10 91.58 -> 91.67 %
//    converged after 1 s, step_stats lookahead, the two binaries alternated twice.) The start
//    transients (p99: the first steps run to
//    max_iterations) crawl: stage 0's Newton step is 3-17 rad (the pose term in the norm's linear
//    region, |c| ~ 18), scaled to the trust radius and then cut ~16x by the line search, so the
//    merit falls ~0.5 % in 200 iterations. Tried and left: Levenberg-Marquardt in place of that
//    scaling (the step recomputed with a shift of the input Hessians from |g| / radius, x4 per
//    try, up to 4-8 tries): p99 on the differential-drive paper paths 4.5 -> 1.5-2 ms, none on
//    the holonomic ones, and jump / sprint RMSE ratios 0.47 -> 0.52-0.59 / 0.07 -> 0.32-0.41.
//    Since the pose chain's second-order terms are kept in the linear region too (add_curvature),
//    a start-transient solve on the paper paths still runs to max_iterations (holonomic vertical
//    helix at dt 0.1, N = 10: its first four steps; the differential-drive sine at N = 4: its
//    first two): the pass with the second-order terms is indefinite, and the Gauss-Newton step
//    (the norm's majoriser) is cut ~128x by the line search. Tried and left (2026-12-24,
//    step_stats lookahead): in iterations where a stage is in the linear region, a Levenberg-
//    Marquardt shift of the indefinite Hessian instead of Gauss-Newton (from 1e-2, x4 per failed
//    factorisation or line search, /4 after a full step): the paper transients' slowest step
//    13-17 -> 9-10 ms, but median iterations on the jump path 5 -> 16-19 (the lookahead stages
//    that see the jump are in the linear region at every step) and sprint RMSE ratios 0.08 ->
//    0.17; the same with that stage's second-order terms by forward differences of C^T g (exact
//    at a large error, where the BCH terms leave out d Jr^-1(e) and the base's own exponential):
//    step 0 of the holonomic helix 200 -> 17-28 iterations, the jump path again 14-15; eigenvalue
//    magnitudes for an indefinite free block (saddle-free Newton): the holonomic jump's RMSE ratio
//    0.50 -> 4.1, its median iterations 5 -> 200; a penalty radius doubling to 3.2 after whole clipped
//    steps: the 1.5 m jump in 13-19 iterations (39-48), no change on the planner's transients; the
//    new second-to-last stage warm-started with the previous plan's second-to-last multiplier
//    (the last one's now jumps by ~0.9 at the first update): the same iterations. In a steady
//    step at the wrist singularity (the holonomic sine at dt 0.1, N = 10: 8 steps at the
//    200-iteration cap, rotation error 2-6e-9 against the 1e-9 tolerance) stage 0's multiplier
//    converges linearly (each update moves it by rho |c| ~ 2e-4); raising stage 0's rho x10
//    whenever the inner step is converged and |c_0| fell by less than 4x fixes those 8, but on
//    the random robots at N = 10 90.96 % converge (91.38 %), and the jump's RMSE ratio rises
//    0.44 -> 0.48: left.
//    Found 2026-12-24, taken 2026-12-25 (random robots, N = 10): the hold pass below tested a
//    free variable's step against 0, but a rate-bound side moves with the stages before, so a
//    variable at a side that rose faster than its step was still pushed by the projection; the
//    step is now tested against the side's own motion, with an epsilon-active set (kActiveSet,
//    with its figures). Left then because the solves those stalls used to end early ran on to
//    the 200-iteration cap on the jump and sprint paths; kMaxFlatUpdates (stage 0 within reach,
//    neither moving nor converging) ends them now. Still slow: a stage far out of reach converges
//    linearly (its line search at 0.5 every iteration), and stage 0, at its goal, moves on in its
//    null space until its step is below plan_tolerance (the holonomic jump's step 53: 184
//    iterations, 21 ms). The way on: a faster method for stages in the linear region.
//    Tried and left (2026-12-25): SQP for the start transients too, the stages whose warm
//    multiplier is on the sphere on the exact penalty's smooth branch ||c|| (its Gauss-Newton
//    Hessian (I - c^ c^T) / |c| + mu, or the majoriser I / |c| + mu) and the others as
//    constraints, falling back where such a stage comes within 1e-3 of its goal: the paper
//    runs' transient steps the same 10-15 ms (step_stats lookahead). Their Newton steps are
//    1-25 rad long (the second-order pass indefinite, Gauss-Newton) and the line search takes
//    0.4-5 % of them, so SQP gives up at the trust radius after one iteration, or, allowed
//    past it, runs its 20-30 iterations without converging. Those transient steps (the
//    holonomic vertical helix's steps 0-2: stage 0 0.5-1 m out of reach, |c_0| the same to 4
//    digits for 200 iterations while the step, 2-6 rad, is cut to 1-2 % and points back the
//    next iteration) would end at a stop for a flat |c_0| with stage 0 out of reach (within
//    1e-3 over 10 updates): paper runs' slowest steps 11-16 -> 1.2-10.8 ms, p99 at most 1 ms in
//    7 of the 12 runs (6), but RMSE ratios to greedy 0.918 -> 0.923, 0.893 -> 0.896, 0.961 ->
//    0.973 (holonomic vertical helix and sine at dt 0.1, sine at 0.2) and the random robots at
//    N = 10 95.75 -> 95.22 % converged; at 1e-4, 95.21 %: left.
//    Found and left (2026-12-24, step_stats lookahead, N = 10): in a steady step the new last
//    stage starts in the norm's linear region (its extrapolated warm start ~1e-4 m off, |c| ~
//    3e-3 > 1/rho), where the majoriser's curvature 1/|z| < rho lets its first step stop at |c|
//    ~ 1e-4; the update y + rho c then moves its multiplier 0.06 -> 0.19 and the next step back
//    (the iteration's 'dy ~ 0.1-0.8'), and the second-order pass fails twice after it. Updating
//    each stage's multiplier with its own model's gradient, hc z (rho z inside, z / |z_k| in the
//    linear region: the step's QP multiplier, which there is 0.062 against the final 0.064):
//    steady steps 8 -> 5, 6 -> 4 iterations on the differential-drive sine, median step time
//    ratio to greedy over the runs 44.8 -> 41.2; but the random robots at N = 10 90.5 % converged
//    after 1 s (91.6 %; the differential-drive cases 85.2 -> 82.6 %), and with the update only
//    where the step ends inside the quadratic region, or only for multipliers below 0.5, or with
//    the stop test on the old update's size, 90.3-90.8 %. A least-squares estimate of that
//    stage's multiplier at its warm start (stationarity in u over its free variables) is 0.066
//    there: no better than the warm start's 0.064.

#include "horizon_solver.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

#include "sqp_common.hpp"

namespace slithers::optim::detail {

namespace {

/// [lo, hi] intersected with [a, b] (a bound of kind k), as planner.cpp's box always did; if they
/// do not meet, the point of [lo, hi] nearest [a, b]. d*: each side's derivatives in u1, u2.
void intersect(double& lo, double& hi, double& dlo1, double& dlo2, double& dhi1, double& dhi2, LimitKind& klo,
               LimitKind& khi, double a, double b, double da1, double db1, LimitKind k) {
  const double nlo = std::max(lo, a), nhi = std::min(hi, b);
  if (nlo <= nhi) {
    if (a > lo) {
      klo = k;
      dlo1 = da1;
      dlo2 = 0.0;
    }
    if (b < hi) {
      khi = k;
      dhi1 = db1;
      dhi2 = 0.0;
    }
    lo = nlo;
    hi = nhi;
  } else if (a > hi) {
    lo = hi;
    klo = khi;
    dlo1 = dhi1;
    dlo2 = dhi2;
  } else {
    hi = lo;
    khi = klo;
    dhi1 = dlo1;
    dhi2 = dlo2;
  }
}

/// How far a joint at distance d from a position limit may move towards it this step (duration h)
/// and still stop before it at deceleration a: the largest x with d - x >= v^2 / (2 a), v = x / h,
/// i.e. x = a h^2 (sqrt(1 + 2 d / (a h^2)) - 1) (0 at or beyond the limit); dx: its derivative in d.
/// The continuous stopping distance v^2 / (2 a) bounds the discrete one (velocity falling by a h
/// per step) from above, so from any state that meets it the full-deceleration step meets it
/// again: the box never has to leave the position interval for the acceleration bound.
void braking_reach(double d, double a, double h, double& x, double& dx) {
  if (!std::isfinite(d)) {
    x = model::kInf;
    dx = 0.0;
    return;
  }
  const double ah2 = a * h * h;
  if (!(d > 0.0) || !(ah2 > 0.0)) {  // at or beyond the limit, or (underflow) no deceleration at all
    x = 0.0;
    dx = 0.0;
    return;
  }
  const double r = std::sqrt(1.0 + 2.0 * d / ah2);
  x = ah2 * (r - 1.0);
  dx = 1.0 / r;
}

}  // namespace

void step_box(const model::RobotModel& m, const VecN& u1v, const VecN& u2v, double h, double hp, StepBox& box) {
  const int n = m.num_variables(), nb = m.num_base();
  box.lower.resize(n);
  box.upper.resize(n);
  box.dlower1.resize(n);
  box.dlower2.resize(n);
  box.dupper1.resize(n);
  box.dupper2.resize(n);
  for (int i = 0; i < n; ++i) {
    const auto& v = m.variables[static_cast<std::size_t>(i)];
    const double u1 = u1v(i);
    double lo = -model::kInf, hi = model::kInf, dl1 = 0.0, dl2 = 0.0, dh1 = 0.0, dh2 = 0.0;
    LimitKind& klo = box.lower_kind[static_cast<std::size_t>(i)];
    LimitKind& khi = box.upper_kind[static_cast<std::size_t>(i)];
    klo = khi = LimitKind::kAcceleration;
    if (i < nb) {
      if (std::isfinite(v.max_acceleration)) {
        lo = u1 - v.max_acceleration * h;
        hi = u1 + v.max_acceleration * h;
        dl1 = dh1 = 1.0;
      }
      intersect(lo, hi, dl1, dl2, dh1, dh2, klo, khi, v.velocity.lower, v.velocity.upper, 0.0, 0.0,
                LimitKind::kVelocity);
    } else {
      const double qd1 = (u1 - u2v(i)) / hp;  // last joint velocity
      if (std::isfinite(v.max_acceleration)) {
        lo = u1 + h * (qd1 - v.max_acceleration * h);
        hi = u1 + h * (qd1 + v.max_acceleration * h);
        dl1 = dh1 = 1.0 + h / hp;
        dl2 = dh2 = -h / hp;
      }
      intersect(lo, hi, dl1, dl2, dh1, dh2, klo, khi, u1 + h * v.velocity.lower, u1 + h * v.velocity.upper, 1.0,
                1.0, LimitKind::kVelocity);
      if (std::isfinite(v.max_acceleration)) {
        // Braking: the joint must still be able to stop inside its position interval at its
        // acceleration bound (a side of kind acceleration: the bound leaves no more room).
        double blo = 0.0, bhi = 0.0, dblo = 0.0, dbhi = 0.0;
        braking_reach(v.position.upper - u1, v.max_acceleration, h, bhi, dbhi);
        braking_reach(u1 - v.position.lower, v.max_acceleration, h, blo, dblo);
        intersect(lo, hi, dl1, dl2, dh1, dh2, klo, khi, u1 - blo, u1 + bhi, 1.0 - dblo, 1.0 - dbhi,
                  LimitKind::kAcceleration);
      }
      intersect(lo, hi, dl1, dl2, dh1, dh2, klo, khi, v.position.lower, v.position.upper, 0.0, 0.0,
                LimitKind::kPosition);
    }
    box.lower(i) = lo;
    box.upper(i) = hi;
    box.dlower1(i) = dl1;
    box.dlower2(i) = dl2;
    box.dupper1(i) = dh1;
    box.dupper2(i) = dh2;
  }
}

namespace {

using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;

/// rho of the augmented Lagrangian of ||c|| (c = W e, so 1/rho = 1e-3 is 40 um at lambda_e = 25):
/// large enough that one multiplier update shrinks a reachable stage's error by ~1e-6 (the pose
/// term's curvature rho W^2 |J|^2 ~ 6e5 against f's ~0.1), small enough that the Newton systems
/// stay well conditioned (~1e7).
constexpr double kRho = 1e3;
/// Inner Newton iteration is converged when its step is below this (relative to |U|).
constexpr double kInnerStep = 1e-11;
/// Newton steps per iteration at most, each holding the free variables the last one pushed out.
constexpr int kMaxHoldPasses = 4;
/// Inner iterations in a row that find no descent end the solve: the iterate no longer moves, only
/// the multipliers, and each such iteration costs a linearisation, a recursion and a failed line
/// search (kMaxBacktracks rollouts). Measured (step_stats lookahead, N = 10): at the jump and
/// sprint paths' transients up to 200 iterations in a row ended so, stage 0 already converged
/// (slowest step 36-39 ms); with 3: 4-11 ms, RMSE ratios to greedy within 0.007 of before.
constexpr int kMaxStalls = 3;
/// Multiplier updates in a row that reverse stage 0's (the last update's change and this one's
/// point apart) end the solve if stage 0 is not at its tolerance and |c_0| has not halved since
/// they began: the proximal multiplier iteration is then in a two-cycle that makes no progress,
/// stage 0 (reachable, no bound held) swinging across its goal with |c_0| ~ 1e-3 ~ 1/rho while
/// its multiplier flips by ~0.9 and back, the Huber term in its quadratic region one iteration
/// and in its linear one the next. Found on the jump path (tests/core/lookahead_test.cpp,
/// differential drive, step 81, near the path's end) once round-off in the Riccati pass
/// changed: 200 iterations at |c_0| = 8-10e-4. Measured (step_stats lookahead, N = 10; the 60
/// random robots at N = 10, rk harness): at 16, no step at the cap there, the paper runs the
/// same but for two start transients (holonomic vertical helix dt 0.1 RMSE 0.09616 -> 0.09617,
/// holonomic sine dt 0.1 0.06890 -> 0.06906, both still below greedy's), random robots
/// converged after 1 s 91.67 -> 91.63 %. Without the tolerance test a steady step of the
/// holonomic horizontal helix at dt 0.2 stopped at 8.8e-10 (4e-13); at 8, 89.7 %; counting only
/// reversals that do not shrink by half, 89.3 % (at 4) and 90.8 % (at 8), or only changes above
/// plan_scale, that step still at the cap, as at 32: two-cycles that end by themselves are
/// common in the random robots' differential-drive transients, and that one is irregular.
constexpr int kMaxMultiplierReversals = 16;
/// Multiplier updates in a row that neither move stage 0 (its step below plan_tolerance) nor halve
/// |c_0|, stage 0 short of its tolerance with its multiplier inside the unit ball, end the solve.
/// Within reach, an update shrinks stage 0's error once the Newton steps follow it; where stage 0
/// stays put instead, the steps are stuck in later stages and its multiplier creeps by rho |c_0|
/// an update. Found on the differential-drive jump path (step 69) once the quadratic stop
/// (kSqpContraction) changed the plans before it: |c_0| = 2.2e-6 (7e-8 m) for 200 iterations,
/// its multiplier +2e-3 each, while stages 8-9 alternated a rejected 0.19 step and a 6e-4 one,
/// their multipliers swinging by ~0.9 (25 ms, max_iterations). With this: best effort at 6e-8 m in 11
/// iterations (1.3 ms). Since the hold pass's fix (kActiveSet) that step converges in 3, and
/// without this stop the holonomic jump's step 62 runs to max_iterations
/// (Lookahead.TenStepsCutTheErrorAtJumps). Without the test that stage 0 does not move, a cold start's first
/// step (the horizontal helix's: |c_0| ~ 1e-4 for 10 updates while its steps are ~2e-2) stopped
/// at 4e-6 m.
constexpr int kMaxFlatUpdates = 10;
/// The epsilon-active set of the projected Newton step (Bertsekas 1982), relative to 1 + |u|: a
/// variable this close to a side of its box, with the gradient (or, in the hold pass, its step
/// against the side's own motion) pushing out, is held at that side. At 1e-12 (an exact active
/// set), with the hold pass testing the step against 0 rather than the side's motion, a
/// variable at a rate-bound side that rose faster than its step was still cut by the
/// projection, at first order: the merit rose along a descent direction and the solve stopped
/// after kMaxStalls, stage 0 up to 5e-5 from a reachable goal (264 steps of the random robots
/// after 1 s ended best effort with no bound active at stage 0). Measured (2026-12-25, N = 10):
/// random robots (step_stats random --lookahead 10) converged after 1 s 91.12 -> 93.79 % with
/// the side's motion, 95.75 % with 1e-5 as well, steps at max_iterations 8 -> 6; step_stats
/// lookahead: the paper runs the same, the jump's RMSE ratio to greedy 0.441 -> 0.417
/// (differential drive; largest error 0.478 -> 0.389 m) and 0.496 -> 0.463 (holonomic), the
/// sprint's 0.083 -> 0.071 and 0.014 -> 0.006. The cost: the solves those false stalls ended
/// early now run on where a stage far out of reach converges linearly (line search at 0.5
/// every iteration, stage 0 at its goal and moving in its null space), so the limit paths'
/// slowest steps are 7-21 ms (4.1-5.8 ms before).
constexpr double kActiveSet = 1e-5;
/// SQP iterations (sqp()) before the augmented Lagrangian iteration takes over. Measured
/// (step_stats lookahead, N = 10): converged SQP solves take 1-3 iterations on the paper runs'
/// steady steps, up to 6 in their transients.
constexpr int kSqpIterations = 8;
/// An SQP solve's first step from its warm start (the shifted plan) ends it, once every stage is
/// at its tolerance, if it was taken whole and its stage-0 part is at most this long (rad, m,
/// rad/s, m/s); later steps must be below plan_tolerance, as in the multiplier method. From a
/// converged plan Newton's quadratic convergence leaves the next step ~1e-6 (the paper runs'
/// steady steps: stage-0 steps of 3.4e-5 followed by 4e-7, 3.3e-6 by 1.5e-8), and the greedy step
/// ends as soon as its pose is at the tolerance (sqp_common.hpp finished_at). With plan_tolerance
/// here too, the second iteration that confirms it nearly doubles the step time (step_stats
/// lookahead --repeat 3, N = 10, both binaries in one session: median ratio to greedy 25.3 ->
/// 16.4), with the same RMSE to 5 digits and steady errors <= 4.4e-10 m (<= 1.4e-13). At every
/// iteration instead of the first only: 15.1, but from a cold start the plan then stops up to
/// 4e-5 rad from the optimum (tests/core/lookahead_test.cpp, the dense reference and the
/// one-stage horizon against the greedy step, 1e-5); at every iteration of the solves warm-started
/// from a converged plan only (an `alternative` given): 14.6 against 16.7, but the
/// differential-drive jump path's step 69 then ran the multiplier method to max_iterations
/// (25 ms; Lookahead.TenStepsCutTheErrorAtJumps) and the differential-drive sine's start
/// transient took a step of 8.4 ms (p99 1.3 ms before).
constexpr double kSqpStopStep = 1e-4;
/// sqp()'s quadratic stop: a full Newton step (second-order terms in, the held sets of the step
/// before) at most this fraction of the full Newton step before it counts as quadratic
/// convergence, len_k ~ C len_{k-1}^2, and ends the solve, every stage at its tolerance, where
/// the next step it predicts, C len_k^2 = len_k^3 / len_{k-1}^2, is below plan_tolerance. A
/// linearly converging iteration (a Gauss-Newton step, a held set that changed) is never taken
/// for quadratic: its rate r <= 0.1 would predict r^2 len_k where r len_k comes. Measured: see the
/// notes at the top (SQP first).
constexpr double kSqpContraction = 0.1;

class Horizon {
 public:
  explicit Horizon(const HorizonProblem& p)
      : p_(p),
        m_(*p.model),
        n_(p.n()),
        nb_(m_.num_base()),
        nxi_(nb_ > 0 ? 3 : 0),
        M_(p.horizon()),
        nh_(history_blocks(p)),
        nx_(nxi_ + std::min(nh_, 2) * n_ + (nh_ == 3 ? n_ - nb_ : 0)),
        nz_(nx_ + n_),
        plan_step_(std::max(p.plan_tolerance, p.tolerance)),
        st_(static_cast<std::size_t>(M_)) {}

  /// How many earlier stages the state x_i carries (du_{i-1}, du_{i-2}, du_{i-3} of the joints):
  /// as many as a term reads. The motion term and the velocity bounds read u_{i-1}; only a joint's
  /// acceleration bound (its box, through its last velocity) and the jerk term read u_{i-2}, and
  /// only a joint's jerk u_{i-3}. Without those the state is nxi + n (12 for the holonomic robot,
  /// against nxi + 2 n = 21), and the recursion's cost falls with its square.
  static int history_blocks(const HorizonProblem& p) {
    if (p.lambda_j > 0.0) return 3;
    const model::RobotModel& m = *p.model;
    for (int i = m.num_base(); i < m.num_variables(); ++i)
      if (std::isfinite(m.variables[static_cast<std::size_t>(i)].max_acceleration)) return 2;
    return 1;
  }

  HorizonSolution run(const HorizonSolution& warm, const HorizonSolution* alternative) {
    HorizonSolution out;
    std::vector<VecN> U;
    std::vector<lie::Vec6> Y;
    start_from(warm, U, Y);
    if (alternative != nullptr) {
      // Two warm starts: the one with the lower exact objective Phi (after projection).
      std::vector<VecN> Ua;
      std::vector<lie::Vec6> Ya;
      start_from(*alternative, Ua, Ya);
      if (merit(Ua, nullptr) < merit(U, nullptr)) {
        U.swap(Ua);
        Y.swap(Ya);
      }
      project(U);  // the boxes of the chosen U
    }
    bool done = false;
    // SQP only where every stage's warm multiplier is inside the unit ball: on its sphere the last
    // plan left that stage short of its goal (the exact penalty's optimum with c_i != 0).
    bool reachable = true;
    for (const lie::Vec6& y : Y) reachable = reachable && y.norm() < 1.0 - 1e-9;
    if (p_.sqp && reachable) {
      std::vector<VecN> U0 = U;
      std::vector<lie::Vec6> Y0 = Y;
      done = sqp(U, Y);
      if (!done) {  // the AL iteration from the same warm start
        U.swap(U0);
        Y.swap(Y0);
        project(U);
        curvature_failed_ = false;
      }
    }
    const double cscale = kRho * p_.tolerance * p_.weights.minCoeff();
    const double plan_scale = kRho * plan_step_ * p_.weights.minCoeff();
    const double plan_step = plan_step_;
    // One Newton step per multiplier update (see "Why these choices"): the iteration ends when a
    // Newton step is below kInnerStep (or finds no descent) and the multipliers no longer move.
    int stalls = 0;
    int flat = 0;              // updates in a row with stage 0 within reach, still, |c_0| not halved
    double c0_flat = 0.0;      // |c_0| at the first of them
    while (!done && iterations_ < p_.max_iterations && !failed_) {
      const Inner r = inner(U, Y, kInnerStep);
      if (r == Inner::kFailed) break;
      stalls = r == Inner::kStalled ? stalls + 1 : 0;
      if (stalls >= kMaxStalls) break;
      // Multiplier update y <- proj_ball(y + rho c) and its size (rho |c| while inside the ball).
      // With c linearised along the step taken, c_i + t dc_i (the QP's multiplier, as in SQP),
      // not c at the new U: with rho W = 2.5e4, the O(|step|^2) part of c that the Gauss-Newton
      // model leaves out (1e-5 after a 0.03 rad step) would move y by ~0.5, and every such swing
      // costs the next steps (measured: median iterations 25 -> 21 on the differential-drive
      // helix, 17 -> 11 on the holonomic sine; the same fixed points, as dc -> 0 with the step).
      double dy0 = 0.0, dy = 0.0;
      const auto update = [&](int i, const lie::Vec6& c) {
        auto& y = Y[static_cast<std::size_t>(i)];
        lie::Vec6 yn = y + kRho * c;
        if (yn.norm() > 1.0) yn.normalize();
        if (i == 0) {
          const lie::Vec6 change = yn - y;
          reversals0_ = change.dot(last_change0_) < 0.0 ? reversals0_ + 1 : 0;
          if (reversals0_ <= 1) c0_at_reversal_ = st_[0].c.norm();
          last_change0_ = change;
        }
        (i == 0 ? dy0 : dy) = std::max(i == 0 ? dy0 : dy, (yn - y).norm());
        y = yn;
      };
      for (int i = 0; i < M_; ++i) {
        const Stage& st = st_[static_cast<std::size_t>(i)];
        update(i, st.c + step_taken_ * st.dc);
      }
      // Converged: stage 0 at `tolerance`, the others at plan_tolerance, and a Newton step below
      // kInnerStep; or, with a looser plan_tolerance, a step whose stage-0 part (the step that is
      // applied) is below it: the later stages' remaining steps are the next step's to take, as it
      // re-solves them from this plan anyway (measured, step_stats lookahead --repeat 3, N = 10:
      // median iterations on the sines 12 -> 7, 10 -> 5 (differential drive, dt 0.1, 0.2), 11 -> 8,
      // 11 -> 6 (holonomic), elsewhere -1 to -3; steady error <= 2.1e-10, RMSE to 4 digits the same).
      const bool small = r != Inner::kStepped || (plan_scale > cscale && last_len0_ <= plan_step);
      if (dy0 <= cscale && dy <= plan_scale && small) break;
      if (reversals0_ > kMaxMultiplierReversals && st_[0].c.norm() > std::max(cscale, 0.5 * c0_at_reversal_)) break;
      // Stage 0 within reach (its multiplier inside the ball), not moving, and |c_0| not halving:
      // see kMaxFlatUpdates.
      const double c0 = st_[0].c.norm();
      const bool still = Y[0].norm() < 1.0 && step_taken_ * last_len0_ <= plan_step && !at_goal(0, st_[0].c);
      if (!still || c0 <= 0.5 * c0_flat) flat = 0;
      if (still) {
        if (flat == 0) c0_flat = c0;
        if (++flat >= kMaxFlatUpdates) break;
      }
    }
    lie::Vec6 e0 = lie::Vec6::Zero();
    rollout(U, [&](int i, const lie::Vec6& c) {
      if (i == 0) e0 = c.cwiseQuotient(p_.weights);
    });
    out.iterations = iterations_;
    if (!e0.allFinite() || failed_)
      out.status = StepStatus::kFailed;
    else if (e0.lpNorm<Eigen::Infinity>() <= p_.tolerance)
      out.status = StepStatus::kConverged;
    else if (iterations_ >= p_.max_iterations)
      out.status = StepStatus::kMaxIterations;
    else
      out.status = StepStatus::kBestEffort;
    out.u = std::move(U);
    out.y = std::move(Y);
    return out;
  }

  /// SQP on the problem with every stage at its goal (c_i = 0), from U, Y: Newton steps on the
  /// Lagrangian f + sum y_i^T c_i + mu/2 |c_i|^2 with each stage's linearised constraint
  /// eliminated in the recursion's free block (add_pose_constraint), the multipliers from it, and
  /// an augmented Lagrangian merit in the line search (inner()). true: converged (kSqpStopStep),
  /// every stage at its tolerance and every multiplier in the unit ball, so that the point is
  /// also the exact penalty's optimum (its subgradient condition with ||y_i|| <= 1); false: some
  /// stage cannot meet its goal (fewer than 6 free inputs or a constraint of rank < 6 in them, a
  /// multiplier outside the ball, no descent) or no convergence within kSqpIterations.
  bool sqp(std::vector<VecN>& U, std::vector<lie::Vec6>& Y) {
    sqp_ = true;
    bool ok = false;
    double prev_len = 0.0;        // the last full Newton step's length (0: none)
    for (int it = 0; it < kSqpIterations && iterations_ < p_.max_iterations; ++it) {
      const Inner r = inner(U, Y, kInnerStep);
      // Quadratic convergence seen: two full Newton steps in a row on the same held sets, the
      // second at most kSqpContraction of the first; then the next step is ~ C len^2 with
      // C = len / prev_len^2, and the stop below takes the predicted one against plan_tolerance.
      const bool newton = step_taken_ == 1.0 && last_exact_;
      const bool quadratic = newton && held_same_ && prev_len > 0.0 && last_len_ <= kSqpContraction * prev_len &&
                             last_len_ * (last_len_ / prev_len) * (last_len_ / prev_len) <= plan_step_;
      prev_len = newton ? last_len_ : 0.0;
      // A step cut to the trust radius: the goals are far from this warm start, the regime the
      // augmented Lagrangian iteration is built for (a stage may well be out of reach).
      if (r == Inner::kFailed || r == Inner::kStalled || last_len_ > kTrustRadius) break;
      bool ball = true;
      for (int i = 0; i < M_; ++i) {
        lie::Vec6& y = Y[static_cast<std::size_t>(i)];
        y += step_taken_ * st_[static_cast<std::size_t>(i)].nu;
        ball = ball && y.norm() <= 1.0;
      }
      if (!ball && it >= 1) break;
      // Converged once every stage is at its tolerance after a full step whose stage-0 part is
      // below plan_tolerance, or, for the first step from the warm start, below kSqpStopStep, or
      // one that shows quadratic convergence (kSqpContraction).
      if (r != Inner::kSmall && !(step_taken_ == 1.0 && (last_len0_ <= (it == 0 ? kSqpStopStep : plan_step_) || quadratic)))
        continue;
      // At the goals: known from the line search's rollout of the accepted step, else a rollout.
      bool at_goals = at_goals_;
      if (!searched_) {
        at_goals = true;
        rollout(U, [&](int i, const lie::Vec6& c) { at_goals = at_goals && at_goal(i, c); });
      }
      if (at_goals && ball) {
        ok = true;
        break;
      }
      if (r == Inner::kSmall) break;
    }
    sqp_ = false;
    return ok;
  }

  /// U and Y of a warm start (missing or invalid stages: the greedy step's warm start, held over
  /// the stages; multipliers 0), projected on the chained boxes.
  void start_from(const HorizonSolution& warm, std::vector<VecN>& U, std::vector<lie::Vec6>& Y) {
    U.assign(static_cast<std::size_t>(M_), VecN());
    Y.assign(static_cast<std::size_t>(M_), lie::Vec6::Zero());
    for (int i = 0; i < M_; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (k < warm.u.size() && warm.u[k].size() == n_ && warm.u[k].allFinite())
        U[k] = warm.u[k];
      else  // the greedy step's warm start, held over the stages
        U[k] = i == 0 ? VecN(2.0 * p_.u1 - p_.u2) : U[k - 1];
      if (k < warm.y.size() && warm.y[k].allFinite() && warm.y[k].norm() <= 1.0) Y[k] = warm.y[k];
    }
    project(U);
  }

  /// sum f_i + ybar_i^T c_i + mu/2 |c_i|^2 (SQP's line search).
  /// Also notes whether every stage is at its tolerance there (at_goals_).
  double lagrangian_merit(const std::vector<VecN>& U, const std::vector<lie::Vec6>& Ybar) {
    double v = 0.0;
    at_goals_ = true;
    rollout(U, [&](int i, const lie::Vec6& c) {
      v += Ybar[static_cast<std::size_t>(i)].dot(c) + 0.5 * p_.error_weight * c.squaredNorm() + smooth_value(U, i);
      at_goals_ = at_goals_ && at_goal(i, c);
    });
    return v;
  }
  /// Stage i's pose error within its tolerance (stage 0: `tolerance`, the others plan_tolerance).
  bool at_goal(int i, const lie::Vec6& c) const {
    return c.cwiseQuotient(p_.weights).lpNorm<Eigen::Infinity>() <=
           (i == 0 ? p_.tolerance : plan_step_);
  }

  /// Phi(U) (exact) or its augmented form with multipliers Y.
  double merit(const std::vector<VecN>& U, const std::vector<lie::Vec6>* Y) const {
    double v = 0.0;
    rollout(U, [&](int i, const lie::Vec6& c) { v += stage_merit(c, Y, i) + smooth_value(U, i); });
    return v;
  }

 private:
  double stage_merit(const lie::Vec6& c, const std::vector<lie::Vec6>* Y, int i) const {
    return (Y != nullptr ? huber(c, (*Y)[static_cast<std::size_t>(i)]) : c.norm()) +
           0.5 * p_.error_weight * c.squaredNorm();
  }

  struct Stage {
    StepBox box;
    kinematics::StepKinematics kin;
    MatX L, K;        // stage model in z = [x; u], control law du = k + K x
    // Dynamics x' = A x + B u, stored by their only non-trivial blocks: xi' = Axi xi + Bxi u,
    // h1' = u, h_{s+1}' = h_s (A_x, B_u and their transposes below).
    lie::Mat6 Axi;
    Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, model::kMaxVariables> Bxi;
    MatX Lc;          // second-order (Lagrangian) part of L, left out when it makes a stage indefinite
    VecX l, k;
    // Body columns of the pose chain: [Ad(T^-1 base_{i-1}) (xi), J_b (u)], 6 x (6 + n): up to 6
    // more columns than a Mat6N holds (a model of more than 18 variables overflowed it).
    Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6 + model::kMaxVariables> cols;
    lie::Vec6 gc;            // its gradient in c: the multiplier estimate
    lie::Vec6 c;             // c_i at the linearisation point
    Mat6N Cu;                // dc / du_i
    lie::Mat6 Cx;            // dc / dxi_{i-1}
    lie::Vec6 dc;            // the step's linear change of c_i (forward), scaled to the step taken
    int held[model::kMaxVariables] = {};  // 0 free, 1 at its lower side, 2 at its upper side
    int last_held[model::kMaxVariables] = {};  // held of the previous step (inner())
    // SQP mode (add_pose_constraint): the step's multiplier change nu = nk + Nk x (forward).
    Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor> Nk;
    lie::Vec6 nk, nu = lie::Vec6::Zero();
  };

  const VecN& hist(const std::vector<VecN>& U, int i, int s) const {
    const int j = i - s;
    if (j >= 0) return U[static_cast<std::size_t>(j)];
    return j == -1 ? p_.u1 : j == -2 ? p_.u2 : p_.u3;
  }
  double hprev(int i) const { return i == 0 ? p_.h_prev : p_.stages[static_cast<std::size_t>(i - 1)].h; }
  /// Index of u_{i-s}(j) in z = [x; u]. The third history block du_{i-3} holds the joints only:
  /// only a joint's jerk term reads u_{i-3} (a base velocity's jerk is its second difference).
  int slot(int s, int j) const {
    return s == 0 ? nx_ + j : s == 3 ? nxi_ + 2 * n_ + (j - nb_) : nxi_ + (s - 1) * n_ + j;
  }
  /// The planar blocks of the dynamics and of c's Jacobian in xi (see kXi0).
  auto Axi_r(const Stage& st) const { return st.Axi.block(kXi0, kXi0, nxi_, nxi_); }
  auto Bxi_r(const Stage& st) const { return st.Bxi.middleRows(kXi0, nxi_); }
  auto Cx_r(const Stage& st) const { return st.Cx.middleCols(kXi0, nxi_); }

  /// Stage i's headroom weight: HorizonProblem::kappa scaled by the stage's duration
  /// (base_step_scale, as in the greedy step).
  double kappa(int i) const { return p_.kappa * base_step_scale(p_.stages[static_cast<std::size_t>(i)].h); }

  lie::Vec6 error_of(int i, const lie::SE3& T, lie::Vec6* log_arg = nullptr) const {
    const HorizonStage& s = p_.stages[static_cast<std::size_t>(i)];
    if (p_.error_model == ErrorModel::kGeodesic) {
      const lie::Vec6 e = (s.goal_T_world * T).log();
      if (log_arg != nullptr) *log_arg = e;
      return e;
    }
    const lie::Vec6 l = T.log();
    if (log_arg != nullptr) *log_arg = l;
    return l - s.log_goal;
  }

  /// Calls fn(i, c_i) for every stage, integrating the base.
  template <class Fn>
  void rollout(const std::vector<VecN>& U, Fn&& fn) const {
    lie::SE3 base = p_.world_T_base;
    for (int i = 0; i < M_; ++i) {
      const VecN& u = U[static_cast<std::size_t>(i)];
      base = kinematics::advance_base(m_, base, u.head(nb_), p_.stages[static_cast<std::size_t>(i)].h);
      const lie::SE3 T = base * kinematics::arm_fk(m_, u.tail(n_ - nb_));
      fn(i, lie::Vec6(p_.weights.cwiseProduct(error_of(i, T))));
    }
  }

  static double huber(const lie::Vec6& c, const lie::Vec6& y) {
    const double nz = (c + y / kRho).norm();
    return nz <= 1.0 / kRho ? 0.5 * kRho * nz * nz : nz - 0.5 / kRho;
  }

  /// Calls fn(w, a, r) for each separable term 1/2 w r^2 of stage i and variable j, with
  /// r = sum_s a[s] u_{i-s}(j) - b: motion, jerk, posture (planner.hpp).
  template <class Fn>
  void separable_terms(const std::vector<VecN>& U, int i, int j, Fn&& fn) const {
    const double u0 = U[static_cast<std::size_t>(i)](j), u1 = hist(U, i, 1)(j), u2 = hist(U, i, 2)(j);
    const double h = p_.stages[static_cast<std::size_t>(i)].h;
    const double wm = p_.wm(j), wp = p_.wp(j) * (j < nb_ ? base_step_scale(h) : 1.0);
    fn(wm, std::array<double, 4>{1.0, -1.0, 0.0, 0.0}, u0 - u1);
    double wj = 0.0;
    if (p_.lambda_j > 0.0) {
      if (j < nb_) {  // base velocity: jerk = (u - 2 u1 + u2) / h^2
        const double s = p_.lambda_j / (h * h);
        wj = s * s;
        fn(wj, std::array<double, 4>{1.0, -2.0, 1.0, 0.0}, u0 - 2.0 * u1 + u2);
      } else {  // joint position: jerk = (q - 3 q1 + 3 q2 - q3) / h^3
        const double s = p_.lambda_j / (h * h * h);
        wj = s * s;
        fn(wj, std::array<double, 4>{1.0, -3.0, 3.0, -1.0}, u0 - 3.0 * u1 + 3.0 * u2 - hist(U, i, 3)(j));
      }
    }
    // The greedy step's floor: a variable with no weight at all keeps a positive curvature.
    fn(wm + wp + wj < 1e-12 ? 1e-12 : wp, std::array<double, 4>{1.0, 0.0, 0.0, 0.0}, u0 - p_.posture(j));
  }

  double smooth_value(const std::vector<VecN>& U, int i) const {
    double v = 0.0;
    for (int j = 0; j < n_; ++j) separable_terms(U, i, j, [&](double w, const auto&, double r) { v += 0.5 * w * r * r; });
    if (p_.kappa > 0.0) {
      const VecN& u = U[static_cast<std::size_t>(i)];
      const auto over = (u - p_.soft_upper).cwiseMax(0.0).array() + (p_.soft_lower - u).cwiseMax(0.0).array();
      v += 0.5 * kappa(i) * over.square().sum();
    }
    if (p_.singularity.active()) v += p_.singularity.cost(m_, U[static_cast<std::size_t>(i)]);
    return v;
  }

  /// Sequential projection: each stage into the box its (projected) history gives.
  void project(std::vector<VecN>& U) {
    for (int i = 0; i < M_; ++i) {
      StepBox& b = st_[static_cast<std::size_t>(i)].box;
      step_box(m_, hist(U, i, 1), hist(U, i, 2), p_.stages[static_cast<std::size_t>(i)].h, hprev(i), b);
      VecN& u = U[static_cast<std::size_t>(i)];
      u = u.cwiseMax(b.lower).cwiseMin(b.upper);
    }
  }

  /// Second-order terms of the Lagrangian (sqp_common.hpp add_constraint_curvature): stage i's
  /// pose chain is T_i = base_{i-1} Exp(xi) Exp(V h) prod Exp(S_j q_j) M, whose body columns in
  /// chain order are b = [Ad(T^-1 base_{i-1}) e_a (xi); J_b (base, joints)]; by Baker-Campbell-
  /// Hausdorff e(z + d) ~ e + J d + 1/2 sum_{a<b} [b_a, b_b] d_a d_b, so with the multiplier
  /// W gc: K_ab = 1/2 (W gc)^T ad(b_a) b_b for a before b in different factors (within one
  /// exponential, xi-xi and base-base, there is no bracket; the base block's own term, from
  /// Jr(V h) changing with u, is left out here: the greedy step's (sqp_common.hpp
  /// add_constraint_curvature) added to Lc, measured against none (step_stats lookahead
  /// --lookahead 10, both in one session), did not change the step times (median ratio to greedy
  /// 39.6 -> 40.5) and moved the limit paths' results only (holonomic jump RMSE 0.598 -> 0.622x
  /// greedy's, differential-drive 0.481 -> 0.440x)).
  /// The dynamics xi_i = Ad xi_{i-1} + B du + 1/2 [Ad xi_{i-1}, B du] contribute
  /// 1/2 lambda_xi^T [Ad e_a, B e_b] with lambda_xi the cost-to-go's gradient in xi_i.
  /// The pose chain's terms hold in both regions of the Huber term: gc is its gradient in c,
  /// rho z inside, z / |z| in the norm's linear region (a stage whose goal is out of reach), where
  /// they are as large (|W gc| = |W|) and were once left out: the model then missed the arm's
  /// own curvature, and the steps to an unreachable goal converged linearly (a 1.5 m jump on the
  /// paper's robots, tests/core/lookahead_test.cpp: 196-200 iterations, stopped at
  /// max_iterations up to 6 % above the optimum; with them 39-48 and at it).
  /// Tried and left (2026-12-24, step_stats lookahead, N = 10, both in one session): the exact
  /// terms where a stage's Log argument exceeds 1e-3 (sqp_common.hpp
  /// add_exact_constraint_curvature: brackets with Jr^-T(a) W gc, plus the term through
  /// Jr^-1(a)): the paper runs the same (RMSE to 4 digits, their start transients still 12-18 ms),
  /// the limit paths' RMSE ratios lower (holonomic jump 0.598 -> 0.534, differential-drive 0.486 ->
  /// 0.460, sprint 0.082 -> 0.074) but their steps slower (median 391 -> 564 us on the
  /// differential-drive jump, the holonomic jump's slowest step 7 -> 20 ms).
  void add_curvature(Stage& st, const VecX& lambda_next) const {
    // Only the xi and u rows/columns are non-zero: Lc is (6 + n) square over [xi; u].
    st.Lc.setZero(6 + n_, 6 + n_);
    // 1/2 y^T [a, b] = 1/2 (y_w . (a_w x b_w) + y_v . (a_w x b_v + a_v x b_w)) = 1/2 a^T Q(y) b,
    // Q(y) = -[[y_w]x [y_v]x; [y_v]x 0], so each block of brackets is one small product.
    const auto bracket_matrix = [](const lie::Vec6& y) {
      lie::Mat6 Q = lie::Mat6::Zero();
      Q.topLeftCorner<3, 3>() = -lie::hat(lie::Vec3(y.head<3>()));
      Q.topRightCorner<3, 3>() = -lie::hat(lie::Vec3(y.tail<3>()));
      Q.bottomLeftCorner<3, 3>() = Q.topRightCorner<3, 3>();
      return Q;
    };
    const lie::Mat6 Q = bracket_matrix(p_.weights.cwiseProduct(st.gc));
    // QC = 1/2 Q cols over the inputs u; a pair (a, b) has a bracket when b comes after a's own
    // exponential: xi (columns 0..5) with every input, a base velocity with every joint, a
    // joint with each joint after it.
    Mat6N QC(6, n_);
    QC.noalias() = 0.5 * Q.lazyProduct(st.cols.rightCols(n_));
    const int nj = n_ - nb_;
    st.Lc.block(0, 6, 6, n_).noalias() = st.cols.leftCols<6>().transpose().lazyProduct(QC);
    if (nb_ > 0)
      st.Lc.block(6, 6 + nb_, nb_, nj).noalias() =
          st.cols.middleCols(6, nb_).transpose().lazyProduct(QC.rightCols(nj));
    for (int a = 0; a + 1 < nj; ++a) {
      const int ca = 6 + nb_ + a;
      st.Lc.row(ca).segment(ca + 1, nj - a - 1).noalias() =
          st.cols.col(ca).transpose().lazyProduct(QC.rightCols(nj - a - 1));
    }
    if (nb_ > 0) {
      lie::Vec6 lx = lie::Vec6::Zero();
      lx.segment(kXi0, nxi_) = lambda_next.head(nxi_);
      st.Lc.block(0, 6, 6, nb_).noalias() += 0.5 * st.Axi.transpose() * bracket_matrix(lx) * st.Bxi.leftCols(nb_);
    }
    st.Lc.triangularView<Eigen::StrictlyLower>() = st.Lc.transpose();
  }

  /// Stage models (gradient l, Gauss-Newton Hessian L in z = [x; u]) and dynamics at U.
  void linearize(const std::vector<VecN>& U, const std::vector<lie::Vec6>& Y) {
    lie::SE3 base = p_.world_T_base;
    phi_at_u_ = 0.0;
    Mat6N Cu(6, n_);
    for (int i = 0; i < M_; ++i) {
      Stage& st = st_[static_cast<std::size_t>(i)];
      const double h = p_.stages[static_cast<std::size_t>(i)].h;
      const VecN& u = U[static_cast<std::size_t>(i)];
      kinematics::step_fk_jacobian(m_, base, u, h, st.kin);
      lie::Vec6 log_arg;
      const lie::Vec6 e = error_of(i, st.kin.world_T_ee, &log_arg);
      const lie::Vec6 c = p_.weights.cwiseProduct(e);
      phi_at_u_ += stage_merit(c, sqp_ ? nullptr : &Y, i) + smooth_value(U, i);
      const lie::Mat6 E = p_.weights.asDiagonal() * lie::se3_right_jacobian_inv(log_arg);
      // c's Jacobian: in u (the greedy step's Jc) and in xi_{i-1}: T = base Exp(xi) Exp(V h) base_T_ee
      // = T Exp(Ad(T^-1 base) xi).
      const lie::Mat6 Cx = E * (st.kin.world_T_ee.inverse() * base).adjoint();
      Cu.noalias() = E.lazyProduct(st.kin.J_body);
      st.c = c;
      st.Cx = Cx;
      st.Cu = Cu;
      // Huber: gradient gc = proj_ball(y + rho c) in c, Hessian Hc.
      const lie::Vec6 z = c + Y[static_cast<std::size_t>(i)] / kRho;
      const double nzn = z.norm();
      lie::Vec6 gc;
      double hc;  // the Hessian in c is hc I
      const bool quadratic = nzn <= 1.0 / kRho;
      if (sqp_) {
        // SQP (sqp()): the Lagrangian f + y^T c + mu/2 |c|^2 with the multiplier estimate y; the
        // constraint c + C d = 0 enters the recursion's free block (add_pose_constraint).
        gc = Y[static_cast<std::size_t>(i)];
        hc = 0.0;
      } else if (quadratic) {
        gc = kRho * z;
        hc = kRho;
      } else {
        // The norm's linear region: the majoriser ||z||^2 / (2 |z_k|) + |z_k| / 2 of ||z|| at z_k
        // (iteratively reweighted least squares) instead of the norm's own Gauss-Newton Hessian
        // (I - z^ z^T) / |z|, which has no curvature along z and so lets f alone size the step
        // towards the goal (measured: 2-3x the iterations on the start transient and at jumps).
        gc = z / nzn;
        hc = 1.0 / nzn;
      }
      // The squared error term: gradient mu c, Hessian mu I in c (Gauss-Newton).
      const lie::Vec6 gt = gc + p_.error_weight * c;
      hc += p_.error_weight;
      // C = [Cx 0 Cu]: only the xi and u blocks of C^T C are non-zero.
      st.l.setZero(nz_);
      const auto Cxr = Cx.middleCols(kXi0, nxi_);
      st.l.head(nxi_).noalias() = Cxr.transpose() * gt;
      st.l.tail(n_).noalias() = Cu.transpose() * gt;
      st.L.setZero(nz_, nz_);
      st.L.topLeftCorner(nxi_, nxi_).noalias() = hc * Cxr.transpose().lazyProduct(Cxr);
      st.L.topRightCorner(nxi_, n_).noalias() = hc * Cxr.transpose().lazyProduct(Cu);
      st.L.bottomLeftCorner(n_, nxi_) = st.L.topRightCorner(nxi_, n_).transpose();
      st.L.bottomRightCorner(n_, n_).noalias() = hc * Cu.transpose().lazyProduct(Cu);
      // The second-order terms' multiplier: in SQP mode y alone (the augmentation's own
      // curvature rho c^T d2c is no part of the equality-constrained QP).
      st.gc = sqp_ ? Y[static_cast<std::size_t>(i)] : gc;
      st.cols.resize(6, 6 + n_);
      st.cols.leftCols<6>() = (st.kin.world_T_ee.inverse() * base).adjoint();
      st.cols.rightCols(n_) = st.kin.J_body;
      for (int j = 0; j < n_; ++j) {
        separable_terms(U, i, j, [&](double w, const std::array<double, 4>& a, double r) {
          for (int s = 0; s < 4; ++s) {
            if (a[static_cast<std::size_t>(s)] == 0.0) continue;
            const int is = slot(s, j);
            st.l(is) += w * r * a[static_cast<std::size_t>(s)];
            for (int t = 0; t < 4; ++t)
              if (a[static_cast<std::size_t>(t)] != 0.0)
                st.L(is, slot(t, j)) += w * a[static_cast<std::size_t>(s)] * a[static_cast<std::size_t>(t)];
          }
        });
      }
      if (p_.kappa > 0.0) {
        for (int j = 0; j < n_; ++j) {
          const double over = std::max(u(j) - p_.soft_upper(j), 0.0) - std::max(p_.soft_lower(j) - u(j), 0.0);
          if (over != 0.0) {
            st.l(nx_ + j) += kappa(i) * over;
            st.L(nx_ + j, nx_ + j) += kappa(i);
          }
        }
      }
      if (p_.singularity.active()) {
        // The singularity margin on the stage's joints: gradient and Gauss-Newton Hessian R R^T.
        VecN g = VecN::Zero(n_);
        GaussNewtonFactor r;
        p_.singularity.cost(m_, u, &st.kin.J_body, &g, &r);
        st.l.segment(nx_, n_) += g;
        if (r.size() > 0) st.L.block(nx_, nx_, n_, n_).noalias() += r * r.transpose();
      }
      // Dynamics: xi_i = Ad(Exp(-V h)) xi_{i-1} + Ad(base_T_ee) J_b^base du^base; the history shifts.
      st.Axi = (base.inverse() * st.kin.world_T_base).inverse().adjoint();
      st.Bxi.setZero(6, n_);
      if (nb_ > 0) st.Bxi.leftCols(nb_) = st.kin.base_T_ee.adjoint() * st.kin.J_body.leftCols(nb_);
      base = st.kin.world_T_base;
    }
  }

  /// Y = P A (P: nx columns over x'): column block xi -> P_xi' Axi, h_s -> P_{h_{s+1}'}, h_nh -> 0
  /// (with jerk, h_2's base part -> 0 too: h_3 holds the joints only).
  void A_x(const MatX& P, const Stage& st, MatX& Y) const {
    Y.resize(P.rows(), nx_);
    Y.leftCols(nxi_).noalias() = P.leftCols(nxi_).lazyProduct(Axi_r(st));
    if (nh_ == 1) {
      Y.middleCols(nxi_, n_).setZero();
      return;
    }
    Y.middleCols(nxi_, n_) = P.middleCols(nxi_ + n_, n_);
    if (nh_ == 3) {
      Y.middleCols(nxi_ + n_, nb_).setZero();
      Y.middleCols(nxi_ + n_ + nb_, n_ - nb_) = P.middleCols(nxi_ + 2 * n_, n_ - nb_);
      Y.rightCols(n_ - nb_).setZero();
    } else {
      Y.rightCols(n_).setZero();
    }
  }
  /// Y = P B: P_xi' Bxi + P_h1'.
  void B_u(const MatX& P, const Stage& st, MatX& Y) const {
    Y.noalias() = P.leftCols(nxi_).lazyProduct(Bxi_r(st));
    Y += P.middleCols(nxi_, n_);
  }
  /// Z += A^T Y, Z += B^T Y (Y over x' rows), without temporaries of Z's size.
  template <class Mat, class Out>
  void add_At(const Stage& st, const Mat& Y, Out& Z) const {
    Z.topRows(nxi_).noalias() += Axi_r(st).transpose().lazyProduct(Y.topRows(nxi_));
    if (nh_ >= 2) Z.middleRows(nxi_, n_) += Y.middleRows(nxi_ + n_, n_);
    if (nh_ == 3) Z.middleRows(nxi_ + n_ + nb_, n_ - nb_) += Y.middleRows(nxi_ + 2 * n_, n_ - nb_);
  }
  template <class Mat, class Out>
  void add_Bt(const Stage& st, const Mat& Y, Out& Z) const {
    Z += Y.middleRows(nxi_, n_);
    Z.noalias() += Bxi_r(st).transpose().lazyProduct(Y.topRows(nxi_));
  }

  /// Gradient of the (augmented) merit in U, by the adjoint of the linearised dynamics.
  /// With it, each stage's second-order part (add_curvature), which needs the costates.
  void gradient(std::vector<VecN>& G) {
    VecX lam = VecX::Zero(nx_);
    for (int i = M_ - 1; i >= 0; --i) {
      Stage& st = st_[static_cast<std::size_t>(i)];
      add_curvature(st, lam);
      VecX& g = qu_;
      g = st.l.tail(n_);
      add_Bt(st, lam, g);
      G[static_cast<std::size_t>(i)] = g;
      VecX& next = qx_;
      next = st.l.head(nx_);
      add_At(st, lam, next);
      lam.swap(next);
    }
  }

  /// SQP mode (sqp()): the stage's linearised pose constraint c + Ct x + Cf du_f = 0 (Ct: its
  /// dependence on the state, through xi and the pinned inputs) in the free block, after the
  /// unconstrained block's forward substitution (Qff = L L^T, V = L^-1 Qfx, v = L^-1 qf; with the
  /// squared error term's mu C^T C in Qff, which vanishes where the constraint holds and makes Qff
  /// positive definite where the Lagrangian's Hessian is on the constraint's null space). By the
  /// Schur complement S = G^T G of the constraint, G = L^-1 Cf^T: the multiplier is
  /// nu = S^-1 r(x), r = (Ct - G^T V) x + c - G^T v, the step du_f = -L^-T (V x + v + G nu), and the
  /// cost-to-go gains 1/2 r^T S^-1 r = 1/2 |Wt x + w0|^2 (Wt = Ls^-1 (Ct - G^T V), S = Ls Ls^T).
  /// Here Vt, v become V + G Ls^-T Wt, v + G Ls^-T w0 for the back substitution, and Qxx_, qx_ the
  /// cost-to-go's; st.Nk, st.nk: nu = nk + Nk x (forward()). false: rank(Cf) < 6 (cond(S) > 1e12).
  bool add_pose_constraint(Stage& st, const int* free_idx, int nf, const int* held_idx, int nh) {
    const MatX& Lf = llt_.matrixLLT();
    MatX& Vt = V_;
    VecX& v = v_;
    MatX& Qxx = Qxx_;
    VecX& qx = qx_;
    Eigen::Matrix<double, Eigen::Dynamic, 6, 0, model::kMaxVariables, 6> G(nf, 6);  // L^-1 Cf^T
    for (int a = 0; a < nf; ++a) {
      G.row(a) = st.Cu.col(free_idx[a]).transpose();
      for (int b = 0; b < a; ++b) G.row(a) -= Lf(a, b) * G.row(b);
      G.row(a) /= Lf(a, a);
    }
    const lie::Mat6 S = G.transpose().lazyProduct(G);
    Eigen::LLT<lie::Mat6> ls(S);
    if (ls.info() != Eigen::Success) return false;
    const lie::Vec6 d = ls.matrixLLT().diagonal();
    if (!(d.minCoeff() > 1e-6 * d.maxCoeff())) return false;
    // Wt = Ct - G^T V: Ct's xi columns and the pinned inputs' columns.
    auto& Wt = st.Nk;
    Wt.setZero(6, nx_);
    Wt.leftCols(nxi_) = Cx_r(st);
    for (int a = 0; a < nh; ++a) {
      const int j = held_idx[a];
      for (int s = 1; s <= pin_slots_; ++s) Wt.col(slot(s, j)) += st.K(j, slot(s, j)) * st.Cu.col(j);
    }
    Wt.noalias() -= G.transpose().lazyProduct(Vt.transpose());
    lie::Vec6& w0 = st.nk;
    w0 = st.c;
    w0.noalias() -= G.transpose() * v;
    const lie::Mat6& Lm = ls.matrixLLT();  // lower triangle: Ls
    // Ls^-1 by forward substitution on Wt's rows (contiguous: Wt is row-major).
    for (int r = 0; r < 6; ++r) {
      for (int k = 0; k < r; ++k) {
        Wt.row(r) -= Lm(r, k) * Wt.row(k);
        w0(r) -= Lm(r, k) * w0(k);
      }
      Wt.row(r) /= Lm(r, r);
      w0(r) /= Lm(r, r);
    }
    // Qxx += Wt^T Wt (lower triangle), qx += Wt^T w0.
    for (int c = 0; c < nx_; ++c) Qxx.col(c).tail(nx_ - c).noalias() += Wt.rightCols(nx_ - c).transpose() * Wt.col(c);
    qx.noalias() += Wt.transpose() * w0;
    for (int r = 5; r >= 0; --r) {  // Nk = Ls^-T Wt, nk = Ls^-T w0 by back substitution
      for (int k = r + 1; k < 6; ++k) {
        Wt.row(r) -= Lm(k, r) * Wt.row(k);
        w0(r) -= Lm(k, r) * w0(k);
      }
      Wt.row(r) /= Lm(r, r);
      w0(r) /= Lm(r, r);
    }
    Vt.noalias() += Wt.transpose().lazyProduct(G.transpose());
    v.noalias() += G * w0;
    return true;
  }

  /// Riccati recursion for the Newton step with the held variables pinned to their (moving) side
  /// and `reg` added to every stage's input Hessian. false: a stage's reduced Hessian is not
  /// positive definite.
  bool backward(double reg, bool curvature) {
    MatX& P = P_;
    VecX& pv = pv_;
    P.setZero(nx_, nx_);
    pv.setZero(nx_);
    for (int i = M_ - 1; i >= 0; --i) {
      Stage& st = st_[static_cast<std::size_t>(i)];
      A_x(P, st, PA_);
      B_u(P, st, PB_);
      // Q = L (+ Lc) + [A B]^T P [A B], accumulated in place (A^T, B^T by their blocks).
      MatX& Qxx = Qxx_;
      MatX& Qux = Qux_;
      MatX& Quu = Quu_;
      VecX& qx = qx_;
      VecX& qu = qu_;
      Qxx = st.L.topLeftCorner(nx_, nx_);
      add_At(st, PA_, Qxx);
      Qux = st.L.bottomLeftCorner(n_, nx_);
      add_Bt(st, PA_, Qux);
      Quu = st.L.bottomRightCorner(n_, n_);
      add_Bt(st, PB_, Quu);
      if (curvature) {
        Qxx.topLeftCorner(nxi_, nxi_) += st.Lc.block(kXi0, kXi0, nxi_, nxi_);
        Qux.leftCols(nxi_) += st.Lc.block(6, kXi0, n_, nxi_);
        Quu += st.Lc.bottomRightCorner(n_, n_);
      }
      Quu.diagonal().array() += reg;
      qx = st.l.head(nx_);
      add_At(st, pv, qx);
      qu = st.l.tail(n_);
      add_Bt(st, pv, qu);
      // Pins du(j) = G x: the held side as a function of the same variable one and two stages
      // back, so row j of G has two entries, g1 at slot(1, j) and g2 at slot(2, j). Substituted:
      // Qxx += G^T Qux + Qux^T G + G^T Quu G = G^T R + R^T G with R = Qux + 1/2 Quu G,
      // Qux += Quu G, qx += G^T qu, each by its few columns.
      int free_idx[model::kMaxVariables], held_idx[model::kMaxVariables];
      int nf = 0, nh = 0;
      st.K.setZero(n_, nx_);
      for (int j = 0; j < n_; ++j) {
        const int hj = st.held[j];
        if (hj == 0) {
          free_idx[nf++] = j;
          continue;
        }
        held_idx[nh++] = j;
        st.K(j, slot(1, j)) = hj == 1 ? st.box.dlower1(j) : st.box.dupper1(j);
        if (pin_slots_ == 2) st.K(j, slot(2, j)) = hj == 1 ? st.box.dlower2(j) : st.box.dupper2(j);
      }
      if (nh > 0) {
        MatX& R = R_;
        R = Qux;
        for (int a = 0; a < nh; ++a) {
          const int j = held_idx[a];
          for (int s = 1; s <= pin_slots_; ++s) R.col(slot(s, j)) += 0.5 * st.K(j, slot(s, j)) * Quu.col(j);
        }
        for (int a = 0; a < nh; ++a) {
          const int j = held_idx[a];
          for (int s = 1; s <= pin_slots_; ++s) {
            const int c = slot(s, j);
            const double g = st.K(j, c);
            Qxx.row(c) += g * R.row(j);
            Qxx.col(c) += g * R.row(j).transpose();
            qx(c) += g * qu(j);
          }
        }
        for (int a = 0; a < nh; ++a) {
          const int j = held_idx[a];
          for (int s = 1; s <= pin_slots_; ++s) Qux.col(slot(s, j)) += st.K(j, slot(s, j)) * Quu.col(j);
        }
      }
      st.k.setZero(n_);
      if (sqp_ && nf < 6) return false;  // fewer free inputs than the pose constraint's rows
      if (nf > 0) {
        // Free block: Qff = L L^T, V = L^-1 Qfx, v = L^-1 qf; K_f = -L^-T V, k_f = -L^-T v and
        // the cost-to-go P = Qxx - V^T V, p = qx - V^T v.
        // V is held transposed (Vt = V^T, nx x nf), so that each substitution below is a column
        // operation on contiguous vectors of length nx: at these sizes (nf <= n, nx ~ 12-30)
        // Eigen's blocked triangular solves and rank update spend most of their time packing.
        MatX& Qff = Qff_;
        MatX& Vt = V_;
        VecX& v = v_;
        Qff.resize(nf, nf);
        Vt.resize(nx_, nf);
        v.resize(nf);
        for (int a = 0; a < nf; ++a) {
          v(a) = qu(free_idx[a]);
          Vt.col(a) = Qux.row(free_idx[a]).transpose();
          for (int b = 0; b < nf; ++b) Qff(a, b) = Quu(free_idx[a], free_idx[b]);
        }
        llt_.compute(Qff);
        if (llt_.info() != Eigen::Success) return false;
        const MatX& Lf = llt_.matrixLLT();  // lower triangle: L
        for (int a = 0; a < nf; ++a) {  // L^-1 by forward substitution
          for (int b = 0; b < a; ++b) {
            Vt.col(a) -= Lf(a, b) * Vt.col(b);
            v(a) -= Lf(a, b) * v(b);
          }
          Vt.col(a) /= Lf(a, a);
          v(a) /= Lf(a, a);
        }
        // Qxx -= V^T V, lower triangle only (P below is taken from it), and qx -= V^T v.
        for (int a = 0; a < nf; ++a) {
          for (int c = 0; c < nx_; ++c) Qxx.col(c).tail(nx_ - c) -= Vt(c, a) * Vt.col(a).tail(nx_ - c);
          qx -= v(a) * Vt.col(a);
        }
        if (sqp_ && !add_pose_constraint(st, free_idx, nf, held_idx, nh)) return false;
        for (int a = nf - 1; a >= 0; --a) {  // L^-T by back substitution
          for (int b = a + 1; b < nf; ++b) {
            Vt.col(a) -= Lf(b, a) * Vt.col(b);
            v(a) -= Lf(b, a) * v(b);
          }
          Vt.col(a) /= Lf(a, a);
          v(a) /= Lf(a, a);
        }
        for (int a = 0; a < nf; ++a) {
          st.K.row(free_idx[a]) -= Vt.col(a).transpose();
          st.k(free_idx[a]) = -v(a);
        }
      }
      P = Qxx.selfadjointView<Eigen::Lower>();
      pv = qx;
    }
    return true;
  }

  /// The step D of the recursion's control laws, and each stage's linearised dc = Cx dxi + Cu du.
  void forward(std::vector<VecN>& D) {
    VecX x = VecX::Zero(nx_);
    for (int i = 0; i < M_; ++i) {
      Stage& st = st_[static_cast<std::size_t>(i)];
      const VecX du = st.k + st.K * x;
      D[static_cast<std::size_t>(i)] = du;
      if (sqp_) {
        st.nu = st.nk;
        st.nu.noalias() += st.Nk * x;
      }
      st.dc.noalias() = Cx_r(st) * x.head(nxi_);
      st.dc.noalias() += st.Cu * du;
      VecX xn(nx_);
      xn.head(nxi_).noalias() = Axi_r(st) * x.head(nxi_);
      xn.head(nxi_).noalias() += Bxi_r(st) * du;
      xn.segment(nxi_, n_) = du;
      if (nh_ >= 2) xn.segment(nxi_ + n_, n_) = x.segment(nxi_, n_);
      if (nh_ == 3) xn.segment(nxi_ + 2 * n_, n_ - nb_) = x.segment(nxi_ + n_ + nb_, n_ - nb_);
      x.swap(xn);
    }
  }

  enum class Inner { kSmall, kStepped, kStalled, kFailed };
  /// One projected (Gauss-)Newton step on the augmented merit with multipliers Y: kSmall, the
  /// step was below step_tol (converged for these Y); kStepped; kStalled, no descent direction or
  /// the line search failed with Gauss-Newton; kFailed, a non-finite step or no factorisation.
  Inner inner(std::vector<VecN>& U, const std::vector<lie::Vec6>& Y, double step_tol) {
    std::vector<VecN> G(static_cast<std::size_t>(M_)), D(static_cast<std::size_t>(M_)), trial;
    bool gauss_newton_next = false;
    while (iterations_ < p_.max_iterations) {
      ++iterations_;
      step_taken_ = 0.0;
      searched_ = false;
      linearize(U, Y);
      gradient(G);
      double unorm = 0.0;
      for (int i = 0; i < M_; ++i) {
        Stage& st = st_[static_cast<std::size_t>(i)];
        const VecN& u = U[static_cast<std::size_t>(i)];
        const VecN& g = G[static_cast<std::size_t>(i)];
        unorm = std::max(unorm, u.lpNorm<Eigen::Infinity>());
        for (int j = 0; j < n_; ++j) {
          const double tol = kActiveSet * (1.0 + std::abs(u(j)));
          if (st.box.upper(j) - st.box.lower(j) <= 0.0 || (u(j) <= st.box.lower(j) + tol && g(j) > 0.0))
            st.held[j] = 1;
          else if (u(j) >= st.box.upper(j) - tol && g(j) < 0.0)
            st.held[j] = 2;
          else
            st.held[j] = 0;
        }
      }
      // Newton step on the free variables; a free variable at a side of its box whose step
      // points out of it is held too and the step recomputed (else the projection would cut the
      // step, and with it the descent, off).
      // Newton with the second-order terms; where they make it indefinite, Gauss-Newton (positive
      // semidefinite stage terms plus f's positive diagonal); a shift only as a last resort.
      // An iteration after one whose second-order terms made a stage indefinite starts with
      // Gauss-Newton: the terms come from the multipliers, which one update moves little, so the
      // pass with them would most likely fail again (measured, step_stats lookahead, N = 10: 56 %
      // of the passes with them failed, at the fourth stage from the end on average, ~11 % of the
      // solver's time; with this, Newton iterations +1.6 % in all, median step time ratio to
      // greedy over the runs 71.3 -> 67.6, --repeat 3). Every other iteration still tries them,
      // so the quadratic phase starts at most one iteration later.
      double reg = 0.0;
      bool curvature = !gauss_newton_next && (!curvature_failed_ || sqp_);
      const bool tried_curvature = curvature;
      gauss_newton_next = false;
      for (int pass = 0; pass < kMaxHoldPasses; ++pass) {
        while (!backward(reg, curvature)) {
          if (curvature) {
            curvature = false;
            continue;
          }
          if (sqp_) return Inner::kFailed;  // no shift: the AL iteration takes over (sqp())
          reg = reg == 0.0 ? std::max(p_.wp.minCoeff(), 1e-8) : 4.0 * reg;
          if (reg > 1e12) {
            failed_ = true;
            return Inner::kFailed;
          }
        }
        curvature_failed_ = tried_curvature && !curvature;
        forward(D);
        bool more = false;
        for (int i = 0; i < M_; ++i) {
          Stage& st = st_[static_cast<std::size_t>(i)];
          const VecN& u = U[static_cast<std::size_t>(i)];
          const VecN& d = D[static_cast<std::size_t>(i)];
          for (int j = 0; j < n_; ++j) {
            if (st.held[j] != 0) continue;
            // Against the side's own motion under the step: a side of a rate bound moves with the
            // same variable at the two stages before (StepBox's derivatives).
            const double tol = kActiveSet * (1.0 + std::abs(u(j)));
            double mlo = 0.0, mhi = 0.0;
            if (i >= 1) {
              const double d1 = D[static_cast<std::size_t>(i - 1)](j), d2 = i >= 2 ? D[static_cast<std::size_t>(i - 2)](j) : 0.0;
              mlo = st.box.dlower1(j) * d1 + st.box.dlower2(j) * d2;
              mhi = st.box.dupper1(j) * d1 + st.box.dupper2(j) * d2;
            }
            if (u(j) <= st.box.lower(j) + tol && d(j) < mlo) {
              st.held[j] = 1;
              more = true;
            } else if (u(j) >= st.box.upper(j) - tol && d(j) > mhi) {
              st.held[j] = 2;
              more = true;
            }
          }
        }
        if (!more) break;
      }
      // The step's model for sqp()'s quadratic stop: the second-order terms in, the held sets
      // those of the previous step.
      last_exact_ = curvature;
      held_same_ = true;
      for (int i = 0; i < M_; ++i) {
        Stage& st = st_[static_cast<std::size_t>(i)];
        for (int j = 0; j < n_; ++j) {
          held_same_ = held_same_ && st.held[j] == st.last_held[j];
          st.last_held[j] = st.held[j];
        }
      }
      double len = 0.0, slope = 0.0;
      for (int i = 0; i < M_; ++i) {
        len = std::max(len, D[static_cast<std::size_t>(i)].lpNorm<Eigen::Infinity>());
        slope += G[static_cast<std::size_t>(i)].dot(D[static_cast<std::size_t>(i)]);
      }
      last_len_ = len;
      last_len0_ = D[0].lpNorm<Eigen::Infinity>();
      if (!std::isfinite(len)) {
        failed_ = !sqp_;
        return Inner::kFailed;
      }
      double phi0 = phi_at_u_;  // the merit at U from linearize's kinematics
      if (sqp_) {
        // The augmented Lagrangian merit f + ybar^T c + mu/2 |c|^2 with the step's multipliers
        // ybar = y + nu: G is its gradient at the old ones, so its slope is G . D + nu . dc.
        ybar_.resize(static_cast<std::size_t>(M_));
        for (int i = 0; i < M_; ++i) {
          const Stage& st = st_[static_cast<std::size_t>(i)];
          ybar_[static_cast<std::size_t>(i)] = Y[static_cast<std::size_t>(i)] + st.nu;
          slope += st.nu.dot(st.dc);
          phi0 += ybar_[static_cast<std::size_t>(i)].dot(st.c) - st.c.norm();
        }
      }
      if (!(len > 1e-15 * (1.0 + unorm))) return Inner::kSmall;
      if (!(slope < 0.0)) return Inner::kStalled;
      if (len < step_tol * (1.0 + unorm)) return Inner::kSmall;
      if (len < kNewtonRegion) {
        for (int i = 0; i < M_; ++i) U[static_cast<std::size_t>(i)] += D[static_cast<std::size_t>(i)];
        project(U);
        step_taken_ = 1.0;
        // Below kNewtonRegion the next step would be below kInnerStep: converged for these Y.
        return Inner::kSmall;
      }
      double scale = 1.0;
      if (len > kTrustRadius) {
        const double s = kTrustRadius / len;
        scale = s;
        for (auto& d : D) d *= s;
        slope *= s;
      }
      bool accepted = false;
      double alpha = 1.0;
      for (int k = 0; k < kMaxBacktracks && !accepted; ++k, alpha *= 0.5) {
        trial = U;
        for (int i = 0; i < M_; ++i) trial[static_cast<std::size_t>(i)] += alpha * D[static_cast<std::size_t>(i)];
        project(trial);
        const double phi = sqp_ ? lagrangian_merit(trial, ybar_) : merit(trial, &Y);
        if (std::isfinite(phi) && phi <= phi0 + kArmijo * alpha * slope) accepted = true;
      }
      if (!accepted) {
        project(U);  // restore the boxes of U
        if (!curvature) return Inner::kStalled;
        gauss_newton_next = true;  // the second-order model misled the step: retry with Gauss-Newton
        continue;
      }
      U.swap(trial);
      searched_ = true;
      step_taken_ = scale * 2.0 * alpha;  // (alpha was halved once more after acceptance)
      return Inner::kStepped;
    }
    return Inner::kStalled;
  }

  const HorizonProblem& p_;
  const model::RobotModel& m_;
  /// The base pose perturbation xi lives in se(2): the base twists of all three kinds are planar
  /// (kinematics.cpp base_twist: [omega_z, v_x, v_y] = components kXi0.. of a twist), and
  /// Ad(Exp(-V h)) and Jr(V h) of a planar V keep that subspace, so from xi_{-1} = 0 every xi_i
  /// has only these nxi_ = 3 components (0 with a fixed base).
  static constexpr int kXi0 = 2;
  const int n_, nb_, nxi_, M_, nh_, nx_, nz_;
  /// The pose-error tolerance of the stages after the first (plan_tolerance, at least tolerance).
  const double plan_step_;
  /// History slots a pinned side reads (u_{i-1}, and u_{i-2} where the state holds it).
  const int pin_slots_ = std::min(nh_, 2);
  std::vector<Stage> st_;
  MatX PA_, PB_, P_, Qxx_, Qux_, Quu_, Qff_, V_, R_;
  VecX pv_, qx_, qu_, v_;
  Eigen::LLT<MatX> llt_;
  bool sqp_ = false;                     // linearize / backward / forward in SQP mode (sqp())
  std::vector<lie::Vec6> ybar_;          // SQP: the step's multipliers (inner())
  bool at_goals_ = false;                // SQP: every stage at its tolerance at the last lagrangian_merit
  bool searched_ = false;                // the last step was accepted by the line search
  int iterations_ = 0;
  double last_len_ = 0.0;
  double last_len0_ = 0.0;               // stage 0's part of it
  bool last_exact_ = false;              // the last step's model had the second-order terms
  bool held_same_ = false;               // its held sets were the previous step's
  double phi_at_u_ = 0.0;                // the augmented merit at U (linearize)
  double step_taken_ = 0.0;              // fraction of the last forward()'s step taken
  bool failed_ = false;
  lie::Vec6 last_change0_ = lie::Vec6::Zero();  // the last update's change of stage 0's multiplier
  int reversals0_ = 0;                          // updates in a row that reversed it
  double c0_at_reversal_ = 0.0;                 // |c_0| at the linearisation where they began
  bool curvature_failed_ = false;        // the last iteration's pass with curvature failed
};

}  // namespace

HorizonSolution solve_horizon(const HorizonProblem& p, const HorizonSolution& warm, const HorizonSolution* alternative) {
  return Horizon(p).run(warm, alternative);
}

double horizon_objective(const HorizonProblem& p, const std::vector<VecN>& U) { return Horizon(p).merit(U, nullptr); }

}  // namespace slithers::optim::detail
