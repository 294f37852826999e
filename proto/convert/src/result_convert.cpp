#include "slithers/convert/convert.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "fields.hpp"

namespace slithers::convert {

using detail::kNaN;
using detail::join;
using detail::indexed;
using detail::invalid;
using detail::vector_to_proto;

// ----- results -----

void to_proto(const optim::StepResult& s, v1::StepResult* out) {
  out->set_step(static_cast<uint32_t>(s.step));
  out->set_t(s.t);
  vector_to_proto(s.u, out->mutable_u());
  to_proto(s.world_T_base, out->mutable_base_pose());
  to_proto(s.world_T_ee, out->mutable_ee_pose());
  to_proto(s.world_T_goal, out->mutable_goal_pose());
  out->set_position_error(s.position_error);
  out->set_rotation_error(s.rotation_error);
  out->set_iterations(static_cast<uint32_t>(std::max(0, s.iterations)));
  out->set_status(to_proto(s.status));
  out->set_solve_time_us(s.solve_time_us);
  out->set_horizon(static_cast<uint32_t>(std::max(1, s.horizon)));
  for (const auto& b : s.active_bounds) {
    auto* pb = out->add_active_bounds();
    pb->set_variable(static_cast<uint32_t>(b.variable));
    pb->set_kind(to_proto(b.kind));
    pb->set_upper(b.upper);
  }
  for (const auto& x : s.start_outside) {
    auto* px = out->add_start_outside_bounds();
    px->set_variable(static_cast<uint32_t>(x.variable));
    px->set_kind(to_proto(x.kind));
    px->set_amount(x.amount);
  }
  if (s.singular_value_ratio) out->set_singular_value_ratio(*s.singular_value_ratio);
}

v1::StepResult to_proto(const optim::StepResult& s) {
  v1::StepResult out;
  to_proto(s, &out);
  return out;
}

Result<optim::StepResult> step_from_proto(const v1::StepResult& ps, std::string_view field) {
  optim::StepResult s;
  s.step = static_cast<int>(ps.step());
  s.t = ps.t();
  s.u = Eigen::Map<const Eigen::VectorXd>(ps.u().data(), ps.u_size());
  auto base = pose_from_proto(ps.base_pose(), join(field, "base_pose"));
  if (!base) return std::move(base).error();
  auto ee = pose_from_proto(ps.ee_pose(), join(field, "ee_pose"));
  if (!ee) return std::move(ee).error();
  auto goal = pose_from_proto(ps.goal_pose(), join(field, "goal_pose"));
  if (!goal) return std::move(goal).error();
  s.world_T_base = *base;
  s.world_T_ee = *ee;
  s.world_T_goal = *goal;
  s.position_error = ps.position_error();
  s.rotation_error = ps.rotation_error();
  s.iterations = static_cast<int>(ps.iterations());
  auto status = step_status_from_proto(ps.status(), join(field, "status"));
  if (!status) return std::move(status).error();
  s.status = *status;
  s.solve_time_us = ps.solve_time_us();
  // 0: a server from before lookahead (every step greedy).
  if (ps.horizon() > static_cast<uint32_t>(optim::kMaxLookahead)) {
    return invalid(join(field, "horizon"),
                   fmt::format("must be in [1, {}] (0: unset = 1), got {}", optim::kMaxLookahead, ps.horizon()));
  }
  s.horizon = ps.horizon() == 0 ? 1 : static_cast<int>(ps.horizon());
  const auto variable = [&](uint32_t v, std::string_view f) -> Result<int> {
    if (v >= static_cast<uint32_t>(ps.u_size())) {
      return invalid(f, fmt::format("variable index {} out of range (the step has {} variables)", v, ps.u_size()));
    }
    return static_cast<int>(v);
  };
  for (int i = 0; i < ps.active_bounds_size(); ++i) {
    const auto& pb = ps.active_bounds(i);
    const std::string f = indexed(field, "active_bounds", i);
    auto v = variable(pb.variable(), join(f, "variable"));
    if (!v) return std::move(v).error();
    auto kind = limit_kind_from_proto(pb.kind(), join(f, "kind"));
    if (!kind) return std::move(kind).error();
    s.active_bounds.push_back({*v, *kind, pb.upper()});
  }
  for (int i = 0; i < ps.start_outside_bounds_size(); ++i) {
    const auto& px = ps.start_outside_bounds(i);
    const std::string f = indexed(field, "start_outside_bounds", i);
    auto v = variable(px.variable(), join(f, "variable"));
    if (!v) return std::move(v).error();
    auto kind = limit_kind_from_proto(px.kind(), join(f, "kind"));
    if (!kind) return std::move(kind).error();
    s.start_outside.push_back({*v, *kind, px.amount()});
  }
  if (ps.has_singular_value_ratio()) {
    const double r = ps.singular_value_ratio();
    if (!(r >= 0.0 && r <= 1.0))
      return invalid(join(field, "singular_value_ratio"), fmt::format("must be in [0, 1], got {}", r));
    s.singular_value_ratio = r;
  }
  return s;
}

namespace {

void window_to_proto(const metrics::Window& w, v1::MetricsWindow* out) {
  out->set_steps(w.steps);
  out->set_position_rmse(w.position_rmse);
  out->set_rotation_rmse(w.rotation_rmse);
  out->set_max_position_error(w.max_position_error);
  out->set_max_rotation_error(w.max_rotation_error);
  for (const auto& v : w.variables) {
    auto* pv = out->add_variables();
    pv->set_name(v.name);
    pv->set_max_velocity(v.max_velocity);
    pv->set_max_acceleration(v.max_acceleration);
    pv->set_max_jerk(v.max_jerk);
  }
}

metrics::Window window_from_proto(const v1::MetricsWindow& pw) {
  metrics::Window w;
  w.steps = pw.steps();
  w.position_rmse = pw.position_rmse();
  w.rotation_rmse = pw.rotation_rmse();
  w.max_position_error = pw.max_position_error();
  w.max_rotation_error = pw.max_rotation_error();
  for (const auto& pv : pw.variables()) {
    w.variables.push_back({pv.name(), pv.max_velocity(), pv.max_acceleration(), pv.max_jerk()});
  }
  return w;
}

}  // namespace

v1::Summary to_proto(const metrics::Metrics& m, std::size_t steps_solved) {
  v1::Summary out;
  out.set_steps_solved(steps_solved);
  window_to_proto(m.whole, out.mutable_whole());
  window_to_proto(m.steady, out.mutable_steady());
  out.set_steady_start(m.steady_start);
  out.set_mean_solve_us(m.mean_solve_us);
  out.set_median_solve_us(m.median_solve_us);
  out.set_p99_solve_us(m.p99_solve_us);
  out.set_mean_iterations(m.mean_iterations);
  out.set_converged_steps(m.converged_steps);
  out.set_steady_unconverged_steps(m.steady_unconverged_steps);
  out.set_min_horizon(static_cast<std::uint32_t>(std::max(m.min_horizon, 0)));
  out.set_max_horizon(static_cast<std::uint32_t>(std::max(m.max_horizon, 0)));
  out.set_bound_violations(m.bound_violations);
  const auto opt = [&](double v, void (v1::Summary::*set)(double)) {
    if (!std::isnan(v)) (out.*set)(v);
  };
  opt(m.max_forward_velocity, &v1::Summary::set_max_forward_velocity);
  opt(m.max_forward_acceleration, &v1::Summary::set_max_forward_acceleration);
  opt(m.max_forward_jerk, &v1::Summary::set_max_forward_jerk);
  opt(m.max_translation_velocity, &v1::Summary::set_max_translation_velocity);
  opt(m.max_translation_acceleration, &v1::Summary::set_max_translation_acceleration);
  opt(m.max_translation_jerk, &v1::Summary::set_max_translation_jerk);
  opt(m.max_angular_velocity, &v1::Summary::set_max_angular_velocity);
  opt(m.max_angular_acceleration, &v1::Summary::set_max_angular_acceleration);
  opt(m.max_angular_jerk, &v1::Summary::set_max_angular_jerk);
  opt(m.max_joint_velocity, &v1::Summary::set_max_joint_velocity);
  opt(m.max_joint_acceleration, &v1::Summary::set_max_joint_acceleration);
  opt(m.max_joint_jerk, &v1::Summary::set_max_joint_jerk);
  opt(m.steady_max_joint_jerk, &v1::Summary::set_steady_max_joint_jerk);
  opt(m.steady_max_base_jerk, &v1::Summary::set_steady_max_base_jerk);
  return out;
}

metrics::Metrics metrics_from_proto(const v1::Summary& s) {
  metrics::Metrics m;
  m.whole = window_from_proto(s.whole());
  m.steady = window_from_proto(s.steady());
  m.steady_start = s.steady_start();
  m.mean_solve_us = s.mean_solve_us();
  m.median_solve_us = s.median_solve_us();
  m.p99_solve_us = s.p99_solve_us();
  m.mean_iterations = s.mean_iterations();
  m.converged_steps = s.converged_steps();
  m.steady_unconverged_steps = s.steady_unconverged_steps();
  m.min_horizon = static_cast<int>(std::min<std::uint32_t>(s.min_horizon(), optim::kMaxLookahead));
  m.max_horizon = static_cast<int>(std::min<std::uint32_t>(s.max_horizon(), optim::kMaxLookahead));
  m.bound_violations = s.bound_violations();
  const auto get = [](bool has, double v) { return has ? v : kNaN; };
  m.max_forward_velocity = get(s.has_max_forward_velocity(), s.max_forward_velocity());
  m.max_forward_acceleration = get(s.has_max_forward_acceleration(), s.max_forward_acceleration());
  m.max_forward_jerk = get(s.has_max_forward_jerk(), s.max_forward_jerk());
  m.max_translation_velocity = get(s.has_max_translation_velocity(), s.max_translation_velocity());
  m.max_translation_acceleration = get(s.has_max_translation_acceleration(), s.max_translation_acceleration());
  m.max_translation_jerk = get(s.has_max_translation_jerk(), s.max_translation_jerk());
  m.max_angular_velocity = get(s.has_max_angular_velocity(), s.max_angular_velocity());
  m.max_angular_acceleration = get(s.has_max_angular_acceleration(), s.max_angular_acceleration());
  m.max_angular_jerk = get(s.has_max_angular_jerk(), s.max_angular_jerk());
  m.max_joint_velocity = get(s.has_max_joint_velocity(), s.max_joint_velocity());
  m.max_joint_acceleration = get(s.has_max_joint_acceleration(), s.max_joint_acceleration());
  m.max_joint_jerk = get(s.has_max_joint_jerk(), s.max_joint_jerk());
  m.steady_max_joint_jerk = get(s.has_steady_max_joint_jerk(), s.steady_max_joint_jerk());
  m.steady_max_base_jerk = get(s.has_steady_max_base_jerk(), s.steady_max_base_jerk());
  return m;
}

}  // namespace slithers::convert
