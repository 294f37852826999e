#include "slithers/convert/convert.hpp"

#include <fmt/format.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace slithers::convert {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string join(std::string_view field, std::string_view child) {
  if (field.empty()) return std::string(child);
  return fmt::format("{}.{}", field, child);
}

std::string indexed(std::string_view field, std::string_view child, int i) {
  return fmt::format("{}[{}]", join(field, child), i);
}

Error invalid(std::string_view field, std::string_view what) {
  return invalid_argument(fmt::format("{}: {}", field, what));
}

Result<lie::Vec3> vec3_from_proto(const v1::Vector3& v, std::string_view field) {
  const lie::Vec3 out(v.x(), v.y(), v.z());
  if (!out.allFinite()) return invalid(field, fmt::format("must be finite, got ({}, {}, {})", v.x(), v.y(), v.z()));
  return out;
}

void vec3_to_proto(const lie::Vec3& v, v1::Vector3* out) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

Result<Eigen::VectorXd> vector_from_proto(const google::protobuf::RepeatedField<double>& values,
                                          std::string_view field) {
  Eigen::VectorXd out(values.size());
  for (int i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      return invalid_argument(fmt::format("{}[{}]: must be finite, got {}", field, i, values[i]));
    }
    out[i] = values[i];
  }
  return out;
}

void vector_to_proto(const Eigen::Ref<const Eigen::VectorXd>& v, google::protobuf::RepeatedField<double>* out) {
  out->Clear();
  out->Reserve(static_cast<int>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) out->AddAlreadyReserved(v[i]);
}

}  // namespace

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

// ----- models -----

v1::RobotModel to_proto(const model::RobotModel& m) {
  v1::RobotModel out;
  out.set_name(m.name);
  out.set_description(m.description);
  out.set_base_kind(to_proto(m.base_kind));
  for (const auto& v : m.variables) {
    auto* pv = out.add_variables();
    pv->set_name(v.name);
    if (v.position.bounded()) *pv->mutable_position() = to_proto(v.position);
    if (v.velocity.bounded()) *pv->mutable_velocity() = to_proto(v.velocity);
    if (std::isfinite(v.max_acceleration)) pv->set_max_acceleration(v.max_acceleration);
  }
  for (const auto& j : m.joints) {
    auto* pj = out.add_joints();
    pj->set_type(to_proto(j.type));
    vec3_to_proto(j.screw.head<3>(), pj->mutable_screw()->mutable_omega());
    vec3_to_proto(j.screw.tail<3>(), pj->mutable_screw()->mutable_v());
  }
  to_proto(m.home, out.mutable_home());
  vector_to_proto(m.home_posture, out.mutable_home_posture());
  return out;
}

Result<std::shared_ptr<const model::RobotModel>> model_from_proto(const v1::RobotModel& pm, std::string_view field) {
  if (auto s = validate_model_name(pm.name(), join(field, "name")); !s) return s.error();
  model::RobotModel m;
  m.name = pm.name();
  m.description = pm.description();
  auto kind = base_kind_from_proto(pm.base_kind(), join(field, "base_kind"));
  if (!kind) return std::move(kind).error();
  m.base_kind = *kind;
  if (pm.variables_size() > model::kMaxVariables) {
    return invalid(join(field, "variables"),
                   fmt::format("at most {} variables supported, got {}", model::kMaxVariables, pm.variables_size()));
  }
  for (int i = 0; i < pm.variables_size(); ++i) {
    const auto& pv = pm.variables(i);
    const std::string vf = indexed(field, "variables", i);
    model::Variable v;
    v.name = pv.name();
    auto pos = interval_from_proto(pv.position(), join(vf, "position"));
    if (!pos) return std::move(pos).error();
    auto vel = interval_from_proto(pv.velocity(), join(vf, "velocity"));
    if (!vel) return std::move(vel).error();
    v.position = *pos;
    v.velocity = *vel;
    if (pv.has_max_acceleration()) {
      if (!(pv.max_acceleration() > 0.0)) {
        return invalid(join(vf, "max_acceleration"), fmt::format("must be > 0 (unset for none), got {}", pv.max_acceleration()));
      }
      v.max_acceleration = pv.max_acceleration();
    }
    m.variables.push_back(std::move(v));
  }
  for (int i = 0; i < pm.joints_size(); ++i) {
    const auto& pj = pm.joints(i);
    const std::string jf = indexed(field, "joints", i);
    auto type = joint_type_from_proto(pj.type(), join(jf, "type"));
    if (!type) return std::move(type).error();
    if (!pj.has_screw()) return invalid(join(jf, "screw"), "required");
    auto w = vec3_from_proto(pj.screw().omega(), join(jf, "screw.omega"));
    if (!w) return std::move(w).error();
    auto v = vec3_from_proto(pj.screw().v(), join(jf, "screw.v"));
    if (!v) return std::move(v).error();
    model::Joint j;
    j.type = *type;
    j.screw = lie::twist(*w, *v);
    m.joints.push_back(j);
  }
  if (!pm.has_home()) return invalid(join(field, "home"), "required (base_T_ee at q = 0)");
  auto home = pose_from_proto(pm.home(), join(field, "home"));
  if (!home) return std::move(home).error();
  m.home = *home;
  if (pm.home_posture_size() != 0) {
    auto posture = vector_from_proto(pm.home_posture(), join(field, "home_posture"));
    if (!posture) return std::move(posture).error();
    m.home_posture = *posture;
  }
  auto shared = model::make_shared_model(std::move(m));  // validates it: the one check
  if (!shared) return within(std::move(shared).error(), field);
  return shared;
}

