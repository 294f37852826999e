#pragma once
/// @file convert.hpp
/// Protobuf (slithers.v1) <-> core conversion, shared by the server and the client. Core never
/// sees Protobuf; this is the only place that knows both.
///
/// Direction proto -> core validates: every function takes the field path of the message it
/// converts (e.g. "path.poses.poses[3].pose") and returns INVALID_ARGUMENT naming the first bad
/// field with expected vs got, e.g.
///   "path.poses.poses[3].pose.orientation: quaternion norm 0.5, expected 1".
/// Direction core -> proto never fails.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "slithers/core/lie/se3.hpp"
#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/model/urdf.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers/core/result.hpp"
#include "slithers/v1/planner.pb.h"

namespace slithers::convert {

namespace v1 = ::slithers::v1;

/// Tolerance on |q| - 1 for quaternions read from messages (renormalised within it).
inline constexpr double kQuaternionNormTolerance = 1e-6;
/// Longest model name.
inline constexpr std::size_t kMaxModelNameLength = 64;

// ----- names -----

/// 1..64 characters of [A-Za-z0-9_.-], not "." or ".." (so a name is always a safe file name).
Status validate_model_name(std::string_view name, std::string_view field = "name");

// ----- enums -----

v1::BaseKind to_proto(model::BaseKind kind);
/// UNSPECIFIED is an error unless `unspecified_default` is given.
Result<model::BaseKind> base_kind_from_proto(v1::BaseKind kind, std::string_view field,
                                             std::optional<model::BaseKind> unspecified_default = {});
v1::JointType to_proto(model::JointType type);
Result<model::JointType> joint_type_from_proto(v1::JointType type, std::string_view field);
v1::ErrorModel to_proto(optim::ErrorModel m);
v1::Algorithm to_proto(optim::Algorithm a);
v1::StepStatus to_proto(optim::StepStatus s);
v1::LimitKind to_proto(optim::LimitKind k);
Result<optim::LimitKind> limit_kind_from_proto(v1::LimitKind k, std::string_view field);
Result<optim::StepStatus> step_status_from_proto(v1::StepStatus s, std::string_view field);

// ----- geometry -----

void to_proto(const lie::SE3& pose, v1::Pose* out);
v1::Pose to_proto(const lie::SE3& pose);
/// Requires both position and orientation; finite values; |q| within 1e-6 of 1.
Result<lie::SE3> pose_from_proto(const v1::Pose& pose, std::string_view field);
v1::Interval to_proto(const model::Interval& interval);
/// Unset bounds are +-inf; NaN and lower > upper are errors.
Result<model::Interval> interval_from_proto(const v1::Interval& interval, std::string_view field);

// ----- models -----

v1::RobotModel to_proto(const model::RobotModel& model);
/// Converts and validates once (model::make_shared_model; errors placed inside `field`),
/// including the name rules of validate_model_name: the shared, validated model a planner runs on.
Result<std::shared_ptr<const model::RobotModel>> model_from_proto(const v1::RobotModel& model,
                                                                  std::string_view field = "model");
/// URDF import options (without the text), validated against the base kind.
Result<model::UrdfImportOptions> urdf_options_from_proto(const v1::UrdfImport& urdf,
                                                         std::string_view field = "urdf");
v1::RobotInfo robot_info(const model::RobotModel& model, bool builtin);

/// Protobuf JSON of a model (the model-repository file format): indented, field names as in the
/// .proto (snake_case; the parser accepts lowerCamelCase too).
std::string model_to_json(const v1::RobotModel& model);
/// Parses Protobuf JSON (unknown fields are errors). `source` names the input in messages.
Result<v1::RobotModel> model_from_json(std::string_view json, std::string_view source = "<json>");

// ----- planning inputs -----

/// Every field of the proto set. The proto carries what a client may choose; the core's
/// headroom, headroom_weight and exact_penalty_subproblem are not in it (a server always uses
/// their defaults), so only options with those defaults round-trip through it.
v1::PlannerOptions to_proto(const optim::PlannerOptions& options);
/// Converts (checking the message's shape: value counts, enums) and resolves against the model
/// (optim::resolve, which checks the values; its errors placed inside `field`). `default_dt` is
/// used when options.dt is unset (see default_dt()); `start`, when given, is the start state the
/// default posture is taken from (PlannerOptions::posture).
Result<optim::ResolvedOptions> options_from_proto(const v1::PlannerOptions& options,
                                                 const model::RobotModel& model,
                                                 std::string_view field = "options",
                                                 double default_dt = path::kDefaultStepDuration,
                                                 const optim::State* start = nullptr);

v1::State to_proto(const optim::State& state);
/// Requires base_pose; u must have num_variables finite values (optim::validate). Values outside
/// the position/velocity bounds are accepted (a measured state is noisy): the planner plans
/// the next step back inside and reports it (StepResult::start_outside).
Result<optim::State> state_from_proto(const v1::State& state, const model::RobotModel& model,
                                      std::string_view field);

/// The dt a PathSpec implies when options.dt is unset: a generator's dt if set; an explicit
/// path's own spacing t[1] - t[0]; else path::kDefaultStepDuration (0.1 s).
double default_dt(const v1::PathSpec& path);

/// Builds the path: explicit poses (validated: non-empty, finite, unit quaternions, strictly
/// increasing t) or a generator (name and parameters validated; unset dt = `options_dt`).
/// More than `max_length` samples: RESOURCE_EXHAUSTED (checked before generating).
Result<path::Path> path_from_proto(const v1::PathSpec& path, double options_dt, std::size_t max_length,
                                   std::string_view field = "path");
void to_proto(const path::TimedPose& pose, v1::TimedPose* out);

// ----- results -----

void to_proto(const optim::StepResult& step, v1::StepResult* out);
v1::StepResult to_proto(const optim::StepResult& step);
/// For clients: back to the core type (u bit for bit; poses via the quaternion).
Result<optim::StepResult> step_from_proto(const v1::StepResult& step, std::string_view field = "step");

/// The Table I metrics; NaN aggregates are left unset. wall_time_s / replica_id are the caller's.
v1::Summary to_proto(const metrics::Metrics& metrics, std::size_t steps_solved);
/// For clients: unset aggregates become NaN.
metrics::Metrics metrics_from_proto(const v1::Summary& summary);

}  // namespace slithers::convert
