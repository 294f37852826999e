// Helpers shared by the conversion sources (not installed, not part of the API).
#pragma once

#include <fmt/format.h>
#include <google/protobuf/repeated_field.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>

#include "slithers/core/lie/se3.hpp"
#include "slithers/core/result.hpp"
#include "slithers/v1/planner.pb.h"

namespace slithers::convert::detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

inline std::string join(std::string_view field, std::string_view child) {
  if (field.empty()) return std::string(child);
  return fmt::format("{}.{}", field, child);
}

inline std::string indexed(std::string_view field, std::string_view child, int i) {
  return fmt::format("{}[{}]", join(field, child), i);
}

inline Error invalid(std::string_view field, std::string_view what) {
  return invalid_argument(fmt::format("{}: {}", field, what));
}

inline Result<lie::Vec3> vec3_from_proto(const v1::Vector3& v, std::string_view field) {
  const lie::Vec3 out(v.x(), v.y(), v.z());
  if (!out.allFinite()) return invalid(field, fmt::format("must be finite, got ({}, {}, {})", v.x(), v.y(), v.z()));
  return out;
}

inline void vec3_to_proto(const lie::Vec3& v, v1::Vector3* out) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}

inline Result<Eigen::VectorXd> vector_from_proto(const google::protobuf::RepeatedField<double>& values,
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

inline void vector_to_proto(const Eigen::Ref<const Eigen::VectorXd>& v, google::protobuf::RepeatedField<double>* out) {
  out->Clear();
  out->Reserve(static_cast<int>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) out->AddAlreadyReserved(v[i]);
}


}  // namespace slithers::convert::detail