Result<model::UrdfImportOptions> urdf_options_from_proto(const v1::UrdfImport& urdf, std::string_view field) {
  model::UrdfImportOptions o;
  if (!urdf.name().empty()) {
    if (auto s = validate_model_name(urdf.name(), join(field, "name")); !s) return s.error();
  }
  o.name = urdf.name();
  o.base_link = urdf.base_link();
  o.tip_link = urdf.tip_link();
  auto kind = base_kind_from_proto(urdf.base_kind(), join(field, "base_kind"), model::BaseKind::kFixed);
  if (!kind) return std::move(kind).error();
  o.base_kind = *kind;
  const int nb = model::base_variable_count(o.base_kind);
  if (urdf.base_velocity_size() != 0 && urdf.base_velocity_size() != nb) {
    return invalid(join(field, "base_velocity"),
                   fmt::format("expected {} intervals (one per base variable of a {} base) or none, got {}", nb,
                               model::to_string(o.base_kind), urdf.base_velocity_size()));
  }
  for (int i = 0; i < urdf.base_velocity_size(); ++i) {
    const std::string f = indexed(field, "base_velocity", i);
    auto iv = interval_from_proto(urdf.base_velocity(i), f);
    if (!iv) return std::move(iv).error();
    if (!std::isfinite(iv->lower) || !std::isfinite(iv->upper)) {
      return invalid(f, "base velocity bounds must be finite (set both lower and upper)");
    }
    o.base_velocity.push_back(*iv);
  }
  if (urdf.base_max_acceleration_size() != 0 && urdf.base_max_acceleration_size() != nb) {
    return invalid(join(field, "base_max_acceleration"),
                   fmt::format("expected {} values (one per base variable) or none, got {}", nb,
                               urdf.base_max_acceleration_size()));
  }
  for (int i = 0; i < urdf.base_max_acceleration_size(); ++i) {
    const double a = urdf.base_max_acceleration(i);
    if (!(a > 0.0)) {
      return invalid(indexed(field, "base_max_acceleration", i), fmt::format("must be > 0, got {}", a));
    }
    o.base_max_acceleration.push_back(a);
  }
  return o;
}

v1::RobotInfo robot_info(const model::RobotModel& m, bool builtin) {
  v1::RobotInfo info;
  info.set_name(m.name);
  info.set_description(m.description);
  info.set_base_kind(to_proto(m.base_kind));
  info.set_num_variables(static_cast<uint32_t>(m.num_variables()));
  info.set_num_joints(static_cast<uint32_t>(m.num_joints()));
  info.set_builtin(builtin);
  return info;
}

std::string model_to_json(const v1::RobotModel& m) {
  google::protobuf::util::JsonPrintOptions opts;
  opts.add_whitespace = true;
  opts.preserve_proto_field_names = true;
  std::string out;
  // Printing a valid message cannot fail.
  (void)google::protobuf::util::MessageToJsonString(m, &out, opts);
  return out;
}

Result<v1::RobotModel> model_from_json(std::string_view json, std::string_view source) {
  v1::RobotModel m;
  google::protobuf::util::JsonParseOptions opts;
  opts.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), &m, opts);
  if (!status.ok()) {
    std::string why = status.message().as_string();
    std::replace(why.begin(), why.end(), '\n', ' ');  // one-line messages (logs, CLI)
    return invalid_argument(fmt::format("{}: not a valid RobotModel JSON: {}", source, why));
  }
  return m;
}

