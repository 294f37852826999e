/// @file metrics.cpp
/// Table I metrics on proper definitions (see metrics.hpp). Two implementations of the
/// derivative chains share only the per-window bookkeeping: compute() differences whole columns
/// of the trajectory, Accumulator carries the last samples of each variable from step to step.
/// Both perform the same floating-point operations in the same order, so their results are equal
/// bit for bit (tested).
///
/// Finite differences (backward, h_k = t_k - t_{k-1}; a non-positive or non-finite h_k gives NaN):
///   D1_k = (x_k - x_{k-1}) / h_k,  D2_k = (D1_k - D1_{k-1}) / h_k,  D3_k = (D2_k - D2_{k-1}) / h_k
/// which for a uniform step are the plain D^n x / h^n. Joints (x = q): velocity D1 (k >= 1),
/// acceleration D2 (k >= 2), jerk D3 (k >= 3). Base variables (x = u, already a velocity):
/// velocity u (k >= 0), acceleration (k >= 1), jerk (k >= 2). Maxima are of absolute values, and
/// a NaN anywhere makes the maximum NaN (it is not silently skipped).
///
/// Bound violations use the same differences but with the start state as history: before step 0
/// the robot is at rest in its start state (u_{-1} = start.u, joint velocity 0). The duration of
/// step 0 is not part of a StepResult; it is taken as t_1 - t_0 (the planner's dt for generated
/// paths). With a single step its rate bounds are not checked (only the intervals on u and q).

#include "slithers/core/metrics/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace slithers::metrics {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// A value counts as outside a bound when it is past it by more than this, relative to the
/// bound's scale (max(1, |bound|)): the planner's own boxes are exact up to rounding.
constexpr double kBoundTolerance = 1e-9;
/// t >= steady_start is tested with this slack (relative), so that a time that is k * dt up to
/// rounding lands on the intended side.
constexpr double kSteadyTimeTolerance = 1e-9;

/// m = max(m, |x|), with NaN absorbing.
void update_max(double& m, double x) {
  if (std::isnan(m)) return;
  const double a = std::abs(x);
  if (std::isnan(a) || a > m) m = a;
}

double value_at(const Eigen::VectorXd& u, int i) { return i < u.size() ? u[i] : kNaN; }

/// Backward difference; NaN when the step duration is not positive.
double diff(double x, double x_prev, double h) { return h > 0.0 ? (x - x_prev) / h : kNaN; }

double bound_slack(double bound) { return kBoundTolerance * std::max(1.0, std::abs(bound)); }

bool beyond_interval(const model::Interval& iv, double x) {
  if (std::isnan(x)) return iv.bounded();
  if (iv.lower > -model::kInf && x < iv.lower - bound_slack(iv.lower)) return true;
  if (iv.upper < model::kInf && x > iv.upper + bound_slack(iv.upper)) return true;
  return false;
}

bool beyond_magnitude(double max_abs, double x) {
  if (!(max_abs < model::kInf)) return false;
  return !(std::abs(x) <= max_abs + bound_slack(max_abs));
}

double position_error(const optim::StepResult& s) {
  return (s.world_T_goal.translation() - s.world_T_ee.translation()).norm();
}

double rotation_error(const optim::StepResult& s) {
  return lie::so3_angle(s.world_T_goal.rotation(), s.world_T_ee.rotation());
}

bool in_steady(double t, double steady_start) {
  return t >= steady_start - kSteadyTimeTolerance * std::max(1.0, std::abs(steady_start));
}

/// Running sums of one window.
struct WindowAcc {
  std::size_t steps = 0;
  double sum_pos2 = 0.0;
  double sum_rot2 = 0.0;
  double max_pos = 0.0;
  double max_rot = 0.0;
  std::vector<VariableStats> vars;

  explicit WindowAcc(const model::RobotModel& model) {
    vars.resize(model.variables.size());
    for (std::size_t i = 0; i < vars.size(); ++i) vars[i].name = model.variables[i].name;
  }

  void add_errors(double pos, double rot) {
    ++steps;
    sum_pos2 += pos * pos;
    sum_rot2 += rot * rot;
    update_max(max_pos, pos);
    update_max(max_rot, rot);
  }

  /// Derivatives of variable i at one step; `have` = how many of (vel, acc, jerk) exist there.
  void add_derivatives(std::size_t i, int have, double vel, double acc, double jerk) {
    if (have >= 1) update_max(vars[i].max_velocity, vel);
    if (have >= 2) update_max(vars[i].max_acceleration, acc);
    if (have >= 3) update_max(vars[i].max_jerk, jerk);
  }

