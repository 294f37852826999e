/// @file urdf.cpp
/// load_urdf: a URDF chain (parsed by urdfdom) -> RobotModel (screw axes in the base-link frame).
///
/// Import rules:
///  - The chain runs from base_link down the kinematic tree to tip_link. base_link defaults to the
///    URDF's root link; tip_link defaults to the end of the longest chain below base_link, where
///    "longest" means the most revolute/continuous/prismatic joints, then the most joints of any
///    type. Tied chains with the same moving joints (differing only in fixed frames at the end)
///    resolve to the greatest link name (tool0 over ee_link in a UR URDF); tied chains with
///    different joints (two arms, two fingers) are ambiguous and rejected: the user names tip_link.
///  - Fixed joints are folded into the transforms: base_T_link accumulates every joint origin.
///  - Moving joints become space-form screws at q = 0 ([MR] §4.1.1), rows [omega; v]: with
///    base_T_joint = (R, p) the joint frame (= child link frame at q = 0) and a the unit axis in
///    that frame, w = R a; revolute/continuous S = (w, -w x p) ([MR] Eq. (4.15)); prismatic
///    S = (0, w). URDF axes that are not unit length are normalised (as KDL does).
///  - The home pose M = base_T_tip at q = 0.
///  - Limits: revolute/prismatic position bounds from <limit lower upper>; continuous: none.
///    Velocity bound [-velocity, velocity] from <limit velocity>; velocity="0" (a common
///    placeholder) and a missing <limit> on a continuous joint mean no velocity bound.
///  - Mimic, floating, planar joints inside the chain are rejected; outside it they are ignored.

#include "slithers/core/model/urdf.hpp"

#include "slithers/core/io/file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "urdf_parse.hpp"

namespace slithers::model {

namespace {

bool looks_like_xml(std::string_view text) {
  if (text.substr(0, detail::kUtf8Bom.size()) == detail::kUtf8Bom) text.remove_prefix(detail::kUtf8Bom.size());
  for (const char c : text) {
    if (std::isspace(static_cast<unsigned char>(c)) != 0) continue;
    return c == '<';
  }
  return false;
}

const char* joint_type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FIXED: return "fixed";
    default: return "unknown";
  }
}

bool is_moving(const urdf::Joint& j) {
  return j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS ||
         j.type == urdf::Joint::PRISMATIC;
}

lie::SE3 to_se3(const urdf::Pose& pose) {
  const Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  return {q, lie::Vec3(pose.position.x, pose.position.y, pose.position.z)};
}

std::string in_quotes(const std::string& s) { return "'" + s + "'"; }

/// Deepest leaves below `link` by (moving joints, joints); ties are all kept.
struct TipSearch {
  int best_moving = -1;
  int best_depth = -1;
  std::vector<std::string> best;

  /// Without recursion: a URDF may hold a chain deeper than the stack (fuzz_urdf: 30 000 links
  /// in 4 MB overflowed it). Children are visited in the order of a recursive walk.
  void visit(const urdf::Link& start, int moving0, int depth0) {
    struct Item {
      const urdf::Link* link;
      int moving;
      int depth;
    };
    std::vector<Item> stack = {{&start, moving0, depth0}};
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      const urdf::Link& link = *item.link;
      if (link.child_links.empty()) {
        if (item.moving > best_moving || (item.moving == best_moving && item.depth > best_depth)) {
          best_moving = item.moving;
          best_depth = item.depth;
          best.clear();
        }
        if (item.moving == best_moving && item.depth == best_depth) best.push_back(link.name);
        continue;
      }
      for (auto c = link.child_links.rbegin(); c != link.child_links.rend(); ++c) {
        const auto& child = *c;
        if (!child) continue;
        const int m = child->parent_joint && is_moving(*child->parent_joint) ? 1 : 0;
        stack.push_back({child.get(), item.moving + m, item.depth + 1});
      }
    }
  }
};