// ----- planning inputs -----

v1::PlannerOptions to_proto(const optim::PlannerOptions& o) {
  v1::PlannerOptions out;
  out.set_dt(o.dt);
  vector_to_proto(o.lambda_e, out.mutable_lambda_e());
  vector_to_proto(o.lambda_v, out.mutable_lambda_v());
  vector_to_proto(o.lambda_p, out.mutable_lambda_p());
  vector_to_proto(o.posture, out.mutable_posture());
  out.set_lambda_j(o.lambda_j);
  out.set_error_model(to_proto(o.error_model));
  out.set_algorithm(to_proto(o.algorithm));
  out.set_tolerance(o.tolerance);
  out.set_max_iterations(o.max_iterations);
  return out;
}

Result<optim::ResolvedOptions> options_from_proto(const v1::PlannerOptions& po, const model::RobotModel& model,
                                                  std::string_view field, double default_dt,
                                                  const optim::State* start) {
  // Shape only (how many values, which enum): optim::resolve() checks the values, once.
  optim::PlannerOptions o;
  o.dt = po.has_dt() ? po.dt() : default_dt;
  if (po.lambda_e_size() != 0) {
    if (po.lambda_e_size() != 6) {
      return invalid(join(field, "lambda_e"), fmt::format("expected 6 values [rx, ry, rz, x, y, z] or none, got {}",
                                                          po.lambda_e_size()));
    }
    o.lambda_e = Eigen::Map<const lie::Vec6>(po.lambda_e().data());
  }
  const auto per_variable = [&](const google::protobuf::RepeatedField<double>& values, std::string_view name,
                                Eigen::VectorXd& target) -> Status {
    if (values.empty()) return Status::Ok();
    if (values.size() != model.num_variables()) {
      return invalid(join(field, name), fmt::format("expected {} values (one per variable of '{}') or none, got {}",
                                                    model.num_variables(), model.name, values.size()));
    }
    target = Eigen::Map<const Eigen::VectorXd>(values.data(), values.size());
    return Status::Ok();
  };
  if (auto s = per_variable(po.lambda_v(), "lambda_v", o.lambda_v); !s) return s.error();
  if (auto s = per_variable(po.lambda_p(), "lambda_p", o.lambda_p); !s) return s.error();
  if (auto s = per_variable(po.posture(), "posture", o.posture); !s) return s.error();
  if (po.has_lambda_j()) o.lambda_j = po.lambda_j();
  switch (po.error_model()) {
    case v1::ERROR_MODEL_UNSPECIFIED: break;
    case v1::ERROR_MODEL_GEODESIC: o.error_model = optim::ErrorModel::kGeodesic; break;
    case v1::ERROR_MODEL_PAPER: o.error_model = optim::ErrorModel::kPaper; break;
    default:
      return invalid(join(field, "error_model"), fmt::format("unknown error model {}", static_cast<int>(po.error_model())));
  }
  switch (po.algorithm()) {
    case v1::ALGORITHM_UNSPECIFIED: break;
    case v1::ALGORITHM_NEWTON: o.algorithm = optim::Algorithm::kNewton; break;
    case v1::ALGORITHM_NLOPT_SLSQP: o.algorithm = optim::Algorithm::kNloptSlsqp; break;
    case v1::ALGORITHM_NLOPT_LBFGS: o.algorithm = optim::Algorithm::kNloptLbfgs; break;
    case v1::ALGORITHM_NLOPT_MMA: o.algorithm = optim::Algorithm::kNloptMma; break;
    case v1::ALGORITHM_NLOPT_CCSAQ: o.algorithm = optim::Algorithm::kNloptCcsaq; break;
    default:
      return invalid(join(field, "algorithm"), fmt::format("unknown algorithm {}", static_cast<int>(po.algorithm())));
  }
  if (po.has_tolerance()) o.tolerance = po.tolerance();
  if (po.has_max_iterations()) o.max_iterations = po.max_iterations();
  auto resolved = optim::resolve(o, model, start);
  if (!resolved) return within(std::move(resolved).error(), field);
  return resolved;
}

v1::State to_proto(const optim::State& state) {
  v1::State out;
  to_proto(state.world_T_base, out.mutable_base_pose());
  vector_to_proto(state.u, out.mutable_u());
  return out;
}

