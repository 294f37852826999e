#include "slithers/core/model/robot_model.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <unordered_set>

namespace slithers::model {

std::string_view to_string(BaseKind kind) noexcept {
  switch (kind) {
    case BaseKind::kFixed: return "fixed";
    case BaseKind::kDifferentialDrive: return "differential_drive";
    case BaseKind::kHolonomic: return "holonomic";
  }
  return "unknown";
}

Result<BaseKind> parse_base_kind(std::string_view text) {
  if (text == "fixed") return BaseKind::kFixed;
  if (text == "differential_drive" || text == "differential-drive" || text == "diff_drive") return BaseKind::kDifferentialDrive;
  if (text == "holonomic") return BaseKind::kHolonomic;
  return invalid_argument(
      fmt::format("base kind: expected fixed, differential_drive or holonomic, got '{}'", text));
}

std::string_view to_string(JointType type) noexcept {
  return type == JointType::kRevolute ? "revolute" : "prismatic";
}

int base_variable_count(BaseKind kind) noexcept {
  switch (kind) {
    case BaseKind::kFixed: return 0;
    case BaseKind::kDifferentialDrive: return 2;
    case BaseKind::kHolonomic: return 3;
  }
  return 0;
}

std::vector<lie::Vec6> base_screws(BaseKind kind) {
  const lie::Vec6 omega = (lie::Vec6() << 0, 0, 1, 0, 0, 0).finished();
  const lie::Vec6 vx = (lie::Vec6() << 0, 0, 0, 1, 0, 0).finished();
  const lie::Vec6 vy = (lie::Vec6() << 0, 0, 0, 0, 1, 0).finished();
  switch (kind) {
    case BaseKind::kFixed: return {};
    case BaseKind::kDifferentialDrive: return {omega, vx};
    case BaseKind::kHolonomic: return {omega, vx, vy};
  }
  return {};
}

int RobotModel::index_of(std::string_view variable_name) const noexcept {
  for (std::size_t i = 0; i < variables.size(); ++i) {
    if (variables[i].name == variable_name) return static_cast<int>(i);
  }
  return -1;
}

namespace {

constexpr double kUnitTol = 1e-6;

bool valid_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
         c == '.';
}

Status check_interval(const Interval& iv, const std::string& field) {
  if (std::isnan(iv.lower) || std::isnan(iv.upper))
    return invalid_field(field, "bounds must not be NaN");
  if (iv.lower > iv.upper)
    return invalid_field(field, fmt::format("lower bound {} is greater than upper bound {}", iv.lower, iv.upper));
  if (iv.lower == kInf || iv.upper == -kInf)
    return invalid_field(field, fmt::format("empty interval [{}, {}]", iv.lower, iv.upper));
  return {};
}

}  // namespace

