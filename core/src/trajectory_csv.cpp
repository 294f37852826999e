/// @file trajectory_csv.cpp
/// The trajectory CSV (schema in trajectory_csv.hpp): writer and a checking reader.

#include "csv_fields.hpp"
#include "slithers/core/io/file.hpp"
#include "slithers/core/io/trajectory_csv.hpp"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <istream>
#include <limits>
#include <optional>
#include <ostream>
#include <sstream>
#include <system_error>
#include <utility>

namespace slithers::io {
namespace {

/// A quaternion read back must have unit norm within this (the writer prints 17 digits, so a
/// larger error means the file was damaged or written at low precision); it is then normalised.
constexpr double kQuatNormTolerance = 1e-6;

constexpr std::array<std::string_view, 7> kPoseSuffixes = {"x", "y", "z", "qw", "qx", "qy", "qz"};
constexpr std::array<optim::StepStatus, 4> kStatuses = {
    optim::StepStatus::kConverged, optim::StepStatus::kBestEffort, optim::StepStatus::kMaxIterations,
    optim::StepStatus::kFailed};

/// Unit quaternion of a rotation with w >= 0; at w = 0 exactly (a rotation by pi) the first
/// non-zero of x, y, z is made positive, so that the sign is always determined.
Eigen::Quaterniond canonical_quaternion(const lie::Mat3& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  bool flip = q.w() < 0.0;
  if (q.w() == 0.0) {
    for (int i = 0; i < 3; ++i) {
      if (q.vec()[i] != 0.0) {
        flip = q.vec()[i] < 0.0;
        break;
      }
    }
  }
  if (flip) q.coeffs() = -q.coeffs();
  q.coeffs() = q.coeffs().array() + 0.0;  // -0 + 0 = +0: no "-0" in the file
  return q;
}

void put_pose(std::ostream& out, const lie::SE3& pose) {
  const lie::Vec3& t = pose.translation();
  const Eigen::Quaterniond q = canonical_quaternion(pose.rotation());
  const std::array<double, 7> v = {t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z()};
  for (double x : v) {
    out << ',';
    detail::put_number(out, x);
  }
}


/// One row being parsed: turns fields into values, or records the first error.
class RowReader {
 public:
  RowReader(std::string_view source, std::size_t line, const std::vector<std::string>& names,
            const std::vector<std::string_view>& fields)
      : source_(source), line_(line), names_(names), fields_(fields) {}

  double number() {
    const std::size_t c = next_++;
    if (error_) return 0.0;
    std::string_view f = fields_[c];
    if (f.size() > 1 && f.front() == '+' && f[1] != '-' && f[1] != '+') f.remove_prefix(1);
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
    if (f.empty() || ptr != f.data() + f.size() || (ec != std::errc() && ec != std::errc::result_out_of_range)) {
      fail(c, fmt::format("not a number: '{}'", fields_[c]));
    } else if (ec == std::errc::result_out_of_range || !std::isfinite(v)) {
      fail(c, fmt::format("not a finite number: '{}'", fields_[c]));
    }
    return v;
  }

  /// An empty cell (none), or a number in [0, 1].
  std::optional<double> optional_ratio() {
    if (error_) return std::nullopt;
    if (fields_[next_].empty()) {
      ++next_;
      return std::nullopt;
    }
    const std::size_t c = next_;
    const double v = number();
    if (error_) return std::nullopt;
    if (!(v >= 0.0 && v <= 1.0)) {
      fail(c, fmt::format("expected a ratio in [0, 1] or an empty cell, got '{}'", fields_[c]));
      return std::nullopt;
    }
    return v;
  }

  int count() {
    const std::size_t c = next_++;
    if (error_) return 0;
    const std::string_view f = fields_[c];
    long long v = 0;
    const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
    if (f.empty() || ec != std::errc() || ptr != f.data() + f.size() || v < 0 ||
        v > std::numeric_limits<int>::max()) {
      fail(c, fmt::format("expected a non-negative integer, got '{}'", f));
      return 0;
    }
    return static_cast<int>(v);
  }

  optim::StepStatus status() {
    const std::size_t c = next_++;
    if (error_) return optim::StepStatus::kFailed;
    for (const auto s : kStatuses) {
      if (fields_[c] == optim::to_string(s)) return s;
    }
    std::string expected;
    for (const auto s : kStatuses) {
      if (!expected.empty()) expected += ", ";
      expected += optim::to_string(s);
    }
    fail(c, fmt::format("unknown status '{}', expected one of {}", fields_[c], expected));
    return optim::StepStatus::kFailed;
  }

  lie::SE3 pose() {
    const std::size_t first = next_;
    std::array<double, 7> v{};
    for (double& x : v) x = number();
    if (error_) return {};
    Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    const double norm = q.norm();
    if (!(std::abs(norm - 1.0) <= kQuatNormTolerance)) {
      fail(first + 3, fmt::format("quaternion ({}..{}) has norm {}, expected 1 within {}", names_[first + 3],
                                  names_[first + 6], norm, kQuatNormTolerance));
      return {};
    }
    q.coeffs() /= norm;
    return {q.toRotationMatrix(), lie::Vec3(v[0], v[1], v[2])};
  }

