#include "plan_flags.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <csignal>
#include <sstream>
#include <utility>

#include "cli_common.hpp"
#include "plan_output.hpp"
#include "slithers/core/io/trajectory_csv.hpp"

namespace slithers::cli {

namespace {

volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void on_interrupt(int) { g_interrupted = 1; }

}  // namespace

void catch_interrupts() {
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
}
bool interrupted() { return g_interrupted != 0; }

void add_planner_flags(CLI::App& cmd, PlanFlags& f) {
  cmd.add_option("--robot", f.robot, "Hosted robot to plan for (see `slithers robots`)")->required();
  cmd.add_option("--dt", f.dt,
                 fmt::format("Step duration (s): the sampling of a generated path (default {}), or the first step of "
                             "a path file (default: the file's own spacing t1 - t0; later steps always follow the "
                             "file's times)",
                             path::kDefaultStepDuration))
      ->check(CLI::PositiveNumber);
  cmd.add_option("--lambda-e", f.lambda_e, "Pose-error weights: 1 or 6 values [rx,ry,rz,x,y,z] (default 25)");
  cmd.add_option("--lambda-v", f.lambda_v, "Motion weights: 1 value or one per variable (default: core's)");
  cmd.add_option("--lambda-p", f.lambda_p, "Posture weights: 1 value or one per variable (default: core's)");
  cmd.add_option("--posture", f.posture,
                 "Posture: 1 value or one per variable (default: the model's home posture, else the start "
                 "state's joint positions with the base at rest)");
  cmd.add_option("--lambda-j", f.lambda_j, "Jerk weight")->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd.add_option("--error-model", f.error_model, "Pose-error model")
      ->capture_default_str()
      ->check(CLI::IsMember({"geodesic", "paper"}));
  cmd.add_option("--algorithm", f.algorithm, "Step solver")
      ->capture_default_str()
      ->check(CLI::IsMember({"newton", "slsqp", "lbfgs", "mma", "ccsaq"}));
  cmd.add_option("--tolerance", f.tolerance, "Pose error (rad, m) at which a step has converged")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd.add_option("--max-iterations", f.max_iterations, "Iteration cap per step")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  cmd.add_option("--lookahead", f.lookahead,
                 "Lookahead (receding horizon) in steps: each step optimises its goal and the next N - 1 "
                 "together and applies the first; 1 = the greedy step. N > 1 needs --algorithm newton")
      ->capture_default_str()
      ->check(CLI::Range(1, optim::kMaxLookahead));
  cmd.add_option("--singularity-weight", f.singularity_weight,
                 "Singularity margin weight: keeps the arm's body-Jacobian singular values above "
                 "--singularity-margin where the path allows (0 = off; 1000 keeps the UR5e's wrist >= 0.13 rad "
                 "from its singularity on the paper paths, at the price of more jerk and iterations)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--singularity-margin", f.singularity_margin,
                 "Singular value (rad; linear rows divided by the arm's length) below which the singularity "
                 "term acts")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--start-u", f.start_u, "Start state: one value per variable (default all zero, base at origin)");
  cmd.add_option("--steady-start", f.steady_start, "Start (s) of the steady-state window of the metrics")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--steps-per-message", f.steps_per_message,
                 "Solved steps that may share one response message (throughput)")
      ->capture_default_str()
      ->check(CLI::Range(1u, 256u));
  cmd.add_flag("-q,--quiet", f.quiet, "No progress output");
}

Result<PlanSetup> planner_setup(const PlanFlags& f, const model::RobotModel& m, double first_step) {
  PlanSetup s;
  auto& o = s.options;
  o.dt = std::isnan(f.dt) ? first_step : f.dt;
  const int n = m.num_variables();
  if (!f.lambda_e.empty()) {
    auto v = parse_weights(f.lambda_e, "--lambda-e", 6, "rx,ry,rz,x,y,z");
    if (!v) return std::move(v).error();
    o.lambda_e = *v;
  }
  auto per_variable = [&](const std::string& text, std::string_view flag, Eigen::VectorXd& out) -> Status {
    if (text.empty()) return Status::Ok();
    auto v = parse_weights(text, flag, n, fmt::format("one per variable of {}", m.name));
    if (!v) return std::move(v).error();
    out = *v;
    return Status::Ok();
  };
  if (Status st = per_variable(f.lambda_v, "--lambda-v", o.lambda_v); !st) return st.error();
  if (Status st = per_variable(f.lambda_p, "--lambda-p", o.lambda_p); !st) return st.error();
  if (Status st = per_variable(f.posture, "--posture", o.posture); !st) return st.error();
  o.lambda_j = f.lambda_j;
  auto em = optim::parse_error_model(f.error_model);
  if (!em) return std::move(em).error();
  o.error_model = *em;
  auto alg = optim::parse_algorithm(f.algorithm);
  if (!alg) return std::move(alg).error();
  o.algorithm = *alg;
  o.tolerance = f.tolerance;
  o.max_iterations = f.max_iterations;
  o.lookahead = f.lookahead;
  o.singularity_weight = f.singularity_weight;
  o.singularity_margin = f.singularity_margin;
  if (!f.start_u.empty()) {
    auto start = parse_start_state(f.start_u, m);
    if (!start) return std::move(start).error();
    s.start = std::move(start).value();
  }
  // The defaults the server would fill (posture from the model or the start), checked here so
  // that a bad flag is named as the flag.
  const optim::State start = s.start.value_or(optim::zero_state(m));
  auto resolved = optim::resolve(o, m, &start);
  if (!resolved) return cli_field_error(within(std::move(resolved).error(), "options"));
  s.options = *resolved;
  return s;
}

Result<optim::State> parse_start_state(std::string_view text, const model::RobotModel& m) {
  auto u = parse_list(text, "--start-u", m.num_variables(), fmt::format("(one per variable of {})", m.name));
  if (!u) return std::move(u).error();
  optim::State start = optim::zero_state(m);
  start.u = Eigen::Map<const Eigen::VectorXd>(u->data(), m.num_variables());
  return start;
}

std::string trajectory_csv(const model::RobotModel& m, const std::vector<optim::StepResult>& steps) {
  std::ostringstream out;
  io::write_trajectory_header(out, m);
  for (const auto& s : steps) io::write_trajectory_row(out, s, m);
  return out.str();
}

}  // namespace slithers::cli
