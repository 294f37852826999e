#include "slithers/convert/convert.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "fields.hpp"

namespace slithers::convert {

using detail::join;
using detail::invalid;
using detail::vec3_from_proto;
using detail::vec3_to_proto;

// ----- names -----

Status validate_model_name(std::string_view name, std::string_view field) {
  if (name.empty()) return invalid(field, "must not be empty");
  if (name.size() > kMaxModelNameLength) {
    return invalid(field, fmt::format("at most {} characters, got {}", kMaxModelNameLength, name.size()));
  }
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.';
    if (!ok) {
      const auto code = static_cast<unsigned>(static_cast<unsigned char>(c));
      return invalid(field, code >= 0x20 && code < 0x7f
                                ? fmt::format("character '{}' not allowed (use [A-Za-z0-9_.-])", c)
                                : fmt::format("character 0x{:02x} not allowed (use [A-Za-z0-9_.-])", code));
    }
  }
  if (name == "." || name == "..") return invalid(field, fmt::format("'{}' is not a model name", name));
  return Status::Ok();
}

// ----- enums -----

v1::BaseKind to_proto(model::BaseKind kind) {
  switch (kind) {
    case model::BaseKind::kFixed: return v1::BASE_KIND_FIXED;
    case model::BaseKind::kDifferentialDrive: return v1::BASE_KIND_DIFFERENTIAL_DRIVE;
    case model::BaseKind::kHolonomic: return v1::BASE_KIND_HOLONOMIC;
  }
  return v1::BASE_KIND_UNSPECIFIED;
}

Result<model::BaseKind> base_kind_from_proto(v1::BaseKind kind, std::string_view field,
                                             std::optional<model::BaseKind> unspecified_default) {
  switch (kind) {
    case v1::BASE_KIND_FIXED: return model::BaseKind::kFixed;
    case v1::BASE_KIND_DIFFERENTIAL_DRIVE: return model::BaseKind::kDifferentialDrive;
    case v1::BASE_KIND_HOLONOMIC: return model::BaseKind::kHolonomic;
    case v1::BASE_KIND_UNSPECIFIED:
      if (unspecified_default) return *unspecified_default;
      return invalid(field, "unspecified, expected BASE_KIND_FIXED, BASE_KIND_DIFFERENTIAL_DRIVE or BASE_KIND_HOLONOMIC");
    default: break;
  }
  return invalid(field, fmt::format("unknown base kind {}", static_cast<int>(kind)));
}

v1::JointType to_proto(model::JointType type) {
  switch (type) {
    case model::JointType::kRevolute: return v1::JOINT_TYPE_REVOLUTE;
    case model::JointType::kPrismatic: return v1::JOINT_TYPE_PRISMATIC;
  }
  return v1::JOINT_TYPE_UNSPECIFIED;
}

Result<model::JointType> joint_type_from_proto(v1::JointType type, std::string_view field) {
  switch (type) {
    case v1::JOINT_TYPE_REVOLUTE: return model::JointType::kRevolute;
    case v1::JOINT_TYPE_PRISMATIC: return model::JointType::kPrismatic;
    case v1::JOINT_TYPE_UNSPECIFIED:
      return invalid(field, "unspecified, expected JOINT_TYPE_REVOLUTE or JOINT_TYPE_PRISMATIC");
    default: break;
  }
  return invalid(field, fmt::format("unknown joint type {}", static_cast<int>(type)));
}

v1::ErrorModel to_proto(optim::ErrorModel m) {
  switch (m) {
    case optim::ErrorModel::kGeodesic: return v1::ERROR_MODEL_GEODESIC;
    case optim::ErrorModel::kPaper: return v1::ERROR_MODEL_PAPER;
  }
  return v1::ERROR_MODEL_UNSPECIFIED;
}

v1::Algorithm to_proto(optim::Algorithm a) {
  switch (a) {
    case optim::Algorithm::kNewton: return v1::ALGORITHM_NEWTON;
    case optim::Algorithm::kNloptSlsqp: return v1::ALGORITHM_NLOPT_SLSQP;
    case optim::Algorithm::kNloptLbfgs: return v1::ALGORITHM_NLOPT_LBFGS;
    case optim::Algorithm::kNloptMma: return v1::ALGORITHM_NLOPT_MMA;
    case optim::Algorithm::kNloptCcsaq: return v1::ALGORITHM_NLOPT_CCSAQ;
  }
  return v1::ALGORITHM_UNSPECIFIED;
}

