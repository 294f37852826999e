// slithers report TRAJECTORY.csv -o plan.html: the HTML report of a trajectory CSV written earlier,
// with the model from the server (--robot) or from a model file (--model, no server).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>

#include "cli_common.hpp"
#include "commands.hpp"
#include "plan_flags.hpp"
#include "robot_models.hpp"
#include "slithers/core/io/trajectory_csv.hpp"
#include "slithers/core/metrics/metrics.hpp"
#include "slithers/report/report.hpp"

namespace slithers::cli {
namespace {

struct ReportFlags {
  std::string csv, robot, model_file, output, path_label;
  std::string start_u;  ///< the plan's start state (as `plan --start-u`), for the first step's bounds
  double dt = std::numeric_limits<double>::quiet_NaN();
  double steady_start = metrics::kDefaultSteadyStart;
};

int write_report(const Context& ctx, const ReportFlags& rf) {
  if (rf.robot.empty() && rf.model_file.empty()) {
    std::cerr << "slithers: error: report: give --robot NAME (model from the server) or --model FILE.json\n";
    return kExitUsage;
  }
  model::RobotModel m;
  if (!rf.model_file.empty()) {
    auto local = read_model_file(rf.model_file);
    if (!local) return report_file_error(local.error());
    m = std::move(local).value();
  } else {
    int rc = 0;
    auto c = ctx.connect(rc);
    if (!c) return rc;
    auto remote = fetch_model(*c, rf.robot);
    if (!remote) return robot_error("report", remote.error(), rf.robot, ctx.global.server);
    m = std::move(remote).value();
  }
  auto steps = io::read_trajectory_file(rf.csv, m);
  if (!steps) return report_file_error(steps.error());
  if (steps->empty()) {
    std::cerr << "slithers: error: " << rf.csv << ": no steps\n";
    return kExitBadFile;
  }
  optim::State start = optim::zero_state(m);
  if (!rf.start_u.empty()) {
    auto parsed = parse_start_state(rf.start_u, m);
    if (!parsed) return usage_error(parsed.error());
    start = std::move(parsed).value();
  }
  const auto metrics = metrics::compute(m, *steps, start, rf.steady_start);
  report::ReportSettings settings;
  settings.robot = m.name;
  settings.path = rf.path_label.empty() ? std::filesystem::path(rf.csv).filename().string() : rf.path_label;
  settings.source = rf.csv;
  settings.dt = rf.dt;
  if (Status s = report::write_html_file(rf.output, m, *steps, metrics, settings); !s) {
    std::cerr << "slithers: error: -o " << rf.output << ": " << s.error().message << "\n";
    return s.error().code == Code::kInvalidArgument ? kExitBadFile : kExitFailure;
  }
  std::cout << fmt::format("HTML report of {} steps: {}\n", steps->size(), rf.output);
  return kExitOk;
}

}  // namespace

void add_report_command(CLI::App& app, Context& ctx) {
  auto rf = std::make_shared<ReportFlags>();
  auto* cmd = app.add_subcommand("report", "Write the HTML report of a trajectory CSV written earlier");
  cmd->add_option("TRAJECTORY", rf->csv, "Trajectory CSV (as written by `plan --csv`)")->required();
  cmd->add_option("--robot", rf->robot, "Robot whose model the CSV belongs to (fetched from the server)");
  cmd->add_option("--model", rf->model_file, "Use this model file (Protobuf JSON) instead of the server");
  cmd->add_option("-o,--output", rf->output, "HTML file to write")->required();
  cmd->add_option("--path-name", rf->path_label, "Name of the path shown in the report");
  cmd->add_option("--dt", rf->dt, "Step duration (s) shown in the settings");
  cmd->add_option("--steady-start", rf->steady_start, "Start (s) of the steady-state window")->capture_default_str();
  cmd->add_option("--start-u", rf->start_u,
                  "The plan's start state, as given to `plan --start-u` (default all zero): the history of the "
                  "first step's bound check");
  on_run(*cmd, ctx, [&ctx, rf] { return write_report(ctx, *rf); });
}

}  // namespace slithers::cli
