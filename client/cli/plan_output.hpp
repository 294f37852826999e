#pragma once
/// @file plan_output.hpp
/// What `slithers plan` and `plan-batch` tell about a plan beyond its metrics: why steps did not
/// converge (the bounds they ended at, a start or measured state outside its bounds), and error
/// messages whose field paths are renamed to the CLI flags that set those fields.

#include <cstddef>
#include <iosfwd>
#include <map>
#include <string>

#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/result.hpp"

namespace slithers::cli {

/// An error from the planner options or the start state (core or server) with its field path
/// named as the flag that sets it: "options.posture[6] (wrist): ..." -> "--posture[6] (wrist): ...",
/// "start.u: ..." -> "--start-u: ...". Other messages are returned unchanged.
Error cli_field_error(Error error);

/// The horizon a plan used: its lookahead and the range of StepResult::horizon over its steps.
class HorizonRange {
 public:
  void add(const optim::StepResult& step);
  void clear() { *this = HorizonRange(); }
  /// "lookahead 1 (greedy)"; "lookahead 5: horizon 5 steps"; "lookahead 5: horizon 1 to 5 steps"
  /// where it shrank (near the end of the path).
  std::string text(int lookahead) const;

 private:
  int min_ = 0, max_ = 0;
};

/// Counts the steps that did not converge, by reason, over a plan.
class StepReasons {
 public:
  StepReasons(const model::RobotModel& model, double steady_start) : model_(model), steady_start_(steady_start) {}
  void add(const optim::StepResult& step);
  void clear();
  /// Steps in the steady window (t >= steady_start) that did not converge.
  std::size_t steady_unconverged() const { return steady_unconverged_; }
  /// Nothing when every step converged; else one line per reason with its count and the first
  /// step it happened at, and the steady-state count.
  void print(std::ostream& out) const;

  /// One step's reason: "at bounds: base_v:velocity:upper;..." / "near a singularity (no bound
  /// active)" (singular_value_ratio below optim::kNearSingularRatio) / "out of reach (no bound
  /// active)", or "" when converged.
  static std::string reason(const optim::StepResult& step, const model::RobotModel& model);

 private:
  struct Count {
    std::size_t steps = 0;
    int first_step = -1;
    double first_t = 0.0;
  };
  const model::RobotModel& model_;
  double steady_start_;
  std::map<std::string, Count> by_reason_;
  std::size_t steady_unconverged_ = 0;
  std::size_t start_outside_ = 0;
};

}  // namespace slithers::cli