  /// `active_bounds` (trajectory_csv.hpp), if the file has the column.
  std::vector<optim::ActiveBound> active_bounds(const model::RobotModel& model) {
    std::vector<optim::ActiveBound> out;
    items(model, [&](std::size_t c, int variable, optim::LimitKind kind, std::string_view last) {
      if (last != "lower" && last != "upper") {
        fail(c, fmt::format("expected lower or upper after the limit kind, got '{}'", last));
        return;
      }
      out.push_back({variable, kind, last == "upper"});
    });
    return out;
  }

  /// `start_outside` (trajectory_csv.hpp), if the file has the column.
  std::vector<optim::StateExcess> state_excess(const model::RobotModel& model) {
    std::vector<optim::StateExcess> out;
    items(model, [&](std::size_t c, int variable, optim::LimitKind kind, std::string_view last) {
      double v = 0.0;
      const auto [ptr, ec] = std::from_chars(last.data(), last.data() + last.size(), v);
      if (last.empty() || ec != std::errc() || ptr != last.data() + last.size() || !std::isfinite(v)) {
        fail(c, fmt::format("expected a finite amount after the limit kind, got '{}'", last));
        return;
      }
      out.push_back({variable, kind, v});
    });
    return out;
  }

  const std::optional<Error>& error() const { return error_; }

 private:
  /// Splits the next field into `<variable>:<kind>:<last>` items joined by ';'.
  template <typename F>
  void items(const model::RobotModel& model, F&& each) {
    const std::size_t c = next_++;
    if (error_) return;
    std::string_view f = fields_[c];
    while (!f.empty() && !error_) {
      const std::size_t end = std::min(f.find(';'), f.size());
      const std::string_view item = f.substr(0, end);
      f.remove_prefix(std::min(end + 1, f.size()));
      const std::size_t a = item.find(':');
      const std::size_t b = a == std::string_view::npos ? a : item.find(':', a + 1);
      if (b == std::string_view::npos) {
        fail(c, fmt::format("expected <variable>:<kind>:<value>, got '{}'", item));
        return;
      }
      const std::string_view name = item.substr(0, a);
      const int variable = model.index_of(name);
      if (variable < 0) {
        fail(c, fmt::format("unknown variable '{}' of model '{}'", name, model.name));
        return;
      }
      auto kind = optim::parse_limit_kind(item.substr(a + 1, b - a - 1));
      if (!kind) {
        fail(c, kind.error().message);
        return;
      }
      each(c, variable, *kind, item.substr(b + 1));
    }
  }

  void fail(std::size_t column, const std::string& what) {
    error_ = invalid_argument(fmt::format("{}:{}: column {} ({}): {}", source_, line_, column + 1, names_[column], what));
  }

  std::string_view source_;
  std::size_t line_;
  const std::vector<std::string>& names_;
  const std::vector<std::string_view>& fields_;
  std::size_t next_ = 0;
  std::optional<Error> error_;
};

}  // namespace

std::vector<std::string> trajectory_columns(const model::RobotModel& model) {
  std::vector<std::string> cols = {"step", "t"};
  for (const auto s : kPoseSuffixes) cols.push_back(fmt::format("base_{}", s));
  for (const auto& v : model.variables) cols.push_back(v.name);
  for (const auto s : kPoseSuffixes) cols.push_back(fmt::format("ee_{}", s));
  for (const auto s : kPoseSuffixes) cols.push_back(fmt::format("goal_{}", s));
  for (const char* c : {"pos_err_m", "rot_err_rad", "solve_time_us", "iterations", "status"}) cols.emplace_back(c);
  return cols;
}

namespace {

/// Columns appended after `status` (trajectory_csv.hpp); a file may end before any of them.
constexpr std::array<std::string_view, 3> kLimitColumns = {"active_bounds", "start_outside",
                                                           "singular_value_ratio"};

std::string variable_name(const model::RobotModel* model, int i) {
  if (model != nullptr && i >= 0 && i < model->num_variables()) return model->variables[static_cast<std::size_t>(i)].name;
  return fmt::format("u{}", i);
}

}  // namespace

std::string format_active_bounds(const std::vector<optim::ActiveBound>& bounds, const model::RobotModel* model) {
  std::string out;
  for (const auto& b : bounds) {
    if (!out.empty()) out += ';';
    out += fmt::format("{}:{}:{}", variable_name(model, b.variable), optim::to_string(b.kind),
                       b.upper ? "upper" : "lower");
  }
  return out;
}

std::string format_state_excess(const std::vector<optim::StateExcess>& excess, const model::RobotModel* model) {
  std::string out;
  for (const auto& x : excess) {
    if (!out.empty()) out += ';';
    std::array<char, 32> buf{};
    const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), x.amount, std::chars_format::general, 17);
    out += fmt::format("{}:{}:{}", variable_name(model, x.variable), optim::to_string(x.kind),
                       std::string_view(buf.data(), static_cast<std::size_t>(res.ptr - buf.data())));
  }
  return out;
}

