#include "slithers/core/optim/planner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "horizon_solver.hpp"
#include "planner_problem.hpp"

namespace slithers::optim {

using detail::VecN;

namespace {

/// mu of the lookahead problem's squared error term 1/2 mu ||W e||^2 per stage (planner.hpp
/// "Lookahead"). Measured on the jump path (tests/core/lookahead_test.cpp, holonomic, 1 m, N = 10):
/// mu = 0 (the exact penalty alone) 0.68x greedy's RMSE and 0.66x its largest error, 0.1: 0.52x /
/// 0.47x, 1: 0.51x / 0.43x, 10: 0.62x / 0.49x.
constexpr double kLookaheadErrorWeight = 1.0;
/// The pose-error tolerance of the horizon's stages after the first (HorizonProblem::
/// plan_tolerance; stage 0, the step that is applied, keeps PlannerOptions::tolerance): those
/// stages are only the warm start of the next step, which re-solves them, so converging their
/// multipliers to 1e-9 buys nothing the next step would keep. 1e-6 is the steady-state
/// accuracy. Measured (step_stats lookahead, N = 10): median iterations on the differential-drive
/// sine 59 -> 14, elsewhere -1 to -2; stage 0's steady error unchanged (<= 1e-10). (1e-5 would
/// save another ~15 % of the step time, steady error <= 9e-10: not taken, as nothing but the
/// measurement would justify it.)
constexpr double kLookaheadPlanTolerance = 1e-6;

}  // namespace

struct StepPlanner::Impl {
  std::shared_ptr<const model::RobotModel> model;
  PlannerOptions options;
  State state;           // world_T_base after the last step, u = u_{k-1}
  VecN u2, u3;           // u_{k-2}, u_{k-3}
  double h_prev = 0.0;   // duration of the last step
  lie::Vec6 multiplier = lie::Vec6::Zero();
  detail::StepProblem problem;
  int step_index = 0;
  /// The last box (bounds()), with which limit made each side.
  detail::StepBox box_;
  /// Lookahead: the last horizon's plan and multipliers (stage 0 applied), the next warm start.
  detail::HorizonSolution plan;
  /// The last step's warm start when it was the plan before it shifted (else empty).
  detail::HorizonSolution last_shift;
  detail::HorizonProblem horizon;
  /// The state the next step starts from was outside its bounds (start or measured state).
  std::vector<StateExcess> pending_excess;
  /// Lookahead: the last step's goal and time, and how many stages it solved (extend_horizon()).
  lie::SE3 prev_goal;
  double prev_t = 0.0;
  int prev_stages = 0;
  std::vector<path::TimedPose> extended;

  /// Where the known goals run out before the horizon does (the end of a path, or a Track preview
  /// shorter than the last one), the goals the last step's horizon had are continued with the
  /// path's last motion: each further goal is the one before moved by the last step's
  /// displacement (G_{j+1} = G_j (G_{j-1}^-1 G_j)), one step duration later. They are a terminal
  /// term only: stage 0 is still this step's goal, StepResult::horizon still counts the known
  /// goals, and a horizon never grows beyond the last step's this way. Without it the horizon's
  /// end reached the applied step: the plan over the last stages is shaped by having no future
  /// (a free end), and following it put joint jerks of 6-60 rad/s^3 into the last second of the
  /// paper paths at N = 10 (steady window elsewhere <= 1.6); with it <= 1.7 there, RMSE the same.
  /// (Holding the last goal instead is a sudden stop: 150-250 rad/s^3.)
  std::span<const path::TimedPose> extend_horizon(const lie::SE3& goal, double t, std::span<const path::TimedPose> known) {
    const int target = std::min(options.lookahead, prev_stages);
    const int stages = static_cast<int>(known.size()) + 1;
    if (stages >= target || (stages == 1 && plan.u.empty())) return known;
    extended.assign(known.begin(), known.end());
    lie::SE3 a = stages >= 3 ? known[known.size() - 2].pose : stages == 2 ? goal : prev_goal;
    double ta = stages >= 3 ? known[known.size() - 2].t : stages == 2 ? t : prev_t;
    lie::SE3 b = stages >= 2 ? known.back().pose : goal;
    double tb = stages >= 2 ? known.back().t : t;
    if (!(tb > ta)) return known;
    const lie::SE3 delta = a.inverse() * b;
    while (static_cast<int>(extended.size()) + 1 < target) {
      const lie::SE3 c = b * delta;
      const double tc = tb + (tb - ta);
      extended.push_back({tc, c});
      ta = tb;
      tb = tc;
      b = c;
    }
    return extended;
  }

