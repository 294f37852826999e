// slithers-paper: runs the six cases of the paper's Table I (PAPER.md) with the core library and
// prints our figures beside the published Table I and the reference code's figures on proper
// metric definitions.
//
//   slithers-paper [--dt 0.1|0.2] [--csv-dir DIR] [--algorithm newton|slsqp|...]
//                  [--error-model geodesic|paper] [--lookahead N] [--paper-weights] [--check]

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "slithers/core/io/file.hpp"
#include "slithers/core/io/trajectory_csv.hpp"
#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/path/path.hpp"

namespace {

using namespace slithers;

constexpr std::array<const char*, 2> kRobots = {"husky_ur5e", "holonomic_ur5e"};
constexpr std::array<const char*, 3> kPaths = {"vertical_helix", "sine", "horizontal_helix"};
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Table I as published (PAPER.md), case order NH vhelix, NH sine, NH hhelix, H vhelix, H sine,
/// H hhelix. These are the paper's own metric definitions (see PAPER.md).
struct PublishedRow {
  const char* label;
  std::array<double, 6> value;
};
const PublishedRow kTable1[] = {
    {"Position RMSE (m)", {0.0415, 0.0299, 0.0031, 0.0472, 0.0147, 0.0094}},
    {"Rotation RMSE (rad)", {0.0214, 0.0159, 0.0016, 0.0199, 0.2841, 0.0011}},
    {"Computation time (s, mean/step)", {0.1862, 0.1092, 0.1216, 0.1572, 0.1075, 0.1312}},
    {"Max forward velocity (m/s)", {0.8317, 0.3004, 3.6881, 2.0000, 1.4923, 0.5514}},
    {"Max translation velocity (m/s)", {kNaN, kNaN, kNaN, 0.9933, 0.9028, 0.9650}},
    {"Max angular velocity (rad/s)", {2.5299, 1.7195, 0.6449, 3.1416, 2.4128, 0.4185}},
    {"Max forward acceleration (m/s^2)", {1.1774, 0.5491, 1.1238, 3.4888, 3.1030, 1.2341}},
    {"Max translation acceleration (m/s^2)", {kNaN, kNaN, kNaN, 0.6746, 0.5749, 0.4107}},
    {"Max angular acceleration (rad/s^2)", {5.8892, 4.2186, 1.2413, 6.1535, 5.1969, 1.0681}},
    {"Max forward jerk (m/s^3)", {5.8309, 1.5568, 3.4703, 24.6442, 15.3703, 11.4400}},
    {"Max translation jerk (m/s^3)", {kNaN, kNaN, kNaN, 1.1581, 0.6296, 0.3900}},
    {"Max angular jerk (rad/s^3)", {23.7865, 19.4592, 6.7439, 36.1791, 25.6212, 3.4932}},
    {"Max joint velocity (rad/s)", {1.7848, 1.8732, 1.0609, 6.1663, 1.2688, 2.6576}},
    {"Max joint acceleration (rad/s^2)", {1.9905, 2.5079, 1.1399, 5.4608, 1.4042, 1.8988}},
    {"Max joint jerk (rad/s^3)", {10.0259, 7.9320, 2.6727, 9.6929, 2.7737, 3.4553}},
};
/// The reference code's own saved runs at dt = 0.1 on proper definitions (PAPER.md).
constexpr std::array<double, 6> kRefPositionRmse = {0.0657, 0.0449, 0.0000, 0.0800, 0.0227, 0.0000};
constexpr std::array<double, 6> kRefRotationRmse = {0.0295, 0.0185, 0.0000, 0.0371, 0.0097, 0.0000};

struct CaseResult {
  std::string robot, path;
  metrics::Metrics m;
  double mean_iterations = 0.0;
  int min_horizon = 0, max_horizon = 0;  ///< StepResult::horizon over the steps
};

double ours(const metrics::Metrics& m, std::size_t row) {
  switch (row) {
    case 0: return m.whole.position_rmse;
    case 1: return m.whole.rotation_rmse;
    case 2: return m.mean_solve_us * 1e-6;
    case 3: return m.max_forward_velocity;
    case 4: return m.max_translation_velocity;
    case 5: return m.max_angular_velocity;
    case 6: return m.max_forward_acceleration;
    case 7: return m.max_translation_acceleration;
    case 8: return m.max_angular_acceleration;
    case 9: return m.max_forward_jerk;
    case 10: return m.max_translation_jerk;
    case 11: return m.max_angular_jerk;
    case 12: return m.max_joint_velocity;
    case 13: return m.max_joint_acceleration;
    case 14: return m.max_joint_jerk;
    default: return kNaN;
  }
}

std::string cell(double v) {
  if (std::isnan(v)) return "-";
  if (v != 0.0 && (std::abs(v) < 1e-3 || std::abs(v) >= 1e4)) return fmt::format("{:.3e}", v);
  return fmt::format("{:.4f}", v);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Reproduces the paper's Table I (six cases) with the SLITHERS core planner"};
  double dt = path::kDefaultStepDuration;  // Table I's
  std::string csv_dir, algorithm = "newton", error_model = "geodesic";
  int lookahead = optim::PlannerOptions{}.lookahead;
  bool paper_weights = false, check = false;
  app.add_option("--dt", dt, "step duration in s (Table I was computed at 0.1; the text says 0.2)")
      ->check(CLI::PositiveNumber);
  app.add_option("--csv-dir", csv_dir, "write one trajectory CSV per case, <robot>_<path>.csv");
  app.add_option("--algorithm", algorithm, "newton (default), slsqp, lbfgs, mma, ccsaq");
  app.add_option("--error-model", error_model, "geodesic (default) or paper");
  app.add_option("--lookahead", lookahead,
                 "receding horizon in steps: each step optimises its goal and the next N - 1 together "
                 "(1 = the greedy step; N > 1 needs --algorithm newton)")
      ->capture_default_str()
      ->check(CLI::Range(1, optim::kMaxLookahead));
  app.add_flag("--paper-weights", paper_weights,
               "use the text's literal weights as motion weights, no posture term, lambda_j = 0.001");
  app.add_flag("--check", check,
               fmt::format("exit 1 unless every case meets the targets: steady (t >= {} s) error <= 1 um / 1 urad, "
                           "steady jerk <= 5, no bound violations, NH RMSE <= the reference's",
                           metrics::kDefaultSteadyStart));
  // A usage error (a value out of range, an unknown flag) exits 2, as the slithers CLI does
  // (client/cli/run.cpp), not with CLI11's own codes (105 for a failed check); --help exits 0.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  auto alg = optim::parse_algorithm(algorithm);
  auto em = optim::parse_error_model(error_model);
  if (!alg || !em) {
    fmt::print(stderr, "error: {}\n", !alg ? alg.error().message : em.error().message);
    return 2;
  }
  if (lookahead > 1 && *alg != optim::Algorithm::kNewton) {
    fmt::print(stderr, "error: --lookahead: lookahead {} needs --algorithm newton, got {}\n", lookahead, algorithm);
    return 2;
  }
  if (!csv_dir.empty()) std::filesystem::create_directories(csv_dir);

  std::vector<CaseResult> results;
  bool failed = false;
  for (const char* robot : kRobots) {
    auto model = model::make_shared_model(*model::builtin_model(robot));
    if (!model) {
      fmt::print(stderr, "error: {}\n", model.error().message);
      return 1;
    }
    for (const char* path_name : kPaths) {
      path::GeneratorParams gp;
      gp.dt = dt;
      gp.duration = 20.0;
      auto path = path::generate(path_name, gp);
      if (!path) {
        fmt::print(stderr, "error: {}\n", path.error().message);
        return 1;
      }
      optim::PlannerOptions opt;
      opt.dt = dt;
      opt.lambda_e = lie::Vec6::Constant(25.0);
      opt.algorithm = *alg;
      opt.error_model = *em;
      opt.lookahead = lookahead;
      if (paper_weights) {
        const int n = (*model)->num_variables(), nb = (*model)->num_base();
        opt.lambda_v.resize(n);
        for (int i = 0; i < n; ++i) opt.lambda_v(i) = i < nb ? 1.0 : (i < nb + 2 ? 0.25 : 0.1);
        opt.lambda_p = Eigen::VectorXd::Zero(n);
        opt.lambda_j = 0.001;
      }
      const optim::State start = optim::zero_state(**model);
      auto steps = optim::plan_all(*model, *path, opt, start);
      if (!steps) {
        fmt::print(stderr, "error: {}\n", steps.error().message);
        return 1;
      }
      CaseResult r{robot, path_name, metrics::compute(**model, *steps, start, metrics::kDefaultSteadyStart), 0.0};
      r.mean_iterations = r.m.mean_iterations;
      for (const auto& s : *steps) {
        r.min_horizon = r.min_horizon == 0 ? s.horizon : std::min(r.min_horizon, s.horizon);
        r.max_horizon = std::max(r.max_horizon, s.horizon);
      }
      if (!csv_dir.empty()) {
        const std::string file = fmt::format("{}/{}_{}.csv", csv_dir, robot, path_name);
        std::ostringstream out;
        io::write_trajectory_header(out, **model);
        for (const auto& s : *steps) io::write_trajectory_row(out, s, **model);
        if (Status st = io::write_file_atomic(file, out.str()); !st) {
          fmt::print(stderr, "error: {}\n", st.error().message);
          return 1;
        }
      }
      results.push_back(std::move(r));
    }
  }

  fmt::print("SLITHERS vs the paper's Table I  (dt = {} s, T = 20 s, lambda_e = 25, paper bounds, start at zero; "
             "algorithm {}, error model {}, lookahead {}{})\n",
             dt, algorithm, error_model, lookahead == 1 ? std::string("1 (greedy)") : std::to_string(lookahead),
             paper_weights ? ", the text's literal weights" : "");
  fmt::print("Ours: proper definitions (Euclidean / geodesic errors, plain finite differences). Paper: its own "
             "definitions (PAPER.md). Ref: the reference code's saved runs at dt = 0.1 on proper definitions.\n\n");
  fmt::print("{:<38}", "metric");
  for (std::size_t c = 0; c < results.size(); ++c)
    fmt::print(" | {:>21}", fmt::format("{} {}", c < 3 ? "NH" : "H", results[c].path));
  fmt::print("\n{:<38}", "");
  for (std::size_t c = 0; c < results.size(); ++c) fmt::print(" | {:>10} {:>10}", "ours", "paper");
  fmt::print("\n");
  for (std::size_t row = 0; row < std::size(kTable1); ++row) {
    fmt::print("{:<38}", kTable1[row].label);
    for (std::size_t c = 0; c < results.size(); ++c)
      fmt::print(" | {:>10} {:>10}", cell(ours(results[c].m, row)), cell(kTable1[row].value[c]));
    fmt::print("\n");
  }
  auto line = [&](const char* label, auto&& f) {
    fmt::print("{:<38}", label);
    for (std::size_t c = 0; c < results.size(); ++c) fmt::print(" | {:>21}", f(c));
    fmt::print("\n");
  };
  fmt::print("\n");
  line("Position RMSE (m), ours | ref", [&](std::size_t c) {
    return fmt::format("{} | {}", cell(results[c].m.whole.position_rmse), cell(kRefPositionRmse[c]));
  });
  line("Rotation RMSE (rad), ours | ref", [&](std::size_t c) {
    return fmt::format("{} | {}", cell(results[c].m.whole.rotation_rmse), cell(kRefRotationRmse[c]));
  });
  line("Steady (t>=2s) position RMSE (m)", [&](std::size_t c) { return cell(results[c].m.steady.position_rmse); });
  line("Steady rotation RMSE (rad)", [&](std::size_t c) { return cell(results[c].m.steady.rotation_rmse); });
  line("Steady largest position error (m)", [&](std::size_t c) { return cell(results[c].m.steady.max_position_error); });
  line("Steady largest rotation error (rad)", [&](std::size_t c) { return cell(results[c].m.steady.max_rotation_error); });
  line("Steady max joint jerk (rad/s^3)", [&](std::size_t c) { return cell(results[c].m.steady_max_joint_jerk); });
  line("Steady max base jerk (m/s^3, rad/s^3)", [&](std::size_t c) { return cell(results[c].m.steady_max_base_jerk); });
  line("Bound violations (steps)", [&](std::size_t c) { return fmt::format("{}", results[c].m.bound_violations); });
  if (lookahead > 1) {
    line("Horizon per step (steps, min - max)",
         [&](std::size_t c) { return fmt::format("{} - {}", results[c].min_horizon, results[c].max_horizon); });
  }
  line("Iterations per step (mean)", [&](std::size_t c) { return fmt::format("{:.2f}", results[c].mean_iterations); });
  line("Solve time per step, median (us)", [&](std::size_t c) { return fmt::format("{:.1f}", results[c].m.median_solve_us); });
  line("Solve time per step, mean (us)", [&](std::size_t c) { return fmt::format("{:.1f}", results[c].m.mean_solve_us); });
  line("Speed-up vs paper (mean time)", [&](std::size_t c) {
    return fmt::format("{:.0f}x", kTable1[2].value[c] / (results[c].m.mean_solve_us * 1e-6));
  });
  if (!csv_dir.empty()) fmt::print("\nTrajectories written to {}/<robot>_<path>.csv\n", csv_dir);

  if (check) {
    for (std::size_t c = 0; c < results.size(); ++c) {
      const auto& m = results[c].m;
      const std::string name = results[c].robot + " " + results[c].path;
      auto fail = [&](const std::string& what) {
        fmt::print(stderr, "CHECK FAILED {}: {}\n", name, what);
        failed = true;
      };
      if (m.steady.max_position_error > 1e-6) fail(fmt::format("steady position error {}", m.steady.max_position_error));
      if (m.steady.max_rotation_error > 1e-6) fail(fmt::format("steady rotation error {}", m.steady.max_rotation_error));
      if (m.steady_max_joint_jerk > 5.0) fail(fmt::format("steady joint jerk {}", m.steady_max_joint_jerk));
      if (m.steady_max_base_jerk > 5.0) fail(fmt::format("steady base jerk {}", m.steady_max_base_jerk));
      if (m.bound_violations != 0) fail(fmt::format("{} bound violations", m.bound_violations));
      if (c < 3 && m.whole.position_rmse > kRefPositionRmse[c] + 5e-5)
        fail(fmt::format("position RMSE {} above the reference's {}", m.whole.position_rmse, kRefPositionRmse[c]));
      if (c < 3 && m.whole.rotation_rmse > kRefRotationRmse[c] + 5e-5)
        fail(fmt::format("rotation RMSE {} above the reference's {}", m.whole.rotation_rmse, kRefRotationRmse[c]));
    }
    fmt::print("\ncheck: {}\n", failed ? "FAILED" : "all targets met");
  }
  return failed ? 1 : 0;
}
