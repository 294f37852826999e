// kill -9 of slithers-server while several clients store models (PutRobot storms), then a restart
// on the same directory, several times over: every acknowledged model is there and identical to
// what was sent, no file is half-written, no temporary file survives the restart.
#include <google/protobuf/util/message_differencer.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "fault_support.hpp"
#include "slithers/convert/convert.hpp"
#include "slithers/v1/planner.grpc.pb.h"

namespace slithers::fault {
namespace {

namespace v1 = ::slithers::v1;
using google::protobuf::util::MessageDifferencer;

constexpr int kThreads = 4;
constexpr int kOwnNames = 3;     // names only one thread writes (sequential versions)
constexpr int kSharedNames = 2;  // names every thread writes
constexpr int kCycles = 4;
constexpr unsigned kSeed = 7031;

std::unique_ptr<v1::PlannerService::Stub> stub_for(const std::string& address) {
  return v1::PlannerService::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
}

/// What a name may hold on disk after the crash.
struct Expectation {
  std::optional<v1::RobotModel> acked;   // last acknowledged value (or the one verified earlier)
  std::vector<v1::RobotModel> unacked;   // sent after `acked`, not acknowledged (may have landed)
  bool shared = false;
};

/// Equal values field by field; an unset field equals its default (the JSON file format drops
/// -0.0 like any zero, so a screw component -0 comes back as an unset 0: the same number).
bool same(const v1::RobotModel& a, const v1::RobotModel& b, std::string* diff = nullptr) {
  MessageDifferencer d;
  d.set_message_field_comparison(MessageDifferencer::EQUIVALENT);
  if (diff != nullptr) d.ReportDifferencesToString(diff);
  return d.Compare(a, b);
}

std::string describe(const v1::RobotModel& m) {
  return m.description() + " (base_v upper " + std::to_string(m.variables(1).velocity().upper()) + ")";
}

TEST(ServerCrash, KillDuringPutRobotStormsLosesNoAcknowledgedModel) {
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  std::mt19937 rng{kSeed};
  ScratchDir scratch;
  const std::string dir = scratch.file("models");
  std::map<std::string, Expectation> expect;
  std::mutex mu;  // guards `expect` during a storm
  int version = 0;
  int total_acked = 0, total_unacked = 0, temp_files_seen = 0;

  for (int cycle = 0; cycle < kCycles; ++cycle) {
    SCOPED_TRACE("cycle " + std::to_string(cycle));
    auto server = Server::start(scratch.path(), {"--model-dir", dir});
    std::atomic<bool> killed{false};
    std::atomic<int> acked_this_cycle{0};
    std::atomic<int> errors_before_kill{0};
    std::string first_error;
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t) {
      threads.emplace_back([&, t] {
        auto stub = stub_for(server.address());
        for (int i = 0; !killed; ++i) {
          const bool shared = i % 3 == 2;
          const std::string name = shared ? "shared-" + std::to_string(i % kSharedNames)
                                          : "own-" + std::to_string(t) + "-" + std::to_string(i % kOwnNames);
          v1::RobotModel sent;
          {
            std::lock_guard lock(mu);
            sent = convert::to_proto(variant(name, ++version));
            auto& e = expect[name];
            e.shared = shared;
            e.unacked.push_back(sent);
          }
          grpc::ClientContext ctx;
          ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
          v1::PutRobotRequest req;
          *req.mutable_model() = sent;
          v1::PutRobotResponse resp;
          const auto status = stub->PutRobot(&ctx, req, &resp);
          if (!status.ok()) {
            if (!killed && errors_before_kill++ == 0) {
              std::lock_guard lock(mu);
              first_error = status.error_message();
            }
            if (killed) return;
            continue;
          }
          std::lock_guard lock(mu);
          auto& e = expect[name];
          if (!shared) {
            // Sequential within this thread: everything sent before is superseded.
            e.acked = sent;
            e.unacked.clear();
          } else {
            e.acked = sent;  // shared: any value sent in this cycle stays possible (see below)
          }
          ++acked_this_cycle;
        }
      });
    }
    // Let the storm run, then kill -9 at a seeded moment.
    std::this_thread::sleep_for(std::chrono::milliseconds(300 + rng() % 700));
    // (The flag first, so that no failure caused by the kill counts as one before it.)
    killed = true;
    ASSERT_EQ(server.stop(SIGKILL), 128 + SIGKILL);
    for (auto& th : threads) th.join();
    EXPECT_EQ(errors_before_kill.load(), 0) << "PutRobot failed before the kill: " << first_error;
    EXPECT_GT(acked_this_cycle.load(), 0) << "no PutRobot was acknowledged before the kill";
    total_acked += acked_this_cycle.load();
    for (const auto& f : list_dir(dir)) temp_files_seen += is_repository_temp_file(f) ? 1 : 0;

    // Restart on the same directory.
    auto again = Server::start(scratch.path(), {"--model-dir", dir});
    // No file is half-written: every .json parses into a valid model named after its file; no
    // temporary file is left.
    for (const auto& f : list_dir(dir)) {
      EXPECT_FALSE(is_repository_temp_file(f)) << "leftover temporary file after restart: " << f;
      if (f.size() < 5 || f.compare(f.size() - 5, 5, ".json") != 0) continue;
      std::ifstream in(dir + "/" + f);
      std::stringstream text;
      text << in.rdbuf();
      auto pm = convert::model_from_json(text.str(), f);
      ASSERT_TRUE(pm.ok()) << f << ": " << pm.error().message;
      auto m = convert::model_from_proto(*pm);
      ASSERT_TRUE(m.ok()) << f << ": " << m.error().message;
      EXPECT_EQ((*m)->name + ".json", f);
    }
    EXPECT_EQ(again.log().find("skipping"), std::string::npos) << again.log();

    auto stub = stub_for(again.address());
    for (auto& [name, e] : expect) {
      grpc::ClientContext ctx;
      ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
      v1::GetRobotRequest req;
      req.set_name(name);
      v1::GetRobotResponse resp;
      const auto status = stub->GetRobot(&ctx, req, &resp);
      if (!status.ok()) {
        ASSERT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND) << name << ": " << status.error_message();
        EXPECT_FALSE(e.acked.has_value()) << name << ": acknowledged as " << describe(*e.acked) << " but gone";
        total_unacked += static_cast<int>(e.unacked.size());
        e.unacked.clear();
        continue;
      }
      // Present: it is one of the values that may have landed, byte for byte.
      std::vector<v1::RobotModel> allowed = e.unacked;
      if (e.acked) allowed.push_back(*e.acked);
      const bool known = std::any_of(allowed.begin(), allowed.end(), [&](const v1::RobotModel& m) {
        return same(m, resp.model());
      });
      if (!known) {
        std::string diff;
        same(allowed.back(), resp.model(), &diff);
        ADD_FAILURE() << name << ": holds " << describe(resp.model()) << ", which was never sent; vs the last: " << diff;
      }
      if (!e.shared && e.acked && known && !same(*e.acked, resp.model())) {
        // Only the write in flight at the kill may have replaced the acknowledged one.
        EXPECT_TRUE(same(e.unacked.front(), resp.model()))
            << name << ": acknowledged " << describe(*e.acked) << ", holds " << describe(resp.model());
      }
      // What is there now is the baseline of the next cycle.
      e.acked = resp.model();
      e.unacked.clear();
    }
    EXPECT_EQ(again.stop(SIGTERM), 0) << again.log();
  }
  std::printf("%d cycles: %d PutRobot acknowledged, %d unacknowledged writes gone, %d temporary files left by "
              "kills (all removed at restart)\n",
              kCycles, total_acked, total_unacked, temp_files_seen);
}

}  // namespace
}  // namespace slithers::fault
