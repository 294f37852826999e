/// @file path.cpp
/// The paper's three path generators (PAPER.md "Paths"), the path CSV reader/writer and
/// validate().

#include "csv_fields.hpp"
#include "slithers/core/path/path.hpp"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <istream>
#include <ostream>
#include <system_error>

namespace slithers::path {
namespace {

using lie::Mat3;
using lie::Vec3;

constexpr double kPi = 3.14159265358979323846;
/// A quaternion read from a file may be off unit norm by this much; it is then normalised.
constexpr double kQuatNormTolerance = 1e-3;
/// validate(): largest |R^T R - I| entry accepted for a rotation built elsewhere.
constexpr double kOrthonormalTolerance = 1e-6;

constexpr std::array<std::string_view, 8> kColumns = {"t", "x", "y", "z", "qw", "qx", "qy", "qz"};
constexpr std::string_view kHeader = "t,x,y,z,qw,qx,qy,qz";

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

// ---------------------------------------------------------------------------------------------
// CSV helpers.


enum class ParseOutcome { kOk, kNotANumber, kNotFinite };

/// Parses a whole field as a double (an optional leading '+' is accepted).
ParseOutcome parse_double(std::string_view field, double& out) {
  if (field.size() > 1 && field.front() == '+' && field[1] != '-' && field[1] != '+') field.remove_prefix(1);
  if (field.empty()) return ParseOutcome::kNotANumber;
  const char* first = field.data();
  const char* last = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(first, last, out);
  if (ec == std::errc::result_out_of_range && ptr == last) return ParseOutcome::kNotFinite;
  if (ec != std::errc() || ptr != last) return ParseOutcome::kNotANumber;
  return std::isfinite(out) ? ParseOutcome::kOk : ParseOutcome::kNotFinite;
}

/// 17 significant digits: enough to read back the same double.
void put_number(std::ostream& out, double x) {
  std::array<char, 32> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), x, std::chars_format::general, 17);
  out.write(buf.data(), res.ptr - buf.data());
}

/// Unit quaternion of a rotation, w >= 0 (q and -q are one rotation; this picks one).
Eigen::Quaterniond canonical_quaternion(const Mat3& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  q.coeffs() = q.coeffs().array() + 0.0;  // -0 + 0 = +0: no "-0" in the file
  return q;
}

bool is_header(const std::vector<std::string_view>& fields) {
  if (fields.size() != kColumns.size()) return false;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (fields[i] != kColumns[i]) return false;
  }
  return true;
}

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
  if (!std::isfinite(params.dt) || params.dt <= 0.0) {
    return invalid_field("dt", fmt::format("must be finite and > 0 (s), got {}", params.dt));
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

Result<Path> read_csv(std::istream& in, std::string_view source_name) {
  const auto fail = [&](std::size_t line_no, const std::string& what) {
    return invalid_argument(fmt::format("{}:{}: {}", source_name, line_no, what));
  };

  Path out;
  std::string line;
  std::size_t line_no = 0;
  bool have_header = false;
  std::size_t previous_line = 0;
  std::string_view view;
  std::vector<std::string_view> fields;
  while (detail::next_record(in, line, line_no, view, fields)) {

    if (!have_header) {
      if (!is_header(fields)) {
        double ignored = 0.0;
        if (parse_double(fields.front(), ignored) == ParseOutcome::kOk) {
          return fail(line_no, fmt::format("missing header row: expected '{}' before the data", kHeader));
        }
        return fail(line_no, fmt::format("bad header: expected '{}', got '{}'", kHeader, view));
      }
      have_header = true;
      continue;
    }

    if (fields.size() != kColumns.size()) {
      return fail(line_no, fmt::format("expected {} columns ({}), got {}", kColumns.size(), kHeader, fields.size()));
    }
    std::array<double, 8> v{};
    for (std::size_t c = 0; c < kColumns.size(); ++c) {
      switch (parse_double(fields[c], v[c])) {
        case ParseOutcome::kOk: break;
        case ParseOutcome::kNotANumber:
          return fail(line_no, fmt::format("column {} ({}): not a number: '{}'", c + 1, kColumns[c], fields[c]));
        case ParseOutcome::kNotFinite:
          return fail(line_no, fmt::format("column {} ({}): not a finite number: '{}'", c + 1, kColumns[c], fields[c]));
      }
    }
    if (!out.empty() && !(v[0] > out.back().t)) {
      return fail(line_no, fmt::format("t = {} is not greater than the previous t = {} (line {}): times must "
                                       "strictly increase",
                                       v[0], out.back().t, previous_line));
    }
    Eigen::Quaterniond q(v[4], v[5], v[6], v[7]);
    const double norm = q.norm();
    if (!(std::abs(norm - 1.0) <= kQuatNormTolerance)) {
      return fail(line_no, fmt::format("quaternion (qw,qx,qy,qz) = ({}, {}, {}, {}) has norm {}, expected 1 "
                                       "within {}",
                                       v[4], v[5], v[6], v[7], norm, kQuatNormTolerance));
    }
    q.coeffs() /= norm;
    out.push_back({v[0], lie::SE3(q.toRotationMatrix(), Vec3(v[1], v[2], v[3]))});
    previous_line = line_no;
  }
  if (in.bad()) return invalid_argument(fmt::format("{}: read error after line {}", source_name, line_no));
  if (!have_header) {
    return invalid_argument(fmt::format("{}: empty file: expected the header row '{}' and at least one pose",
                                        source_name, kHeader));
  }
  if (out.empty()) return invalid_argument(fmt::format("{}: no poses after the header row", source_name));
  return out;
}

Result<Path> read_csv_file(const std::string& file_path) {
  std::ifstream in(file_path);
  if (!in) return Error{Code::kNotFound, fmt::format("cannot open path file '{}'", file_path)};
  return read_csv(in, file_path);
}

void write_csv(std::ostream& out, const Path& path) {
  out << kHeader << '\n';
  for (const auto& p : path) {
    const Vec3& x = p.pose.translation();
    const Eigen::Quaterniond q = canonical_quaternion(p.pose.rotation());
    const std::array<double, 8> row = {p.t, x.x(), x.y(), x.z(), q.w(), q.x(), q.y(), q.z()};
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c > 0) out << ',';
      put_number(out, row[c]);
    }
    out << '\n';
  }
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
