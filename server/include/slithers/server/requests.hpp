#pragma once
/// @file requests.hpp
/// Validation of the requests that come from outside: each turns a decoded request message into
/// what the service runs, or an Error whose message names the offending field. No I/O and no
/// gRPC calls: the service, the fuzz targets and the tests share these functions.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "slithers/core/lie/se3.hpp"
#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers/core/result.hpp"
#include "slithers/server/model_repository.hpp"
#include "slithers/v1/planner.pb.h"

namespace slithers::server {

/// PlanRequest.max_steps_per_message is capped at this (a larger value is served as this).
inline constexpr std::uint32_t kMaxStepsPerMessage = 256;

/// request_id: at most 128 printable ASCII characters (it is logged).
Status validate_request_id(const std::string& id, std::string_view field);

/// A validated Plan request.
struct PlanJob {
  std::shared_ptr<const model::RobotModel> model;
  optim::ResolvedOptions options;
  path::Path path;
  optim::State start;
  double steady_start = metrics::kDefaultSteadyStart;
  std::uint32_t batch = 1;
  std::string robot;  ///< label for logs: the hosted name or "<name> (inline)"
  std::string request_id;
};

/// PlanRequest -> PlanJob; the robot is looked up in `repo` or built from the inline model, the
/// path has at most `max_path_length` poses.
Result<PlanJob> prepare_plan(const ModelRepository& repo, std::size_t max_path_length, const v1::PlanRequest& req);

/// A validated TrackStart.
struct TrackSetup {
  std::shared_ptr<const model::RobotModel> model;
  optim::ResolvedOptions options;
  optim::State start;
  std::string robot;  ///< label for logs
  std::string request_id;
};

/// TrackStart -> TrackSetup (fields are named "start.<field>").
Result<TrackSetup> prepare_track(const ModelRepository& repo, const v1::TrackStart& start);

/// A validated TrackGoal: the step the session solves next.
struct TrackStep {
  std::string field;  ///< "goal[<index>]", the prefix of this goal's fields in messages
  lie::SE3 goal;      ///< world_T_goal
  double t = 0.0;     ///< s
  double dt = 0.0;    ///< the step's duration (s)
  std::optional<optim::State> measured;
  /// The goals known after this one (TrackGoal.preview): the horizon of a lookahead step.
  path::Path preview;
};

/// Most preview goals one TrackGoal may carry (optim::kMaxLookahead: more than a horizon uses).
inline constexpr int kMaxTrackPreview = optim::kMaxLookahead;

/// Goal number `index` (from 0) of a session on `model` -> TrackStep. t must be finite and, after
/// the first goal, greater than `last_t` (the previous goal's); goal is required; the step lasts
/// goal.dt when set (finite, > 0), else t - last_t, else (the first goal) `first_dt`; measured,
/// when set, is a state of `model`; preview has at most kMaxTrackPreview goals, each with a valid
/// pose and a finite time after the one before it (the first after t).
Result<TrackStep> prepare_track_goal(const v1::TrackGoal& goal, std::size_t index, double last_t, double first_dt,
                                     const model::RobotModel& model);

/// PutRobotRequest -> a validated, shareable model (from the Protobuf model or the URDF text).
/// `label` receives a name for logs even when validation fails.
Result<std::shared_ptr<const model::RobotModel>> model_from_put_request(const v1::PutRobotRequest& req,
                                                                         std::string* label);

}  // namespace slithers::server