Status validate(const RobotModel& m) {
  if (m.name.empty()) return invalid_field("name", "must not be empty");
  if (m.name.size() > 64) return invalid_field("name", fmt::format("at most 64 characters, got {}", m.name.size()));
  for (char c : m.name) {
    if (!valid_name_char(c))
      return invalid_field("name", fmt::format("only letters, digits, '_', '-' and '.' are allowed, got '{}'", m.name));
  }
  if (m.name == "." || m.name == "..") return invalid_field("name", "'.' and '..' are not model names");
  const int nb = m.num_base();
  const int expected = nb + m.num_joints();
  if (m.num_variables() != expected) {
    return invalid_field("variables", fmt::format(
        "expected {} ({} base variables for a {} base + {} joints), got {}", expected, nb,
        to_string(m.base_kind), m.num_joints(), m.num_variables()));
  }
  if (expected == 0) return invalid_field("variables", "a model needs at least one variable");
  if (expected > kMaxVariables)
    return invalid_field("variables", fmt::format("at most {} supported, got {}", kMaxVariables, expected));
  std::unordered_set<std::string> names;
  for (int i = 0; i < m.num_variables(); ++i) {
    const Variable& v = m.variables[static_cast<std::size_t>(i)];
    const std::string field = fmt::format("variables[{}]", i);
    if (v.name.empty()) return invalid_field(field + ".name", "must not be empty");
    if (!names.insert(v.name).second)
      return invalid_field(field + ".name", fmt::format("duplicate variable name '{}'", v.name));
    if (auto s = check_interval(v.position, field + ".position"); !s) return s;
    if (auto s = check_interval(v.velocity, field + ".velocity"); !s) return s;
    if (std::isnan(v.max_acceleration) || v.max_acceleration <= 0.0)
      return invalid_field(field + ".max_acceleration",
                           fmt::format("must be > 0 (or infinite for none), got {}", v.max_acceleration));
    if (i < nb) {
      if (v.position.bounded())
        return invalid_field(field + ".position",
                             fmt::format("base variable '{}' is a velocity and has no position bounds", v.name));
      if (!std::isfinite(v.velocity.lower) || !std::isfinite(v.velocity.upper))
        return invalid_field(field + ".velocity", fmt::format("base variable '{}' needs finite velocity bounds", v.name));
    }
  }
  for (int i = 0; i < m.num_joints(); ++i) {
    const Joint& j = m.joints[static_cast<std::size_t>(i)];
    const std::string field = fmt::format("joints[{}].screw", i);
    if (!j.screw.allFinite()) return invalid_field(field, "must be finite");
    const double wn = j.screw.head<3>().norm();
    if (j.type == JointType::kRevolute) {
      if (std::abs(wn - 1.0) > kUnitTol)
        return invalid_field(field, fmt::format("angular part must be a unit vector for a revolute joint, got norm {}", wn));
      // Space-form screw of a pure rotation: v = -w x p is orthogonal to w (no pitch).
      const double pitch = j.screw.head<3>().dot(j.screw.tail<3>());
      if (std::abs(pitch) > kUnitTol)
        return invalid_field(
            field, fmt::format("revolute joint with pitch {} (w . v must be 0; v = -w x p for an axis through p)", pitch));
    } else {
      if (wn > kUnitTol)
        return invalid_field(field, fmt::format("prismatic joint must have no rotation, got angular norm {}", wn));
      const double vn = j.screw.tail<3>().norm();
      if (std::abs(vn - 1.0) > kUnitTol)
        return invalid_field(field, fmt::format("linear part must be a unit vector for a prismatic joint, got norm {}", vn));
    }
  }
  const lie::Mat3& R = m.home.rotation();
  if (!R.allFinite() || !m.home.translation().allFinite()) return invalid_field("home", "must be finite");
  const double ortho = (R.transpose() * R - lie::Mat3::Identity()).cwiseAbs().maxCoeff();
  if (ortho > 1e-6 || R.determinant() < 0.0)
    return invalid_field("home.rotation", fmt::format("must be a rotation matrix (|R^T R - I| = {}, det = {})", ortho,
                                                      R.determinant()));
  if (m.home_posture.size() != 0) {
    if (m.home_posture.size() != m.num_variables()) {
      return invalid_field("home_posture", fmt::format("expected {} values (one per variable) or none, got {}",
                                                      m.num_variables(), m.home_posture.size()));
    }
    for (int i = 0; i < m.num_variables(); ++i) {
      const Variable& v = m.variables[static_cast<std::size_t>(i)];
      const Interval& iv = i < nb ? v.velocity : v.position;
      const double x = m.home_posture(i);
      if (!std::isfinite(x) || !iv.contains(x)) {
        std::string field = fmt::format("home_posture[{}]", i);  // the variable's name follows the path
        return Error{Code::kInvalidArgument,
                     fmt::format("{} ({}): must be finite and within [{}, {}], got {}", field, v.name, iv.lower,
                                 iv.upper, x),
                     std::move(field)};
      }
    }
  }
  return {};
}

void append_ur5e_arm(RobotModel& model, const lie::Vec3& mount) {
  struct Axis {
    const char* name;
    lie::Vec3 w;
    lie::Vec3 p;
  };
  // PAPER.md "Robots": UR5e axes, points before the mount offset.
  const Axis axes[] = {
      {"shoulder_pan", {0, 0, 1}, {0, 0, 0.163}},         {"shoulder_lift", {0, 1, 0}, {0, 0, 0.163}},
      {"elbow", {0, 1, 0}, {0.425, 0, 0.162}},           {"wrist_1", {0, 1, 0}, {0.817, 0.133, 0.162}},
      {"wrist_2", {0, 0, -1}, {0.817, 0.133, 0.063}},    {"wrist_3", {0, 1, 0}, {0.817, 0.233, 0.063}},
  };
  for (const Axis& a : axes) {
    const lie::Vec3 p = a.p + mount;
    model.joints.push_back({JointType::kRevolute, lie::twist(a.w, -a.w.cross(p))});
    Variable v;
    v.name = a.name;
    v.position = {-2.0 * std::numbers::pi, 2.0 * std::numbers::pi};
    model.variables.push_back(v);
  }
  lie::Mat3 R;
  R << -1, 0, 0, 0, 0, 1, 0, 1, 0;
  model.home = lie::SE3(R, lie::Vec3(0.817, 0.233, 0.063) + mount);
}