void write_trajectory_header(std::ostream& out, const model::RobotModel& model) {
  const auto cols = trajectory_columns(model);
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (i > 0) out << ',';
    out << cols[i];
  }
  for (const auto c : kLimitColumns) out << ',' << c;
  out << '\n';
}

void write_trajectory_row(std::ostream& out, const optim::StepResult& step, const model::RobotModel& model) {
  out << step.step << ',';
  detail::put_number(out, step.t);
  put_pose(out, step.world_T_base);
  for (Eigen::Index i = 0; i < step.u.size(); ++i) {
    out << ',';
    detail::put_number(out, step.u[i]);
  }
  put_pose(out, step.world_T_ee);
  put_pose(out, step.world_T_goal);
  for (double x : {step.position_error, step.rotation_error, step.solve_time_us}) {
    out << ',';
    detail::put_number(out, x);
  }
  out << ',' << step.iterations << ',' << optim::to_string(step.status);
  out << ',' << format_active_bounds(step.active_bounds, &model) << ',' << format_state_excess(step.start_outside, &model)
      << ',';
  if (step.singular_value_ratio) detail::put_number(out, *step.singular_value_ratio);
  out << '\n';
}

Result<std::vector<optim::StepResult>> read_trajectory(std::istream& in, const model::RobotModel& model,
                                                       std::string_view source_name) {
  // Columns after `status` (a later writer's additions) are accepted and ignored.
  const std::vector<std::string> names = trajectory_columns(model);
  std::vector<std::string> header_names;
  std::vector<optim::StepResult> out;
  std::string line;
  std::size_t line_no = 0;
  bool have_header = false;
  bool has_bounds = false, has_excess = false, has_ratio = false;
  std::string_view view;
  std::vector<std::string_view> fields;
  while (detail::next_record(in, line, line_no, view, fields)) {

    if (!have_header) {
      for (std::size_t c = 0; c < names.size(); ++c) {
        if (c >= fields.size()) {
          return invalid_argument(fmt::format("{}:{}: header has {} columns, model '{}' needs {}: missing column {} ({})",
                                              source_name, line_no, fields.size(), model.name, names.size(), c + 1,
                                              names[c]));
        }
        if (fields[c] != names[c]) {
          return invalid_argument(fmt::format("{}:{}: header column {}: expected '{}' for model '{}', got '{}'",
                                              source_name, line_no, c + 1, names[c], model.name, fields[c]));
        }
      }
      header_names.assign(fields.begin(), fields.end());
      have_header = true;
      // The limit columns, where a file has them, come right after `status`, in this order.
      const std::size_t n = names.size();
      has_bounds = header_names.size() > n && header_names[n] == kLimitColumns[0];
      has_excess = has_bounds && header_names.size() > n + 1 && header_names[n + 1] == kLimitColumns[1];
      has_ratio = has_excess && header_names.size() > n + 2 && header_names[n + 2] == kLimitColumns[2];
      continue;
    }

    if (fields.size() != header_names.size()) {
      return invalid_argument(fmt::format("{}:{}: expected {} columns as in the header, got {}", source_name, line_no,
                                          header_names.size(), fields.size()));
    }
    RowReader row(source_name, line_no, header_names, fields);
    optim::StepResult s;
    s.step = row.count();
    s.t = row.number();
    s.world_T_base = row.pose();
    s.u.resize(model.num_variables());
    for (Eigen::Index i = 0; i < s.u.size(); ++i) s.u[i] = row.number();
    s.world_T_ee = row.pose();
    s.world_T_goal = row.pose();
    s.position_error = row.number();
    s.rotation_error = row.number();
    s.solve_time_us = row.number();
    s.iterations = row.count();
    s.status = row.status();
    if (has_bounds) s.active_bounds = row.active_bounds(model);
    if (has_excess) s.start_outside = row.state_excess(model);
    if (has_ratio) s.singular_value_ratio = row.optional_ratio();
    if (row.error()) return *row.error();
    out.push_back(std::move(s));
  }
  if (in.bad()) return invalid_argument(fmt::format("{}: read error after line {}", source_name, line_no));
  if (!have_header) {
    return invalid_argument(fmt::format("{}: empty file: expected the header row for model '{}'", source_name,
                                        model.name));
  }
  return out;
}

Result<std::vector<optim::StepResult>> read_trajectory_file(const std::string& file_path,
                                                            const model::RobotModel& model) {
  auto text = read_file(file_path, kMaxTextFileBytes);
  if (!text.ok()) return std::move(text).error();
  std::istringstream in(std::move(text).value());
  return read_trajectory(in, model, file_path);
}

}  // namespace slithers::io
