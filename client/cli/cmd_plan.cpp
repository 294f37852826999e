// slithers plan: stream the plan of one path (a generated one or a path file), show its progress,
// print the Table I metrics, optionally write the trajectory CSV and the HTML report.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>

#include "cli_common.hpp"
#include "commands.hpp"
#include "plan_flags.hpp"
#include "plan_output.hpp"
#include "progress.hpp"
#include "robot_models.hpp"
#include "slithers/core/io/path_csv.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers/report/report.hpp"

namespace slithers::cli {
namespace {

struct PlanCmdFlags {
  PlanFlags plan;
  std::string csv, report;
};

std::string status_counts(const std::map<std::string, std::size_t>& counts) {
  std::string out;
  for (const auto& [k, v] : counts) out += fmt::format("{}{} {}", out.empty() ? "" : ", ", v, k);
  return out;
}

report::ReportSettings report_settings(const PlanSetup& setup, const std::string& robot, const std::string& path,
                                       const std::string& server) {
  report::ReportSettings settings;
  settings.options = setup.options;
  settings.robot = robot;
  settings.path = path;
  settings.source = "slithers plan via " + server;
  settings.extra.emplace_back("server", server);
  return settings;
}

int plan(const Context& ctx, const PlanCmdFlags& pf) {
  const PlanFlags& f = pf.plan;
  if (f.path_name.empty() == f.path_file.empty()) {
    std::cerr << "slithers: error: plan: give exactly one of --path NAME and --path-file FILE\n";
    return kExitUsage;
  }
  client::PlanRequest req;
  req.robot = f.robot;
  std::size_t total = 0;
  std::string path_label;
  double first_step = path::kDefaultStepDuration;
  if (!f.path_file.empty()) {
    auto p = io::read_path_file(f.path_file);
    if (!p) return report_file_error(p.error());
    req.poses = std::move(p).value();
    total = req.poses.size();
    path_label = f.path_file;
    first_step = path::first_step_duration(req.poses);
  } else {
    client::GeneratedPath g;
    g.name = f.path_name;
    g.params.duration = f.duration;
    g.params.dt = std::isnan(f.dt) ? path::kDefaultStepDuration : f.dt;
    g.params.a = f.a;
    g.params.b = f.b;
    total = static_cast<std::size_t>(std::max(0.0, std::round(f.duration / g.params.dt)));
    req.generator = g;
    path_label = f.path_name;
    first_step = g.params.dt;
  }
  int rc = 0;
  auto c = ctx.connect(rc);
  if (!c) return rc;
  auto m = fetch_model(*c, f.robot);
  if (!m) return robot_error("plan", m.error(), f.robot, ctx.global.server);
  auto setup = planner_setup(f, *m, first_step);
  if (!setup) return usage_error(setup.error());
  req.options = setup->options;
  req.start = setup->start;
  req.steady_start = f.steady_start;
  req.max_steps_per_message = f.steps_per_message;

  PlanProgress progress(std::cout, total, stdout_is_tty(), f.quiet);
  std::map<std::string, std::size_t> statuses;  // of the current attempt
  client::PlanHooks hooks;
  // Keep the steps only when a file needs them (a long path costs ~1 KB per step).
  hooks.keep_steps = !pf.csv.empty() || !pf.report.empty();
  StepReasons reasons(*m, f.steady_start);
  HorizonRange horizon;
  hooks.on_step = [&progress, &statuses, &reasons, &horizon](const optim::StepResult& s, const client::Attempt& a) {
    progress.step(s, a.replica);
    ++statuses[std::string(optim::to_string(s.status))];
    reasons.add(s);
    horizon.add(s);
    return !interrupted();
  };
  hooks.on_retry = [&progress, &statuses, &reasons, &horizon](const client::Attempt& next, const Error& why) {
    statuses.clear();
    reasons.clear();
    horizon.clear();
    progress.restart(next.number, fmt::format("{}: {}", code_name(why.code), why.message));
  };
  catch_interrupts();
  auto r = c->plan(req, hooks);
  progress.finish();
  if (r && r->cancelled) {
    std::cerr << fmt::format("slithers: interrupted after {} steps; the plan was cancelled\n", r->steps_solved);
    return kExitInterrupted;
  }
  if (!r) {
    if (r.error().code == Code::kNotFound) return robot_error("plan", r.error(), f.robot, ctx.global.server);
    return report_error("plan", cli_field_error(r.error()), ctx.global.server);
  }
  std::cout << fmt::format("planned {} steps of {} for robot '{}' on replica {} (attempt {}): {}\n",
                           r->steps_solved, path_label, f.robot, r->attempt.replica.empty() ? "?" : r->attempt.replica,
                           r->attempt.number, status_counts(statuses));
  std::cout << horizon.text(setup->options.lookahead) << "\n";
  reasons.print(std::cout);
  int exit_code = kExitOk;
  if (!pf.csv.empty()) {
    if (Status s = write_text_file(pf.csv, trajectory_csv(*m, r->steps)); !s) {
      std::cerr << "slithers: error: --csv: " << s.error().message << "\n";
      exit_code = kExitFailure;
    } else {
      std::cout << "trajectory CSV: " << pf.csv << "\n";
    }
  }
  if (!pf.report.empty()) {
    const auto settings = report_settings(*setup, f.robot, path_label, ctx.global.server);
    if (Status s = report::write_html_file(pf.report, *m, r->steps, r->metrics, settings); !s) {
      std::cerr << "slithers: error: --report: " << s.error().message << "\n";
      exit_code = kExitFailure;
    } else {
      std::cout << "HTML report: " << pf.report << "\n";
    }
  }
  print_metrics(std::cout, r->metrics, r->steps_solved);
  return exit_code;
}

}  // namespace

void add_plan_command(CLI::App& app, Context& ctx) {
  auto pf = std::make_shared<PlanCmdFlags>();
  auto* cmd = app.add_subcommand("plan", "Stream a plan of a path and print the Table I metrics");
  add_planner_flags(*cmd, pf->plan);
  auto* path_opt = cmd->add_option("--path", pf->plan.path_name, "One of the paper's paths")
                       ->check(CLI::IsMember({"vertical_helix", "sine", "horizontal_helix"}));
  auto* file_opt = cmd->add_option("--path-file", pf->plan.path_file, "Path CSV: t,x,y,z,qw,qx,qy,qz with a header");
  path_opt->excludes(file_opt);
  cmd->add_option("--duration", pf->plan.duration, "Length of a generated path (s)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--path-a", pf->plan.a, "Shape parameter a of a generated path (m; default: the paper's)");
  cmd->add_option("--path-b", pf->plan.b, "Shape parameter b of a generated path (m; default: the paper's)");
  cmd->add_option("--csv", pf->csv, "Write the trajectory CSV here");
  cmd->add_option("--report", pf->report, "Write a self-contained HTML report here");
  on_run(*cmd, ctx, [&ctx, pf] { return plan(ctx, *pf); });
}

}  // namespace slithers::cli
