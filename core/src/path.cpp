/// @file path.cpp
/// The paper's three path generators (PAPER.md "Paths") and validate(). The path CSV is in
/// path_csv.cpp.

#include "slithers/core/path/path.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>

namespace slithers::path {
namespace {

using lie::Mat3;
using lie::Vec3;

constexpr double kPi = 3.14159265358979323846;
/// validate(): largest |R^T R - I| entry accepted for a rotation built elsewhere.
constexpr double kOrthonormalTolerance = 1e-6;

// ---------------------------------------------------------------------------------------------
// Generators. PAPER.md "Paths": R0 = [[0,0,1],[1,0,0],[0,1,0]], R1 = [[-1,0,0],[0,0,1],[0,1,0]],
// Rz(theta) = rotation about world z.

Mat3 rz(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  Mat3 m;
  m << c, -s, 0.0,  //
      s, c, 0.0,    //
      0.0, 0.0, 1.0;
  return m;
}

Mat3 r0() {
  Mat3 m;
  m << 0.0, 0.0, 1.0,  //
      1.0, 0.0, 0.0,   //
      0.0, 1.0, 0.0;
  return m;
}

Mat3 r1() {
  Mat3 m;
  m << -1.0, 0.0, 0.0,  //
      0.0, 0.0, 1.0,    //
      0.0, 1.0, 0.0;
  return m;
}

/// Vertical helix: p = (a cos t, a sin t, b t + 0.5), R = Rz(t) R0.
lie::SE3 vertical_helix(double t, double a, double b) {
  return {rz(t) * r0(), Vec3(a * std::cos(t), a * std::sin(t), b * t + 0.5)};
}

/// Sine wave: p = (t + 2, 0.947, b sin(pi t / 2) + 0.5), R = R1 (a is unused by the formula).
lie::SE3 sine(double t, double /*a*/, double b) {
  return {r1(), Vec3(t + 2.0, 0.947, b * std::sin(kPi * t / 2.0) + 0.5)};
}

/// Horizontal helix: p = (b t + 1, a sin t + 0.5, 0.5 a cos t + a + 0.25), R = R0.
lie::SE3 horizontal_helix(double t, double a, double b) {
  return {r0(), Vec3(b * t + 1.0, a * std::sin(t) + 0.5, 0.5 * a * std::cos(t) + a + 0.25)};
}

struct Generator {
  std::string_view name;
  double default_a;
  double default_b;
  lie::SE3 (*pose)(double t, double a, double b);
};

constexpr std::array<Generator, 3> kGenerators = {{
    {"vertical_helix", 2.5, 0.0125, &vertical_helix},
    {"sine", 0.25, 0.25, &sine},
    {"horizontal_helix", 0.5, 1.0, &horizontal_helix},
}};

}  // namespace

std::vector<std::string> generator_names() {
  std::vector<std::string> names;
  names.reserve(kGenerators.size());
  for (const auto& g : kGenerators) names.emplace_back(g.name);
  return names;
}

Result<Path> generate(std::string_view name, const GeneratorParams& params, std::size_t max_samples) {
  const Generator* gen = nullptr;
  for (const auto& g : kGenerators) {
    if (g.name == name) gen = &g;
  }
  if (gen == nullptr) {
    return invalid_field(
        "name", fmt::format("unknown generator '{}', expected one of vertical_helix, sine, horizontal_helix", name));
  }
  if (!(params.dt > 0.0 && params.dt <= kMaxStepDuration)) {
    return invalid_field("dt", fmt::format("must be in (0, {}] s, got {}", kMaxStepDuration, params.dt));
  }
  if (!std::isfinite(params.duration) || params.duration < params.dt) {
    return invalid_field("duration",
                         fmt::format("must be finite and >= dt = {} (s), got {}", params.dt, params.duration));
  }
  // NaN selects the default; an infinity is an error.
  const double a = std::isnan(params.a) ? gen->default_a : params.a;
  const double b = std::isnan(params.b) ? gen->default_b : params.b;
  if (!std::isfinite(a)) return invalid_field("a", fmt::format("must be finite, got {}", a));
  if (!std::isfinite(b)) return invalid_field("b", fmt::format("must be finite, got {}", b));

  // round(duration/dt) samples; compare as a double first so that a huge ratio cannot overflow.
  const double ratio = std::round(params.duration / params.dt);
  if (!(ratio <= static_cast<double>(max_samples))) {
    return invalid_field("duration", fmt::format("duration / dt = {} samples, more than the limit of {}", ratio,
                                                 max_samples));
  }
  const auto n = static_cast<std::size_t>(ratio);
  Path out;
  out.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    // t = k dt, not a running sum, so that t carries one rounding only.
    const double t = static_cast<double>(k) * params.dt;
    out.push_back({t, gen->pose(t, a, b)});
  }
  return out;
}

Status validate(const Path& path) {
  if (path.empty()) return invalid_argument("must contain at least one pose, got 0");
  for (std::size_t i = 0; i < path.size(); ++i) {
    const TimedPose& p = path[i];
    const auto at = [i](std::string_view child) { return fmt::format("[{}].{}", i, child); };
    if (!std::isfinite(p.t)) return invalid_field(at("t"), fmt::format("must be finite, got {}", p.t));
    if (i > 0 && !(p.t > path[i - 1].t)) {
      return invalid_field(at("t"), fmt::format("times must strictly increase, got {} after {}", p.t, path[i - 1].t));
    }
    if (i > 0 && !(p.t - path[i - 1].t <= kMaxStepDuration)) {
      return invalid_field(at("t"), fmt::format("{} s after the previous pose (t = {}): a step lasts at most {} s",
                                                p.t - path[i - 1].t, path[i - 1].t, kMaxStepDuration));
    }
    if (!p.pose.translation().allFinite()) return invalid_field(at("pose.translation"), "must be finite");
    const Mat3& R = p.pose.rotation();
    if (!R.allFinite()) return invalid_field(at("pose.rotation"), "must be finite");
    const double off = (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff();
    if (!(off <= kOrthonormalTolerance)) {
      return invalid_field(at("pose.rotation"),
                           fmt::format("not orthonormal, max |R^T R - I| = {} > {}", off, kOrthonormalTolerance));
    }
    if (!(R.determinant() > 0.0)) {
      return invalid_field(at("pose.rotation"),
                           fmt::format("a reflection (det = {}), expected a rotation", R.determinant()));
    }
  }
  return Status::Ok();
}

}  // namespace slithers::path
