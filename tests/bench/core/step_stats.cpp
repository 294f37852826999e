// step_stats: per-step solve time and iteration distributions of the default planner.
//
//   step_stats paper [--repeat R] [--dump]  the twelve paper runs (two robots x three paths x
//                                            dt 0.1, 0.2; PAPER.md): per run median / p99 / max
//                                            step time, iterations, statuses, whole-path RMSE,
//                                            steady (t >= 2 s) largest error, bound violations
//   step_stats random [--cases N]             random screw-model robots on reachable paths (the
//                     [--lookahead N]         generator of tests/core/best_effort_test.cpp), by
//                                            default greedy (lookahead 1): iterations and time
//                                            distribution, convergence after the first second
//                                            and after 3 s, the cases whose every step
//                                            converges after each, the steps outside a
//                                            bound (45 before the braking side, planner.hpp),
//                                            and the steady (t >= 3 s) joint jerk over the cases
//
//   step_stats lookahead [--lookahead N]     greedy against lookahead N (default 10), in the same
//                                            run: the twelve paper runs and the jump path
//                                            (tests/support/jump_path.hpp) and the sprint
//                                            path (sprint_path.hpp: 1.5x the base's top speed
//                                            for 1 s) on both "_limits" robots:
//                                            median / p99 step time of each and their ratio,
//                                            whole-path position RMSE and largest error of
//                                            each, bound violations, steady largest error
//
//   step_stats lookahead [--lookahead-iterations K]   the same with the lookahead planner's
//                                            max_iterations at K (greedy keeps the default)
//
//   step_stats rates [--lookahead N]         tracking against the step duration: the paper's
//                                            three paths on the four built-in robots, and 30
//                                            random robots (the random mode's first 30, 3 s
//                                            paths), each at dt 0.1, 0.02, 0.005 and 0.002:
//                                            steps at the goal (pose error <= 2e-9; paper paths
//                                            after 3 s, random ones after 1 s), largest error,
//                                            steady joint jerk (paper paths), median step time
//
// --sl2qp plans with PlannerOptions::exact_penalty_subproblem (the alternative solver).
// --singularity W plans with PlannerOptions::singularity_weight W (paper and random modes).
// With --repeat R every run is planned R times (the plan is deterministic) and a step's time is
// its minimum over the R runs, which removes most of the noise of a shared machine; R = 1 is one
// plain run. Speed is measured here, never asserted in tests.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "jump_path.hpp"
#include "paper_runs.hpp"
#include "random_robot.hpp"
#include "sprint_path.hpp"
#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/path/path.hpp"

