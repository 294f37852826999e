#pragma once
/// @file plan_flags.hpp
/// What `plan` and `plan-batch` share: the planner flags with their one registration, the
/// planner options and start state they give for a model, the trajectory CSV of a plan, and
/// SIGINT/SIGTERM handling (the streams are cancelled and the command exits 130).

#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/result.hpp"

namespace CLI {
class App;
}

namespace slithers::cli {

struct PlanFlags {
  std::string robot;
  std::string path_name;
  std::string path_file;
  double duration = 20.0;
  double a = std::numeric_limits<double>::quiet_NaN(), b = std::numeric_limits<double>::quiet_NaN();
  /// unset: a generated path's default sampling, a path file's own spacing
  double dt = std::numeric_limits<double>::quiet_NaN();
  std::string lambda_e, lambda_v, lambda_p, posture, start_u;
  // Defaults are the core planner's own (so that the CLI plans what the library plans).
  double lambda_j = optim::PlannerOptions{}.lambda_j;
  std::string error_model{optim::to_string(optim::PlannerOptions{}.error_model)};
  std::string algorithm{optim::to_string(optim::PlannerOptions{}.algorithm)};
  double tolerance = optim::PlannerOptions{}.tolerance;
  int max_iterations = optim::PlannerOptions{}.max_iterations;
  int lookahead = optim::PlannerOptions{}.lookahead;
  double singularity_weight = optim::PlannerOptions{}.singularity_weight;
  double singularity_margin = optim::PlannerOptions{}.singularity_margin;
  double steady_start = metrics::kDefaultSteadyStart;
  unsigned steps_per_message = 16;
  bool quiet = false;
};

/// Registers the planner flags (--robot, --dt, the weights, the solver, --start-u, ...) on `cmd`.
void add_planner_flags(CLI::App& cmd, PlanFlags& f);

/// Planner options and start state from the flags, checked against the model.
struct PlanSetup {
  optim::PlannerOptions options;
  std::optional<optim::State> start;
};

/// `first_step`: the first step's duration when --dt is not given. Errors name the flag.
Result<PlanSetup> planner_setup(const PlanFlags& f, const model::RobotModel& m, double first_step);

/// --start-u: the start state, one value per variable of `m` (base at the world origin).
Result<optim::State> parse_start_state(std::string_view text, const model::RobotModel& m);

/// The trajectory CSV of a plan's steps (io::write_trajectory_*).
std::string trajectory_csv(const model::RobotModel& m, const std::vector<optim::StepResult>& steps);

/// From now on SIGINT and SIGTERM set interrupted() instead of ending the process.
void catch_interrupts();
bool interrupted();

}  // namespace slithers::cli
