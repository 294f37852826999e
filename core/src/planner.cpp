#include "slithers/core/optim/planner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "planner_problem.hpp"

namespace slithers::optim {

using detail::VecN;

namespace {

/// Per-step box (planner.hpp): the bounds on u(k) given the history.
struct Box {
  VecN lower, upper;
};

}  // namespace

namespace {

/// [lo, hi] intersected with [a, b] (a bound of kind k); if they do not meet, the point of
/// [lo, hi] nearest [a, b]: the rate bounds of a history outside [a, b] are kept, so the step
/// moves back towards [a, b] as fast as they allow. klo/khi: which limit made each side.
void intersect(double& lo, double& hi, LimitKind& klo, LimitKind& khi, double a, double b, LimitKind k) {
  const double nlo = std::max(lo, a), nhi = std::min(hi, b);
  if (nlo <= nhi) {
    if (a > lo) klo = k;
    if (b < hi) khi = k;
    lo = nlo;
    hi = nhi;
  } else if (a > hi) {
    lo = hi;
    klo = khi;
  } else {
    hi = lo;
    khi = klo;
  }
}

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
  /// Which limit made each side of the last box (bounds()).
  std::array<LimitKind, model::kMaxVariables> lower_kind{}, upper_kind{};
  /// The state the next step starts from was outside its bounds (start or measured state).
  std::vector<StateExcess> pending_excess;

  Box bounds(double h) {
    const model::RobotModel& m = *model;
    const int n = m.num_variables(), nb = m.num_base();
    Box box{VecN(n), VecN(n)};
    const double hp = h_prev > 0.0 ? h_prev : h;
    for (int i = 0; i < n; ++i) {
      const auto& v = m.variables[static_cast<std::size_t>(i)];
      const double u1 = state.u(i);
      double lo = -model::kInf, hi = model::kInf;
      LimitKind& klo = lower_kind[static_cast<std::size_t>(i)];
      LimitKind& khi = upper_kind[static_cast<std::size_t>(i)];
      klo = khi = LimitKind::kAcceleration;
      if (i < nb) {
        if (std::isfinite(v.max_acceleration)) {
          lo = u1 - v.max_acceleration * h;
          hi = u1 + v.max_acceleration * h;
        }
        intersect(lo, hi, klo, khi, v.velocity.lower, v.velocity.upper, LimitKind::kVelocity);
      } else {
        const double qd1 = (u1 - u2(i)) / hp;  // last joint velocity
        if (std::isfinite(v.max_acceleration)) {
          lo = u1 + h * (qd1 - v.max_acceleration * h);
          hi = u1 + h * (qd1 + v.max_acceleration * h);
        }
        intersect(lo, hi, klo, khi, u1 + h * v.velocity.lower, u1 + h * v.velocity.upper, LimitKind::kVelocity);
        intersect(lo, hi, klo, khi, v.position.lower, v.position.upper, LimitKind::kPosition);
      }
      box.lower(i) = lo;
      box.upper(i) = hi;
    }
    return box;
  }

  StepResult step(const lie::SE3& goal, double t, double h) {
    const auto t0 = std::chrono::steady_clock::now();
    const model::RobotModel& m = *model;
    const int n = m.num_variables(), nb = m.num_base();
    detail::StepProblem& p = problem;
    p.world_T_base_prev = state.world_T_base;
    p.world_T_goal = goal;
    p.goal_T_world = goal.inverse();
    if (options.error_model == ErrorModel::kPaper) p.log_goal = goal.log();
    p.dt = h;
    Box box = bounds(h);
    p.lower = box.lower;
    p.upper = box.upper;
    // f(u): motion (u - u1), posture (u - posture) and jerk, all separable quadratics.
    p.hdiag.resize(n);
    p.ref.resize(n);
    const VecN u1 = state.u;
    for (int i = 0; i < n; ++i) {
      const double wm = options.lambda_v(i) * options.lambda_v(i);
      const double wp = options.lambda_p(i) * options.lambda_p(i);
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
    p.kappa = options.headroom_weight;
    if (p.kappa > 0.0) {
      // The linear base velocities (every base variable after omega).
      for (int i = 1; i < nb; ++i) {
        const auto& v = m.variables[static_cast<std::size_t>(i)].velocity;
        p.soft_lower(i) = options.headroom * v.lower;
        p.soft_upper(i) = options.headroom * v.upper;
      }
    }
    // Warm start: linear extrapolation of the history.
    const VecN u0 = p.clamp(2.0 * u1 - u2);
    detail::SolveOutcome sol = options.algorithm == Algorithm::kNewton
                                   ? (options.exact_penalty_subproblem ? detail::solve_sl2qp(p, u0, multiplier)
                                                                       : detail::solve_newton(p, u0, multiplier))
                                   : detail::solve_nlopt(p, u0, options.algorithm);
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
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (std::isfinite(p.lower(i)) && sol.u(i) <= p.lower(i) + detail::bound_slack(p.lower(i)))
        r.active_bounds.push_back({i, lower_kind[k], false});
      if (std::isfinite(p.upper(i)) && sol.u(i) >= p.upper(i) - detail::bound_slack(p.upper(i)))
        r.active_bounds.push_back({i, upper_kind[k], true});
    }
    r.start_outside = std::move(pending_excess);
    pending_excess.clear();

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
  return StepPlanner(std::move(impl));
}

StepResult StepPlanner::step(const lie::SE3& world_T_goal, double t, double dt) {
  return impl_->step(world_T_goal, t, dt > 0.0 ? dt : impl_->options.dt);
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
    const StepResult r = planner.step(path[i].pose, path[i].t, step_duration(path, i, planner.options().dt));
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