Result<std::vector<Variable>> base_variables(const UrdfImportOptions& options) {
  std::vector<std::string> names;
  std::vector<Interval> defaults;
  constexpr double kPi = 3.14159265358979323846;
  switch (options.base_kind) {
    case BaseKind::kFixed:
      break;
    case BaseKind::kDifferentialDrive:
      names = {"base_omega", "base_v"};
      defaults = {{-kPi, kPi}, {-1.0, 1.0}};
      break;
    case BaseKind::kHolonomic:
      names = {"base_omega", "base_vx", "base_vy"};
      defaults = {{-kPi, kPi}, {-1.0, 1.0}, {-1.0, 1.0}};
      break;
  }
  const std::size_t n = names.size();
  std::string order;
  for (const auto& nm : names) order += (order.empty() ? "" : ", ") + nm;
  const std::string kind(to_string(options.base_kind));
  if (!options.base_velocity.empty() && options.base_velocity.size() != n) {
    return invalid_field("base_velocity", "expected " + std::to_string(n) + " intervals" +
                            (n ? " (" + order + ")" : "") + " for base kind " + kind + ", got " +
                            std::to_string(options.base_velocity.size()));
  }
  if (!options.base_max_acceleration.empty() && options.base_max_acceleration.size() != n) {
    return invalid_field("base_max_acceleration", "expected " + std::to_string(n) + " values" +
                            (n ? " (" + order + ")" : "") + " for base kind " + kind + ", got " +
                            std::to_string(options.base_max_acceleration.size()));
  }
  std::vector<Variable> vars(n);
  for (std::size_t i = 0; i < n; ++i) {
    vars[i].name = names[i];
    vars[i].velocity = options.base_velocity.empty() ? defaults[i] : options.base_velocity[i];
    if (!options.base_max_acceleration.empty()) vars[i].max_acceleration = options.base_max_acceleration[i];
  }
  return vars;
}

/// urdfdom accepts joints that make a link its own ancestor (a joint from a link to itself, or a
/// loop of links beside the tree); walking up from the tip or down the tree would never end.
/// Linear: each link is walked once (1 = on the current walk, 2 = reaches the root).
Status check_acyclic(const urdf::ModelInterface& urdf_model) {
  std::map<const urdf::Link*, int> state;
  for (const auto& entry : urdf_model.links_) {
    std::vector<const urdf::Link*> walk;
    for (urdf::LinkConstSharedPtr l = entry.second; l; l = l->getParent()) {
      int& s = state[l.get()];
      if (s == 2) break;
      if (s == 1) {
        return invalid_argument("urdf: malformed URDF: link " + in_quotes(l->name) +
                                " is its own ancestor (the joints form a cycle)");
      }
      s = 1;
      walk.push_back(l.get());
    }
    for (const urdf::Link* l : walk) state[l] = 2;
  }
  return Status::Ok();
}

