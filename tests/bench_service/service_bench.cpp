// Service throughput and latency over loopback, with the in-process planner as the baseline in
// the same run.
//
//  - InProcess:         StepPlanner::step in a loop (no gRPC): the baseline steps/s.
//  - Plan/streams:N:    N concurrent Plan streams of a path the robot follows all along: the
//                       paper's vertical helix without its climb (b = 0: a 2.5 m circle at
//                       0.5 m; the climbing helix leaves the arm's reach after ~70 s, so most of
//                       a 200 s run would be best-effort solves). Server in this
//                       process on 127.0.0.1:0, client through the generated stub, one channel per
//                       stream. steps_per_s counts every step received by the clients; the
//                       per-step latency is the gap between consecutive steps as the client sees
//                       them (p50, p99 over all streams); first_step_us is request -> first step.
//                       vs_inprocess = steps_per_s / InProcess steps_per_s.
//  - Track:             closed loop, one goal per round trip: p50/p99 of request -> answer.
//  - PlanUnreachable:   one stream of the climbing 200 s vertical helix, which leaves the
//                       arm's reach after ~70 s: the cost of best-effort steps, kept apart.
#include <benchmark/benchmark.h>
#include <grpcpp/grpcpp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "slithers/convert/convert.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers/server/server.hpp"
#include "slithers/v1/planner.grpc.pb.h"

namespace {

namespace v1 = ::slithers::v1;
using Clock = std::chrono::steady_clock;
using namespace slithers;

constexpr double kDuration = 200.0;  // 2000 steps per stream per iteration
constexpr double kDt = 0.1;
double g_inprocess_steps_per_s = 0.0;

server::Server& the_server() {
  static std::unique_ptr<server::Server> s = [] {
    spdlog::set_level(spdlog::level::warn);
    server::ServerConfig c;
    c.listen = "127.0.0.1:0";
    c.log_level = "warn";
    c.replica_id = "bench";
    auto r = server::Server::start(c);
    if (!r) {
      std::fprintf(stderr, "server: %s\n", r.error().message.c_str());
      std::abort();
    }
    return std::move(r).value();
  }();
  return *s;
}

std::shared_ptr<grpc::Channel> new_channel() {
  grpc::ChannelArguments args;
  args.SetInt("grpc.use_local_subchannel_pool", 1);  // a separate connection per channel
  return grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(the_server().port()),
                                   grpc::InsecureChannelCredentials(), args);
}

double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

/// The followable path (see the file comment): the vertical helix with b = 0.
constexpr double kReachableClimb = 0.0;

path::Path bench_path() {
  path::GeneratorParams p;
  p.duration = kDuration;
  p.dt = kDt;
  p.b = kReachableClimb;
  return *path::generate("vertical_helix", p);
}

v1::PlanRequest plan_request(bool reachable, std::uint32_t batch) {
  v1::PlanRequest req;
  req.set_robot_name("husky_ur5e");
  auto* g = req.mutable_path()->mutable_generator();
  g->set_name("vertical_helix");
  g->set_duration(kDuration);
  g->set_dt(kDt);
  if (reachable) g->set_b(kReachableClimb);
  req.set_max_steps_per_message(batch);
  return req;
}

void InProcess(benchmark::State& state) {
  auto m = *model::make_shared_model(*model::builtin_model("husky_ur5e"));
  const auto path = bench_path();
  std::vector<double> step_us;
  std::size_t steps = 0;
  for (auto _ : state) {
    auto planner = optim::StepPlanner::create(m, optim::PlannerOptions{}, optim::zero_state(*m));
    for (std::size_t i = 0; i < path.size(); ++i) {
      const auto t0 = Clock::now();
      auto r = planner->step(path[i].pose, path[i].t, i == 0 ? kDt : path[i].t - path[i - 1].t);
      benchmark::DoNotOptimize(r);
      step_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    }
    steps += path.size();
  }
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.counters["p50_us"] = percentile(step_us, 0.5);
  state.counters["p99_us"] = percentile(step_us, 0.99);
}

/// Runs one Plan stream to the end; appends inter-arrival gaps (us) and returns steps received.
std::size_t one_stream(v1::PlannerService::Stub& stub, const v1::PlanRequest& req, std::vector<double>& gaps,
                       double& first_us) {
  grpc::ClientContext ctx;
  const auto t0 = Clock::now();
  auto reader = stub.Plan(&ctx, req);
  v1::PlanResponse resp;
  std::size_t steps = 0;
  auto last = t0;
  bool first = true;
  while (reader->Read(&resp)) {
    const auto now = Clock::now();
    const std::size_t n = resp.has_step() ? 1 : resp.has_batch() ? static_cast<std::size_t>(resp.batch().steps_size()) : 0;
    if (n == 0) continue;
    if (first) {
      first_us = std::chrono::duration<double, std::micro>(now - t0).count();
      first = false;
    } else {
      const double gap = std::chrono::duration<double, std::micro>(now - last).count() / static_cast<double>(n);
      for (std::size_t k = 0; k < n; ++k) gaps.push_back(gap);
    }
    last = now;
    steps += n;
  }
  const auto s = reader->Finish();
  if (!s.ok()) std::fprintf(stderr, "plan failed: %s\n", s.error_message().c_str());
  return steps;
}