  Window finish() const {
    Window w;
    w.steps = steps;
    if (steps > 0) {
      w.position_rmse = std::sqrt(sum_pos2 / static_cast<double>(steps));
      w.rotation_rmse = std::sqrt(sum_rot2 / static_cast<double>(steps));
    }
    w.max_position_error = max_pos;
    w.max_rotation_error = max_rot;
    w.variables = vars;
    return w;
  }
};

/// How many derivatives variable i has at step k (k = 0-based index of the solved step).
int derivatives_available(bool is_base, std::size_t k) {
  const auto kk = static_cast<int>(std::min<std::size_t>(k, 3));
  return std::min(3, is_base ? kk + 1 : kk);
}

/// History for the bound checks: the previous u and the previous joint velocities.
struct BoundHistory {
  Eigen::VectorXd u;
  Eigen::VectorXd joint_velocity;
};

BoundHistory start_history(const model::RobotModel& model, const optim::State& start) {
  const int nv = model.num_variables();
  BoundHistory h;
  h.u.resize(nv);
  for (int i = 0; i < nv; ++i) h.u[i] = value_at(start.u, i);
  h.joint_velocity = Eigen::VectorXd::Zero(nv);  // at rest before the first step
  return h;
}

/// Checks one step against every bound and advances the history. `rates`: whether the step's
/// duration h is known (velocity of joints, accelerations).
bool step_violates(const model::RobotModel& model, const Eigen::VectorXd& u, double h, bool rates,
                   BoundHistory& hist) {
  const int nv = model.num_variables();
  const int nb = std::min(model.num_base(), nv);
  bool bad = u.size() != nv;
  for (int i = 0; i < nv; ++i) {
    const model::Variable& var = model.variables[static_cast<std::size_t>(i)];
    const double x = value_at(u, i);
    if (!std::isfinite(x)) bad = true;
    if (i < nb) {
      // A base variable is a velocity: its interval bounds u itself, max_acceleration bounds Du/h.
      bad = beyond_interval(var.velocity, x) || bad;
      if (rates) bad = beyond_magnitude(var.max_acceleration, diff(x, hist.u[i], h)) || bad;
    } else {
      // A joint: position interval on q, velocity interval on Dq/h, max_acceleration on D^2q/h^2.
      bad = beyond_interval(var.position, x) || bad;
      if (rates) {
        const double vel = diff(x, hist.u[i], h);
        bad = beyond_interval(var.velocity, vel) || bad;
        bad = beyond_magnitude(var.max_acceleration, diff(vel, hist.joint_velocity[i], h)) || bad;
        hist.joint_velocity[i] = vel;
      }
    }
    hist.u[i] = x;
  }
  return bad;
}

