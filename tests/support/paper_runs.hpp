#pragma once
/// The twelve paper runs (PAPER.md: the differential-drive and the holonomic UR5e, the vertical
/// helix, the sine and the horizontal helix, dt 0.1 and 0.2, T = 20 s, start at zero), each with
/// its path and the default options at its dt. Shared by tests/core/best_effort_test.cpp,
/// lookahead_test.cpp, planner_test.cpp (paper_path) and tests/bench/core/step_stats.

#include <memory>
#include <string>
#include <vector>

#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/options.hpp"
#include "slithers/core/path/path.hpp"

namespace slithers::testing {

struct PaperRun {
  std::string robot;  ///< built-in model name
  std::string path_name;
  double dt = 0.1;
  std::shared_ptr<const model::RobotModel> model;
  path::Path path;
  optim::PlannerOptions options;  ///< defaults, options.dt = dt
};

/// One of the paper's paths ("vertical_helix", "sine", "horizontal_helix") sampled every dt for
/// `duration` s.
inline path::Path paper_path(const char* name, double dt, double duration) {
  path::GeneratorParams gp;
  gp.dt = dt;
  gp.duration = duration;
  return *path::generate(name, gp);
}

/// In the order robot (husky_ur5e, holonomic_ur5e), dt (0.1, 0.2), path (vertical helix, sine,
/// horizontal helix).
inline std::vector<PaperRun> paper_runs() {
  std::vector<PaperRun> runs;
  for (const char* robot : {"husky_ur5e", "holonomic_ur5e"}) {
    auto m = *model::make_shared_model(*model::builtin_model(robot));
    for (double dt : {0.1, 0.2}) {
      for (const char* name : {"vertical_helix", "sine", "horizontal_helix"}) {
        PaperRun r;
        r.robot = robot;
        r.path_name = name;
        r.dt = dt;
        r.model = m;
        r.path = paper_path(name, dt, 20.0);
        r.options.dt = dt;
        runs.push_back(std::move(r));
      }
    }
  }
  return runs;
}

}  // namespace slithers::testing
