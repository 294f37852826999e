#include "slithers/core/optim/step.hpp"

#include <Eigen/SVD>
#include <fmt/format.h>

#include <cmath>

#include "planner_problem.hpp"

namespace slithers::optim {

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

State zero_state(const model::RobotModel& model) {
  return State{lie::SE3::identity(), Eigen::VectorXd::Zero(model.num_variables())};
}

Status validate(const State& s, const model::RobotModel& model) {
  const int n = model.num_variables();
  if (s.u.size() != n) return invalid_field("u", fmt::format("expected {} values, got {}", n, s.u.size()));
  const lie::Mat3& R = s.world_T_base.rotation();
  if (!R.allFinite() || !s.world_T_base.translation().allFinite()) return invalid_field("base_pose", "must be finite");
  if (const double far = s.world_T_base.translation().cwiseAbs().maxCoeff(); far > kMaxStateMagnitude) {
    return invalid_field("base_pose", fmt::format("translation {:g} m from the origin along an axis: at most {:g} accepted",
                                                  far, kMaxStateMagnitude));
  }
  if ((R.transpose() * R - lie::Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0.0)
    return invalid_field("base_pose", "rotation is not orthonormal");
  for (int i = 0; i < n; ++i) {
    const double x = s.u(i);
    if (std::isfinite(x) && std::abs(x) <= kMaxStateMagnitude) continue;
    // "u[3] (wrist_2): ...": the variable's name follows the field path.
    std::string field = fmt::format("u[{}]", i);
    const std::string what = std::isfinite(x)
                                 ? fmt::format("{:g} is not a plausible state (|value| at most {:g} accepted)", x,
                                               kMaxStateMagnitude)
                                 : fmt::format("must be finite, got {}", x);
    return Error{Code::kInvalidArgument,
                 fmt::format("{} ({}): {}", field, model.variables[static_cast<std::size_t>(i)].name, what),
                 std::move(field)};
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
    if (x > iv.upper + detail::bound_slack(iv.upper)) out.push_back({i, kind, x - iv.upper});
    if (x < iv.lower - detail::bound_slack(iv.lower)) out.push_back({i, kind, x - iv.lower});
  }
  return out;
}

double singular_value_ratio(const lie::Vec6& weights, const Eigen::Ref<const Eigen::MatrixXd>& J) {
  // Fewer variables than the pose's 6 rows: rank at most their count, the rest is 0.
  if (J.cols() < 6) return 0.0;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(weights.asDiagonal() * J);
  const Eigen::VectorXd& sv = svd.singularValues();  // descending
  return sv(0) > 0.0 ? sv(sv.size() - 1) / sv(0) : 0.0;
}

}  // namespace slithers::optim