Result<RobotModel> import(const urdf::ModelInterface& urdf_model, const UrdfImportOptions& options) {
  const urdf::LinkConstSharedPtr root = urdf_model.getRoot();
  if (!root) return invalid_argument("urdf: malformed URDF: no root link");
  if (const Status st = check_acyclic(urdf_model); !st.ok()) return st.error();

  // --- base and tip links ---
  const std::string base_name = options.base_link.empty() ? root->name : options.base_link;
  const urdf::LinkConstSharedPtr base = urdf_model.getLink(base_name);
  if (!base) {
    return invalid_field("base_link", "no link named " + in_quotes(base_name) + " in URDF robot " +
                            in_quotes(urdf_model.getName()));
  }
  std::string tip_name = options.tip_link;
  if (tip_name.empty()) {
    TipSearch search;
    search.visit(*base, 0, 0);
    // Equally long chains that differ only in fixed frames after the same last moving joint
    // (ur5e.urdf: ee_link and tool0 on wrist_3_link) are resolved by the greatest link name, so
    // that the default is deterministic; different joints (two arms, two fingers) are ambiguous.
    const auto moving_joints_above = [&](const std::string& leaf) {
      std::vector<std::string> names;
      for (urdf::LinkConstSharedPtr l = urdf_model.getLink(leaf); l && l->name != base_name; l = l->getParent()) {
        if (!l->parent_joint) break;
        if (is_moving(*l->parent_joint)) names.push_back(l->parent_joint->name);
      }
      return names;
    };
    const std::vector<std::string> first_joints = moving_joints_above(search.best.front());
    bool same_joints = true;
    for (const auto& leaf : search.best) same_joints = same_joints && moving_joints_above(leaf) == first_joints;
    if (!same_joints) {
      std::string list;
      for (const auto& nm : search.best) list += (list.empty() ? "" : ", ") + in_quotes(nm);
      return invalid_field("tip_link", "not given and ambiguous: the longest chains below base_link " +
                              in_quotes(base_name) + " end at " + list + "; name one as tip_link");
    }
    tip_name = *std::max_element(search.best.begin(), search.best.end());
  }
  const urdf::LinkConstSharedPtr tip = urdf_model.getLink(tip_name);
  if (!tip) {
    return invalid_field("tip_link", "no link named " + in_quotes(tip_name) + " in URDF robot " +
                            in_quotes(urdf_model.getName()));
  }

  // --- the chain, tip upwards to base, then reversed ---
  std::vector<urdf::JointConstSharedPtr> chain;
  for (urdf::LinkConstSharedPtr link = tip; link->name != base_name;) {
    const urdf::LinkConstSharedPtr parent = link->getParent();
    if (!link->parent_joint || !parent) {
      return invalid_field("tip_link", "link " + in_quotes(tip_name) + " is not below base_link " +
                              in_quotes(base_name) + " (walking up from the tip reaches the root " +
                              in_quotes(link->name) + " without passing base_link)");
    }
    chain.push_back(link->parent_joint);
    link = parent;
  }
  std::vector<urdf::JointConstSharedPtr> ordered(chain.rbegin(), chain.rend());

  // --- variables and screws ---
  RobotModel model;
  model.name = options.name.empty() ? urdf_model.getName() : options.name;
  model.base_kind = options.base_kind;
  auto base_vars = base_variables(options);
  if (!base_vars.ok()) return std::move(base_vars).error();
  model.variables = std::move(base_vars).value();

  lie::SE3 base_T_link;  // frame of the current link at q = 0, in the base frame
  std::string joint_list;
  for (const auto& jp : ordered) {
    const urdf::Joint& j = *jp;
    const std::string where = "joint " + in_quotes(j.name) + " (" + joint_type_name(j.type) + ", " +
                              in_quotes(j.parent_link_name) + " -> " + in_quotes(j.child_link_name) + ")";
    if (j.mimic) {
      return invalid_argument("urdf: " + where + ": mimic joints are not supported (it mimics " +
                              in_quotes(j.mimic->joint_name) + "), but it lies on the chain " +
                              in_quotes(base_name) + " -> " + in_quotes(tip_name));
    }
    if (j.type == urdf::Joint::FLOATING || j.type == urdf::Joint::PLANAR ||
        j.type == urdf::Joint::UNKNOWN) {
      return invalid_argument("urdf: " + where + ": " + joint_type_name(j.type) +
                              " joints are not supported inside the chain " + in_quotes(base_name) +
                              " -> " + in_quotes(tip_name) +
                              " (model the mobile base with the base kind instead)");
    }
    const lie::SE3 origin = to_se3(j.parent_to_joint_origin_transform);
    if (!origin.matrix().allFinite()) return invalid_argument("urdf: " + where + ": <origin> is not finite");
    const lie::SE3 base_T_joint = base_T_link * origin;
    base_T_link = base_T_joint;
    if (!is_moving(j)) continue;

    const lie::Vec3 axis(j.axis.x, j.axis.y, j.axis.z);
    const double axis_norm = axis.norm();
    constexpr double kMinAxisNorm = 1e-9;  // below this the axis has no direction
    if (!std::isfinite(axis_norm) || axis_norm < kMinAxisNorm) {
      return invalid_argument("urdf: " + where + ": <axis xyz> must be a non-zero finite vector, got (" +
                              std::to_string(axis.x()) + ", " + std::to_string(axis.y()) + ", " +
                              std::to_string(axis.z()) + ")");
    }
    const lie::Vec3 w = base_T_joint.rotation() * (axis / axis_norm);
    const lie::Vec3& p = base_T_joint.translation();
    Joint joint;
    Variable var;
    var.name = j.name;
    if (j.type == urdf::Joint::PRISMATIC) {
      joint.type = JointType::kPrismatic;
      joint.screw = lie::twist(lie::Vec3::Zero(), w);
    } else {
      joint.type = JointType::kRevolute;
      joint.screw = lie::twist(w, -w.cross(p));  // [MR] Eq. (4.15)
    }
    if (j.type != urdf::Joint::CONTINUOUS) {
      if (!j.limits) return invalid_argument("urdf: " + where + ": <limit> is required");
      if (!(j.limits->lower <= j.limits->upper)) {
        return invalid_argument("urdf: " + where + ": <limit> lower must be <= upper, got lower " +
                                std::to_string(j.limits->lower) + ", upper " +
                                std::to_string(j.limits->upper));
      }
      var.position = {j.limits->lower, j.limits->upper};
    }
    if (j.limits) {
      const double v = j.limits->velocity;
      if (!(v >= 0.0)) {
        return invalid_argument("urdf: " + where + ": <limit velocity> must be >= 0, got " + std::to_string(v));
      }
      if (v > 0.0) var.velocity = {-v, v};
    }
    model.joints.push_back(joint);
    model.variables.push_back(std::move(var));
    joint_list += (joint_list.empty() ? "" : ", ") + j.name;
  }
  if (model.joints.empty()) {
    return invalid_field("tip_link", "the chain from base_link " + in_quotes(base_name) + " to tip_link " +
                            in_quotes(tip_name) + " has no revolute, continuous or prismatic joint");
  }
  model.home = base_T_link;
  model.description = "imported from URDF robot " + in_quotes(urdf_model.getName()) + ", chain " +
                      base_name + " -> " + tip_name + " (" + joint_list + ")";

  if (const Status st = validate(model); !st.ok()) {
    return Error{st.error().code, "urdf import: " + st.error().message};
  }
  return model;
}

}  // namespace

Result<RobotModel> load_urdf(std::string_view urdf, const UrdfImportOptions& options) {
  if (!looks_like_xml(urdf)) {
    if (urdf.find_first_not_of(" \t\r\n") == std::string_view::npos) {
      return invalid_argument("urdf: empty (expected URDF XML text)");
    }
    return invalid_argument("urdf: expected URDF XML text, starting with '<'");
  }
  auto parsed = detail::parse_urdf_xml(std::string(urdf));
  if (!parsed.ok()) return std::move(parsed).error();
  auto result = import(*parsed.value(), options);
  // urdfdom's links own their children (shared_ptr): links that form a cycle would keep each
  // other alive after the model is dropped (a leak per malformed request) unless cut here.
  for (auto& entry : parsed.value()->links_) {
    if (entry.second) entry.second->child_links.clear();
  }
  return result;
}

Result<RobotModel> load_urdf_file(const std::string& path, const UrdfImportOptions& options) {
  auto text = io::read_file(path, io::kMaxTextFileBytes);
  if (!text.ok()) {
    Error e = std::move(text).error();
    return Error{e.code, "urdf: " + e.message};
  }
  return load_urdf(*text, options);
}

}  // namespace slithers::model
