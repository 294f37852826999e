/// @file path_csv.cpp
/// The path CSV (format in path_csv.hpp): a checking reader and a writer.

#include "csv_fields.hpp"
#include "slithers/core/io/file.hpp"
#include "slithers/core/io/path_csv.hpp"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <istream>
#include <ostream>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

namespace slithers::io {
namespace {

using lie::Mat3;
using lie::Vec3;
using path::Path;

/// A quaternion read from a file may be off unit norm by this much; it is then normalised.
constexpr double kQuatNormTolerance = 1e-3;

constexpr std::array<std::string_view, 8> kColumns = {"t", "x", "y", "z", "qw", "qx", "qy", "qz"};
constexpr std::string_view kHeader = "t,x,y,z,qw,qx,qy,qz";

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

Result<Path> read_path(std::istream& in, std::string_view source_name) {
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
    if (!out.empty() && !(v[0] - out.back().t <= path::kMaxStepDuration)) {
      return fail(line_no, fmt::format("t = {} is {} s after the previous t = {} (line {}): a step lasts at most {} s",
                                       v[0], v[0] - out.back().t, out.back().t, previous_line, path::kMaxStepDuration));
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

Result<Path> read_path_file(const std::string& file_path) {
  auto text = read_file(file_path, kMaxTextFileBytes);
  if (!text.ok()) return std::move(text).error();
  std::istringstream in(std::move(text).value());
  return read_path(in, file_path);
}

void write_path(std::ostream& out, const Path& path) {
  out << kHeader << '\n';
  for (const auto& p : path) {
    const Vec3& x = p.pose.translation();
    const Eigen::Quaterniond q = canonical_quaternion(p.pose.rotation());
    const std::array<double, 8> row = {p.t, x.x(), x.y(), x.z(), q.w(), q.x(), q.y(), q.z()};
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c > 0) out << ',';
      detail::put_number(out, row[c]);
    }
    out << '\n';
  }
}

}  // namespace slithers::io