v1::StepStatus to_proto(optim::StepStatus s) {
  switch (s) {
    case optim::StepStatus::kConverged: return v1::STEP_STATUS_CONVERGED;
    case optim::StepStatus::kBestEffort: return v1::STEP_STATUS_BEST_EFFORT;
    case optim::StepStatus::kMaxIterations: return v1::STEP_STATUS_MAX_ITERATIONS;
    case optim::StepStatus::kFailed: return v1::STEP_STATUS_FAILED;
  }
  return v1::STEP_STATUS_UNSPECIFIED;
}

v1::LimitKind to_proto(optim::LimitKind k) {
  switch (k) {
    case optim::LimitKind::kPosition: return v1::LIMIT_KIND_POSITION;
    case optim::LimitKind::kVelocity: return v1::LIMIT_KIND_VELOCITY;
    case optim::LimitKind::kAcceleration: return v1::LIMIT_KIND_ACCELERATION;
  }
  return v1::LIMIT_KIND_UNSPECIFIED;
}

Result<optim::LimitKind> limit_kind_from_proto(v1::LimitKind k, std::string_view field) {
  switch (k) {
    case v1::LIMIT_KIND_POSITION: return optim::LimitKind::kPosition;
    case v1::LIMIT_KIND_VELOCITY: return optim::LimitKind::kVelocity;
    case v1::LIMIT_KIND_ACCELERATION: return optim::LimitKind::kAcceleration;
    default: break;
  }
  return invalid(field, fmt::format("unknown limit kind {}", static_cast<int>(k)));
}

Result<optim::StepStatus> step_status_from_proto(v1::StepStatus s, std::string_view field) {
  switch (s) {
    case v1::STEP_STATUS_CONVERGED: return optim::StepStatus::kConverged;
    case v1::STEP_STATUS_BEST_EFFORT: return optim::StepStatus::kBestEffort;
    case v1::STEP_STATUS_MAX_ITERATIONS: return optim::StepStatus::kMaxIterations;
    case v1::STEP_STATUS_FAILED: return optim::StepStatus::kFailed;
    default: break;
  }
  return invalid(field, fmt::format("unknown or unspecified step status {}", static_cast<int>(s)));
}

// ----- geometry -----

void to_proto(const lie::SE3& pose, v1::Pose* out) {
  vec3_to_proto(pose.translation(), out->mutable_position());
  const Eigen::Quaterniond q = pose.quaternion();
  auto* o = out->mutable_orientation();
  o->set_w(q.w());
  o->set_x(q.x());
  o->set_y(q.y());
  o->set_z(q.z());
}

v1::Pose to_proto(const lie::SE3& pose) {
  v1::Pose out;
  to_proto(pose, &out);
  return out;
}

Result<lie::SE3> pose_from_proto(const v1::Pose& pose, std::string_view field) {
  if (!pose.has_position()) return invalid(join(field, "position"), "required");
  if (!pose.has_orientation()) return invalid(join(field, "orientation"), "required (w first; identity is w = 1)");
  auto t = vec3_from_proto(pose.position(), join(field, "position"));
  if (!t) return std::move(t).error();
  const auto& o = pose.orientation();
  const std::string of = join(field, "orientation");
  if (!std::isfinite(o.w()) || !std::isfinite(o.x()) || !std::isfinite(o.y()) || !std::isfinite(o.z())) {
    return invalid(of, fmt::format("must be finite, got (w, x, y, z) = ({}, {}, {}, {})", o.w(), o.x(), o.y(), o.z()));
  }
  const Eigen::Quaterniond q(o.w(), o.x(), o.y(), o.z());
  const double norm = q.norm();
  if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance)) {
    return invalid(of, fmt::format("quaternion norm {}, expected 1", norm));
  }
  return lie::SE3(q, *t);
}

v1::Interval to_proto(const model::Interval& interval) {
  v1::Interval out;
  if (interval.lower > -model::kInf) out.set_lower(interval.lower);
  if (interval.upper < model::kInf) out.set_upper(interval.upper);
  return out;
}

Result<model::Interval> interval_from_proto(const v1::Interval& interval, std::string_view field) {
  model::Interval out;
  if (interval.has_lower()) {
    if (std::isnan(interval.lower())) return invalid(join(field, "lower"), "must not be NaN");
    out.lower = interval.lower();
  }
  if (interval.has_upper()) {
    if (std::isnan(interval.upper())) return invalid(join(field, "upper"), "must not be NaN");
    out.upper = interval.upper();
  }
  if (out.lower > out.upper) {
    return invalid(field, fmt::format("lower bound {} is greater than upper bound {}", out.lower, out.upper));
  }
  return out;
}

}  // namespace slithers::convert
