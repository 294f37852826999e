/// @file fuzz_requests.cpp
/// Fuzz target: the request validation on raw serialized request bytes (server/include/slithers/
/// server/requests.hpp), against a memory-only repository with the built-in models.
/// Byte 0 (mod 4) picks the kind, the rest is the message:
///   0  PlanRequest      -> prepare_plan (paths of at most kMaxPath poses); an accepted job must
///                          give a StepPlanner, which then runs at most 3 steps (iteration cap
///                          lowered to 50 so the work per input stays bounded): every step's u
///                          and poses finite.
///   1  TrackRequest     -> prepare_track on its start; an accepted one gets a planner and a step.
///   2  PutRobotRequest  -> model_from_put_request; an accepted model must survive what PutRobot
///                          and a restart do with it: to_proto, Protobuf serialization (the reply)
///                          and model_to_json -> model_from_json -> model_from_proto (validated
///                          and shared: the repository file), giving the same model.
///   3  a Track session  -> up to 4 TrackRequests, each [u16 little-endian length][bytes]: a
///                          start, then goals handled as the server's Track handler does
///                          (prepare_track_goal, the measured state), one step each.
/// Inputs that do not parse as the message are skipped (gRPC would reject them).

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "fuzz_target.hpp"
#include "model_compare.hpp"
#include "slithers/convert/convert.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/server/model_repository.hpp"
#include "slithers/server/requests.hpp"

