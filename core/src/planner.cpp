#include "slithers/core/optim/planner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "planner_problem.hpp"

namespace slithers::optim {

using detail::VecN;

std::string_view to_string(ErrorModel m) noexcept { return m == ErrorModel::kGeodesic ? "geodesic" : "paper"; }

Result<ErrorModel> parse_error_model(std::string_view text) {
  if (text == "geodesic") return ErrorModel::kGeodesic;
  if (text == "paper") return ErrorModel::kPaper;
  return invalid_argument(fmt::format("error model: expected geodesic or paper, got '{}'", text));
}

std::string_view to_string(Algorithm a) noexcept {
  switch (a) {
    case Algorithm::kNewton: return "newton";
    case Algorithm::kNloptSlsqp: return "slsqp";
    case Algorithm::kNloptLbfgs: return "lbfgs";
    case Algorithm::kNloptMma: return "mma";
    case Algorithm::kNloptCcsaq: return "ccsaq";
  }
  return "unknown";
}

Result<Algorithm> parse_algorithm(std::string_view text) {
  if (text.starts_with("nlopt_")) text.remove_prefix(6);
  if (text == "newton") return Algorithm::kNewton;
  if (text == "slsqp") return Algorithm::kNloptSlsqp;
  if (text == "lbfgs") return Algorithm::kNloptLbfgs;
  if (text == "mma") return Algorithm::kNloptMma;
  if (text == "ccsaq") return Algorithm::kNloptCcsaq;
  return invalid_argument(
      fmt::format("algorithm: expected newton, slsqp, lbfgs, mma or ccsaq, got '{}'", text));
}

std::string_view to_string(StepStatus s) noexcept {
  switch (s) {
    case StepStatus::kConverged: return "converged";
    case StepStatus::kBestEffort: return "best_effort";
    case StepStatus::kMaxIterations: return "max_iterations";
    case StepStatus::kFailed: return "failed";
  }
  return "unknown";
}

std::string_view to_string(LimitKind k) noexcept {
  switch (k) {
    case LimitKind::kPosition: return "position";
    case LimitKind::kVelocity: return "velocity";
    case LimitKind::kAcceleration: return "acceleration";
  }
  return "unknown";
}

Result<LimitKind> parse_limit_kind(std::string_view text) {
  for (const auto k : {LimitKind::kPosition, LimitKind::kVelocity, LimitKind::kAcceleration}) {
    if (text == to_string(k)) return k;
  }
  return invalid_argument(fmt::format("limit kind: expected position, velocity or acceleration, got '{}'", text));
}

namespace {

constexpr double kDefaultPostureWeight = 0.3;
/// A value within this (relative) of a bound is at it; beyond it, outside.
constexpr double kBoundTolerance = 1e-9;
double bound_slack(double bound) { return kBoundTolerance * (1.0 + std::abs(bound)); }
/// Default headroom weight on a holonomic base's linear velocities (measured: with it, the
/// holonomic vertical helix, whose 2.5 m/s exceeds either axis' 2 m/s, turns the base so that
/// both axes share the speed instead of saturating one and losing the path).
constexpr double kDefaultHolonomicHeadroomWeight = 3.0;

Status check_weights(const Eigen::VectorXd& w, int n, const char* field) {
  if (w.size() != n) return invalid_argument(fmt::format("options.{}: expected {} values, got {}", field, n, w.size()));
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(w(i)) || w(i) < 0.0)
      return invalid_argument(fmt::format("options.{}[{}]: must be finite and >= 0, got {}", field, i, w(i)));
  }
  return {};
}

}  // namespace