Result<optim::State> state_from_proto(const v1::State& ps, const model::RobotModel& model, std::string_view field) {
  if (!ps.has_base_pose()) return invalid(join(field, "base_pose"), "required (world_T_base)");
  auto base = pose_from_proto(ps.base_pose(), join(field, "base_pose"));
  if (!base) return std::move(base).error();
  if (ps.u_size() != model.num_variables()) {
    return invalid(join(field, "u"), fmt::format("expected {} values (one per variable of '{}'), got {}",
                                                 model.num_variables(), model.name, ps.u_size()));
  }
  auto u = vector_from_proto(ps.u(), join(field, "u"));
  if (!u) return std::move(u).error();
  optim::State s{*base, *u};
  if (auto st = optim::validate(s, model); !st) return within(st.error(), field);
  return s;
}

double default_dt(const v1::PathSpec& path) {
  // An invalid generator dt is reported by path_from_proto as path.generator.dt, invalid times
  // of an explicit path as path.poses.poses[i].t.
  if (path.has_generator() && path.generator().has_dt() && std::isfinite(path.generator().dt()) &&
      path.generator().dt() > 0.0) {
    return path.generator().dt();
  }
  if (path.has_poses() && path.poses().poses_size() >= 2) {
    return path::first_step_duration(path.poses().poses(0).t(), path.poses().poses(1).t());
  }
  return path::kDefaultStepDuration;
}

Result<path::Path> path_from_proto(const v1::PathSpec& ps, double options_dt, std::size_t max_length,
                                   std::string_view field) {
  switch (ps.kind_case()) {
    case v1::PathSpec::kPoses: {
      const std::string pf = join(field, "poses.poses");
      const auto& poses = ps.poses().poses();
      if (poses.empty()) return invalid(pf, "must contain at least one pose, got 0");
      if (static_cast<std::size_t>(poses.size()) > max_length) {
        return Error{Code::kResourceExhausted,
                     fmt::format("{}: {} poses, more than the server's limit of {}", pf, poses.size(), max_length)};
      }
      path::Path out;
      out.reserve(static_cast<std::size_t>(poses.size()));
      for (int i = 0; i < poses.size(); ++i) {
        const std::string f = fmt::format("{}[{}]", pf, i);
        const auto& tp = poses[i];
        if (!tp.has_pose()) return invalid(f + ".pose", "required");
        auto pose = pose_from_proto(tp.pose(), f + ".pose");
        if (!pose) return std::move(pose).error();
        out.push_back({tp.t(), *pose});
      }
      if (auto s = path::validate(out); !s) return within(s.error(), pf);
      return out;
    }
    case v1::PathSpec::kGenerator: {
      const auto& g = ps.generator();
      const std::string gf = join(field, "generator");
      // Shape here; path::generate() checks the values.
      path::GeneratorParams params;
      params.dt = g.has_dt() ? g.dt() : options_dt;
      if (g.has_duration()) params.duration = g.duration();
      if (g.has_a()) params.a = g.a();
      if (g.has_b()) params.b = g.b();
      // The server's limit is a resource limit, not a bad value (a non-finite count is left to generate()).
      const double samples = std::round(params.duration / params.dt);
      if (std::isfinite(samples) && samples > static_cast<double>(max_length)) {
        return Error{Code::kResourceExhausted,
                     fmt::format("{}: duration / dt = {} samples, more than the server's limit of {}", gf, samples,
                                 max_length)};
      }
      auto path = path::generate(g.name(), params, max_length);
      if (!path) return within(std::move(path).error(), gf);
      return path;
    }
    case v1::PathSpec::KIND_NOT_SET: break;
  }
  return invalid(field, "required: set poses (explicit timed poses) or generator");
}

void to_proto(const path::TimedPose& pose, v1::TimedPose* out) {
  out->set_t(pose.t);
  to_proto(pose.pose, out->mutable_pose());
}

// ----- results -----

