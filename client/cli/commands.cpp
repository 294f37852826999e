#include "commands.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <utility>

#include "cli_common.hpp"
#include "json_syntax.hpp"
#include "plan_output.hpp"
#include "progress.hpp"
#include "slithers/client/client.hpp"
#include "slithers/convert/convert.hpp"
#include "slithers/core/io/trajectory_csv.hpp"
#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/model/urdf.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers/report/report.hpp"

namespace slithers::cli {
namespace {

namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Set by SIGINT/SIGTERM during plan and plan-batch: the streams are cancelled (the server stops
/// solving) and the command exits 130.
volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void on_interrupt(int) { g_interrupted = 1; }
constexpr int kExitInterrupted = 130;

void catch_interrupts() {
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
}
bool interrupted() { return g_interrupted != 0; }

// ----- shared state of a run -----

struct Context {
  GlobalFlags global;
  /// Connects (no network traffic yet); prints the error and sets `rc` on failure.
  std::optional<client::Client> connect(int& rc) const {
    auto opts = client_options(global);
    if (!opts) {
      std::cerr << "slithers: error: " << opts.error().message << "\n";
      rc = kExitUsage;
      return std::nullopt;
    }
    // Local security files: a missing or unreadable one is a bad file (exit 6) naming the flag.
    for (const auto& [flag, file] : {std::pair{"--tls-ca", &global.tls_ca}, std::pair{"--tls-cert", &global.tls_cert},
                                     std::pair{"--tls-key", &global.tls_key}}) {
      if (file->empty()) continue;
      if (auto text = read_text_file(*file); !text) {
        rc = report_file_error(Error{text.error().code, std::string(flag) + ": " + text.error().message});
        return std::nullopt;
      }
    }
    auto token = resolve_token(global);
    if (!token) {
      rc = report_file_error(token.error());
      return std::nullopt;
    }
    opts->token = std::move(token).value();
    auto c = client::Client::connect(*opts);
    if (!c) {
      std::cerr << "slithers: error: " << c.error().message << "\n";
      rc = c.error().message.rfind("tls_", 0) == 0 || c.error().message.rfind("token", 0) == 0 ? kExitBadFile
                                                                                                : kExitUsage;
      return std::nullopt;
    }
    return std::move(c).value();
  }
};

/// Model file (Protobuf JSON of slithers.v1.RobotModel) -> validated core model.
Result<model::RobotModel> read_model_file(const std::string& file) {
  auto text = read_text_file(file);
  if (!text) return std::move(text).error();
  auto msg = convert::model_from_json(*text, file);
  if (!msg) {
    // Protobuf's parser says what but not where: point at the line of a syntax error.
    if (const auto syntax = json_syntax_error(*text))
      return invalid_argument(fmt::format("{}:{}:{}: invalid JSON: {}", file, syntax->line, syntax->column,
                                          syntax->message));
    return std::move(msg).error();
  }
  auto m = convert::model_from_proto(*msg, file);
  if (!m) return std::move(m).error();
  return **m;
}

std::string model_json(const model::RobotModel& m) { return convert::model_to_json(convert::to_proto(m)); }

/// The robot model for a command that needs it locally: from --model FILE, else from the server.
Result<model::RobotModel> fetch_model(const client::Client& c, const std::string& robot) {
  auto entry = c.get_robot(robot);
  if (!entry) return std::move(entry).error();
  return std::move(entry)->model;
}

int robot_error(std::string_view what, const Error& e, const std::string& robot, const std::string& server) {
  if (e.code == Code::kNotFound) {
    std::cerr << "slithers: error: " << what << ": unknown robot '" << robot << "' on " << server
              << " (NOT_FOUND: " << e.message << ")\n  hint: `slithers robots` lists the hosted robots\n";
    return kExitNotFound;
  }
  return report_error(what, e, server);
}

std::string interval_text(const model::Interval& iv) {
  if (!iv.bounded()) return "unbounded";
  auto b = [](double v) { return std::isfinite(v) ? fmt::format("{:g}", v) : std::string(v < 0 ? "-inf" : "inf"); };
  return fmt::format("[{}, {}]", b(iv.lower), b(iv.upper));
}

// ----- robots -----

int cmd_robots(const Context& ctx) {
  int rc = 0;
  auto c = ctx.connect(rc);
  if (!c) return rc;
  auto list = c->list_robots();
  if (!list) return report_error("robots", list.error(), ctx.global.server);
  std::cout << fmt::format("{:<24} {:<20} {:>9} {:>6} {:>7}  {}\n", "NAME", "BASE", "VARIABLES", "JOINTS",
                           "BUILTIN", "DESCRIPTION");
  for (const auto& r : *list)
    std::cout << fmt::format("{:<24} {:<20} {:>9} {:>6} {:>7}  {}\n", r.name, model::to_string(r.base_kind),
                             r.num_variables, r.num_joints, r.builtin ? "yes" : "no", r.description);
  return kExitOk;
}

int cmd_robot_show(const Context& ctx, const std::string& name, bool json) {
  int rc = 0;
  auto c = ctx.connect(rc);
  if (!c) return rc;
  auto entry = c->get_robot(name);
  if (!entry) return robot_error("robot show", entry.error(), name, ctx.global.server);
  const auto& m = entry->model;
  if (json) {
    std::cout << model_json(m);
    if (!model_json(m).ends_with('\n')) std::cout << "\n";
    return kExitOk;
  }
  std::cout << fmt::format("name:        {}{}\n", m.name, entry->builtin ? " (built-in)" : "");
  std::cout << fmt::format("description: {}\n", m.description);
  std::cout << fmt::format("base kind:   {}\n", model::to_string(m.base_kind));
  std::cout << fmt::format("variables:   {} ({} base, {} joints)\n", m.num_variables(), m.num_base(), m.num_joints());
  std::cout << fmt::format("  {:<16} {:<10} {:<26} {:<26} {}\n", "name", "kind", "position", "velocity", "max acc");
  for (int i = 0; i < m.num_variables(); ++i) {
    const auto& v = m.variables[static_cast<std::size_t>(i)];
    std::string kind = "base";
    if (i >= m.num_base()) kind = std::string(model::to_string(m.joints[static_cast<std::size_t>(i - m.num_base())].type));
    std::cout << fmt::format("  {:<16} {:<10} {:<26} {:<26} {}\n", v.name, kind, interval_text(v.position),
                             interval_text(v.velocity),
                             std::isfinite(v.max_acceleration) ? fmt::format("{:g}", v.max_acceleration) : "none");
  }
  bool joint_limits_missing = false;
  for (int i = m.num_base(); i < m.num_variables(); ++i)
    joint_limits_missing = joint_limits_missing || !m.variables[static_cast<std::size_t>(i)].velocity.bounded();
  if (joint_limits_missing) {
    std::cout << "  note: some joints have no velocity limit: a plan may move them faster than the real arm can"
              << (entry->builtin && !m.name.ends_with("_limits")
                      ? fmt::format(" (the paper's bounds only; '{}_limits' has the manufacturers' limits)", m.name)
                      : std::string())
              << "\n";
  }
  std::cout << "joint screw axes (base frame, [omega; v]):\n";
  for (int j = 0; j < m.num_joints(); ++j) {
    const auto& s = m.joints[static_cast<std::size_t>(j)].screw;
    std::cout << fmt::format("  {:<16} [{:.6g}, {:.6g}, {:.6g}; {:.6g}, {:.6g}, {:.6g}]\n",
                             m.variables[static_cast<std::size_t>(m.num_base() + j)].name, s[0], s[1], s[2], s[3],
                             s[4], s[5]);
  }
  const auto q = m.home.quaternion();
  const auto& t = m.home.translation();
  std::cout << fmt::format("home pose M: position [{:.6g}, {:.6g}, {:.6g}] m, quaternion (w, x, y, z) "
                           "[{:.6g}, {:.6g}, {:.6g}, {:.6g}]\n",
                           t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z());
  return kExitOk;
}

int cmd_robot_put(const Context& ctx, const std::string& file) {
  auto m = read_model_file(file);
  if (!m) return report_file_error(m.error());
  int rc = 0;
  auto c = ctx.connect(rc);
  if (!c) return rc;
  auto r = c->put_robot(*m);
  if (!r) return report_error(fmt::format("robot put {}", file), r.error(), ctx.global.server);
  std::cout << fmt::format("{} robot '{}' ({} variables, {} joints)\n", r->created ? "created" : "replaced",
                           r->model.name, r->model.num_variables(), r->model.num_joints());
  return kExitOk;
}

int cmd_robot_delete(const Context& ctx, const std::string& name) {
  int rc = 0;
  auto c = ctx.connect(rc);
  if (!c) return rc;
  if (Status s = c->delete_robot(name); !s) return robot_error("robot delete", s.error(), name, ctx.global.server);
  std::cout << fmt::format("deleted robot '{}'\n", name);
  return kExitOk;
}

struct ImportFlags {
  std::string file, name, base_link, tip_link, base_kind = "fixed", base_limits, base_max_accel, description,
      output;
};

int cmd_robot_import(const Context& ctx, const ImportFlags& f) {
  model::UrdfImportOptions opts;
  opts.name = f.name;
  opts.base_link = f.base_link;
  opts.tip_link = f.tip_link;
  auto kind = model::parse_base_kind(f.base_kind);
  if (!kind) {
    std::cerr << "slithers: error: --base-kind: " << kind.error().message << "\n";
    return kExitUsage;
  }
  opts.base_kind = *kind;
  const int nb = model::base_variable_count(opts.base_kind);
  if (!f.base_limits.empty()) {
    auto iv = parse_intervals(f.base_limits, "--base-limits");
    if (!iv) {
      std::cerr << "slithers: error: " << iv.error().message << "\n";
      return kExitUsage;
    }
    if (static_cast<int>(iv->size()) != nb) {
      std::cerr << fmt::format("slithers: error: --base-limits: expected {} intervals for a {} base, got {}\n", nb,
                               model::to_string(opts.base_kind), iv->size());
      return kExitUsage;
    }
    opts.base_velocity = std::move(iv).value();
  }
  if (!f.base_max_accel.empty()) {
    auto a = parse_list(f.base_max_accel, "--base-max-accel");
    if (!a) {
      std::cerr << "slithers: error: " << a.error().message << "\n";
      return kExitUsage;
    }
    if (static_cast<int>(a->size()) != nb) {
      std::cerr << fmt::format("slithers: error: --base-max-accel: expected {} values for a {} base, got {}\n", nb,
                               model::to_string(opts.base_kind), a->size());
      return kExitUsage;
    }
    opts.base_max_acceleration = std::move(a).value();
  }
  auto text = read_text_file(f.file);
  if (!text) return report_file_error(text.error());

  if (!f.output.empty()) {
    // Local conversion with the core importer: no server involved.
    auto m = model::load_urdf(*text, opts);
    if (!m) {
      std::cerr << "slithers: error: " << f.file << ": " << m.error().message << "\n";
      return kExitBadFile;
    }
    if (!f.description.empty()) m->description = f.description;
    if (Status s = model::validate(*m); !s) {
      std::cerr << "slithers: error: " << f.file << ": imported model is invalid: " << s.error().message << "\n";
      return kExitBadFile;
    }
    if (Status s = write_text_file(f.output, model_json(*m)); !s) {
      std::cerr << "slithers: error: " << s.error().message << "\n";
      return kExitFailure;
    }
    std::cout << fmt::format("wrote model '{}' ({} base, {} variables, {} joints) to {}\n", m->name,
                             model::to_string(m->base_kind), m->num_variables(), m->num_joints(), f.output);
    return kExitOk;
  }
  int rc = 0;
  auto c = ctx.connect(rc);
  if (!c) return rc;
  auto r = c->put_robot_urdf(*text, opts, f.description);
  if (!r) return report_error(fmt::format("robot import {}", f.file), r.error(), ctx.global.server);
  std::cout << fmt::format("{} robot '{}' from {} ({} base, {} variables, {} joints)\n",
                           r->created ? "created" : "replaced", r->model.name, f.file,
                           model::to_string(r->model.base_kind), r->model.num_variables(), r->model.num_joints());
  return kExitOk;
}

// ----- planning flags -----

struct PlanFlags {
  std::string robot;
  std::string path_name;
  std::string path_file;
  double duration = 20.0;
  double a = kNaN, b = kNaN;
  double dt = kNaN;  ///< unset: a generated path's default sampling, a path file's own spacing
  std::string lambda_e, lambda_v, lambda_p, posture, start_u;
  // Defaults are the core planner's own (so that the CLI plans what the library plans).
  double lambda_j = optim::PlannerOptions{}.lambda_j;
  std::string error_model{optim::to_string(optim::PlannerOptions{}.error_model)};
  std::string algorithm{optim::to_string(optim::PlannerOptions{}.algorithm)};
  double tolerance = optim::PlannerOptions{}.tolerance;
  int max_iterations = optim::PlannerOptions{}.max_iterations;
  double steady_start = 2.0;
  unsigned steps_per_message = 16;
  bool quiet = false;
};

void add_planner_flags(CLI::App* cmd, PlanFlags& f) {
  cmd->add_option("--robot", f.robot, "Hosted robot to plan for (see `slithers robots`)")->required();
  cmd->add_option("--dt", f.dt,
                  "Step duration (s): the sampling of a generated path (default 0.1), or the first step of a path "
                  "file (default: the file's own spacing t1 - t0; later steps always follow the file's times)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--lambda-e", f.lambda_e, "Pose-error weights: 1 or 6 values [rx,ry,rz,x,y,z] (default 25)");
  cmd->add_option("--lambda-v", f.lambda_v, "Motion weights: 1 value or one per variable (default: core's)");
  cmd->add_option("--lambda-p", f.lambda_p, "Posture weights: 1 value or one per variable (default: core's)");
  cmd->add_option("--posture", f.posture,
                  "Posture: 1 value or one per variable (default: the model's home posture, else the start "
                  "state's joint positions with the base at rest)");
  cmd->add_option("--lambda-j", f.lambda_j, "Jerk weight")->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--error-model", f.error_model, "Pose-error model")
      ->capture_default_str()
      ->check(CLI::IsMember({"geodesic", "paper"}));
  cmd->add_option("--algorithm", f.algorithm, "Step solver")
      ->capture_default_str()
      ->check(CLI::IsMember({"newton", "slsqp", "lbfgs", "mma", "ccsaq"}));
  cmd->add_option("--tolerance", f.tolerance, "Pose error (rad, m) at which a step has converged")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-iterations", f.max_iterations, "Iteration cap per step")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--start-u", f.start_u, "Start state: one value per variable (default all zero, base at origin)");
  cmd->add_option("--steady-start", f.steady_start, "Start (s) of the steady-state window of the metrics")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--steps-per-message", f.steps_per_message,
                  "Solved steps that may share one response message (throughput)")
      ->capture_default_str()
      ->check(CLI::Range(1u, 256u));
  cmd->add_flag("-q,--quiet", f.quiet, "No progress output");
}

/// Planner options and start state from the flags, checked against the model.
struct PlanSetup {
  optim::PlannerOptions options;
  std::optional<optim::State> start;
};

/// `first_step`: the first step's duration when --dt is not given.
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
  if (!f.start_u.empty()) {
    auto u = parse_list(f.start_u, "--start-u");
    if (!u) return std::move(u).error();
    if (static_cast<int>(u->size()) != n)
      return invalid_argument(fmt::format("--start-u: expected {} values (one per variable of {}), got {}", n, m.name,
                                          u->size()));
    optim::State st;
    st.u = Eigen::Map<const Eigen::VectorXd>(u->data(), n);
    s.start = st;
  }
  // The defaults the server would fill (posture from the model or the start), checked here so
  // that a bad flag is named as the flag.
  const optim::State start = s.start.value_or(optim::zero_state(m));
  auto resolved = optim::resolve(o, m, &start);
  if (!resolved) return cli_field_error(within(std::move(resolved).error(), "options"));
  s.options = *resolved;
  return s;
}

