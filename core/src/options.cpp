#include "slithers/core/optim/options.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "slithers/core/optim/step.hpp"

namespace slithers::optim {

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

namespace {

constexpr double kDefaultPostureWeight = 0.3;
/// Default headroom weight on a holonomic base's linear velocities (measured: with it, the
/// holonomic vertical helix, whose 2.5 m/s exceeds either axis' 2 m/s, turns the base so that
/// both axes share the speed instead of saturating one and losing the path).
constexpr double kDefaultHolonomicHeadroomWeight = 3.0;

Status check_weights(const Eigen::VectorXd& w, int n, const char* field) {
  if (w.size() != n) return invalid_field(field, fmt::format("expected {} values, got {}", n, w.size()));
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(w(i)) || w(i) < 0.0)
      return invalid_field(fmt::format("{}[{}]", field, i), fmt::format("must be finite and >= 0, got {}", w(i)));
  }
  return {};
}

}  // namespace

Result<ResolvedOptions> resolve(const PlannerOptions& in, const model::RobotModel& model, const State* start) {
  PlannerOptions o = in;
  const int n = model.num_variables();
  const int nb = model.num_base();
  if (!(o.dt > 0.0 && o.dt <= path::kMaxStepDuration))
    return invalid_field("dt", fmt::format("must be in (0, {}] s, got {}", path::kMaxStepDuration, o.dt));
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(o.lambda_e(i)) || o.lambda_e(i) <= 0.0)
      return invalid_field(fmt::format("lambda_e[{}]", i), fmt::format("must be finite and > 0, got {}", o.lambda_e(i)));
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
  if (o.posture.size() != n) return invalid_field("posture", fmt::format("expected {} values, got {}", n, o.posture.size()));
  for (int i = 0; i < n; ++i) {
    const auto& v = model.variables[static_cast<std::size_t>(i)];
    const model::Interval& iv = i < nb ? v.velocity : v.position;
    if (!std::isfinite(o.posture(i)) || !iv.contains(o.posture(i))) {
      // "posture[3] (wrist_2): ...": the variable's name follows the field path.
      std::string field = fmt::format("posture[{}]", i);
      return Error{Code::kInvalidArgument,
                   fmt::format("{} ({}): must be finite and within [{}, {}], got {}", field, v.name, iv.lower,
                               iv.upper, o.posture(i)),
                   std::move(field)};
    }
  }
  if (!std::isfinite(o.headroom) || o.headroom <= 0.0 || o.headroom > 1.0)
    return invalid_field("headroom", fmt::format("must be in (0, 1], got {}", o.headroom));
  if (std::isnan(o.headroom_weight) || o.headroom_weight == model::kInf ||
      (o.headroom_weight < 0.0 && o.headroom_weight != -1.0))
    return invalid_field("headroom_weight", fmt::format("must be finite and >= 0 (or -1 for the default), got {}",
                                                        o.headroom_weight));
  if (o.headroom_weight < 0.0)
    o.headroom_weight = model.base_kind == model::BaseKind::kHolonomic ? kDefaultHolonomicHeadroomWeight : 0.0;
  if (!std::isfinite(o.lambda_j) || o.lambda_j < 0.0)
    return invalid_field("lambda_j", fmt::format("must be finite and >= 0, got {}", o.lambda_j));
  if (!std::isfinite(o.singularity_weight) || o.singularity_weight < 0.0)
    return invalid_field("singularity_weight", fmt::format("must be finite and >= 0, got {}", o.singularity_weight));
  if (!std::isfinite(o.singularity_margin) || o.singularity_margin < 0.0)
    return invalid_field("singularity_margin", fmt::format("must be finite and >= 0, got {}", o.singularity_margin));
  // Without redundancy the margin could only trade pose error (options.hpp).
  if (n <= 6) o.singularity_weight = 0.0;
  if (!std::isfinite(o.tolerance) || o.tolerance < 1e-15 || o.tolerance > 1.0)
    return invalid_field("tolerance", fmt::format("must be in [1e-15, 1], got {}", o.tolerance));
  if (o.max_iterations < 1 || o.max_iterations > 100000)
    return invalid_field("max_iterations", fmt::format("must be in [1, 100000], got {}", o.max_iterations));
  if (o.lookahead < 1 || o.lookahead > kMaxLookahead)
    return invalid_field("lookahead", fmt::format("must be in [1, {}], got {}", kMaxLookahead, o.lookahead));
  if (o.lookahead > 1 && o.algorithm != Algorithm::kNewton)
    return invalid_field("lookahead", fmt::format("lookahead {} needs algorithm newton, got {}", o.lookahead,
                                                  to_string(o.algorithm)));
  return ResolvedOptions(std::move(o));
}

}  // namespace slithers::optim
