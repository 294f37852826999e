#pragma once
/// @file robot_model.hpp
/// The robot model: a mobile base of one of three kinds plus a serial arm written as screw axes
/// (product of exponentials, [MR] §4.1). Immutable once validated; shared as
/// std::shared_ptr<const RobotModel> with one planner workspace per request.

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "slithers/core/lie/se3.hpp"
#include "slithers/core/result.hpp"

namespace slithers::model {

/// Most variables (base + arm) a model may have; lets the step loop use fixed-capacity storage.
inline constexpr int kMaxVariables = 24;

enum class BaseKind {
  kFixed,              ///< no base variables: the arm is mounted on a fixed base at world_T_base
  kDifferentialDrive,  ///< [omega (rad/s) about base z, v (m/s) along base x]
  kHolonomic,          ///< [omega (rad/s) about base z, vx (m/s) along base x, vy (m/s) along base y]
};

enum class JointType { kRevolute, kPrismatic };

std::string_view to_string(BaseKind kind) noexcept;
Result<BaseKind> parse_base_kind(std::string_view text);  ///< "fixed", "differential_drive", "holonomic"
std::string_view to_string(JointType type) noexcept;

/// Number of base variables of a kind (0, 2, 3).
int base_variable_count(BaseKind kind) noexcept;
/// The base's screw axes in the base frame, one per base variable, rows [omega; v]. The base
/// moves by one exponential of their sum over a step: world_T_base(k+1) =
/// world_T_base(k) * Exp(sum_j S_j u_j dt) (PAPER.md; paper Eq. (7)).
std::vector<lie::Vec6> base_screws(BaseKind kind);

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// A closed interval; [-inf, inf] means unbounded.
struct Interval {
  double lower = -kInf;
  double upper = kInf;
  bool bounded() const { return lower > -kInf || upper < kInf; }
  bool contains(double x, double tol = 0.0) const { return x >= lower - tol && x <= upper + tol; }
};

/// One planning variable. Base variables are velocities; arm variables are joint positions.
///  - position: joints only (rad or m); must stay unbounded for base variables.
///  - velocity: joints: bound on dq/dt (rad/s or m/s); base variables: bound on the variable itself
///    (m/s or rad/s).
///  - max_acceleration: optional (inf = none), bound on |d(velocity)/dt|.
struct Variable {
  std::string name;
  Interval position;
  Interval velocity;
  double max_acceleration = kInf;
};

/// An arm joint: a screw axis in the mobile-base frame at the home configuration (space form).
/// Revolute: S = (w, -w x p) with |w| = 1 through point p. Prismatic: S = (0, v) with |v| = 1.
struct Joint {
  JointType type = JointType::kRevolute;
  lie::Vec6 screw = lie::Vec6::Zero();
};

struct RobotModel {
  std::string name;
  std::string description;
  BaseKind base_kind = BaseKind::kFixed;
  /// Base variables first (count = base_variable_count(base_kind)), then one per arm joint.
  std::vector<Variable> variables;
  std::vector<Joint> joints;
  /// base_T_ee at q = 0 (the home pose M).
  lie::SE3 home;
  /// Optional home posture, one value per variable (base: velocities, normally 0; joints:
  /// positions), inside the bounds: the planner's default posture (PlannerOptions::posture).
  /// Empty = none (the planner then uses the start state's joint positions). Useful for arms
  /// whose zero configuration is outside their joint limits.
  Eigen::VectorXd home_posture;

  int num_base() const noexcept { return base_variable_count(base_kind); }
  int num_joints() const noexcept { return static_cast<int>(joints.size()); }
  int num_variables() const noexcept { return static_cast<int>(variables.size()); }
  /// Index of a variable by name, or -1.
  int index_of(std::string_view variable_name) const noexcept;
};

/// Checks every invariant and names the first broken field, e.g.
/// "joints[2].screw: angular part must be a unit vector for a revolute joint, got norm 0.5".
/// Checks: name non-empty and of allowed characters; variable count = base count + joints, <=
/// kMaxVariables; unique non-empty variable names; finite screws, unit axes, prismatic joints
/// without rotation; home pose finite and orthonormal; intervals not NaN with lower <= upper;
/// base variables without position bounds and with finite velocity bounds; accelerations > 0;
/// home posture empty or one finite value per variable inside its position (joints) or velocity
/// (base) bounds.
Status validate(const RobotModel& model);

/// Built-in models:
///  - "husky_ur5e" (differential drive, 8 variables) and "holonomic_ur5e" (9 variables): the
///    paper's robots with the paper's bounds only (PAPER.md): base velocity bounds and arm joint
///    positions in [-2 pi, 2 pi]; no joint velocity or acceleration limits, so a plan may move the
///    arm faster than the real UR5e can.
///  - "husky_ur5e_limits" and "holonomic_ur5e_limits": the same geometry with the manufacturers'
///    limits (builtin_limits_note()).
RobotModel husky_ur5e();
RobotModel holonomic_ur5e();
RobotModel husky_ur5e_limits();
RobotModel holonomic_ur5e_limits();
/// Where the limits of the "_limits" built-ins come from (units, sources), for humans.
std::string_view builtin_limits_note() noexcept;
std::vector<std::string> builtin_model_names();
/// NOT_FOUND for an unknown name.
Result<RobotModel> builtin_model(std::string_view name);

/// The UR5e screw axes and home pose on a mount offset in the mobile-base frame (PAPER.md).
void append_ur5e_arm(RobotModel& model, const lie::Vec3& mount_offset);

/// Validates and freezes a model.
Result<std::shared_ptr<const RobotModel>> make_shared_model(RobotModel model);

}  // namespace slithers::model