void Plan(benchmark::State& state) {
  const int streams = static_cast<int>(state.range(0));
  const auto batch = static_cast<std::uint32_t>(state.range(1));
  std::vector<std::shared_ptr<grpc::Channel>> channels;
  std::vector<std::unique_ptr<v1::PlannerService::Stub>> stubs;
  for (int i = 0; i < streams; ++i) {
    channels.push_back(new_channel());
    stubs.push_back(v1::PlannerService::NewStub(channels.back()));
  }
  const v1::PlanRequest req = plan_request(state.range(2) == 0, batch);
  std::vector<double> gaps, firsts;
  std::size_t total = 0;
  for (auto _ : state) {
    std::vector<std::thread> threads;
    std::vector<std::vector<double>> g(static_cast<std::size_t>(streams));
    std::vector<double> f(static_cast<std::size_t>(streams));
    std::atomic<std::size_t> steps{0};
    for (int i = 0; i < streams; ++i) {
      threads.emplace_back([&, i] {
        const auto k = static_cast<std::size_t>(i);
        steps += one_stream(*stubs[k], req, g[k], f[k]);
      });
    }
    for (auto& t : threads) t.join();
    total += steps;
    for (auto& v : g) gaps.insert(gaps.end(), v.begin(), v.end());
    firsts.insert(firsts.end(), f.begin(), f.end());
  }
  const auto rate = benchmark::Counter(static_cast<double>(total), benchmark::Counter::kIsRate);
  state.counters["steps_per_s"] = rate;
  state.counters["p50_us"] = percentile(gaps, 0.5);
  state.counters["p99_us"] = percentile(gaps, 0.99);
  state.counters["first_step_us"] = percentile(firsts, 0.5);
  state.SetItemsProcessed(static_cast<std::int64_t>(total));
}

void Track(benchmark::State& state) {
  auto channel = new_channel();
  auto stub = v1::PlannerService::NewStub(channel);
  const auto path = bench_path();
  std::vector<double> rtt;
  std::size_t total = 0;
  for (auto _ : state) {
    grpc::ClientContext ctx;
    auto stream = stub->Track(&ctx);
    v1::TrackRequest start;
    start.mutable_start()->set_robot_name("husky_ur5e");
    stream->Write(start);
    v1::TrackRequest req;
    v1::TrackResponse resp;
    for (const auto& tp : path) {
      req.mutable_goal()->set_t(tp.t);
      convert::to_proto(tp.pose, req.mutable_goal()->mutable_goal());
      const auto t0 = Clock::now();
      if (!stream->Write(req) || !stream->Read(&resp)) break;
      rtt.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
      ++total;
    }
    stream->WritesDone();
    (void)stream->Finish();
  }
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(total), benchmark::Counter::kIsRate);
  state.counters["p50_us"] = percentile(rtt, 0.5);
  state.counters["p99_us"] = percentile(rtt, 0.99);
}

BENCHMARK(InProcess)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(Plan)
    ->ArgNames({"streams", "batch", "unreachable"})
    ->Args({1, 1, 0})
    ->Args({16, 1, 0})
    ->Args({1, 16, 0})
    ->Args({16, 16, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
// The climbing helix, apart: most of its steps are best-effort (out of reach).
BENCHMARK(Plan)
    ->Name("PlanUnreachable")
    ->ArgNames({"streams", "batch", "unreachable"})
    ->Args({1, 16, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(Track)->Unit(benchmark::kMillisecond)->UseRealTime();

/// Prints the ratio of every service run to the in-process baseline after the run.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      const auto it = r.counters.find("steps_per_s");
      if (it == r.counters.end()) continue;
      const double rate = it->second.value;
      if (r.benchmark_name().rfind("InProcess", 0) == 0) {
        g_inprocess_steps_per_s = rate;
      } else if (g_inprocess_steps_per_s > 0.0) {
        Run copy = r;
        copy.counters["vs_inprocess"] = rate / g_inprocess_steps_per_s;
        ConsoleReporter::ReportRuns({copy});
        continue;
      }
      ConsoleReporter::ReportRuns({r});
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  (void)the_server();
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