void to_proto(const optim::StepResult& s, v1::StepResult* out) {
  out->set_step(static_cast<uint32_t>(s.step));
  out->set_t(s.t);
  vector_to_proto(s.u, out->mutable_u());
  to_proto(s.world_T_base, out->mutable_base_pose());
  to_proto(s.world_T_ee, out->mutable_ee_pose());
  to_proto(s.world_T_goal, out->mutable_goal_pose());
  out->set_position_error(s.position_error);
  out->set_rotation_error(s.rotation_error);
  out->set_iterations(static_cast<uint32_t>(std::max(0, s.iterations)));
  out->set_status(to_proto(s.status));
  out->set_solve_time_us(s.solve_time_us);
  for (const auto& b : s.active_bounds) {
    auto* pb = out->add_active_bounds();
    pb->set_variable(static_cast<uint32_t>(b.variable));
    pb->set_kind(to_proto(b.kind));
    pb->set_upper(b.upper);
  }
  for (const auto& x : s.start_outside) {
    auto* px = out->add_start_outside_bounds();
    px->set_variable(static_cast<uint32_t>(x.variable));
    px->set_kind(to_proto(x.kind));
    px->set_amount(x.amount);
  }
}

v1::StepResult to_proto(const optim::StepResult& s) {
  v1::StepResult out;
  to_proto(s, &out);
  return out;
}

Result<optim::StepResult> step_from_proto(const v1::StepResult& ps, std::string_view field) {
  optim::StepResult s;
  s.step = static_cast<int>(ps.step());
  s.t = ps.t();
  s.u = Eigen::Map<const Eigen::VectorXd>(ps.u().data(), ps.u_size());
  auto base = pose_from_proto(ps.base_pose(), join(field, "base_pose"));
  if (!base) return std::move(base).error();
  auto ee = pose_from_proto(ps.ee_pose(), join(field, "ee_pose"));
  if (!ee) return std::move(ee).error();
  auto goal = pose_from_proto(ps.goal_pose(), join(field, "goal_pose"));
  if (!goal) return std::move(goal).error();
  s.world_T_base = *base;
  s.world_T_ee = *ee;
  s.world_T_goal = *goal;
  s.position_error = ps.position_error();
  s.rotation_error = ps.rotation_error();
  s.iterations = static_cast<int>(ps.iterations());
  auto status = step_status_from_proto(ps.status(), join(field, "status"));
  if (!status) return std::move(status).error();
  s.status = *status;
  s.solve_time_us = ps.solve_time_us();
  const auto variable = [&](uint32_t v, std::string_view f) -> Result<int> {
    if (v >= static_cast<uint32_t>(ps.u_size())) {
      return invalid(f, fmt::format("variable index {} out of range (the step has {} variables)", v, ps.u_size()));
    }
    return static_cast<int>(v);
  };
  for (int i = 0; i < ps.active_bounds_size(); ++i) {
    const auto& pb = ps.active_bounds(i);
    const std::string f = indexed(field, "active_bounds", i);
    auto v = variable(pb.variable(), join(f, "variable"));
    if (!v) return std::move(v).error();
    auto kind = limit_kind_from_proto(pb.kind(), join(f, "kind"));
    if (!kind) return std::move(kind).error();
    s.active_bounds.push_back({*v, *kind, pb.upper()});
  }
  for (int i = 0; i < ps.start_outside_bounds_size(); ++i) {
    const auto& px = ps.start_outside_bounds(i);
    const std::string f = indexed(field, "start_outside_bounds", i);
    auto v = variable(px.variable(), join(f, "variable"));
    if (!v) return std::move(v).error();
    auto kind = limit_kind_from_proto(px.kind(), join(f, "kind"));
    if (!kind) return std::move(kind).error();
    s.start_outside.push_back({*v, *kind, px.amount()});
  }
  return s;
}

namespace {

void window_to_proto(const metrics::Window& w, v1::MetricsWindow* out) {
  out->set_steps(w.steps);
  out->set_position_rmse(w.position_rmse);
  out->set_rotation_rmse(w.rotation_rmse);
  out->set_max_position_error(w.max_position_error);
  out->set_max_rotation_error(w.max_rotation_error);
  for (const auto& v : w.variables) {
    auto* pv = out->add_variables();
    pv->set_name(v.name);
    pv->set_max_velocity(v.max_velocity);
    pv->set_max_acceleration(v.max_acceleration);
    pv->set_max_jerk(v.max_jerk);
  }
}

metrics::Window window_from_proto(const v1::MetricsWindow& pw) {
  metrics::Window w;
  w.steps = pw.steps();
  w.position_rmse = pw.position_rmse();
  w.rotation_rmse = pw.rotation_rmse();
  w.max_position_error = pw.max_position_error();
  w.max_rotation_error = pw.max_rotation_error();
  for (const auto& pv : pw.variables()) {
    w.variables.push_back({pv.name(), pv.max_velocity(), pv.max_acceleration(), pv.max_jerk()});
  }
  return w;
}

}  // namespace

