#pragma once
/// @file urdf.hpp
/// Robot models from URDF (parsed with urdfdom). The arm chain from base_link to tip_link becomes
/// screw axes in the base_link frame (space form) and a home pose; fixed joints are folded into
/// the neighbouring transforms. The mobile base is not part of URDF's chain: its kind and
/// velocity bounds come from the options.

#include <optional>
#include <string>
#include <string_view>

#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/result.hpp"

namespace slithers::model {

struct UrdfImportOptions {
  std::string name;       ///< model name; empty = the URDF robot's name
  std::string base_link;  ///< frame of the mobile base (the arm's chain starts here); empty = root link
  /// End effector; empty = the last link of the longest chain below base_link (a tie between
  /// chains with different joints is INVALID_ARGUMENT: name the tip).
  std::string tip_link;
  BaseKind base_kind = BaseKind::kFixed;
  /// Velocity bounds of the base variables, in order (omega, v) or (omega, vx, vy); empty = the
  /// defaults (omega in [-pi, pi] rad/s, linear in [-1, 1] m/s).
  std::vector<Interval> base_velocity;
  /// Optional acceleration bounds of the base variables (same order); empty = none.
  std::vector<double> base_max_acceleration;
};

/// Imports the URDF XML text `urdf` (a UTF-8 byte order mark and white space may precede the
/// first '<'). INVALID_ARGUMENT with a clear message for empty text or text that does not start
/// with '<', malformed XML, a missing link, a tip not below the base, mimic / floating / planar
/// joints in the chain. Reads no file.
/// An error about one of `options`' fields (base_link, tip_link, base_velocity,
/// base_max_acceleration) names it in Error::field; one about the text has no field and its
/// message starts with "urdf".
Result<RobotModel> load_urdf(std::string_view urdf, const UrdfImportOptions& options);

/// load_urdf on the contents of the file `path` (io::read_file, messages prefixed "urdf: "):
/// also NOT_FOUND for a missing file and INVALID_ARGUMENT for a directory or an unreadable file.
Result<RobotModel> load_urdf_file(const std::string& path, const UrdfImportOptions& options);

}  // namespace slithers::model