  /// The per-step box of the next step (planner.hpp "Per-step box"), in `box_`.
  const detail::StepBox& bounds(double h) {
    detail::step_box(*model, state.u, u2, h, h_prev > 0.0 ? h_prev : h, box_);
    return box_;
  }

  /// One lookahead step over `goal` and `ahead` (planner.hpp "Lookahead"), warm-started from the
  /// last plan shifted by one; `problem` already holds this step's greedy problem (stage 0).
  detail::SolveOutcome solve_horizon(const lie::SE3& goal, double h, std::span<const path::TimedPose> ahead,
                                     double t) {
    detail::HorizonProblem& hp = horizon;
    hp.model = model.get();
    hp.error_model = options.error_model;
    hp.weights = options.lambda_e;
    hp.world_T_base = state.world_T_base;
    hp.u1 = state.u;
    hp.u2 = u2;
    hp.u3 = u3;
    hp.h_prev = h_prev > 0.0 ? h_prev : h;
    hp.wm = options.lambda_v.cwiseProduct(options.lambda_v);
    hp.wp = options.lambda_p.cwiseProduct(options.lambda_p);
    hp.posture = options.posture;
    hp.lambda_j = options.lambda_j;
    hp.kappa = options.headroom_weight;  // scaled per stage by base_step_scale (horizon_solver.cpp)
    hp.singularity = problem.singularity;
    hp.soft_lower = problem.soft_lower;
    hp.soft_upper = problem.soft_upper;
    hp.tolerance = options.tolerance;
    hp.plan_tolerance = kLookaheadPlanTolerance;
    hp.max_iterations = options.max_iterations;
    hp.error_weight = kLookaheadErrorWeight;
    hp.stages.resize(ahead.size() + 1);
    double t_before = t;
    for (std::size_t i = 0; i < hp.stages.size(); ++i) {
      detail::HorizonStage& s = hp.stages[i];
      s.world_T_goal = i == 0 ? goal : ahead[i - 1].pose;
      s.goal_T_world = s.world_T_goal.inverse();
      if (options.error_model == ErrorModel::kPaper) s.log_goal = s.world_T_goal.log();
      s.h = i == 0 ? h : ahead[i - 1].t - t_before;
      if (i > 0) t_before = ahead[i - 1].t;
    }
    // Warm start: the last plan shifted by one, extrapolated past its end (base velocities held,
    // joints at their last velocity; measured: 11 iterations per steady step against 19 when the
    // new stage was a greedy step's solution); none: the greedy plan over the horizon (below).
    detail::HorizonSolution warm;
    if (!plan.u.empty()) {
      const int nb = model->num_base();
      const std::size_t last = plan.u.size() - 1;
      for (std::size_t i = 1; i <= hp.stages.size(); ++i) {
        if (i <= last) {
          warm.u.push_back(plan.u[i]);
        } else {
          VecN u = warm.u.empty() ? plan.u[last] : warm.u.back();
          const VecN& before = warm.u.size() >= 2 ? warm.u[warm.u.size() - 2] : plan.u[last > 0 ? last - 1 : 0];
          const int nj = static_cast<int>(u.size()) - nb;
          u.tail(nj) += u.tail(nj) - before.tail(nj);
          warm.u.push_back(u);
        }
        warm.y.push_back(plan.y[std::min(i, last)]);
      }
    } else {
      // No plan to shift (the first step, or the one after a greedy step): the greedy plan over
      // the horizon, each stage's step solved after the one before by a copy of this planner with
      // lookahead 1. Measured against holding the history over the stages (step_stats lookahead,
      // N = 10): paper RMSE relative to greedy 1.054 -> 0.999 (NH vertical helix dt 0.1), 1.027
      // -> 0.983 (NH sine 0.1), 0.995 -> 0.934 (NH sine 0.2), 0.955 -> 0.918 (H vertical helix
      // 0.1), within +-0.01 on the others; jump paths 0.50x / 0.49x greedy. Its cost, N greedy
      // steps, is paid only here.
      Impl greedy = *this;
      greedy.options.lookahead = 1;
      for (const detail::HorizonStage& s : hp.stages) {
        const StepResult r = greedy.step(s.world_T_goal, t, s.h, {});
        warm.u.push_back(r.u);
        warm.y.push_back(greedy.multiplier);
      }
    }
    // A second warm start: the shifted plan plus the correction the last solve made to its own
    // shifted warm start (stage by stage), i.e. the plan extrapolated in time at a fixed place in
    // the horizon. Where the plan is stationary in time the correction is 0; where it is
    // stationary relative to the horizon (its end shaped by the horizon's end), the shift is what
    // the last solve undid and this is the last plan unshifted. The solve starts from whichever of
    // the two has the lower objective.
    detail::HorizonSolution alt;
    const bool have_alt = !last_shift.u.empty() && last_shift.u.size() == warm.u.size() &&
                          plan.u.size() == warm.u.size() && plan.y.size() == warm.y.size() &&
                          plan.status == StepStatus::kConverged;
    if (have_alt) {
      alt = warm;
      for (std::size_t i = 0; i < alt.u.size(); ++i) {
        alt.u[i] += plan.u[i] - last_shift.u[i];
        alt.y[i] += plan.y[i] - last_shift.y[i];
        if (alt.y[i].norm() > 1.0) alt.y[i].normalize();
      }
    }
    if (!plan.u.empty())
      last_shift = warm;
    else
      last_shift = {};
    plan = detail::solve_horizon(hp, warm, have_alt ? &alt : nullptr);
    detail::SolveOutcome out;
    out.u = plan.u.front();
    out.multiplier = plan.y.front();
    out.iterations = plan.iterations;
    out.status = plan.status;
    return out;
  }

