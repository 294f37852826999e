#pragma once
// Private to the report: the Page every section reads, and the sections, one function each.
// report.cpp assembles the page from them; page_data.cpp checks the input and lays the trajectory
// out as columns; figures.cpp draws the plots, tables.cpp the cards and tables and owns num(),
// which the page header shares.

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

#include "slithers/report/report.hpp"

namespace slithers::report::detail {

/// The trajectory as one vector per plotted quantity, in step order.
struct Columns {
  std::size_t n = 0;
  std::vector<double> t, goal_x, goal_y, goal_z, ee_x, ee_y, ee_z, base_x, base_y, base_z;
  std::vector<double> pos_err, rot_err, solve_us, iterations;
  std::vector<std::vector<double>> u;  ///< per variable
};

/// What a section reads: the inputs as given, the columns, and the resolved robot name and title.
struct Page {
  const model::RobotModel& model;
  const std::vector<optim::StepResult>& steps;
  const metrics::Metrics& m;
  const ReportSettings& settings;
  Columns c;
  std::string robot, title;
};

/// INVALID_ARGUMENT, naming the field, for input the page cannot be drawn from (see write_html).
Status check_input(const model::RobotModel& model, const std::vector<optim::StepResult>& steps,
                   const ReportSettings& settings);
Columns columns_of(const model::RobotModel& model, const std::vector<optim::StepResult>& steps);

/// 4 significant digits, Unicode minus, "–" for NaN (a metric that does not apply).
std::string num(double v, int significant = 4);

// The sections (section_names()). Figures: figures.cpp; cards and tables: tables.cpp.
void section_summary(std::ostream& out, const Page& p);
void section_path(std::ostream& out, const Page& p);
void section_errors(std::ostream& out, const Page& p);
void section_base(std::ostream& out, const Page& p);
void section_joints(std::ostream& out, const Page& p);
void section_solver(std::ostream& out, const Page& p);
void section_metrics(std::ostream& out, const Page& p);
void section_settings(std::ostream& out, const Page& p);

}  // namespace slithers::report::detail
