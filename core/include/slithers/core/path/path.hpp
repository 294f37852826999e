#pragma once
/// @file path.hpp
/// End-effector paths: timed poses in the world frame. The paper's three generators (PAPER.md
/// "Paths"). The path CSV is in io/path_csv.hpp.

#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "slithers/core/lie/se3.hpp"
#include "slithers/core/result.hpp"

namespace slithers::path {

/// A goal pose world_T_goal at time t (s). Times strictly increase along a path.
struct TimedPose {
  double t = 0.0;
  lie::SE3 pose;
};
using Path = std::vector<TimedPose>;

/// The step duration (s) used where nothing else gives one: a generated path's default sampling,
/// the first step of a one-pose path, a Track session's first goal.
inline constexpr double kDefaultStepDuration = 0.1;
/// The longest step (s): PlannerOptions::dt, a path's spacing, a Track goal's dt, a preview
/// goal's spacing. No robot follows a pose a minute away in one step, and a step of unbounded
/// duration integrates the base velocities to a non-finite pose.
inline constexpr double kMaxStepDuration = 60.0;

/// The first step's default duration for a path whose first two times are t0 and t1: its own
/// spacing t1 - t0, or kDefaultStepDuration if that is not in (0, kMaxStepDuration] (an invalid
/// path is reported by validate()).
inline double first_step_duration(double t0, double t1) {
  const double h = t1 - t0;
  return h > 0.0 && h <= kMaxStepDuration ? h : kDefaultStepDuration;
}
/// The same for a whole path (one pose: kDefaultStepDuration).
inline double first_step_duration(const Path& path) {
  return path.size() >= 2 ? first_step_duration(path[0].t, path[1].t) : kDefaultStepDuration;
}

/// Parameters of a generated path. Samples at t = 0, dt, 2 dt, ... : round(duration/dt) samples
/// (the reference uses the first T/dt samples). a, b: the generator's shape parameters; NaN means
/// the generator's default (PAPER.md: vertical helix a = 2.5, b = 0.0125; sine a = 0.25 [unused
/// by its formula], b = 0.25; horizontal helix a = 0.5, b = 1).
struct GeneratorParams {
  double duration = 20.0;  ///< s
  double dt = kDefaultStepDuration;  ///< s
  double a = std::numeric_limits<double>::quiet_NaN();
  double b = std::numeric_limits<double>::quiet_NaN();
};

/// "vertical_helix", "sine", "horizontal_helix".
std::vector<std::string> generator_names();
/// INVALID_ARGUMENT for an unknown name or bad parameters (non-finite, dt outside
/// (0, kMaxStepDuration], duration < dt, more than max_samples samples); Error::field names the
/// argument: "name", "dt", "duration", "a", "b".
Result<Path> generate(std::string_view name, const GeneratorParams& params,
                      std::size_t max_samples = 10'000'000);

/// Checks a path built elsewhere (e.g. from an API request): non-empty, finite, strictly
/// increasing t at most kMaxStepDuration apart, orthonormal rotations. Error::field is the
/// pose's place, e.g. "[3].t" (none for an empty path): a caller places it with
/// within(error, "path.poses").
Status validate(const Path& path);

}  // namespace slithers::path
