#pragma once
/// @file model_compare.hpp
/// Model equality for the store-and-reload checks of the fuzz targets: numbers by value (the
/// Protobuf JSON of -0 reads back as 0), the home rotation within 1e-12 (it travels as a
/// quaternion), everything else exactly.

#include <string>

#include "slithers/core/model/robot_model.hpp"

namespace slithers::fuzz {

/// Empty when equal, else the first difference.
inline std::string model_difference(const model::RobotModel& a, const model::RobotModel& b) {
  if (a.name != b.name) return "name";
  if (a.description != b.description) return "description";
  if (a.base_kind != b.base_kind) return "base_kind";
  if (a.variables.size() != b.variables.size()) return "number of variables";
  for (std::size_t i = 0; i < a.variables.size(); ++i) {
    const auto& x = a.variables[i];
    const auto& y = b.variables[i];
    const std::string at = "variables[" + std::to_string(i) + "]";
    if (x.name != y.name) return at + ".name";
    if (x.position.lower != y.position.lower || x.position.upper != y.position.upper) return at + ".position";
    if (x.velocity.lower != y.velocity.lower || x.velocity.upper != y.velocity.upper) return at + ".velocity";
    if (x.max_acceleration != y.max_acceleration) return at + ".max_acceleration";
  }
  if (a.joints.size() != b.joints.size()) return "number of joints";
  for (std::size_t i = 0; i < a.joints.size(); ++i) {
    if (a.joints[i].type != b.joints[i].type) return "joints[" + std::to_string(i) + "].type";
    if (a.joints[i].screw != b.joints[i].screw) return "joints[" + std::to_string(i) + "].screw";
  }
  if (a.home.translation() != b.home.translation()) return "home.position";
  if (!((a.home.rotation() - b.home.rotation()).cwiseAbs().maxCoeff() <= 1e-12)) return "home.orientation";
  return {};
}

}  // namespace slithers::fuzz
