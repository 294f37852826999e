// The client across replicas (issue 4): three slithers-server processes on loopback, one target
// "ipv4:a,b,c" with gRPC's round_robin; 30 plans; one replica is killed (SIGKILL) in the middle
// of the batch. Every replica served some plans, and all 30 results arrive complete and equal to
// the core planner's in-process results.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "process.hpp"
#include "slithers/client/client.hpp"
#include "slithers/core/io/path_csv.hpp"
#include "slithers/core/io/trajectory_csv.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers_test.hpp"
#include "step_compare.hpp"

namespace slithers::testing {
namespace {

constexpr int kReplicas = 3;
constexpr int kPaths = 30;

struct PathCase {
  std::string generator;
  double duration = 0.0;
  path::Path poses;
};

/// 30 distinct paths: the paper's three generators at 10 lengths, sampled at dt = 0.01 s
/// (1,550..2,000 steps each: longer than the server queues ahead of a reader, so a replica
/// killed mid-stream leaves that stream without its summary).
std::vector<PathCase> make_paths() {
  const std::vector<std::string> names{"vertical_helix", "sine", "horizontal_helix"};
  std::vector<PathCase> out;
  for (int i = 0; i < kPaths; ++i) {
    PathCase c;
    c.generator = names[static_cast<std::size_t>(i % 3)];
    c.duration = 20.0 - 0.5 * (i / 3);
    auto p = path::generate(c.generator, path::GeneratorParams{c.duration, 0.01});
    EXPECT_TRUE(p.ok()) << p.error().message;
    c.poses = std::move(p).value();
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<optim::StepResult> core_plan(const path::Path& p, const optim::PlannerOptions& o) {
  auto m = model::make_shared_model(model::husky_ur5e());
  EXPECT_TRUE(m.ok());
  // The poses travel as quaternions: plan the path the servers received.
  auto steps = optim::plan_all(*m, through_proto(p), o, optim::zero_state(**m));
  EXPECT_TRUE(steps.ok()) << steps.error().message;
  return std::move(steps).value();
}

class ReplicaTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (int i = 0; i < kReplicas; ++i)
      servers_.push_back(ServerProcess::start("replica-" + std::to_string(i), logs_.path()));
    target_ = "ipv4:";
    for (int i = 0; i < kReplicas; ++i) target_ += (i ? "," : "") + servers_[static_cast<std::size_t>(i)].address();
  }
  TempDir logs_;
  std::vector<ServerProcess> servers_;
  std::string target_;
};

TEST_F(ReplicaTest, RoundRobinBatchSurvivesAKilledReplica) {
  const auto paths = make_paths();
  optim::PlannerOptions options;
  options.dt = 0.01;

  client::Options co;
  co.target = target_;
  co.lb_policy = "round_robin";
  co.retry.max_attempts = 5;
  co.retry.initial_backoff = std::chrono::milliseconds(50);
  auto c = client::Client::connect(co);
  ASSERT_TRUE(c.ok()) << c.error().message;

  struct Outcome {
    bool done = false;
    Result<client::PlanResult> result = Error{Code::kInternal, "not run"};
  };
  std::vector<Outcome> outcomes(kPaths);
  std::mutex mu;
  std::condition_variable cv;
  std::size_t completed = 0;
  std::map<std::string, std::size_t> completed_by_replica;
  std::atomic<int> next{0};
  // The kill: after a third of the batch has completed, the first step that arrives from a
  // replica that has already served a plan kills that replica (SIGKILL). Its streaming attempt is
  // then certainly cut before its summary.
  std::atomic<bool> kill_armed{false}, killed{false};
  std::string victim;

  auto worker = [&] {
    for (;;) {
      const int i = next.fetch_add(1);
      if (i >= kPaths) return;
      client::PlanRequest req;
      req.robot = "husky_ur5e";
      req.poses = paths[static_cast<std::size_t>(i)].poses;
      req.options = options;
      req.request_id = "replica-test-" + std::to_string(i);
      client::PlanHooks hooks;
      hooks.on_step = [&](const optim::StepResult& s, const client::Attempt& a) {
        if (s.step == 5 && kill_armed.load()) {
          std::lock_guard lock(mu);
          // The victim must have served a plan already (it cannot serve any after).
          if (!killed.load() && completed_by_replica.count(a.replica) != 0) {
            killed = true;
            victim = a.replica;
            for (auto& srv : servers_)
              if (srv.replica_id() == a.replica) srv.stop(SIGKILL);
          }
        }
        return true;
      };
      auto r = c->plan(req, hooks);
      std::lock_guard lock(mu);
      if (r) ++completed_by_replica[r->attempt.replica];
      outcomes[static_cast<std::size_t>(i)].result = std::move(r);
      outcomes[static_cast<std::size_t>(i)].done = true;
      ++completed;
      if (completed >= kPaths / 3) kill_armed = true;
      cv.notify_all();
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < 6; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();

  ASSERT_TRUE(killed.load()) << "the kill never happened";
  EXPECT_FALSE(victim.empty());
  // Every replica served some plans (the victim before it died).
  std::set<std::string> served;
  std::size_t retried = 0;
  for (int i = 0; i < kPaths; ++i) {
    const auto& o = outcomes[static_cast<std::size_t>(i)];
    ASSERT_TRUE(o.done);
    ASSERT_TRUE(o.result.ok()) << "path " << i << ": " << o.result.error().message;
    served.insert(o.result->attempt.replica);
    if (o.result->attempt.number > 1) {
      ++retried;
      for (const auto& e : o.result->failed_attempts) EXPECT_EQ(e.code, Code::kUnavailable) << e.message;
    }
  }
  EXPECT_EQ(served.size(), static_cast<std::size_t>(kReplicas));
  EXPECT_TRUE(served.count(victim) == 1u);
  EXPECT_GE(retried, 1u) << "the killed replica's stream should have been retried";
  // Complete and equal to the core planner in-process, path by path.
  for (int i = 0; i < kPaths; ++i) {
    SCOPED_TRACE("path " + std::to_string(i));
    const auto& r = *outcomes[static_cast<std::size_t>(i)].result;
    const auto want = core_plan(paths[static_cast<std::size_t>(i)].poses, options);
    EXPECT_EQ(r.steps_solved, want.size());
    EXPECT_TRUE(same_steps(r.steps, want));
  }
  std::cout << "[ replicas ] served:";
  for (const auto& [rep, n] : completed_by_replica) std::cout << " " << rep << "=" << n;
  std::cout << "; killed " << victim << "; " << retried << " plan(s) retried\n";
}

// The same through the CLI: plan-batch across the replicas writes one CSV per path and reports
// every replica in its summary.
TEST_F(ReplicaTest, PlanBatchSpreadsPathsAcrossReplicas) {
  TempDir work;
  const std::string in_dir = work.file("paths"), out_dir = work.file("out");
  std::filesystem::create_directories(in_dir);
  for (int i = 0; i < 9; ++i) {
    const std::vector<std::string> names{"vertical_helix", "sine", "horizontal_helix"};
    auto p = path::generate(names[static_cast<std::size_t>(i % 3)], {2.0 + 0.1 * i, 0.1});
    ASSERT_TRUE(p.ok());
    std::ofstream out(in_dir + "/path" + std::to_string(i) + ".csv");
    io::write_path(out, *p);
  }
  const std::string summary = work.file("summary.csv");
  const auto r = run_cli({"--server", target_, "--lb-policy", "round_robin", "plan-batch", "--robot", "husky_ur5e",
                          "--path-dir", in_dir, "--out-dir", out_dir, "--parallel", "3", "--summary", summary});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("9 of 9 paths planned, 0 failed"), std::string::npos) << r.out;
  std::ifstream in(summary);
  std::string line;
  std::set<std::string> replicas;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    ASSERT_GE(fields.size(), 3u) << line;
    EXPECT_EQ(fields[1], "ok") << line;
    replicas.insert(fields[2]);
  }
  EXPECT_EQ(replicas.size(), static_cast<std::size_t>(kReplicas)) << "round_robin should reach every replica";
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(std::filesystem::exists(out_dir + "/path" + std::to_string(i) + ".csv"));
}

}  // namespace
}  // namespace slithers::testing