namespace {

using namespace slithers;

constexpr std::size_t kMaxPath = 2000;
constexpr int kMaxStepIterations = 50;
constexpr std::size_t kMaxPlanSteps = 3;
constexpr int kMaxLookahead = 4;  // a longer horizon is the same code, only slower

const server::ModelRepository& repo() {
  static const server::ModelRepository* r = [] {
    spdlog::set_level(spdlog::level::off);
    return server::ModelRepository::open("").value().release();
  }();
  return *r;
}

void check_step(const optim::StepResult& r, const model::RobotModel& model) {
  SLITHERS_FUZZ_CHECK(r.u.size() == model.num_variables(), "step u has the wrong size");
  SLITHERS_FUZZ_CHECK(r.u.allFinite(), "step u not finite (status " + std::string(optim::to_string(r.status)) + ")");
  SLITHERS_FUZZ_CHECK(r.world_T_base.matrix().allFinite(), "step base pose not finite");
  SLITHERS_FUZZ_CHECK(r.world_T_ee.matrix().allFinite(), "step end-effector pose not finite");
  v1::StepResult out;
  convert::to_proto(r, &out);  // what the server sends
}

optim::PlannerOptions bounded(optim::PlannerOptions o) {
  o.max_iterations = std::min(o.max_iterations, kMaxStepIterations);
  o.lookahead = std::min(o.lookahead, kMaxLookahead);
  return o;
}

void plan(const std::uint8_t* data, std::size_t size) {
  v1::PlanRequest req;
  if (!req.ParseFromArray(data, static_cast<int>(size))) return;
  auto job = server::prepare_plan(repo(), kMaxPath, req);
  if (!job) {
    SLITHERS_FUZZ_CHECK(!job.error().message.empty(), "an error without a message");
    return;
  }
  SLITHERS_FUZZ_CHECK(!job->path.empty() && job->path.size() <= kMaxPath, "path length outside [1, max]");
  auto planner = optim::StepPlanner::create(job->model, bounded(job->options), job->start);
  SLITHERS_FUZZ_CHECK(planner.ok(), "prepare_plan accepted a job that StepPlanner::create rejects: " +
                                        planner.error().message);
  // The server's loop (optim::run, as plan_call.cpp drives it), cut short.
  std::size_t steps = 0;
  optim::run(*planner, job->path, [&](const optim::StepResult& r) {
    check_step(r, *job->model);
    return ++steps < kMaxPlanSteps;
  });
}

std::optional<optim::StepPlanner> track_start(const v1::TrackStart& start) {
  auto setup = server::prepare_track(repo(), start);
  if (!setup) {
    SLITHERS_FUZZ_CHECK(!setup.error().message.empty(), "an error without a message");
    return std::nullopt;
  }
  auto planner = optim::StepPlanner::create(setup->model, bounded(setup->options), setup->start);
  SLITHERS_FUZZ_CHECK(planner.ok(), "prepare_track accepted a start that StepPlanner::create rejects: " +
                                        planner.error().message);
  return std::move(planner).value();
}

void track(const std::uint8_t* data, std::size_t size) {
  v1::TrackRequest req;
  if (!req.ParseFromArray(data, static_cast<int>(size)) || !req.has_start()) return;
  auto planner = track_start(req.start());
  if (!planner) return;
  const lie::SE3 goal(lie::Mat3::Identity(), lie::Vec3(1.0, 0.0, 0.5));
  check_step(planner->step(goal, 0.0), planner->model());
}

/// The goal handling of the server's Track handler (track_call.cpp: prepare_track_goal, then
/// the measured state and the step); false = the session ends with an error.
bool track_goal(optim::StepPlanner& planner, const v1::TrackGoal& goal, int index, double* last_t) {
  auto next = server::prepare_track_goal(goal, static_cast<std::size_t>(index), *last_t, planner.options().dt,
                                         planner.model());
  if (!next) {
    SLITHERS_FUZZ_CHECK(!next.error().message.empty(), "an error without a message");
    return false;
  }
  if (next->measured) {
    if (auto s = planner.set_measured_state(*next->measured); !s) return false;
  }
  double before = next->t;
  for (const auto& p : next->preview) {
    SLITHERS_FUZZ_CHECK(std::isfinite(p.t) && p.t > before, "prepare_track_goal accepted a preview out of order");
    before = p.t;
  }
  check_step(planner.step(next->goal, next->t, next->dt, next->preview), planner.model());
  *last_t = next->t;
  return true;
}

void track_session(const std::uint8_t* data, std::size_t size) {
  std::optional<optim::StepPlanner> planner;
  double last_t = 0.0;
  for (int message = 0; message < 4 && size >= 2; ++message) {
    const std::size_t len = std::min<std::size_t>(static_cast<std::size_t>(data[0]) | (static_cast<std::size_t>(data[1]) << 8), size - 2);
    v1::TrackRequest req;
    const bool parsed = req.ParseFromArray(data + 2, static_cast<int>(len));
    data += 2 + len;
    size -= 2 + len;
    if (!parsed) return;
    if (message == 0) {
      if (!req.has_start()) return;
      planner = track_start(req.start());
      if (!planner) return;
    } else if (!req.has_goal() || !track_goal(*planner, req.goal(), message - 1, &last_t)) {
      return;
    }
  }
}

void put_robot(const std::uint8_t* data, std::size_t size) {
  v1::PutRobotRequest req;
  if (!req.ParseFromArray(data, static_cast<int>(size))) return;
  std::string label;
  auto m = server::model_from_put_request(req, &label);
  if (!m) {
    SLITHERS_FUZZ_CHECK(!m.error().message.empty(), "an error without a message");
    return;
  }
  const v1::RobotModel stored = convert::to_proto(**m);
  // The reply carries the stored model: the client must be able to parse it.
  v1::RobotModel replied;
  SLITHERS_FUZZ_CHECK(replied.ParseFromString(stored.SerializeAsString()), "the stored model does not serialize");
  // The repository file, read back at the next start.
  const std::string json = convert::model_to_json(stored);
  auto parsed = convert::model_from_json(json, "stored.json");
  SLITHERS_FUZZ_CHECK(parsed.ok(), "the stored model's JSON does not parse: " + parsed.error().message);
  auto shared = convert::model_from_proto(*parsed, "model");  // validated and shared, as at reload
  SLITHERS_FUZZ_CHECK(shared.ok(), "the stored model is rejected at reload: " + shared.error().message);
  const std::string diff = fuzz::model_difference(**m, **shared);
  SLITHERS_FUZZ_CHECK(diff.empty(), "storing and reloading changed the model's " + diff + ":\n" + json);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size - 1 > static_cast<std::size_t>(std::numeric_limits<int>::max())) return 0;
  (void)repo();
  switch (data[0] % 4) {
    case 0: plan(data + 1, size - 1); break;
    case 1: track(data + 1, size - 1); break;
    case 2: put_robot(data + 1, size - 1); break;
    default: track_session(data + 1, size - 1); break;
  }
  return 0;
}