std::string status_counts(const std::map<std::string, std::size_t>& counts) {
  std::string out;
  for (const auto& [k, v] : counts) out += fmt::format("{}{} {}", out.empty() ? "" : ", ", v, k);
  return out;
}

std::string trajectory_csv(const model::RobotModel& m, const std::vector<optim::StepResult>& steps) {
  std::ostringstream out;
  io::write_trajectory_header(out, m);
  for (const auto& s : steps) io::write_trajectory_row(out, s, m);
  return out.str();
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

// ----- plan -----

struct PlanCmdFlags {
  PlanFlags plan;
  std::string csv, report;
};

int cmd_plan(const Context& ctx, const PlanCmdFlags& pf) {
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
    auto p = path::read_csv_file(f.path_file);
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
  if (!setup) {
    std::cerr << "slithers: error: " << setup.error().message << "\n";
    return kExitUsage;
  }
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
  hooks.on_step = [&progress, &statuses, &reasons](const optim::StepResult& s, const client::Attempt& a) {
    progress.step(s, a.replica);
    ++statuses[std::string(optim::to_string(s.status))];
    reasons.add(s);
    return !interrupted();
  };
  hooks.on_retry = [&progress, &statuses, &reasons](const client::Attempt& next, const Error& why) {
    statuses.clear();
    reasons.clear();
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

// ----- plan-batch -----

struct BatchFlags {
  PlanFlags plan;
  std::string path_dir, out_dir, summary;
  int parallel = 4;
  int path_retries = 2;
  bool fail_on_unconverged = false;
};

struct BatchItem {
  fs::path file;
  path::Path poses;
  int tries = 0;
  bool ok = false;
  std::string replica;
  int attempts = 0;  ///< client-level attempts of the successful try
  std::size_t steps = 0;
  std::size_t steady_unconverged = 0;  ///< steps of the steady window that did not converge
  double position_rmse = kNaN, rotation_rmse = kNaN;
  std::string message;
};

bool batch_retryable(Code code) {
  return code == Code::kUnavailable || code == Code::kResourceExhausted || code == Code::kDeadlineExceeded ||
         code == Code::kInternal || code == Code::kCancelled;
}

int cmd_plan_batch(const Context& ctx, const BatchFlags& bf) {
  const PlanFlags& f = bf.plan;
  std::error_code ec;
  if (!fs::is_directory(bf.path_dir, ec)) {
    std::cerr << "slithers: error: --path-dir " << bf.path_dir << ": not a directory\n";
    return kExitBadFile;
  }
  std::vector<BatchItem> items;
  for (const auto& entry : fs::directory_iterator(bf.path_dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".csv") {
      BatchItem item;
      item.file = entry.path();
      items.push_back(std::move(item));
    }
  }
  if (ec) {
    std::cerr << "slithers: error: --path-dir " << bf.path_dir << ": " << ec.message() << "\n";
    return kExitBadFile;
  }
  std::sort(items.begin(), items.end(), [](const BatchItem& x, const BatchItem& y) { return x.file < y.file; });
  if (items.empty()) {
    std::cerr << "slithers: error: --path-dir " << bf.path_dir << ": no *.csv path files\n";
    return kExitBadFile;
  }
  fs::create_directories(bf.out_dir, ec);
  if (!fs::is_directory(bf.out_dir, ec)) {
    std::cerr << "slithers: error: --out-dir " << bf.out_dir << ": cannot create the directory\n";
    return kExitFailure;
  }
  if (fs::equivalent(bf.out_dir, bf.path_dir, ec)) {
    std::cerr << "slithers: error: --out-dir must differ from --path-dir (outputs would overwrite the paths)\n";
    return kExitUsage;
  }

  int rc = 0;
  auto c = ctx.connect(rc);
  if (!c) return rc;
  auto m = fetch_model(*c, f.robot);
  if (!m) return robot_error("plan-batch", m.error(), f.robot, ctx.global.server);
  auto setup = planner_setup(f, *m, path::kDefaultStepDuration);
  if (!setup) {
    std::cerr << "slithers: error: " << setup.error().message << "\n";
    return kExitUsage;
  }

  BatchProgress progress(std::cout, items.size(), stdout_is_tty(), f.quiet);
  std::deque<std::size_t> queue;
  // Local validation first: an invalid file fails at once (with its line), it is not retried.
  for (std::size_t i = 0; i < items.size(); ++i) {
    auto p = path::read_csv_file(items[i].file.string());
    if (!p) {
      items[i].message = p.error().message;
      progress.finished(false, fmt::format("FAILED {}: {}", items[i].file.filename().string(), p.error().message));
      continue;
    }
    items[i].poses = std::move(p).value();
    queue.push_back(i);
  }

  std::mutex mu;
  std::condition_variable cv;
  std::size_t in_flight = 0;
  const client::Client& cl = *c;
  auto worker = [&]() {
    for (;;) {
      std::size_t idx = 0;
      {
        std::unique_lock lock(mu);
        cv.wait(lock, [&] { return !queue.empty() || in_flight == 0; });
        if (queue.empty() || interrupted()) return;
        idx = queue.front();
        queue.pop_front();
        ++in_flight;
      }
      BatchItem& item = items[idx];
      ++item.tries;
      progress.started();
      client::PlanRequest req;
      req.robot = f.robot;
      req.poses = item.poses;
      req.options = setup->options;
      // Each file's first step lasts its own spacing unless --dt says otherwise.
      if (std::isnan(f.dt)) req.options.dt = path::first_step_duration(item.poses);
      req.start = setup->start;
      req.steady_start = f.steady_start;
      req.max_steps_per_message = f.steps_per_message;
      req.request_id = item.file.filename().string();
      client::PlanHooks hooks;
      hooks.on_step = [](const optim::StepResult&, const client::Attempt&) { return !interrupted(); };
      auto r = cl.plan(req, hooks);
      const std::string name = item.file.filename().string();
      bool requeue = false;
      if (r && r->cancelled) {
        item.message = "interrupted";
        progress.finished(false, fmt::format("FAILED {}: interrupted", name));
      } else if (r) {
        const fs::path out = fs::path(bf.out_dir) / (item.file.stem().string() + ".csv");
        if (Status s = write_text_file(out.string(), trajectory_csv(*m, r->steps)); !s) {
          item.message = s.error().message;
          progress.finished(false, fmt::format("FAILED {}: {}", name, item.message));
        } else {
          item.ok = true;
          item.replica = r->attempt.replica;
          item.attempts = r->attempt.number;
          item.steps = r->steps_solved;
          item.steady_unconverged = r->metrics.steady_unconverged_steps;
          item.position_rmse = r->metrics.whole.position_rmse;
          item.rotation_rmse = r->metrics.whole.rotation_rmse;
          item.message = item.steady_unconverged == 0
                             ? std::string()
                             : fmt::format("{} steps not converged in the steady state (t >= {:g} s)",
                                           item.steady_unconverged, f.steady_start);
          progress.finished(true, fmt::format("{} {} -> {}  {} steps  pos RMSE {:.3e} m  rot RMSE {:.3e} rad  "
                                              "replica {}{}{}",
                                              item.steady_unconverged == 0 ? "ok    " : "UNCONV", name, out.string(),
                                              item.steps, item.position_rmse, item.rotation_rmse,
                                              item.replica.empty() ? "?" : item.replica,
                                              item.attempts > 1 ? fmt::format(" (attempt {})", item.attempts) : "",
                                              item.message.empty() ? "" : "  " + item.message));
        }
      } else {
        const Error& e = r.error();
        item.message = fmt::format("{}: {}", code_name(e.code), e.message);
        if (batch_retryable(e.code) && item.tries <= bf.path_retries) {
          requeue = true;
          progress.retrying(fmt::format("retry  {}: {} (try {} of {})", name, item.message, item.tries + 1,
                                        bf.path_retries + 1));
        } else {
          progress.finished(false, fmt::format("FAILED {}: {}", name, item.message));
        }
      }
      {
        std::lock_guard lock(mu);
        --in_flight;
        if (requeue) queue.push_back(idx);
      }
      cv.notify_all();
    }
  };
  catch_interrupts();
  const int n_threads = std::clamp(bf.parallel, 1, 256);
  std::vector<std::thread> threads;
  for (int i = 0; i < n_threads; ++i) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  progress.finish();

  std::size_t ok = 0, unconverged = 0;
  std::map<std::string, std::size_t> per_replica;
  for (auto& it : items)
    if (!it.ok && it.message.empty()) it.message = "not planned (interrupted)";
  for (const auto& it : items) {
    if (it.ok) {
      ++ok;
      if (it.steady_unconverged > 0) ++unconverged;
      ++per_replica[it.replica.empty() ? "?" : it.replica];
    }
  }
  std::cout << fmt::format("plan-batch: {} of {} paths planned, {} failed; {} of the planned with steps not "
                           "converged in the steady state\n",
                           ok, items.size(), items.size() - ok, unconverged);
  if (!per_replica.empty()) {
    std::cout << "  by replica:";
    for (const auto& [rep, n] : per_replica) std::cout << fmt::format(" {}={}", rep, n);
    std::cout << "\n";
  }
  for (const auto& it : items) {
    if (!it.ok) std::cout << fmt::format("  FAILED {} after {} tries: {}\n", it.file.string(), it.tries, it.message);
    if (it.ok && it.steady_unconverged > 0) std::cout << fmt::format("  UNCONV {}: {}\n", it.file.string(), it.message);
  }

  if (!bf.summary.empty()) {
    std::ostringstream s;
    s << "file,status,replica,attempts,tries,steps,position_rmse_m,rotation_rmse_rad,message,steady_unconverged\n";
    for (const auto& it : items) {
      std::string msg = it.message;
      std::replace(msg.begin(), msg.end(), '"', '\'');
      std::replace(msg.begin(), msg.end(), '\n', ' ');
      const char* status = !it.ok ? "failed" : (it.steady_unconverged > 0 ? "unconverged" : "ok");
      s << fmt::format("{},{},{},{},{},{},{:.17g},{:.17g},\"{}\",{}\n", it.file.filename().string(), status,
                       it.replica, it.attempts, it.tries, it.steps, it.position_rmse, it.rotation_rmse, msg,
                       it.steady_unconverged);
    }
    if (Status st = write_text_file(bf.summary, s.str()); !st) {
      std::cerr << "slithers: error: --summary: " << st.error().message << "\n";
      return kExitFailure;
    }
  }
  if (interrupted()) {
    std::cerr << "slithers: interrupted; paths not planned are listed as failed\n";
    return kExitInterrupted;
  }
  if (ok != items.size()) return kExitFailure;
  if (bf.fail_on_unconverged && unconverged > 0) return kExitUnconverged;
  return kExitOk;
}

// ----- report -----

struct ReportFlags {
  std::string csv, robot, model_file, output, path_label;
  std::string start_u;  ///< the plan's start state (as `plan --start-u`), for the first step's bounds
  double dt = kNaN;
  double steady_start = 2.0;
};

int cmd_report(const Context& ctx, const ReportFlags& rf) {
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
  std::ifstream in(rf.csv);
  if (!in) {
    std::cerr << "slithers: error: " << rf.csv << ": cannot open the trajectory file\n";
    return kExitBadFile;
  }
  auto steps = io::read_trajectory(in, m, rf.csv);
  if (!steps) return report_file_error(steps.error());
  if (steps->empty()) {
    std::cerr << "slithers: error: " << rf.csv << ": no steps\n";
    return kExitBadFile;
  }
  optim::State start = optim::zero_state(m);
  if (!rf.start_u.empty()) {
    auto u = parse_list(rf.start_u, "--start-u");
    if (!u) {
      std::cerr << "slithers: error: " << u.error().message << "\n";
      return kExitUsage;
    }
    if (static_cast<int>(u->size()) != m.num_variables()) {
      std::cerr << fmt::format("slithers: error: --start-u: expected {} values (one per variable of {}), got {}\n",
                               m.num_variables(), m.name, u->size());
      return kExitUsage;
    }
    start.u = Eigen::Map<const Eigen::VectorXd>(u->data(), m.num_variables());
  }
  const auto metrics = metrics::compute(m, *steps, start, rf.steady_start);
  report::ReportSettings settings;
  settings.robot = m.name;
  settings.path = rf.path_label.empty() ? fs::path(rf.csv).filename().string() : rf.path_label;
  settings.source = rf.csv;
  settings.dt = rf.dt;
  if (Status s = report::write_html_file(rf.output, m, *steps, metrics, settings); !s) {
    std::cerr << "slithers: error: -o " << rf.output << ": " << s.error().message << "\n";
    return s.error().code == Code::kInvalidArgument ? kExitBadFile : kExitFailure;
  }
  std::cout << fmt::format("HTML report of {} steps: {}\n", steps->size(), rf.output);
  return kExitOk;
}

// ----- health -----

int cmd_health(const Context& ctx, const std::string& service) {
  int rc = 0;
  auto c = ctx.connect(rc);
  if (!c) return rc;
  auto h = c->health(service);
  if (!h) return report_error("health", h.error(), ctx.global.server);
  std::cout << fmt::format("{}{}{}\n", client::to_string(h->status),
                           service.empty() ? "" : fmt::format(" (service {})", service),
                           h->replica.empty() ? "" : fmt::format(" replica {}", h->replica));
  return h->status == client::ServingStatus::kServing ? kExitOk : kExitFailure;
}

}  // namespace

int run(int argc, char** argv) {
  CLI::App app{"slithers: command-line client of the SLITHERS planning service (unified-state planning for "
               "mobile manipulators)",
               "slithers"};
  app.require_subcommand(1);
  app.fallthrough();
  app.footer(exit_code_help());
  app.set_version_flag("--version", "slithers 0.1.0");

  Context ctx;
  auto& g = ctx.global;
  app.add_option("--server", g.server,
                 "gRPC target of the server: host:port, dns:///host:port or ipv4:addr:port,addr:port,...")
      ->capture_default_str()
      ->envname("SLITHERS_SERVER");
  app.add_option("--lb-policy", g.lb_policy, "gRPC load-balancing policy across the target's addresses")
      ->check(CLI::IsMember({"pick_first", "round_robin"}))
      ->envname("SLITHERS_LB_POLICY");
  app.add_option("--timeout", g.timeout_s, "Deadline of each unary call (s); 0 = none")->capture_default_str();
  app.add_option("--plan-timeout", g.plan_timeout_s, "Deadline of each plan attempt (s); 0 = none")
      ->capture_default_str();
  app.add_option("--max-message-mb", g.max_message_mb, "Largest gRPC message sent or received (MiB)")
      ->capture_default_str();
  app.add_option("--retries", g.retries, "Retries of a call or plan that failed with UNAVAILABLE")
      ->capture_default_str();
  // Security: TLS and the bearer token (never a flag with the token itself: it would show in `ps`).
  app.add_flag("--tls", g.tls, "Use TLS, verifying the server against the system's CA roots");
  app.add_option("--tls-ca", g.tls_ca, "PEM CA bundle to verify the server's certificate against (turns TLS on)")
      ->envname("SLITHERS_TLS_CA");
  app.add_option("--tls-cert", g.tls_cert, "PEM client certificate chain for mutual TLS (with --tls-key)")
      ->envname("SLITHERS_TLS_CLIENT_CERT");
  app.add_option("--tls-key", g.tls_key, "PEM private key of --tls-cert")->envname("SLITHERS_TLS_CLIENT_KEY");
  app.add_option("--tls-server-name", g.tls_server_name,
                 "Name to check in the server's certificate instead of the host of --server (e.g. for IP targets)")
      ->envname("SLITHERS_TLS_SERVER_NAME");
  app.add_option("--token-file", g.token_file,
                 "File holding the bearer token (first non-comment line); default: env SLITHERS_TOKEN")
      ->envname("SLITHERS_TOKEN_FILE");
  if (const char* t = std::getenv("SLITHERS_TOKEN")) g.env_token = t;

  const std::string sub_footer =
      "Global options (before or after the subcommand): --server ADDR (default localhost:50051, env\n"
      "SLITHERS_SERVER), --lb-policy pick_first|round_robin, --timeout S, --plan-timeout S,\n"
      "--max-message-mb N, --retries N; security: --tls, --tls-ca FILE, --tls-cert FILE, --tls-key FILE,\n"
      "--tls-server-name NAME, --token-file FILE (or env SLITHERS_TOKEN). See `slithers --help`.\n\n" +
      exit_code_help();
  auto* robots = app.add_subcommand("robots", "List the robots hosted by the server");

  auto* robot = app.add_subcommand("robot", "Show, store, delete or import a robot model");
  robot->require_subcommand(1);
  std::string robot_name, model_file;
  bool show_json = false;
  auto* show = robot->add_subcommand("show", "Print a hosted robot model");
  show->add_option("NAME", robot_name, "Robot name")->required();
  show->add_flag("--json", show_json, "Print the model file format (Protobuf JSON), for `robot put`");
  auto* put = robot->add_subcommand("put", "Create or replace a hosted model from a model file (Protobuf JSON)");
  put->add_option("FILE", model_file, "Model file (.json)")->required();
  auto* del = robot->add_subcommand("delete", "Remove a hosted model");
  del->add_option("NAME", robot_name, "Robot name")->required();
  ImportFlags imp;
  auto* import = robot->add_subcommand(
      "import", "Import a URDF: upload it to the server, or with --output convert it locally to a model file");
  import->add_option("FILE", imp.file, "URDF file")->required();
  import->add_option("--name", imp.name, "Model name (default: the URDF robot's name)");
  import->add_option("--base-link", imp.base_link, "Frame of the mobile base, where the arm chain starts (default: root)");
  import->add_option("--tip-link", imp.tip_link, "End-effector link (default: end of the longest chain)");
  import->add_option("--base-kind", imp.base_kind, "Mobile base kind")
      ->capture_default_str()
      ->check(CLI::IsMember({"fixed", "differential_drive", "holonomic"}));
  import->add_option("--base-limits", imp.base_limits,
                     "Base velocity bounds LO:HI per base variable, (omega,v) or (omega,vx,vy); X means -X:X");
  import->add_option("--base-max-accel", imp.base_max_accel, "Base acceleration bounds, one per base variable");
  import->add_option("--description", imp.description, "Description stored with the model");
  import->add_option("--output,-o", imp.output, "Write the model file here (local conversion, no server)");

  PlanCmdFlags pf;
  auto* plan = app.add_subcommand("plan", "Stream a plan of a path and print the Table I metrics");
  add_planner_flags(plan, pf.plan);
  auto* path_opt = plan->add_option("--path", pf.plan.path_name, "One of the paper's paths")
                       ->check(CLI::IsMember({"vertical_helix", "sine", "horizontal_helix"}));
  auto* file_opt = plan->add_option("--path-file", pf.plan.path_file, "Path CSV: t,x,y,z,qw,qx,qy,qz with a header");
  path_opt->excludes(file_opt);
  plan->add_option("--duration", pf.plan.duration, "Length of a generated path (s)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  plan->add_option("--path-a", pf.plan.a, "Shape parameter a of a generated path (m; default: the paper's)");
  plan->add_option("--path-b", pf.plan.b, "Shape parameter b of a generated path (m; default: the paper's)");
  plan->add_option("--csv", pf.csv, "Write the trajectory CSV here");
  plan->add_option("--report", pf.report, "Write a self-contained HTML report here");

  BatchFlags bf;
  auto* batch = app.add_subcommand("plan-batch", "Plan every *.csv path of a directory, spread across replicas");
  add_planner_flags(batch, bf.plan);
  batch->add_option("--path-dir", bf.path_dir, "Directory of path CSV files")->required();
  batch->add_option("--out-dir", bf.out_dir, "Directory for the trajectory CSVs (one per path, same name)")->required();
  batch->add_option("--parallel", bf.parallel, "Plans in flight at once")->capture_default_str()->check(CLI::Range(1, 256));
  batch->add_option("--path-retries", bf.path_retries, "Extra tries of a path that failed with a retryable error")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  batch->add_option("--summary", bf.summary, "Write a CSV with one line per path (status, replica, tries, RMSE)");
  batch->add_flag("--fail-on-unconverged", bf.fail_on_unconverged,
                  "Exit with code 9 when a planned path has steps not converged in the steady state");

  ReportFlags rf;
  auto* rep = app.add_subcommand("report", "Write the HTML report of a trajectory CSV written earlier");
  rep->add_option("TRAJECTORY", rf.csv, "Trajectory CSV (as written by `plan --csv`)")->required();
  rep->add_option("--robot", rf.robot, "Robot whose model the CSV belongs to (fetched from the server)");
  rep->add_option("--model", rf.model_file, "Use this model file (Protobuf JSON) instead of the server");
  rep->add_option("-o,--output", rf.output, "HTML file to write")->required();
  rep->add_option("--path-name", rf.path_label, "Name of the path shown in the report");
  rep->add_option("--dt", rf.dt, "Step duration (s) shown in the settings");
  rep->add_option("--steady-start", rf.steady_start, "Start (s) of the steady-state window")->capture_default_str();
  rep->add_option("--start-u", rf.start_u,
                  "The plan's start state, as given to `plan --start-u` (default all zero): the history of the "
                  "first step's bound check");

  std::string service;
  auto* health = app.add_subcommand("health", "Check the server's health (exit 0 when SERVING)");
  health->add_option("--service", service, "Service name (default: the whole server)");

  // Every subcommand's --help names the global options and the exit codes.
  std::vector<CLI::App*> pending{&app};
  while (!pending.empty()) {
    CLI::App* a = pending.back();
    pending.pop_back();
    for (CLI::App* sub : a->get_subcommands([](CLI::App*) { return true; })) {
      sub->footer(sub_footer);
      pending.push_back(sub);
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }

  if (robots->parsed()) return cmd_robots(ctx);
  if (show->parsed()) return cmd_robot_show(ctx, robot_name, show_json);
  if (put->parsed()) return cmd_robot_put(ctx, model_file);
  if (del->parsed()) return cmd_robot_delete(ctx, robot_name);
  if (import->parsed()) return cmd_robot_import(ctx, imp);
  if (plan->parsed()) return cmd_plan(ctx, pf);
  if (batch->parsed()) return cmd_plan_batch(ctx, bf);
  if (rep->parsed()) return cmd_report(ctx, rf);
  if (health->parsed()) return cmd_health(ctx, service);
  std::cerr << app.help();
  return kExitUsage;
}

}  // namespace slithers::cli