namespace {
Variable base_variable(const char* name, double bound) {
  Variable v;
  v.name = name;
  v.velocity = {-bound, bound};
  return v;
}
const lie::Vec3 kUr5eMount{0.34, 0.0, 0.384};
}  // namespace

RobotModel husky_ur5e() {
  RobotModel m;
  m.name = "husky_ur5e";
  m.description = "UR5e on a differential-drive (Husky) base, as in the SLITHERS paper (paper's bounds only: no "
                  "joint velocity or acceleration limits)";
  m.base_kind = BaseKind::kDifferentialDrive;
  m.variables = {base_variable("base_omega", std::numbers::pi), base_variable("base_v", 5.0)};
  append_ur5e_arm(m, kUr5eMount);
  return m;
}

RobotModel holonomic_ur5e() {
  RobotModel m;
  m.name = "holonomic_ur5e";
  m.description = "UR5e on a holonomic base, as in the SLITHERS paper (paper's bounds only: no joint velocity or "
                  "acceleration limits)";
  m.base_kind = BaseKind::kHolonomic;
  m.variables = {base_variable("base_omega", std::numbers::pi), base_variable("base_vx", 2.0),
                 base_variable("base_vy", 2.0)};
  append_ur5e_arm(m, kUr5eMount);
  return m;
}

namespace {

/// The UR5e's own joint limits: positions +-2 pi (elbow +-pi, as Universal Robots' description
/// limits it against self-collision), 180 deg/s = pi rad/s for every joint (UR5e datasheet;
/// the same in tests/data/urdf/husky_ur5e.urdf), and 5 rad/s^2: the arm has torque limits, not
/// acceleration limits; 5 rad/s^2 is the conservative value Universal Robots' MoveIt
/// configuration uses for time parametrisation.
void apply_ur5e_limits(RobotModel& m) {
  for (int i = m.num_base(); i < m.num_variables(); ++i) {
    Variable& v = m.variables[static_cast<std::size_t>(i)];
    const double range = v.name == "elbow" ? std::numbers::pi : 2.0 * std::numbers::pi;
    v.position = {-range, range};
    v.velocity = {-std::numbers::pi, std::numbers::pi};
    v.max_acceleration = 5.0;
  }
}

}  // namespace

std::string_view builtin_limits_note() noexcept {
  return "UR5e joints: position +-2 pi rad (elbow +-pi), velocity +-pi rad/s (datasheet 180 deg/s), "
         "acceleration 5 rad/s^2 (Universal Robots' MoveIt configuration); Husky base: v +-1 m/s "
         "(datasheet), omega +-2 rad/s, accelerations 3 m/s^2 and 6 rad/s^2 (Clearpath husky_control); "
         "holonomic base: the paper's velocity bounds, no acceleration limit";
}

RobotModel husky_ur5e_limits() {
  RobotModel m = husky_ur5e();
  m.name = "husky_ur5e_limits";
  m.description = "UR5e on a Husky base with the manufacturers' joint and base limits";
  m.variables[0].velocity = {-2.0, 2.0};
  m.variables[0].max_acceleration = 6.0;
  m.variables[1].velocity = {-1.0, 1.0};
  m.variables[1].max_acceleration = 3.0;
  apply_ur5e_limits(m);
  return m;
}

RobotModel holonomic_ur5e_limits() {
  RobotModel m = holonomic_ur5e();
  m.name = "holonomic_ur5e_limits";
  m.description = "UR5e on a holonomic base (paper's base bounds) with the UR5e's own joint limits";
  apply_ur5e_limits(m);
  return m;
}

std::vector<std::string> builtin_model_names() {
  return {"husky_ur5e", "holonomic_ur5e", "husky_ur5e_limits", "holonomic_ur5e_limits"};
}

Result<RobotModel> builtin_model(std::string_view name) {
  if (name == "husky_ur5e") return husky_ur5e();
  if (name == "holonomic_ur5e") return holonomic_ur5e();
  if (name == "husky_ur5e_limits") return husky_ur5e_limits();
  if (name == "holonomic_ur5e_limits") return holonomic_ur5e_limits();
  return Error{Code::kNotFound, fmt::format("robot '{}': no built-in model of that name (built-ins: husky_ur5e, "
                                            "holonomic_ur5e, husky_ur5e_limits, holonomic_ur5e_limits)",
                                            name)};
}

Result<std::shared_ptr<const RobotModel>> make_shared_model(RobotModel model) {
  if (auto s = validate(model); !s) return s.error();
  return std::shared_ptr<const RobotModel>(std::make_shared<RobotModel>(std::move(model)));
}

}  // namespace slithers::model