  StepResult step(const lie::SE3& goal, double t, double h, std::span<const path::TimedPose> preview) {
    const auto t0 = std::chrono::steady_clock::now();
    const model::RobotModel& m = *model;
    const int n = m.num_variables(), nb = m.num_base();
    detail::StepProblem& p = problem;
    p.world_T_base_prev = state.world_T_base;
    p.world_T_goal = goal;
    p.goal_T_world = goal.inverse();
    if (options.error_model == ErrorModel::kPaper) p.log_goal = goal.log();
    p.dt = h;
    const detail::StepBox& box = bounds(h);
    p.lower = box.lower;
    p.upper = box.upper;
    // f(u): motion (u - u1), posture (u - posture) and jerk, all separable quadratics.
    p.hdiag.resize(n);
    p.ref.resize(n);
    const VecN u1 = state.u;
    for (int i = 0; i < n; ++i) {
      const double wm = options.lambda_v(i) * options.lambda_v(i);
      const double wp = options.lambda_p(i) * options.lambda_p(i) * (i < nb ? detail::base_step_scale(h) : 1.0);
      double jerk_ref, jerk_scale;
      if (i < nb) {  // base velocity: jerk = (u - 2 u1 + u2) / h^2
        jerk_ref = 2.0 * u1(i) - u2(i);
        jerk_scale = h * h;
      } else {  // joint position: jerk = (q - 3 q1 + 3 q2 - q3) / h^3
        jerk_ref = 3.0 * u1(i) - 3.0 * u2(i) + u3(i);
        jerk_scale = h * h * h;
      }
      const double wj = (options.lambda_j / jerk_scale) * (options.lambda_j / jerk_scale);
      // A tiny floor keeps the Hessian positive definite when every weight of a variable is 0.
      const double hsum = std::max(wm + wp + wj, 1e-12);
      p.hdiag(i) = hsum;
      p.ref(i) = (wm * u1(i) + wp * options.posture(i) + wj * jerk_ref) / hsum;
    }
    p.soft_lower = VecN::Constant(n, -model::kInf);
    p.soft_upper = VecN::Constant(n, model::kInf);
    p.kappa = options.headroom_weight * detail::base_step_scale(h);
    if (p.kappa > 0.0) {
      // The linear base velocities (every base variable after omega).
      for (int i = 1; i < nb; ++i) {
        const auto& v = m.variables[static_cast<std::size_t>(i)].velocity;
        p.soft_lower(i) = options.headroom * v.lower;
        p.soft_upper(i) = options.headroom * v.upper;
      }
    }
    // The horizon: this goal and the preview's first lookahead - 1 (while their times increase,
    // by at most kMaxStepDuration).
    int stages = 1;
    if (options.lookahead > 1) {
      double t_before = t;
      for (const auto& g : preview) {
        if (stages >= options.lookahead || !(g.t > t_before && g.t - t_before <= path::kMaxStepDuration)) break;
        t_before = g.t;
        ++stages;
      }
    }
    detail::SolveOutcome sol;
    // The horizon solved: the known goals, continued past their end if they ran out.
    const auto known = preview.first(static_cast<std::size_t>(stages - 1));
    const auto horizon_goals = options.lookahead > 1 && stages == static_cast<int>(preview.size()) + 1
                                   ? extend_horizon(goal, t, known)
                                   : known;
    const int solved_stages = static_cast<int>(horizon_goals.size()) + 1;
    if (solved_stages > 1) {
      sol = solve_horizon(goal, h, horizon_goals, t);
    } else {
      plan.u.clear();
      plan.y.clear();
      last_shift = {};
      // Warm start: linear extrapolation of the history.
      const VecN u0 = p.clamp(2.0 * u1 - u2);
      sol = options.algorithm == Algorithm::kNewton
                ? (options.exact_penalty_subproblem ? detail::solve_sl2qp(p, u0, multiplier)
                                                    : detail::solve_newton(p, u0, multiplier))
                : detail::solve_nlopt(p, u0, options.algorithm);
    }
    if (!sol.u.allFinite() || sol.status == StepStatus::kFailed) {
      sol.u = p.clamp(u1);
      sol.status = StepStatus::kFailed;
      sol.multiplier.setZero();
    }
    multiplier = sol.multiplier;

    StepResult r;
    r.step = step_index++;
    r.t = t;
    r.u = sol.u;
    r.world_T_base = kinematics::advance_base(m, state.world_T_base, sol.u.head(nb), h);
    r.world_T_ee = r.world_T_base * kinematics::arm_fk(m, sol.u.tail(m.num_joints()));
    r.world_T_goal = goal;
    r.position_error = (goal.translation() - r.world_T_ee.translation()).norm();
    r.rotation_error = lie::so3_angle(goal.rotation(), r.world_T_ee.rotation());
    r.iterations = sol.iterations;
    r.status = sol.status;
    r.horizon = stages;
    prev_goal = goal;
    prev_t = t;
    prev_stages = solved_stages;
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (std::isfinite(p.lower(i)) && sol.u(i) <= p.lower(i) + detail::bound_slack(p.lower(i)))
        r.active_bounds.push_back({i, box.lower_kind[k], false});
      if (std::isfinite(p.upper(i)) && sol.u(i) >= p.upper(i) - detail::bound_slack(p.upper(i)))
        r.active_bounds.push_back({i, box.upper_kind[k], true});
    }
    r.start_outside = std::move(pending_excess);
    pending_excess.clear();
    if (r.status != StepStatus::kConverged) {
      kinematics::StepKinematics kin;
      kinematics::step_fk_jacobian(m, state.world_T_base, sol.u, h, kin);
      r.singular_value_ratio = singular_value_ratio(options.lambda_e, kin.J_body);
    }