namespace {

using namespace slithers;

bool g_sl2qp = false;  // --sl2qp: PlannerOptions::exact_penalty_subproblem
/// --lookahead-iterations K: the lookahead planner's iteration cap per step (0: the default).
int g_lookahead_iterations = 0;
double g_singularity_weight = -1.0;  // --singularity W: PlannerOptions::singularity_weight (< 0: default)

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

/// Plans `repeat` times; returns the first run's steps with each step's time the minimum.
std::vector<optim::StepResult> plan_min_time(const std::shared_ptr<const model::RobotModel>& m, const path::Path& path,
                                             const optim::PlannerOptions& opt, const optim::State& start, int repeat) {
  std::vector<optim::StepResult> best;
  for (int r = 0; r < repeat; ++r) {
    auto steps = optim::plan_all(m, path, opt, start);
    if (!steps) {
      fmt::print(stderr, "error: {}\n", steps.error().message);
      std::exit(1);
    }
    if (r == 0) {
      best = std::move(*steps);
    } else {
      for (std::size_t k = 0; k < best.size(); ++k)
        best[k].solve_time_us = std::min(best[k].solve_time_us, (*steps)[k].solve_time_us);
    }
  }
  return best;
}

struct Histogram {
  std::map<int, int> bins;  // upper edge -> count
  void add(int it) {
    int edge = 1;
    while (edge < it) edge *= 2;
    ++bins[edge];
  }
  std::string str() const {
    std::string s;
    for (const auto& [edge, count] : bins) s += fmt::format(" <={}:{}", edge, count);
    return s;
  }
};

int run_paper(int repeat, bool dump) {
  fmt::print("{:<8} {:<17} {:>4} | {:>7} {:>7} {:>8} {:>6} {:>6} | {:>5} {:>6} | {:>4} {:>4} {:>4} | {:>8} {:>8} | "
             "{:>9} {:>9} | {:>3} {:>6}\n",
             "robot", "path", "dt", "med us", "p99 us", "max us", "p99/m", "max/m", "itmax", "itmean", "conv", "best",
             "maxit", "pos RMSE", "rot RMSE", "st pos", "st rot", "bv", "st jrk");
  Histogram all;
  for (const auto& run : testing::paper_runs()) {
    const auto& m = run.model;
    optim::PlannerOptions opt = run.options;
    opt.exact_penalty_subproblem = g_sl2qp;
    if (g_singularity_weight >= 0.0) opt.singularity_weight = g_singularity_weight;
    const optim::State start = optim::zero_state(*m);
    const auto steps = plan_min_time(m, run.path, opt, start, repeat);
    const metrics::Metrics mt = metrics::compute(*m, steps, start, 2.0);
    std::vector<double> times;
    int itmax = 0, counts[4] = {0, 0, 0, 0};
    double itsum = 0.0;
    for (const auto& s : steps) {
      times.push_back(s.solve_time_us);
      itmax = std::max(itmax, s.iterations);
      itsum += s.iterations;
      ++counts[static_cast<int>(s.status)];
      all.add(s.iterations);
      if (dump && (s.status != optim::StepStatus::kConverged || s.iterations > 15))
        fmt::print("   step {:3} t {:5.2f} {:<14} it {:3} {:8.1f} us  pos {:.3e} rot {:.3e}\n", s.step, s.t,
                   optim::to_string(s.status), s.iterations, s.solve_time_us, s.position_error,
                   s.rotation_error);
    }
    const double med = quantile(times, 0.5), p99 = quantile(times, 0.99), mx = quantile(times, 1.0);
    fmt::print("{:<8} {:<17} {:>4} | {:7.1f} {:7.1f} {:8.1f} {:6.1f} {:6.1f} | {:5} {:6.2f} | {:4} {:4} {:4} | "
               "{:8.5f} {:8.5f} | {:9.2e} {:9.2e} | {:3} {:6.2f}{}\n",
               run.robot == "husky_ur5e" ? "NH" : "H", run.path_name, run.dt, med, p99, mx, p99 / med, mx / med,
               itmax, itsum / static_cast<double>(steps.size()), counts[0], counts[1], counts[2],
               mt.whole.position_rmse, mt.whole.rotation_rmse, mt.steady.max_position_error,
               mt.steady.max_rotation_error, mt.bound_violations,
               std::max(mt.steady_max_joint_jerk, mt.steady_max_base_jerk), counts[3] > 0 ? " FAILED STEPS" : "");
  }
  fmt::print("iterations per step, all runs:{}\n", all.str());
  return 0;
}

int run_random(int cases, int repeat, bool verbose, int lookahead) {
  Histogram hist_all, hist_late;
  std::vector<double> times;
  std::size_t late = 0, late_converged = 0, maxit = 0, late_unexplained = 0;
  std::size_t violations = 0;  // steps outside a bound (metrics::Metrics::bound_violations)
  std::size_t later = 0, later_converged = 0;   // t >= 3 s
  int cases_all_late = 0, cases_all_later = 0;  // cases with every step after 1 s / 3 s converged
  std::map<std::string, std::size_t> late_reasons;  // non-converged steps after 1 s, by status and bound kinds
  double worst_late = 0.0;
  std::string worst_case;
  std::vector<double> steady_jerks;      // per case, t >= 3 s
  std::vector<double> trajectory_jerks;  // the same of the trajectory each path was made from
  int jerk_above_bound = 0;          // cases whose steady joint jerk exceeds a_max / dt of a joint with a bound
  const model::BaseKind kinds[] = {model::BaseKind::kFixed, model::BaseKind::kDifferentialDrive,
                                   model::BaseKind::kHolonomic};
  for (int i = 0; i < cases; ++i) {
    const auto kind = kinds[i % 3];
    const int joints = 6 + (i / 3) % 2;
    const double dt = (i / 6) % 2 == 0 ? 0.1 : 0.05;
    const auto c = testing::random_case(1000u + static_cast<unsigned>(i), kind, joints, dt, 10.0);
    optim::PlannerOptions opt;
    opt.dt = c.dt;
    opt.posture = c.posture;
    opt.exact_penalty_subproblem = g_sl2qp;
    opt.lookahead = lookahead;
    if (g_singularity_weight >= 0.0) opt.singularity_weight = g_singularity_weight;
    const auto steps = plan_min_time(c.model, c.path, opt, c.start, repeat);
    violations += metrics::compute(*c.model, steps, c.start, 1.0).bound_violations;
    // Smoothness: the largest joint jerk from 3 s on, against the same of the trajectory the
    // path was made from (third differences of its joint positions) and against a_max / dt, the
    // jerk of a bound's acceleration switched on or off in one step.
    const double jerk = metrics::compute(*c.model, steps, c.start, 3.0).steady_max_joint_jerk;
    steady_jerks.push_back(jerk);
    double own = 0.0;
    for (std::size_t k = 3; k < c.trajectory.size(); ++k) {
      if (c.path[k].t < 3.0) continue;
      for (int j = c.model->num_base(); j < c.model->num_variables(); ++j) {
        const double d3 = c.trajectory[k](j) - 3.0 * c.trajectory[k - 1](j) + 3.0 * c.trajectory[k - 2](j) -
                          c.trajectory[k - 3](j);
        own = std::max(own, std::abs(d3) / (c.dt * c.dt * c.dt));
      }
    }
    trajectory_jerks.push_back(own);
    bool chatter = false;
    for (int j = c.model->num_base(); j < c.model->num_variables(); ++j) {
      const double a = c.model->variables[static_cast<std::size_t>(j)].max_acceleration;
      chatter = chatter || (std::isfinite(a) && jerk > a / c.dt);
    }
    jerk_above_bound += chatter ? 1 : 0;
    if (verbose) {
      int conv = 0, total = 0, itmax = 0;
      double err = 0.0;
      for (const auto& s : steps) {
        if (s.t < 1.0) continue;
        ++total;
        conv += s.status == optim::StepStatus::kConverged ? 1 : 0;
        itmax = std::max(itmax, s.iterations);
        err = std::max(err, std::max(s.position_error, s.rotation_error));
      }
      fmt::print("  {}: t >= 1 s converged {}/{}, largest error {:.2e}, most iterations {}\n", c.description, conv,
                 total, err, itmax);
    }
    bool all_late = true, all_later = true;
    for (const auto& s : steps) {
      const bool conv = s.status == optim::StepStatus::kConverged;
      if (s.t >= 1.0) all_late = all_late && conv;
      if (s.t >= 3.0) {
        ++later;
        later_converged += conv ? 1u : 0u;
        all_later = all_later && conv;
      }
    }
    cases_all_late += all_late ? 1 : 0;
    cases_all_later += all_later ? 1 : 0;
    for (const auto& s : steps) {
      times.push_back(s.solve_time_us);
      hist_all.add(s.iterations);
      maxit += s.status == optim::StepStatus::kMaxIterations ? 1u : 0u;
      if (s.t < 1.0) continue;
      ++late;
      hist_late.add(s.iterations);
      const double err = std::max(s.position_error, s.rotation_error);
      if (s.status == optim::StepStatus::kConverged) {
        ++late_converged;
      } else {
        std::string why(optim::to_string(s.status));
        bool active[3] = {false, false, false};
        for (const auto& b : s.active_bounds) active[static_cast<int>(b.kind)] = true;
        for (const auto k : {optim::LimitKind::kPosition, optim::LimitKind::kVelocity, optim::LimitKind::kAcceleration})
          if (active[static_cast<int>(k)]) {
            why += ' ';
            why += optim::to_string(k);
          }
        if (s.active_bounds.empty() && s.start_outside.empty()) {
          // Near a singular configuration (StepResult::singular_value_ratio) is a reason too.
          if (optim::near_singularity(s)) {
            why += " (no bound, near a singularity)";
          } else {
            why += " (no bound)";
            ++late_unexplained;
          }
        }
        ++late_reasons[why];
      }
      if (err > worst_late) {
        worst_late = err;
        worst_case = fmt::format("{} step {} ({})", c.description, s.step, optim::to_string(s.status));
      }
    }
  }
  fmt::print("random cases: {}, steps: {}\n", cases, times.size());
  fmt::print("time per step (us): median {:.1f}  p90 {:.1f}  p99 {:.1f}  p99.9 {:.1f}  max {:.1f}\n",
             quantile(times, 0.5), quantile(times, 0.9), quantile(times, 0.99), quantile(times, 0.999),
             quantile(times, 1.0));
  fmt::print("iterations, all steps:{}\n", hist_all.str());
  fmt::print("iterations, t >= 1 s:{}\n", hist_late.str());
  fmt::print("max_iterations steps: {}\n", maxit);
  fmt::print("steps outside a bound: {}\n", violations);
  for (const auto& [why, count] : late_reasons) fmt::print("t >= 1 s, not converged: {:5} {}\n", count, why);
  fmt::print("t >= 1 s, not converged with no active bound and not near a singularity: {}\n", late_unexplained);
  fmt::print("t >= 1 s: {} of {} converged ({:.3f} %); largest error {:.3e} at {}\n", late_converged, late,
             100.0 * static_cast<double>(late_converged) / static_cast<double>(std::max<std::size_t>(late, 1)),
             worst_late, worst_case);
  fmt::print("t >= 3 s: {} of {} converged ({:.3f} %)\n", later_converged, later,
             100.0 * static_cast<double>(later_converged) / static_cast<double>(std::max<std::size_t>(later, 1)));
  fmt::print("cases with every step converged: after 1 s {} of {}, after 3 s {} of {}\n", cases_all_late, cases,
             cases_all_later, cases);
  fmt::print("steady joint jerk (t >= 3 s, rad/s^3) over the cases: median {:.1f}  p90 {:.1f}  max {:.1f} "
             "(the paths' own trajectories: median {:.1f}, max {:.1f}); cases above a bounded joint's a_max / dt: "
             "{} of {}\n",
             quantile(steady_jerks, 0.5), quantile(steady_jerks, 0.9), quantile(steady_jerks, 1.0),
             quantile(trajectory_jerks, 0.5), quantile(trajectory_jerks, 1.0), jerk_above_bound, cases);
  return 0;
}

struct RunStats {
  double median_us = 0.0, p99_us = 0.0, max_us = 0.0, median_iterations = 0.0;
  metrics::Metrics metrics;
  int not_converged = 0;
};

RunStats run_stats(const std::shared_ptr<const model::RobotModel>& m, const path::Path& path,
                   const optim::PlannerOptions& opt, const optim::State& start, int repeat) {
  const auto steps = plan_min_time(m, path, opt, start, repeat);
  RunStats r;
  std::vector<double> times, iterations;
  for (const auto& s : steps) {
    times.push_back(s.solve_time_us);
    iterations.push_back(s.iterations);
    r.not_converged += s.status == optim::StepStatus::kConverged ? 0 : 1;
  }
  r.median_iterations = quantile(iterations, 0.5);
  r.median_us = quantile(times, 0.5);
  r.p99_us = quantile(times, 0.99);
  r.max_us = quantile(times, 1.0);
  r.metrics = metrics::compute(*m, steps, start, 2.0);
  return r;
}

int run_lookahead(int lookahead, int repeat) {
  fmt::print("greedy (lookahead 1) against lookahead {}, same run; times are per step (us)\n", lookahead);
  fmt::print("{:<8} {:<17} {:>4} | {:>7} {:>7} {:>7} {:>8} {:>6} {:>4} {:>4} | {:>8} {:>8} {:>6} | {:>7} {:>7} | {:>9} {:>9} | "
             "{:>5}\n",
             "robot", "path", "dt", "med 1", "med N", "p99 N", "max N", "ratio", "it 1", "it N", "RMSE 1", "RMSE N", "N/1",
             "max 1", "max N", "st pos 1", "st pos N", "bv");
  const auto row = [&](const char* robot, const std::string& name, double dt, const RunStats& g, const RunStats& l) {
    fmt::print("{:<8} {:<17} {:>4} | {:7.1f} {:7.1f} {:7.1f} {:8.1f} {:6.1f} {:4.0f} {:4.0f} | {:8.5f} {:8.5f} {:6.3f} | "
               "{:7.4f} {:7.4f} | {:9.2e} {:9.2e} | {:2}/{:<2}\n",
               robot, name, dt, g.median_us, l.median_us, l.p99_us, l.max_us, l.median_us / g.median_us,
               g.median_iterations, l.median_iterations,
               g.metrics.whole.position_rmse, l.metrics.whole.position_rmse,
               l.metrics.whole.position_rmse / std::max(g.metrics.whole.position_rmse, 1e-300),
               g.metrics.whole.max_position_error, l.metrics.whole.max_position_error,
               g.metrics.steady.max_position_error, l.metrics.steady.max_position_error, g.metrics.bound_violations,
               l.metrics.bound_violations);
  };
  std::vector<double> ratios;
  // Greedy and lookahead on the same path, in the same run.
  const auto compare = [&](const char* robot, const std::string& name, double dt,
                           const std::shared_ptr<const model::RobotModel>& m, const path::Path& path,
                           optim::PlannerOptions opt, const optim::State& start) {
    const RunStats g = run_stats(m, path, opt, start, repeat);
    opt.lookahead = lookahead;
    if (g_lookahead_iterations > 0) opt.max_iterations = g_lookahead_iterations;
    const RunStats l = run_stats(m, path, opt, start, repeat);
    ratios.push_back(l.median_us / g.median_us);
    row(robot, name, dt, g, l);
  };
  for (const auto& run : testing::paper_runs()) {
    compare(run.robot == "husky_ur5e" ? "NH" : "H", run.path_name, run.dt, run.model, run.path, run.options,
            optim::zero_state(*run.model));
  }
  for (const char* robot : {"husky_ur5e_limits", "holonomic_ur5e_limits"}) {
    auto m = *model::make_shared_model(*model::builtin_model(robot));
    const optim::State start = testing::bent_start(*m);
    optim::PlannerOptions opt;
    opt.dt = 0.1;
    const char* label = robot == std::string_view("husky_ur5e_limits") ? "NH lim" : "H lim";
    compare(label, "jump 1 m", 0.1, m, testing::jump_path(*m, start, 1.0, 0.1), opt, start);
    compare(label, "sprint", 0.1, m, testing::sprint_path(*m, start, 1.5, 1.0, 0.1), opt, start);
  }
  fmt::print("median step time ratio lookahead {} / greedy over the runs: median {:.1f}, largest {:.1f}\n",
             lookahead, quantile(ratios, 0.5), quantile(ratios, 1.0));
  return 0;
}

/// Tracking against the step duration (see the header): the planner's terms are per step, so
/// the same robot and path planned at a finer dt is a different problem.
int run_rates(int lookahead) {
  const double dts[] = {0.1, 0.02, 0.005, 0.002};
  const auto at_goal = [](const optim::StepResult& s) { return std::max(s.position_error, s.rotation_error) <= 2e-9; };
  fmt::print("lookahead {}; per dt: steps at the goal / steps (after 3 s), largest error (m), steady joint jerk (rad/s^3), median step (us)\n", lookahead);
  fmt::print("{:<22} {:<17}", "robot", "path");
  for (const double dt : dts) fmt::print(" | {:^34}", fmt::format("dt {}", dt));
  fmt::print("\n");
  for (const char* robot : {"husky_ur5e", "holonomic_ur5e", "husky_ur5e_limits", "holonomic_ur5e_limits"}) {
    const auto m = *model::make_shared_model(*model::builtin_model(robot));
    for (const char* name : {"vertical_helix", "sine", "horizontal_helix"}) {
      fmt::print("{:<22} {:<17}", robot, name);
      for (const double dt : dts) {
        const auto path = testing::paper_path(name, dt, 10.0);
        optim::PlannerOptions opt;
        opt.dt = dt;
        opt.lookahead = lookahead;
        const auto start = optim::zero_state(*m);
        const auto steps = *optim::plan_all(m, path, opt, start);
        int late = 0, good = 0;
        double worst = 0.0;
        std::vector<double> times;
        for (const auto& st : steps) {
          times.push_back(st.solve_time_us);
          if (st.t < 3.0) continue;
          ++late;
          good += at_goal(st) ? 1 : 0;
          worst = std::max(worst, st.position_error);
        }
        const auto mt = metrics::compute(*m, steps, start, 3.0);
        fmt::print(" | {:>5}/{:<5} {:8.2e} {:7.1f} {:5.1f}", good, late, worst, mt.steady_max_joint_jerk, quantile(times, 0.5));
      }
      fmt::print("\n");
    }
  }
  const model::BaseKind kinds[] = {model::BaseKind::kFixed, model::BaseKind::kDifferentialDrive,
                                   model::BaseKind::kHolonomic};
  fmt::print("{:<40}", "30 random robots, after 1 s");
  for (const double dt : dts) {
    std::size_t late = 0, good = 0, bound = 0;
    for (int i = 0; i < 30; ++i) {
      const auto c = testing::random_case(1000u + static_cast<unsigned>(i), kinds[i % 3], 6 + (i / 3) % 2, dt, 3.0);
      optim::PlannerOptions opt;
      opt.dt = c.dt;
      opt.posture = c.posture;
      opt.lookahead = lookahead;
      const auto steps = optim::plan_all(c.model, c.path, opt, c.start).value();
      for (const auto& st : steps) {
        if (st.t < 1.0) continue;
        ++late;
        good += at_goal(st) ? 1u : 0u;
        bound += !at_goal(st) && !st.active_bounds.empty() ? 1u : 0u;
      }
    }
    fmt::print(" | {:6.2f} % at the goal ({} short at a bound)", 100.0 * static_cast<double>(good) / static_cast<double>(late), bound);
  }
  fmt::print("\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string_view mode = argc > 1 ? argv[1] : "paper";
  int repeat = 1, cases = 60, lookahead = 10;
  bool lookahead_given = false;
  bool dump = false;
  for (int i = 2; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--cases" && i + 1 < argc) {
      cases = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--lookahead" && i + 1 < argc) {
      lookahead = std::max(1, std::atoi(argv[++i]));
      lookahead_given = true;
    } else if (a == "--lookahead-iterations" && i + 1 < argc) {
      g_lookahead_iterations = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--singularity" && i + 1 < argc) {
      g_singularity_weight = std::atof(argv[++i]);
    } else if (a == "--sl2qp") {
      g_sl2qp = true;
    } else if (a == "--dump") {
      dump = true;
    } else {
      fmt::print(stderr, "usage: step_stats paper|random|lookahead|rates [--sl2qp] [--singularity W] [--repeat R] [--cases N] [--lookahead N] [--lookahead-iterations K] [--dump]\n");
      return 2;
    }
  }
  if (mode == "paper") return run_paper(repeat, dump);
  if (mode == "random") return run_random(cases, repeat, dump, lookahead_given ? lookahead : 1);
  if (mode == "lookahead") return run_lookahead(lookahead, repeat);
  if (mode == "rates") return run_rates(lookahead_given ? lookahead : 1);
  fmt::print(stderr, "usage: step_stats paper|random|lookahead|rates [--sl2qp] [--singularity W] [--repeat R] [--cases N] [--lookahead N] [--lookahead-iterations K] [--dump]\n");
  return 2;
}
