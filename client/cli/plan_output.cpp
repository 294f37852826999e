#include "plan_output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <ostream>
#include <string_view>
#include <utility>

#include "slithers/core/io/trajectory_csv.hpp"

namespace slithers::cli {

Error cli_field_error(Error error) {
  // Longest prefix first where one is a prefix of another.
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 15> kFlags = {{
      {"options.lambda_e", "--lambda-e"},
      {"options.lambda_v", "--lambda-v"},
      {"options.lambda_p", "--lambda-p"},
      {"options.lambda_j", "--lambda-j"},
      {"options.posture", "--posture"},
      {"options.dt", "--dt"},
      {"options.tolerance", "--tolerance"},
      {"options.max_iterations", "--max-iterations"},
      {"options.error_model", "--error-model"},
      {"options.algorithm", "--algorithm"},
      {"options.lookahead", "--lookahead"},
      {"options.singularity_weight", "--singularity-weight"},
      {"options.singularity_margin", "--singularity-margin"},
      {"start.u", "--start-u"},
      {"steady_start", "--steady-start"},
  }};
  std::string& m = error.message;
  for (const auto& [field, flag] : kFlags) {
    if (m.size() >= field.size() && std::string_view(m).substr(0, field.size()) == field &&
        (m.size() == field.size() || m[field.size()] == ':' || m[field.size()] == '[' || m[field.size()] == ' ')) {
      m.replace(0, field.size(), flag);
      break;
    }
  }
  return error;
}

void HorizonRange::add(const optim::StepResult& step) {
  min_ = min_ == 0 ? step.horizon : std::min(min_, step.horizon);
  max_ = std::max(max_, step.horizon);
}

std::string HorizonRange::text(int lookahead) const {
  if (lookahead <= 1) return "lookahead 1 (greedy)";
  if (max_ == 0) return fmt::format("lookahead {}: no steps", lookahead);
  if (min_ == max_) return fmt::format("lookahead {}: horizon {} step{}", lookahead, max_, max_ == 1 ? "" : "s");
  return fmt::format("lookahead {}: horizon {} to {} steps", lookahead, min_, max_);
}

std::string StepReasons::reason(const optim::StepResult& step, const model::RobotModel& model) {
  if (step.status == optim::StepStatus::kConverged) return {};
  if (step.status == optim::StepStatus::kFailed) return "solver failed";
  if (step.active_bounds.empty()) {
    if (optim::near_singularity(step)) return "near a singularity (no bound active)";
    return "out of reach (no bound active)";
  }
  return "at bounds: " + io::format_active_bounds(step.active_bounds, &model);
}

void StepReasons::add(const optim::StepResult& step) {
  if (!step.start_outside.empty()) ++start_outside_;
  const std::string why = reason(step, model_);
  if (why.empty()) return;
  Count& c = by_reason_[why];
  if (c.steps++ == 0) {
    c.first_step = step.step;
    c.first_t = step.t;
  }
  if (step.t >= steady_start_) ++steady_unconverged_;
}

void StepReasons::clear() {
  by_reason_.clear();
  steady_unconverged_ = 0;
  start_outside_ = 0;
}

void StepReasons::print(std::ostream& out) const {
  if (by_reason_.empty() && start_outside_ == 0) return;
  if (!by_reason_.empty()) out << "steps not converged, by reason:\n";
  for (const auto& [why, c] : by_reason_) {
    out << fmt::format("  {:>6}  {} (first: step {}, t = {:g} s)\n", c.steps, why, c.first_step, c.first_t);
  }
  if (start_outside_ > 0) {
    out << fmt::format("  {} steps started from a state outside its bounds (planned back inside)\n", start_outside_);
  }
  if (steady_unconverged_ > 0) {
    out << fmt::format("  {} of them in the steady state (t >= {:g} s): this plan does not track its path there\n",
                       steady_unconverged_, steady_start_);
  }
}

}  // namespace slithers::cli
