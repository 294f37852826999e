// slithers plan-batch: plan every *.csv path file of a directory with --parallel streams over one
// channel (so round_robin spreads them over the replicas), retry a path that failed with a
// retryable code, write one trajectory CSV per path and report every failure.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "plan_flags.hpp"
#include "progress.hpp"
#include "robot_models.hpp"
#include "slithers/core/io/path_csv.hpp"
#include "slithers/core/path/path.hpp"

namespace slithers::cli {
namespace {

namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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

int plan_batch(const Context& ctx, const BatchFlags& bf) {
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
  if (!setup) return usage_error(setup.error());

  BatchProgress progress(std::cout, items.size(), stdout_is_tty(), f.quiet);
  std::deque<std::size_t> queue;
  // Local validation first: an invalid file fails at once (with its line), it is not retried.
  for (std::size_t i = 0; i < items.size(); ++i) {
    auto p = io::read_path_file(items[i].file.string());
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
  std::cout << fmt::format("  lookahead {}{}\n", setup->options.lookahead,
                           setup->options.lookahead > 1 ? " (the horizon shrinks over each path's last steps)"
                                                        : " (greedy)");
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

}  // namespace

void add_plan_batch_command(CLI::App& app, Context& ctx) {
  auto bf = std::make_shared<BatchFlags>();
  auto* cmd = app.add_subcommand("plan-batch", "Plan every *.csv path of a directory, spread across replicas");
  add_planner_flags(*cmd, bf->plan);
  cmd->add_option("--path-dir", bf->path_dir, "Directory of path CSV files")->required();
  cmd->add_option("--out-dir", bf->out_dir, "Directory for the trajectory CSVs (one per path, same name)")->required();
  cmd->add_option("--parallel", bf->parallel, "Plans in flight at once")->capture_default_str()->check(CLI::Range(1, 256));
  cmd->add_option("--path-retries", bf->path_retries, "Extra tries of a path that failed with a retryable error")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  cmd->add_option("--summary", bf->summary, "Write a CSV with one line per path (status, replica, tries, RMSE)");
  cmd->add_flag("--fail-on-unconverged", bf->fail_on_unconverged,
                "Exit with code 9 when a planned path has steps not converged in the steady state");
  on_run(*cmd, ctx, [&ctx, bf] { return plan_batch(ctx, *bf); });
}

}  // namespace slithers::cli
