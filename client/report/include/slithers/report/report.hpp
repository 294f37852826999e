#pragma once
/// @file report.hpp
/// One self-contained HTML report of a plan: the paper's figures (path top and side view,
/// position and rotation error over time, base velocities, arm joints, solve time) as inline SVG,
/// a table of every Table I metric with the steady-state figures, and the planner settings.
/// No network access is needed to view it: inline CSS and SVG only, and a Content-Security-Policy
/// that forbids loading anything.
///
/// Used by `slithers plan ... --report plan.html` and `slithers report trajectory.csv --robot NAME
/// -o plan.html`. Links only slithers_core.

#include <cstddef>
#include <iosfwd>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/options.hpp"
#include "slithers/core/optim/step.hpp"
#include "slithers/core/result.hpp"

namespace slithers::report {

/// Sections of the page, in page order. ReportSettings::sections selects a subset.
///   "summary"  headline figures          "path"     top (x-y) and side (x-z) view
///   "errors"   position/rotation error   "base"     base velocities (not for a fixed base)
///   "joints"   arm joint positions       "solver"   solve time and iterations per step
///   "metrics"  Table I + steady state    "settings" planner settings
std::vector<std::string> section_names();

/// What the report says about how the plan was made. Everything is plain strings and numbers so
/// that a CLI can fill it from its flags; empty fields / empty vectors / NaN print as "not
/// recorded" (e.g. when the report is made from a CSV written earlier).
struct ReportSettings {
  std::string title;        ///< page title; empty = "SLITHERS plan: <robot> / <path>"
  std::string robot;        ///< robot model name; empty = model.name
  std::string path;         ///< path name or file, e.g. "vertical_helix" or "goals.csv"
  std::string source;       ///< where the trajectory came from, e.g. "trajectory.csv" or "planner"
  /// The planner options the plan was made with (resolved: every default filled); unset = not
  /// recorded (a report made from a trajectory CSV alone).
  std::optional<optim::PlannerOptions> options;
  /// The step duration (s) when the options are not recorded but it is known (NaN: unknown).
  double dt = std::numeric_limits<double>::quiet_NaN();
  /// Further rows for the settings table (name, value), e.g. {"server", "localhost:50051"}.
  std::vector<std::pair<std::string, std::string>> extra;

  /// Sections to include (see section_names()); empty = all.
  std::vector<std::string> sections;
  /// Error plots start on a log y axis (a checkbox on the page switches to linear).
  bool log_errors = true;
  /// Points per polyline before thinning (min/max per bucket keeps spikes); 0 = never thin.
  std::size_t max_points = 4000;
};

/// Writes the report. INVALID_ARGUMENT, naming the field, when the steps do not fit the model
/// (e.g. "steps[3].u: expected 8 values, got 7"), when there are no steps, or for an unknown
/// section name. Nothing is written on error.
Status write_html(std::ostream& out, const model::RobotModel& model,
                  const std::vector<optim::StepResult>& steps, const metrics::Metrics& metrics,
                  const ReportSettings& settings);

/// As write_html, to a file: rendered first, then written atomically (io::write_file_atomic), so
/// the file is written whole or not at all. When it cannot be written: NOT_FOUND (no such directory),
/// PERMISSION_DENIED, or INTERNAL, each naming the path and the OS error.
Status write_html_file(const std::string& path, const model::RobotModel& model,
                       const std::vector<optim::StepResult>& steps, const metrics::Metrics& metrics,
                       const ReportSettings& settings);

/// The report as a string (same checks as write_html).
Result<std::string> render_html(const model::RobotModel& model, const std::vector<optim::StepResult>& steps,
                                const metrics::Metrics& metrics, const ReportSettings& settings);

}  // namespace slithers::report
