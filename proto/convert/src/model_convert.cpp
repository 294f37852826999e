#include "slithers/convert/convert.hpp"

#include <fmt/format.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "fields.hpp"

namespace slithers::convert {

using detail::join;
using detail::indexed;
using detail::invalid;
using detail::vec3_from_proto;
using detail::vec3_to_proto;
using detail::vector_from_proto;
using detail::vector_to_proto;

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

}  // namespace slithers::convert