    u3 = u2;
    u2 = u1;
    state.u = sol.u;
    state.world_T_base = r.world_T_base;
    h_prev = h;
    r.solve_time_us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }
};

StepPlanner::StepPlanner(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
StepPlanner::~StepPlanner() = default;
StepPlanner::StepPlanner(StepPlanner&&) noexcept = default;
StepPlanner& StepPlanner::operator=(StepPlanner&&) noexcept = default;

Result<StepPlanner> StepPlanner::create(std::shared_ptr<const model::RobotModel> model, const PlannerOptions& options,
                                        const State& start) {
  if (!model) return invalid_argument("model: missing");
  if (auto s = model::validate(*model); !s) return within(s.error(), "model");
  if (auto s = validate(start, *model); !s) return within(s.error(), "start");
  auto resolved = resolve(options, *model, &start);
  if (!resolved) return within(std::move(resolved).error(), "options");
  return from_checked(std::move(model), *resolved, start);
}

Result<StepPlanner> StepPlanner::create(std::shared_ptr<const model::RobotModel> model, const ResolvedOptions& options,
                                        const State& start) {
  if (!model) return invalid_argument("model: missing");
  if (options.num_variables() != model->num_variables()) {
    return invalid_field("options", fmt::format("resolved for a model of {} variables, this one has {}",
                                                options.num_variables(), model->num_variables()));
  }
  if (auto s = validate(start, *model); !s) return within(s.error(), "start");
  return from_checked(std::move(model), options, start);
}

StepPlanner StepPlanner::from_checked(std::shared_ptr<const model::RobotModel> model, const PlannerOptions& options,
                                      const State& start) {
  auto impl = std::make_unique<Impl>();
  impl->model = std::move(model);
  impl->options = options;
  impl->state = start;
  impl->u2 = start.u;
  impl->u3 = start.u;
  impl->pending_excess = state_excess(start, *impl->model);
  impl->problem.model = impl->model.get();
  impl->problem.error_model = impl->options.error_model;
  impl->problem.weights = impl->options.lambda_e;
  impl->problem.tolerance = impl->options.tolerance;
  impl->problem.max_iterations = impl->options.max_iterations;
  impl->problem.singularity.weight = impl->options.singularity_weight;
  impl->problem.singularity.margin = impl->options.singularity_margin;
  impl->problem.singularity.inv_length = 1.0 / detail::arm_length_scale(*impl->model);
  return StepPlanner(std::move(impl));
}

namespace {

/// step()'s duration: options.dt for dt <= 0 (or NaN), at most kMaxStepDuration.
double step_dt(double dt, double options_dt) {
  return dt > 0.0 ? std::min(dt, path::kMaxStepDuration) : options_dt;
}

}  // namespace

StepResult StepPlanner::step(const lie::SE3& world_T_goal, double t, double dt) {
  return impl_->step(world_T_goal, t, step_dt(dt, impl_->options.dt), {});
}

StepResult StepPlanner::step(const lie::SE3& world_T_goal, double t, double dt,
                             std::span<const path::TimedPose> preview) {
  return impl_->step(world_T_goal, t, step_dt(dt, impl_->options.dt), preview);
}

Status StepPlanner::set_measured_state(const State& measured) {
  if (auto s = validate(measured, *impl_->model); !s) return within(s.error(), "measured");
  impl_->state = measured;
  impl_->pending_excess = state_excess(measured, *impl_->model);
  return {};
}

const State& StepPlanner::state() const { return impl_->state; }
const model::RobotModel& StepPlanner::model() const { return *impl_->model; }
const PlannerOptions& StepPlanner::options() const { return impl_->options; }

Result<PlanSummary> plan(std::shared_ptr<const model::RobotModel> model, const path::Path& path,
                         const PlannerOptions& options, const State& start, const StepCallback& on_step) {
  if (auto s = path::validate(path); !s) return within(s.error(), "path");
  auto planner = StepPlanner::create(std::move(model), options, start);
  if (!planner) return planner.error();
  return run(*planner, path, on_step);
}

double step_duration(const path::Path& path, std::size_t i, double first_dt) {
  return i == 0 ? first_dt : path[i].t - path[i - 1].t;
}

PlanSummary run(StepPlanner& planner, const path::Path& path, const StepCallback& on_step) {
  PlanSummary summary;
  for (std::size_t i = 0; i < path.size(); ++i) {
    const StepResult r = planner.step(path[i].pose, path[i].t, step_duration(path, i, planner.options().dt),
                                      std::span<const path::TimedPose>(path).subspan(i + 1));
    ++summary.steps_solved;
    if (on_step && !on_step(r)) {
      summary.cancelled = true;
      break;
    }
  }
  return summary;
}

Result<std::vector<StepResult>> plan_all(std::shared_ptr<const model::RobotModel> model, const path::Path& path,
                                         const PlannerOptions& options, const State& start) {
  std::vector<StepResult> steps;
  steps.reserve(path.size());
  auto r = plan(std::move(model), path, options, start, [&](const StepResult& s) {
    steps.push_back(s);
    return true;
  });
  if (!r) return r.error();
  return steps;
}

}  // namespace slithers::optim