v1::Summary to_proto(const metrics::Metrics& m, std::size_t steps_solved) {
  v1::Summary out;
  out.set_steps_solved(steps_solved);
  window_to_proto(m.whole, out.mutable_whole());
  window_to_proto(m.steady, out.mutable_steady());
  out.set_steady_start(m.steady_start);
  out.set_mean_solve_us(m.mean_solve_us);
  out.set_median_solve_us(m.median_solve_us);
  out.set_p99_solve_us(m.p99_solve_us);
  out.set_mean_iterations(m.mean_iterations);
  out.set_converged_steps(m.converged_steps);
  out.set_steady_unconverged_steps(m.steady_unconverged_steps);
  out.set_bound_violations(m.bound_violations);
  const auto opt = [&](double v, void (v1::Summary::*set)(double)) {
    if (!std::isnan(v)) (out.*set)(v);
  };
  opt(m.max_forward_velocity, &v1::Summary::set_max_forward_velocity);
  opt(m.max_forward_acceleration, &v1::Summary::set_max_forward_acceleration);
  opt(m.max_forward_jerk, &v1::Summary::set_max_forward_jerk);
  opt(m.max_translation_velocity, &v1::Summary::set_max_translation_velocity);
  opt(m.max_translation_acceleration, &v1::Summary::set_max_translation_acceleration);
  opt(m.max_translation_jerk, &v1::Summary::set_max_translation_jerk);
  opt(m.max_angular_velocity, &v1::Summary::set_max_angular_velocity);
  opt(m.max_angular_acceleration, &v1::Summary::set_max_angular_acceleration);
  opt(m.max_angular_jerk, &v1::Summary::set_max_angular_jerk);
  opt(m.max_joint_velocity, &v1::Summary::set_max_joint_velocity);
  opt(m.max_joint_acceleration, &v1::Summary::set_max_joint_acceleration);
  opt(m.max_joint_jerk, &v1::Summary::set_max_joint_jerk);
  opt(m.steady_max_joint_jerk, &v1::Summary::set_steady_max_joint_jerk);
  opt(m.steady_max_base_jerk, &v1::Summary::set_steady_max_base_jerk);
  return out;
}

metrics::Metrics metrics_from_proto(const v1::Summary& s) {
  metrics::Metrics m;
  m.whole = window_from_proto(s.whole());
  m.steady = window_from_proto(s.steady());
  m.steady_start = s.steady_start();
  m.mean_solve_us = s.mean_solve_us();
  m.median_solve_us = s.median_solve_us();
  m.p99_solve_us = s.p99_solve_us();
  m.mean_iterations = s.mean_iterations();
  m.converged_steps = s.converged_steps();
  m.steady_unconverged_steps = s.steady_unconverged_steps();
  m.bound_violations = s.bound_violations();
  const auto get = [](bool has, double v) { return has ? v : kNaN; };
  m.max_forward_velocity = get(s.has_max_forward_velocity(), s.max_forward_velocity());
  m.max_forward_acceleration = get(s.has_max_forward_acceleration(), s.max_forward_acceleration());
  m.max_forward_jerk = get(s.has_max_forward_jerk(), s.max_forward_jerk());
  m.max_translation_velocity = get(s.has_max_translation_velocity(), s.max_translation_velocity());
  m.max_translation_acceleration = get(s.has_max_translation_acceleration(), s.max_translation_acceleration());
  m.max_translation_jerk = get(s.has_max_translation_jerk(), s.max_translation_jerk());
  m.max_angular_velocity = get(s.has_max_angular_velocity(), s.max_angular_velocity());
  m.max_angular_acceleration = get(s.has_max_angular_acceleration(), s.max_angular_acceleration());
  m.max_angular_jerk = get(s.has_max_angular_jerk(), s.max_angular_jerk());
  m.max_joint_velocity = get(s.has_max_joint_velocity(), s.max_joint_velocity());
  m.max_joint_acceleration = get(s.has_max_joint_acceleration(), s.max_joint_acceleration());
  m.max_joint_jerk = get(s.has_max_joint_jerk(), s.max_joint_jerk());
  m.steady_max_joint_jerk = get(s.has_steady_max_joint_jerk(), s.steady_max_joint_jerk());
  m.steady_max_base_jerk = get(s.has_steady_max_base_jerk(), s.steady_max_base_jerk());
  return m;
}

}  // namespace slithers::convert
