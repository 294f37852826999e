#include "cli_common.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iostream>

#include "slithers/core/io/file.hpp"

namespace slithers::cli {

std::string exit_code_help() {
  return "Exit codes:\n"
         "  0  success\n"
         "  1  the operation failed (a path of a batch, health not SERVING)\n"
         "  2  bad command line\n"
         "  3  server unreachable\n"
         "  4  unknown robot (NOT_FOUND)\n"
         "  5  request rejected by the server (the message names the field), also a missing, unknown\n"
         "     or read-only token (UNAUTHENTICATED, PERMISSION_DENIED)\n"
         "  6  invalid or missing local file (the message names the line)\n"
         "  7  server error (INTERNAL)\n"
         "  8  deadline exceeded\n"
         "  9  plan-batch --fail-on-unconverged: a path has steps not converged in its steady state\n"
         "  130 interrupted (SIGINT/SIGTERM): the plans in flight were cancelled\n";
}

int exit_code_for(Code code) {
  switch (code) {
    case Code::kOk: return kExitOk;
    case Code::kUnavailable: return kExitUnreachable;
    case Code::kNotFound: return kExitNotFound;
    case Code::kInvalidArgument:
    case Code::kFailedPrecondition:
    case Code::kResourceExhausted:
    case Code::kAlreadyExists:
    case Code::kPermissionDenied:
    case Code::kUnauthenticated: return kExitRejected;
    case Code::kDeadlineExceeded: return kExitTimeout;
    case Code::kCancelled: return kExitFailure;
    case Code::kInternal: return kExitServerError;
  }
  return kExitFailure;
}

int report_error(std::string_view what, const Error& error, std::string_view server) {
  std::string msg;
  switch (error.code) {
    case Code::kUnavailable:
      msg = fmt::format("{}: cannot reach the server at {} (UNAVAILABLE): {}\n"
                        "  hint: is slithers-server running there? set the address with --server; a TLS server\n"
                        "  needs --tls-ca (and --tls-cert/--tls-key for mutual TLS), a plaintext one none of them",
                        what, server, error.message);
      break;
    case Code::kUnauthenticated:
      msg = fmt::format("{}: not authenticated by {} (UNAUTHENTICATED): {}\n"
                        "  hint: pass the bearer token with --token-file FILE or the SLITHERS_TOKEN environment "
                        "variable",
                        what, server, error.message);
      break;
    case Code::kPermissionDenied:
      msg = fmt::format("{}: not allowed by {} (PERMISSION_DENIED): {}\n"
                        "  hint: changing models needs a token with the write role",
                        what, server, error.message);
      break;
    case Code::kNotFound:
      msg = fmt::format("{}: {} (NOT_FOUND)", what, error.message);
      break;
    case Code::kDeadlineExceeded:
      msg = fmt::format("{}: deadline exceeded talking to {}: {}", what, server, error.message);
      break;
    default:
      msg = fmt::format("{}: {} ({})", what, error.message, code_name(error.code));
  }
  std::cerr << "slithers: error: " << msg << "\n";
  return exit_code_for(error.code);
}

int report_file_error(const Error& error) {
  std::cerr << "slithers: error: " << error.message << "\n";
  if (error.code == Code::kInternal) return kExitFailure;
  return kExitBadFile;
}

int usage_error(const Error& error) {
  std::cerr << "slithers: error: " << error.message << "\n";
  return kExitUsage;
}

Result<std::string> read_text_file(const std::string& path) { return io::read_file(path, io::kMaxTextFileBytes); }

Status write_text_file(const std::string& path, std::string_view text) { return io::write_file_atomic(path, text); }

namespace {

std::vector<std::string_view> split_list(std::string_view text) {
  std::vector<std::string_view> parts;
  std::size_t i = 0;
  auto is_sep = [](char c) { return c == ',' || c == ' ' || c == '\t' || c == ';'; };
  while (i < text.size()) {
    while (i < text.size() && is_sep(text[i])) ++i;
    std::size_t j = i;
    while (j < text.size() && !is_sep(text[j])) ++j;
    if (j > i) parts.push_back(text.substr(i, j - i));
    i = j;
  }
  return parts;
}

/// `list` unless it is an error or its length is not `expected`.
template <typename List>
Result<List> with_count(Result<List> list, std::string_view flag, int expected, std::string_view noun,
                        std::string_view what) {
  if (list && static_cast<int>(list->size()) != expected)
    return invalid_argument(fmt::format("{}: expected {} {} {}, got {}", flag, expected, noun, what, list->size()));
  return list;
}

Result<double> parse_number(std::string_view s, std::string_view flag) {
  // std::from_chars for double (GCC 12 has it); accepts inf/nan, which we reject below.
  double v = 0.0;
  const char* first = s.data();
  const char* last = s.data() + s.size();
  if (!s.empty() && s.front() == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last)
    return invalid_argument(fmt::format("{}: '{}' is not a number", flag, s));
  return v;
}

}  // namespace

Result<std::vector<double>> parse_list(std::string_view text, std::string_view flag) {
  std::vector<double> out;
  for (const auto part : split_list(text)) {
    auto v = parse_number(part, flag);
    if (!v) return std::move(v).error();
    if (!std::isfinite(*v)) return invalid_argument(fmt::format("{}: '{}' is not finite", flag, part));
    out.push_back(*v);
  }
  if (out.empty()) return invalid_argument(fmt::format("{}: expected at least one number", flag));
  return out;
}

Result<std::vector<double>> parse_list(std::string_view text, std::string_view flag, int expected,
                                       std::string_view what) {
  return with_count(parse_list(text, flag), flag, expected, "values", what);
}

Result<Eigen::VectorXd> parse_weights(std::string_view text, std::string_view flag, int expected,
                                      std::string_view what) {
  auto list = parse_list(text, flag);
  if (!list) return std::move(list).error();
  const auto n = static_cast<int>(list->size());
  if (n != 1 && n != expected)
    return invalid_argument(fmt::format("{}: expected 1 or {} values ({}), got {}", flag, expected, what, n));
  Eigen::VectorXd v(expected);
  for (int i = 0; i < expected; ++i) v[i] = (*list)[static_cast<std::size_t>(n == 1 ? 0 : i)];
  return v;
}

Result<std::vector<model::Interval>> parse_intervals(std::string_view text, std::string_view flag) {
  std::vector<model::Interval> out;
  for (const auto part : split_list(text)) {
    const auto colon = part.find(':');
    model::Interval iv;
    if (colon == std::string_view::npos) {
      auto x = parse_number(part, flag);
      if (!x) return std::move(x).error();
      if (!std::isfinite(*x) || *x <= 0.0)
        return invalid_argument(fmt::format("{}: '{}': a symmetric bound must be finite and > 0", flag, part));
      iv.lower = -*x;
      iv.upper = *x;
    } else {
      auto lo = parse_number(part.substr(0, colon), flag);
      if (!lo) return std::move(lo).error();
      auto hi = parse_number(part.substr(colon + 1), flag);
      if (!hi) return std::move(hi).error();
      if (!std::isfinite(*lo) || !std::isfinite(*hi) || *lo > *hi)
        return invalid_argument(
            fmt::format("{}: '{}': expected finite LO:HI with LO <= HI", flag, part));
      iv.lower = *lo;
      iv.upper = *hi;
    }
    out.push_back(iv);
  }
  if (out.empty()) return invalid_argument(fmt::format("{}: expected LO:HI[,LO:HI...]", flag));
  return out;
}

Result<std::vector<model::Interval>> parse_intervals(std::string_view text, std::string_view flag, int expected,
                                                     std::string_view what) {
  return with_count(parse_intervals(text, flag), flag, expected, "intervals", what);
}

bool stdout_is_tty() { return ::isatty(STDOUT_FILENO) == 1; }

namespace {
std::string num(double v, std::string_view unit) {
  if (!std::isfinite(v)) return "n/a";
  return fmt::format("{:.4g} {}", v, unit);
}
}  // namespace

void print_metrics(std::ostream& out, const metrics::Metrics& m, std::size_t steps) {
  const auto& w = m.whole;
  const auto& s = m.steady;
  out << fmt::format("Metrics (Table I), {} steps\n", steps);
  auto row = [&out](std::string_view name, const std::string& value) {
    out << fmt::format("  {:<34} {}\n", name, value);
  };
  row("position RMSE", num(w.position_rmse, "m"));
  row("rotation RMSE", num(w.rotation_rmse, "rad"));
  row("max position error", num(w.max_position_error, "m"));
  row("max rotation error", num(w.max_rotation_error, "rad"));
  row("solve time mean / median / p99",
      fmt::format("{:.1f} / {:.1f} / {:.1f} us", m.mean_solve_us, m.median_solve_us, m.p99_solve_us));
  row("mean iterations per step", fmt::format("{:.2f}", m.mean_iterations));
  row("converged steps", fmt::format("{} of {}", m.converged_steps, steps));
  row("not converged in steady state", m.steady_unconverged_steps == 0
                                           ? std::string("0")
                                           : fmt::format("{} (t >= {:g} s: the run is not ok)",
                                                         m.steady_unconverged_steps, m.steady_start));
  row("bound violations", fmt::format("{}", m.bound_violations));
  auto triple = [&](std::string_view name, double v, double a, double j, std::string_view vu,
                    std::string_view au, std::string_view ju) {
    if (!std::isfinite(v) && !std::isfinite(a) && !std::isfinite(j)) return;
    row(name, fmt::format("{} / {} / {}", num(v, vu), num(a, au), num(j, ju)));
  };
  triple("max forward vel / acc / jerk", m.max_forward_velocity, m.max_forward_acceleration,
         m.max_forward_jerk, "m/s", "m/s^2", "m/s^3");
  triple("max translation vel / acc / jerk", m.max_translation_velocity, m.max_translation_acceleration,
         m.max_translation_jerk, "m/s", "m/s^2", "m/s^3");
  triple("max angular vel / acc / jerk", m.max_angular_velocity, m.max_angular_acceleration,
         m.max_angular_jerk, "rad/s", "rad/s^2", "rad/s^3");
  triple("max joint vel / acc / jerk", m.max_joint_velocity, m.max_joint_acceleration,
         m.max_joint_jerk, "rad/s", "rad/s^2", "rad/s^3");
  out << fmt::format("Steady state (t >= {:g} s), {} steps\n", m.steady_start, s.steps);
  row("position RMSE", num(s.position_rmse, "m"));
  row("rotation RMSE", num(s.rotation_rmse, "rad"));
  row("max position error", num(s.max_position_error, "m"));
  row("max rotation error", num(s.max_rotation_error, "rad"));
  row("max joint jerk", num(m.steady_max_joint_jerk, "rad/s^3"));
  row("max base jerk", num(m.steady_max_base_jerk, "(m or rad)/s^3"));
  if (!w.variables.empty()) {
    out << fmt::format("  {:<16} {:>12} {:>12} {:>12}\n", "variable", "max vel", "max acc", "max jerk");
    for (const auto& v : w.variables)
      out << fmt::format("  {:<16} {:>12.4g} {:>12.4g} {:>12.4g}\n", v.name, v.max_velocity,
                         v.max_acceleration, v.max_jerk);
  }
}

}  // namespace slithers::cli