double median_of_sorted(const std::vector<double>& v) {
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Nearest-rank percentile: the smallest sample with at least p of the samples at or below it.
double percentile_of_sorted(const std::vector<double>& v, double p) {
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  return v[std::clamp<std::size_t>(rank, 1, v.size()) - 1];
}

struct Totals {
  std::vector<double> solve_us;  // in step order
  double solve_sum = 0.0;
  double iteration_sum = 0.0;
  std::size_t converged = 0;
  std::size_t steady_unconverged = 0;
  std::size_t violations = 0;
  int min_horizon = 0, max_horizon = 0;

  void add(const optim::StepResult& s, bool steady) {
    min_horizon = solve_us.empty() ? s.horizon : std::min(min_horizon, s.horizon);
    max_horizon = solve_us.empty() ? s.horizon : std::max(max_horizon, s.horizon);
    solve_us.push_back(s.solve_time_us);
    solve_sum += s.solve_time_us;
    iteration_sum += s.iterations;
    if (s.status == optim::StepStatus::kConverged) {
      ++converged;
    } else if (steady) {
      ++steady_unconverged;
    }
  }
};

Metrics assemble(const model::RobotModel& model, const WindowAcc& whole, const WindowAcc& steady,
                 const Totals& totals, double steady_start) {
  Metrics m;
  m.whole = whole.finish();
  m.steady = steady.finish();
  m.steady_start = steady_start;
  const std::size_t n = totals.solve_us.size();
  if (n > 0) {
    m.mean_solve_us = totals.solve_sum / static_cast<double>(n);
    std::vector<double> sorted = totals.solve_us;
    std::sort(sorted.begin(), sorted.end());
    m.median_solve_us = median_of_sorted(sorted);
    m.p99_solve_us = percentile_of_sorted(sorted, 0.99);
    m.mean_iterations = totals.iteration_sum / static_cast<double>(n);
  }
  m.converged_steps = totals.converged;
  m.steady_unconverged_steps = totals.steady_unconverged;
  m.bound_violations = totals.violations;
  m.min_horizon = totals.min_horizon;
  m.max_horizon = totals.max_horizon;

  // Table I aggregates, by variable name (built-in models: base_omega, base_v | base_vx, base_vy).
  const auto copy_stats = [&](int idx, double& vel, double& acc, double& jerk) {
    if (idx < 0 || static_cast<std::size_t>(idx) >= m.whole.variables.size()) {
      vel = acc = jerk = kNaN;
      return;
    }
    const VariableStats& s = m.whole.variables[static_cast<std::size_t>(idx)];
    vel = s.max_velocity;
    acc = s.max_acceleration;
    jerk = s.max_jerk;
  };
  int forward = model.index_of("base_v");
  if (forward < 0) forward = model.index_of("base_vx");
  copy_stats(forward, m.max_forward_velocity, m.max_forward_acceleration, m.max_forward_jerk);
  copy_stats(model.index_of("base_vy"), m.max_translation_velocity, m.max_translation_acceleration,
             m.max_translation_jerk);
  copy_stats(model.index_of("base_omega"), m.max_angular_velocity, m.max_angular_acceleration,
             m.max_angular_jerk);

  const std::size_t nv = m.whole.variables.size();
  const std::size_t nb = std::min(static_cast<std::size_t>(std::max(model.num_base(), 0)), nv);
  if (nv > nb) {
    m.max_joint_velocity = m.max_joint_acceleration = m.max_joint_jerk = 0.0;
    m.steady_max_joint_jerk = 0.0;
    for (std::size_t i = nb; i < nv; ++i) {
      update_max(m.max_joint_velocity, m.whole.variables[i].max_velocity);
      update_max(m.max_joint_acceleration, m.whole.variables[i].max_acceleration);
      update_max(m.max_joint_jerk, m.whole.variables[i].max_jerk);
      update_max(m.steady_max_joint_jerk, m.steady.variables[i].max_jerk);
    }
  } else {
    m.max_joint_velocity = m.max_joint_acceleration = m.max_joint_jerk = kNaN;
    m.steady_max_joint_jerk = kNaN;
  }
  if (nb > 0) {
    m.steady_max_base_jerk = 0.0;
    for (std::size_t i = 0; i < nb; ++i) update_max(m.steady_max_base_jerk, m.steady.variables[i].max_jerk);
  } else {
    m.steady_max_base_jerk = kNaN;
  }
  return m;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Batch form: difference whole columns.

Metrics compute(const model::RobotModel& model, const std::vector<optim::StepResult>& steps,
                const optim::State& start, double steady_start) {
  const std::size_t n = steps.size();
  const int nv = model.num_variables();
  const int nb = std::min(model.num_base(), nv);
  WindowAcc whole(model), steady(model);
  Totals totals;

  std::vector<double> h(n, kNaN);  // h[k] = t_k - t_{k-1}, k >= 1
  for (std::size_t k = 1; k < n; ++k) h[k] = steps[k].t - steps[k - 1].t;
  std::vector<char> is_steady(n);
  for (std::size_t k = 0; k < n; ++k) {
    is_steady[k] = in_steady(steps[k].t, steady_start) ? 1 : 0;
    const double pos = position_error(steps[k]);
    const double rot = rotation_error(steps[k]);
    whole.add_errors(pos, rot);
    if (is_steady[k] != 0) steady.add_errors(pos, rot);
    totals.add(steps[k], is_steady[k] != 0);
  }

  // Column i: d1 = velocity, d2 = acceleration, d3 = jerk (see the file comment).
  std::vector<double> x(n), d1(n, kNaN), d2(n, kNaN), d3(n, kNaN);
  for (int i = 0; i < nv; ++i) {
    const bool is_base = i < nb;
    std::fill(d1.begin(), d1.end(), kNaN);
    std::fill(d2.begin(), d2.end(), kNaN);
    std::fill(d3.begin(), d3.end(), kNaN);
    for (std::size_t k = 0; k < n; ++k) x[k] = value_at(steps[k].u, i);
    const std::size_t first = is_base ? 0 : 1;  // first index with a velocity
    for (std::size_t k = first; k < n; ++k) d1[k] = is_base ? x[k] : diff(x[k], x[k - 1], h[k]);
    for (std::size_t k = first + 1; k < n; ++k) d2[k] = diff(d1[k], d1[k - 1], h[k]);
    for (std::size_t k = first + 2; k < n; ++k) d3[k] = diff(d2[k], d2[k - 1], h[k]);
    const auto iu = static_cast<std::size_t>(i);
    for (std::size_t k = 0; k < n; ++k) {
      const int have = derivatives_available(is_base, k);
      whole.add_derivatives(iu, have, d1[k], d2[k], d3[k]);
      if (is_steady[k] != 0) steady.add_derivatives(iu, have, d1[k], d2[k], d3[k]);
    }
  }

  BoundHistory hist = start_history(model, start);
  for (std::size_t k = 0; k < n; ++k) {
    const double hk = k > 0 ? h[k] : (n > 1 ? h[1] : kNaN);
    const bool rates = k > 0 || n > 1;
    if (step_violates(model, steps[k].u, hk, rates, hist)) ++totals.violations;
  }
  return assemble(model, whole, steady, totals, steady_start);
}

// ---------------------------------------------------------------------------------------------
// Streaming form: per variable, the last value and the last two derivatives.

struct Accumulator::Impl {
  model::RobotModel model;
  optim::State start;
  double steady_start;
  WindowAcc whole, steady;
  Totals totals;

  std::size_t count = 0;  // steps added
  double last_t = kNaN;
  Eigen::VectorXd last_x, last_d1, last_d2;  // per variable

  BoundHistory hist;
  // Step 0 waits for step 1 for its duration (t_1 - t_0) before its bounds are checked.
  std::optional<Eigen::VectorXd> pending_first;

  Impl(const model::RobotModel& m, const optim::State& s, double ss)
      : model(m), start(s), steady_start(ss), whole(m), steady(m) {
    const int nv = m.num_variables();
    last_x = last_d1 = last_d2 = Eigen::VectorXd::Constant(nv, kNaN);
    hist = start_history(m, s);
  }
};

Accumulator::Accumulator(const model::RobotModel& model, const optim::State& start, double steady_start)
    : impl_(std::make_shared<Impl>(model, start, steady_start)) {}

void Accumulator::add(const optim::StepResult& step) {
  Impl& s = *impl_;
  const std::size_t k = s.count;
  const double h = k > 0 ? step.t - s.last_t : kNaN;
  const bool steady = in_steady(step.t, s.steady_start);

  const double pos = position_error(step);
  const double rot = rotation_error(step);
  s.whole.add_errors(pos, rot);
  if (steady) s.steady.add_errors(pos, rot);
  s.totals.add(step, steady);

  const int nv = s.model.num_variables();
  const int nb = std::min(s.model.num_base(), nv);
  for (int i = 0; i < nv; ++i) {
    const bool is_base = i < nb;
    const double x = value_at(step.u, i);
    const std::size_t first = is_base ? 0 : 1;
    double d1 = kNaN, d2 = kNaN, d3 = kNaN;
    if (k >= first) d1 = is_base ? x : diff(x, s.last_x[i], h);
    if (k >= first + 1) d2 = diff(d1, s.last_d1[i], h);
    if (k >= first + 2) d3 = diff(d2, s.last_d2[i], h);
    const int have = derivatives_available(is_base, k);
    const auto iu = static_cast<std::size_t>(i);
    s.whole.add_derivatives(iu, have, d1, d2, d3);
    if (steady) s.steady.add_derivatives(iu, have, d1, d2, d3);
    s.last_x[i] = x;
    s.last_d1[i] = d1;
    s.last_d2[i] = d2;
  }

  if (k == 0) {
    s.pending_first = step.u;
  } else {
    if (s.pending_first) {
      if (step_violates(s.model, *s.pending_first, h, true, s.hist)) ++s.totals.violations;
      s.pending_first.reset();
    }
    if (step_violates(s.model, step.u, h, true, s.hist)) ++s.totals.violations;
  }
  s.last_t = step.t;
  ++s.count;
}

Metrics Accumulator::result() const {
  const Impl& s = *impl_;
  Totals totals = s.totals;
  if (s.pending_first) {
    BoundHistory hist = s.hist;
    if (step_violates(s.model, *s.pending_first, kNaN, false, hist)) ++totals.violations;
  }
  return assemble(s.model, s.whole, s.steady, totals, s.steady_start);
}

}  // namespace slithers::metrics
