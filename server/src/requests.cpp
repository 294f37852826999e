#include "slithers/server/requests.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "slithers/convert/convert.hpp"
#include "slithers/core/model/urdf.hpp"

namespace slithers::server {
namespace {

/// The robot of a Plan/Track request: hosted by name or inline.
template <typename Request>
Result<std::shared_ptr<const model::RobotModel>> resolve_robot(const ModelRepository& repo, const Request& req,
                                                               std::string_view prefix, std::string* label) {
  const auto field = [&](std::string_view f) { return prefix.empty() ? std::string(f) : fmt::format("{}.{}", prefix, f); };
  switch (req.robot_case()) {
    case Request::kRobotName: {
      *label = req.robot_name();
      if (auto s = convert::validate_model_name(req.robot_name(), field("robot_name")); !s) return s.error();
      auto e = repo.get(req.robot_name());
      // The hosted names are never listed: a caller learns of other models only from
      // ListRobots, and the message stays short however many models there are.
      if (!e) return not_found_robot(req.robot_name(), field("robot_name"));
      return e->model;
    }
    case Request::kModel: {
      *label = fmt::format("{} (inline)", req.model().name());
      return convert::model_from_proto(req.model(), field("model"));
    }
    case Request::ROBOT_NOT_SET: break;
  }
  return invalid_argument(fmt::format("{}: required: set robot_name (a hosted model) or model (inline)",
                                      field("robot")));
}

/// The model a PutRobot request carries, validated once.
Result<std::shared_ptr<const model::RobotModel>> model_of(const v1::PutRobotRequest& req, std::string* label) {
  switch (req.source_case()) {
    case v1::PutRobotRequest::kModel:
      *label = req.model().name();
      return convert::model_from_proto(req.model(), "model");
    case v1::PutRobotRequest::kUrdf: {
      const auto& u = req.urdf();
      *label = u.name().empty() ? "(urdf)" : u.name();
      auto opts = convert::urdf_options_from_proto(u, "urdf");
      if (!opts) return std::move(opts).error();
      auto m = model::load_urdf(u.text(), *opts);  // text only: the server reads no files
      if (!m) {
        // An error about an import option is placed inside urdf; one about the text already
        // starts with "urdf".
        Error e = std::move(m).error();
        return e.field.empty() ? e : within(std::move(e), "urdf");
      }
      if (!u.description().empty()) m->description = u.description();
      if (auto s = convert::validate_model_name(m->name, "urdf.name"); !s) {
        return Error{Code::kInvalidArgument,
                     s.error().message + " (the URDF robot's name is not a valid model name: set urdf.name)"};
      }
      *label = m->name + " (urdf)";
      // load_urdf validated it (model::validate); the description and the name checked above
      // do not change that.
      return std::shared_ptr<const model::RobotModel>(std::make_shared<model::RobotModel>(std::move(m).value()));
    }
    case v1::PutRobotRequest::SOURCE_NOT_SET: break;
  }
  return invalid_argument("source: required: set model or urdf");
}

}  // namespace

Status validate_request_id(const std::string& id, std::string_view field) {
  if (id.size() > 128) return invalid_argument(fmt::format("{}: at most 128 characters, got {}", field, id.size()));
  for (const char c : id) {
    if (c < 0x20 || c > 0x7e) return invalid_argument(fmt::format("{}: only printable ASCII characters", field));
  }
  return Status::Ok();
}

Result<PlanJob> prepare_plan(const ModelRepository& repo, std::size_t max_path_length, const v1::PlanRequest& req) {
  PlanJob job;
  if (auto s = validate_request_id(req.request_id(), "request_id"); !s) return s.error();
  job.request_id = req.request_id();
  auto m = resolve_robot(repo, req, "", &job.robot);
  if (!m) return std::move(m).error();
  job.model = std::move(m).value();
  if (!req.has_path()) return invalid_argument("path: required: set poses (explicit timed poses) or generator");
  if (req.has_start()) {
    auto st = convert::state_from_proto(req.start(), *job.model, "start");
    if (!st) return std::move(st).error();
    job.start = std::move(st).value();
  } else {
    job.start = optim::zero_state(*job.model);
  }
  auto opts = convert::options_from_proto(req.options(), *job.model, "options", convert::default_dt(req.path()),
                                          &job.start);
  if (!opts) return std::move(opts).error();
  job.options = std::move(opts).value();
  auto path = convert::path_from_proto(req.path(), job.options.dt, max_path_length, "path");
  if (!path) return std::move(path).error();
  job.path = std::move(path).value();
  if (req.has_steady_start()) {
    if (!std::isfinite(req.steady_start()) || req.steady_start() < 0.0) {
      return invalid_argument(fmt::format("steady_start: must be finite and >= 0 (s), got {}", req.steady_start()));
    }
    job.steady_start = req.steady_start();
  }
  // Capped, as the proto says: a larger batch is a throughput hint, not an error.
  job.batch = std::clamp<std::uint32_t>(req.max_steps_per_message(), 1, kMaxStepsPerMessage);
  return job;
}

Result<TrackSetup> prepare_track(const ModelRepository& repo, const v1::TrackStart& start) {
  TrackSetup setup;
  if (auto s = validate_request_id(start.request_id(), "start.request_id"); !s) return s.error();
  setup.request_id = start.request_id();
  auto m = resolve_robot(repo, start, "start", &setup.robot);
  if (!m) return std::move(m).error();
  setup.model = std::move(m).value();
  setup.start = optim::zero_state(*setup.model);
  if (start.has_start()) {
    auto parsed = convert::state_from_proto(start.start(), *setup.model, "start.start");
    if (!parsed) return std::move(parsed).error();
    setup.start = std::move(parsed).value();
  }
  auto opts = convert::options_from_proto(start.options(), *setup.model, "start.options",
                                          path::kDefaultStepDuration, &setup.start);
  if (!opts) return std::move(opts).error();
  setup.options = std::move(opts).value();
  return setup;
}

Result<TrackStep> prepare_track_goal(const v1::TrackGoal& goal, std::size_t index, double last_t, double first_dt,
                                     const model::RobotModel& model) {
  TrackStep step;
  step.field = fmt::format("goal[{}]", index);
  const std::string& field = step.field;
  if (!std::isfinite(goal.t())) return invalid_argument(fmt::format("{}.t: must be finite, got {}", field, goal.t()));
  if (index > 0 && !(goal.t() > last_t)) {
    return invalid_argument(
        fmt::format("{}.t: times must strictly increase, got {} after {}", field, goal.t(), last_t));
  }
  if (!goal.has_goal()) return invalid_argument(fmt::format("{}.goal: required (world_T_goal)", field));
  auto pose = convert::pose_from_proto(goal.goal(), field + ".goal");
  if (!pose) return std::move(pose).error();
  step.goal = *pose;
  step.t = goal.t();
  step.dt = index == 0 ? first_dt : goal.t() - last_t;
  if (goal.has_dt()) {
    if (!(goal.dt() > 0.0 && goal.dt() <= path::kMaxStepDuration)) {
      return invalid_argument(
          fmt::format("{}.dt: must be in (0, {}] s, got {}", field, path::kMaxStepDuration, goal.dt()));
    }
    step.dt = goal.dt();
  } else if (!(step.dt <= path::kMaxStepDuration)) {
    return invalid_argument(fmt::format("{}.t: {} s after the previous goal (t = {}): a step lasts at most {} s "
                                        "(or set {}.dt)",
                                        field, step.dt, last_t, path::kMaxStepDuration, field));
  }
  if (goal.has_measured()) {
    auto measured = convert::state_from_proto(goal.measured(), model, field + ".measured");
    if (!measured) return std::move(measured).error();
    step.measured = std::move(measured).value();
  }
  if (goal.preview_size() > kMaxTrackPreview) {
    return invalid_argument(fmt::format("{}.preview: at most {} goals, got {}", field, kMaxTrackPreview,
                                        goal.preview_size()));
  }
  step.preview.reserve(static_cast<std::size_t>(goal.preview_size()));
  double before = step.t;
  for (int i = 0; i < goal.preview_size(); ++i) {
    const auto& p = goal.preview(i);
    const std::string f = fmt::format("{}.preview[{}]", field, i);
    if (!std::isfinite(p.t())) return invalid_argument(fmt::format("{}.t: must be finite, got {}", f, p.t()));
    if (!(p.t() > before)) {
      return invalid_argument(fmt::format("{}.t: must be after {} ({}), got {}", f,
                                          i == 0 ? field + ".t" : fmt::format("{}.preview[{}].t", field, i - 1),
                                          before, p.t()));
    }
    if (!(p.t() - before <= path::kMaxStepDuration)) {
      return invalid_argument(fmt::format("{}.t: {} s after {} ({}): a step lasts at most {} s", f, p.t() - before,
                                          i == 0 ? field + ".t" : fmt::format("{}.preview[{}].t", field, i - 1),
                                          before, path::kMaxStepDuration));
    }
    if (!p.has_pose()) return invalid_argument(fmt::format("{}.pose: required (world_T_goal)", f));
    auto preview_pose = convert::pose_from_proto(p.pose(), f + ".pose");
    if (!preview_pose) return std::move(preview_pose).error();
    step.preview.push_back({p.t(), *preview_pose});
    before = p.t();
  }
  return step;
}

Result<std::shared_ptr<const model::RobotModel>> model_from_put_request(const v1::PutRobotRequest& req,
                                                                         std::string* label) {
  return model_of(req, label);
}

}  // namespace slithers::server
