// slithers-report-demo: writes the HTML report of a plan without the service.
//
//   slithers-report-demo [--robot husky_ur5e] [--path vertical_helix] [--dt 0.1] [--duration 20]
//                        [--csv trajectory.csv] [--sections path,errors] [--title TEXT] -o report.html
//
// Plans the built-in path with the core planner and its default options, or, with --csv, reads a
// trajectory CSV written earlier for the robot. Used by docs/make-screenshots.sh.

#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "slithers/core/io/trajectory_csv.hpp"
#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers/report/report.hpp"

namespace {

using namespace slithers;

int usage(const std::string& problem) {
  if (!problem.empty()) std::cerr << "slithers-report-demo: " << problem << "\n";
  std::cerr << "usage: slithers-report-demo [--robot NAME] [--path NAME] [--dt S] [--duration S]\n"
               "                            [--csv FILE] [--sections a,b,...] [--title TEXT] -o FILE\n";
  return 2;
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, sep);)
    if (!part.empty()) parts.push_back(part);
  return parts;
}

bool parse_double(const std::string& text, double& out) {
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return end != text.c_str() && *end == '\0';
}

int fail(const Error& e) {
  std::cerr << "slithers-report-demo: " << code_name(e.code) << ": " << e.message << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string robot = "husky_ur5e", path_name = "vertical_helix", csv, output, title;
  std::vector<std::string> sections;
  double dt = path::kDefaultStepDuration, duration = 20.0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&](std::string& into) {
      if (i + 1 >= argc) return false;
      into = argv[++i];
      return true;
    };
    std::string v;
    if (arg == "--robot") {
      if (!value(robot)) return usage("--robot: expected a model name");
    } else if (arg == "--path") {
      if (!value(path_name)) return usage("--path: expected a path name");
    } else if (arg == "--csv") {
      if (!value(csv)) return usage("--csv: expected a file");
    } else if (arg == "-o" || arg == "--output") {
      if (!value(output)) return usage("-o: expected a file");
    } else if (arg == "--title") {
      if (!value(title)) return usage("--title: expected text");
    } else if (arg == "--sections") {
      if (!value(v)) return usage("--sections: expected a comma-separated list");
      sections = split(v, ',');
    } else if (arg == "--dt") {
      if (!value(v) || !parse_double(v, dt) || !(dt > 0.0)) return usage("--dt: expected a positive number, got '" + v + "'");
    } else if (arg == "--duration") {
      if (!value(v) || !parse_double(v, duration) || !(duration > 0.0))
        return usage("--duration: expected a positive number, got '" + v + "'");
    } else if (arg == "-h" || arg == "--help") {
      usage("");
      return 0;
    } else {
      return usage("unknown argument '" + arg + "'");
    }
  }
  if (output.empty()) return usage("-o: an output file is required");

  auto model = model::builtin_model(robot);
  if (!model) return fail(model.error());
  auto shared = model::make_shared_model(*model);
  if (!shared) return fail(shared.error());

  optim::PlannerOptions options;
  options.dt = dt;
  auto resolved = optim::resolve(options, *model);
  if (!resolved) return fail(within(resolved.error(), "options"));
  const optim::State start = optim::zero_state(*model);

  std::vector<optim::StepResult> steps;
  report::ReportSettings settings;
  if (csv.empty()) {
    path::GeneratorParams params;
    params.dt = dt;
    params.duration = duration;
    auto path = path::generate(path_name, params);
    if (!path) return fail(path.error());
    auto planned = optim::plan_all(*shared, *path, *resolved, start);
    if (!planned) return fail(planned.error());
    steps = std::move(planned).value();
    settings.options = *resolved;
    settings.path = path_name;
    settings.source = "planner (slithers-report-demo)";
  } else {
    auto read = io::read_trajectory_file(csv, *model);
    if (!read) return fail(read.error());
    steps = std::move(read).value();
    settings.path = csv;
    settings.source = csv;
  }
  settings.title = title;
  settings.sections = sections;
  const metrics::Metrics metrics = metrics::compute(*model, steps, start);
  if (Status st = report::write_html_file(output, *model, steps, metrics, settings); !st) return fail(st.error());
  std::cerr << "slithers-report-demo: wrote " << output << " (" << steps.size() << " steps)\n";
  return 0;
}