Result<PlannerOptions> resolve(const PlannerOptions& in, const model::RobotModel& model, const State* start) {
  PlannerOptions o = in;
  const int n = model.num_variables();
  const int nb = model.num_base();
  if (!std::isfinite(o.dt) || o.dt <= 0.0 || o.dt > 60.0)
    return invalid_argument(fmt::format("options.dt: must be in (0, 60] s, got {}", o.dt));
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(o.lambda_e(i)) || o.lambda_e(i) <= 0.0)
      return invalid_argument(fmt::format("options.lambda_e[{}]: must be finite and > 0, got {}", i, o.lambda_e(i)));
  }
  if (o.lambda_v.size() == 0) {
    // The paper's pattern (Section IV: 1.0 per base variable, 0.25 for the first two arm joints,
    // 0.1 for the others) scaled by kMotionScale: with the paper's weights as squared motion
    // penalties the base is too stiff against the posture term and the arm winds up against its
    // bounds (measured: steady error up to 1 m on the vertical helix); 0.3 tracks every case.
    constexpr double kMotionScale = 0.3;
    o.lambda_v.resize(n);
    for (int i = 0; i < n; ++i) o.lambda_v(i) = kMotionScale * (i < nb ? 1.0 : (i < nb + 2 ? 0.25 : 0.1));
  }
  if (auto s = check_weights(o.lambda_v, n, "lambda_v"); !s) return s.error();
  if (o.lambda_p.size() == 0) {
    // Posture: a uniform pull of every variable towards the posture (base velocities towards
    // rest, joints towards the home posture) - what keeps the reference on its paths (PAPER.md).
    o.lambda_p = Eigen::VectorXd::Constant(n, kDefaultPostureWeight);
  }
  if (auto s = check_weights(o.lambda_p, n, "lambda_p"); !s) return s.error();
  if (o.posture.size() == 0) {
    // The model's own home posture; else where the arm starts (base at rest), inside the limits.
    if (model.home_posture.size() == n) {
      o.posture = model.home_posture;
    } else {
      o.posture = Eigen::VectorXd::Zero(n);
      if (start != nullptr && start->u.size() == n) o.posture.tail(n - nb) = start->u.tail(n - nb);
      for (int i = 0; i < n; ++i) {
        const auto& v = model.variables[static_cast<std::size_t>(i)];
        const model::Interval& iv = i < nb ? v.velocity : v.position;
        if (std::isfinite(o.posture(i))) o.posture(i) = std::clamp(o.posture(i), iv.lower, iv.upper);
      }
    }
  }
  if (o.posture.size() != n)
    return invalid_argument(fmt::format("options.posture: expected {} values, got {}", n, o.posture.size()));
  for (int i = 0; i < n; ++i) {
    const auto& v = model.variables[static_cast<std::size_t>(i)];
    const model::Interval& iv = i < nb ? v.velocity : v.position;
    if (!std::isfinite(o.posture(i)) || !iv.contains(o.posture(i)))
      return invalid_argument(fmt::format("options.posture[{}] ({}): must be finite and within [{}, {}], got {}", i,
                                          v.name, iv.lower, iv.upper, o.posture(i)));
  }
  if (!std::isfinite(o.headroom) || o.headroom <= 0.0 || o.headroom > 1.0)
    return invalid_argument(fmt::format("options.headroom: must be in (0, 1], got {}", o.headroom));
  if (std::isnan(o.headroom_weight) || o.headroom_weight == model::kInf ||
      (o.headroom_weight < 0.0 && o.headroom_weight != -1.0))
    return invalid_argument(fmt::format(
        "options.headroom_weight: must be finite and >= 0 (or -1 for the default), got {}", o.headroom_weight));
  if (o.headroom_weight < 0.0)
    o.headroom_weight = model.base_kind == model::BaseKind::kHolonomic ? kDefaultHolonomicHeadroomWeight : 0.0;
  if (!std::isfinite(o.lambda_j) || o.lambda_j < 0.0)
    return invalid_argument(fmt::format("options.lambda_j: must be finite and >= 0, got {}", o.lambda_j));
  if (!std::isfinite(o.tolerance) || o.tolerance < 1e-15 || o.tolerance > 1.0)
    return invalid_argument(fmt::format("options.tolerance: must be in [1e-15, 1], got {}", o.tolerance));
  if (o.max_iterations < 1 || o.max_iterations > 100000)
    return invalid_argument(fmt::format("options.max_iterations: must be in [1, 100000], got {}", o.max_iterations));
  return o;
}

State zero_state(const model::RobotModel& model) {
  return State{lie::SE3::identity(), Eigen::VectorXd::Zero(model.num_variables())};
}

Status validate(const State& s, const model::RobotModel& model, std::string_view field) {
  const int n = model.num_variables();
  if (s.u.size() != n) return invalid_argument(fmt::format("{}.u: expected {} values, got {}", field, n, s.u.size()));
  const lie::Mat3& R = s.world_T_base.rotation();
  if (!R.allFinite() || !s.world_T_base.translation().allFinite())
    return invalid_argument(fmt::format("{}.base_pose: must be finite", field));
  if ((R.transpose() * R - lie::Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0.0)
    return invalid_argument(fmt::format("{}.base_pose: rotation is not orthonormal", field));
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(s.u(i))) {
      return invalid_argument(fmt::format("{}.u[{}] ({}): must be finite, got {}", field, i,
                                          model.variables[static_cast<std::size_t>(i)].name, s.u(i)));
    }
  }
  return {};
}

std::vector<StateExcess> state_excess(const State& s, const model::RobotModel& model) {
  std::vector<StateExcess> out;
  const int nb = model.num_base();
  for (int i = 0; i < s.u.size() && i < model.num_variables(); ++i) {
    const auto& v = model.variables[static_cast<std::size_t>(i)];
    const bool base = i < nb;
    const model::Interval& iv = base ? v.velocity : v.position;
    const double x = s.u(i);
    const LimitKind kind = base ? LimitKind::kVelocity : LimitKind::kPosition;
    if (x > iv.upper + bound_slack(iv.upper)) out.push_back({i, kind, x - iv.upper});
    if (x < iv.lower - bound_slack(iv.lower)) out.push_back({i, kind, x - iv.lower});
  }
  return out;
}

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
      if (std::isfinite(p.lower(i)) && sol.u(i) <= p.lower(i) + bound_slack(p.lower(i)))
        r.active_bounds.push_back({i, lower_kind[k], false});
      if (std::isfinite(p.upper(i)) && sol.u(i) >= p.upper(i) - bound_slack(p.upper(i)))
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
  if (auto s = model::validate(*model); !s) return s.error();
  if (auto s = validate(start, *model); !s) return s.error();
  auto resolved = resolve(options, *model, &start);
  if (!resolved) return resolved.error();
  auto impl = std::make_unique<Impl>();
  impl->model = std::move(model);
  impl->options = std::move(resolved).value();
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
  if (auto s = validate(measured, *impl_->model, "measured"); !s) return s;
  impl_->state = measured;
  impl_->pending_excess = state_excess(measured, *impl_->model);
  return {};
}

const State& StepPlanner::state() const { return impl_->state; }
const model::RobotModel& StepPlanner::model() const { return *impl_->model; }
const PlannerOptions& StepPlanner::options() const { return impl_->options; }

Result<PlanSummary> plan(std::shared_ptr<const model::RobotModel> model, const path::Path& path,
                         const PlannerOptions& options, const State& start, const StepCallback& on_step) {
  if (auto s = path::validate(path); !s) return s.error();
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
