// The text sections: the summary cards, the metrics tables (Table I with the steady state, per
// variable) and the planner settings; with the number and "not recorded" formats they print.

#include "page.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include "slithers/report/svg.hpp"

namespace slithers::report::detail {

using svg::escape;

std::string num(double v, int significant) {
  if (std::isnan(v)) return "\u2013";
  if (std::isinf(v)) return v > 0 ? "\u221e" : "\u2212\u221e";
  if (v == 0.0) return "0";
  char format[16];
  std::snprintf(format, sizeof format, "%%.%dg", significant);
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  std::string s = buffer;
  if (!s.empty() && s.front() == '-') s.replace(0, 1, "\u2212");
  return s;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kNotRecorded = "<span class=\"na\">not recorded</span>";

std::string list(const Eigen::VectorXd& values) {
  if (values.size() == 0) return kNotRecorded;
  std::string s = "[";
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (i > 0) s += ", ";
    s += num(values[i]);
  }
  return s + "]";
}

std::string text_or_na(const std::string& s) { return s.empty() ? std::string(kNotRecorded) : escape(s); }
std::string num_or_na(double v, const char* unit = "") {
  if (std::isnan(v)) return kNotRecorded;
  return num(v, 6) + (unit[0] != '\0' ? std::string("&nbsp;") + unit : "");
}

std::string interval(const model::Interval& i) {
  if (!i.bounded()) return "\u2013";
  // Built by appending: g++ 12 -O3 warns (-Wrestrict, a known false positive) on "[" + std::string.
  std::string s = "[";
  s += num(i.lower);
  s += ", ";
  s += num(i.upper);
  return s + "]";
}

/// Variable kind for units: angular (rad) or linear (m) quantity.
bool is_angular(const model::RobotModel& model, int index) {
  if (index < model.num_base()) return index == 0;  // base: omega first, then linear velocities
  const int joint = index - model.num_base();
  return joint >= model.num_joints() ||
         model.joints[static_cast<std::size_t>(joint)].type == model::JointType::kRevolute;
}

/// Largest value of a per-variable statistic over the steady window, for a set of indices.
double steady_max(const metrics::Metrics& m, const std::vector<int>& indices, double metrics::VariableStats::*field) {
  double best = kNaN;
  for (const int i : indices) {
    if (i < 0 || static_cast<std::size_t>(i) >= m.steady.variables.size()) continue;
    const double v = m.steady.variables[static_cast<std::size_t>(i)].*field;
    if (std::isnan(best) || v > best) best = v;
  }
  return best;
}

}  // namespace

void section_summary(std::ostream& out, const Page& p) {
  const auto card = [&](const std::string& label, const std::string& value, const std::string& note) {
    out << "<div class=\"card\"><div class=\"label\">" << label << "</div><div class=\"value\">" << value
        << "</div><div class=\"note\">" << note << "</div></div>";
  };
  const double duration = p.c.t.back() - p.c.t.front();
  out << "<section id=\"summary\"><div class=\"cards\">";
  card("steps", std::to_string(p.c.n), "over " + num(duration) + " s of path");
  card("position RMSE", num(p.m.whole.position_rmse) + " m",
       "steady state: " + num(p.m.steady.position_rmse) + " m");
  card("rotation RMSE", num(p.m.whole.rotation_rmse) + " rad",
       "steady state: " + num(p.m.steady.rotation_rmse) + " rad");
  card("max error, t \u2265 " + num(p.m.steady_start) + " s", num(p.m.steady.max_position_error) + " m",
       num(p.m.steady.max_rotation_error) + " rad (steady state)");
  card("solve time", num(p.m.median_solve_us) + " \u00b5s",
       "median per step; mean " + num(p.m.mean_solve_us) + " \u00b5s");
  card("converged", std::to_string(p.m.converged_steps) + " / " + std::to_string(p.c.n),
       std::to_string(p.m.bound_violations) + " bound violation" + (p.m.bound_violations == 1 ? "" : "s"));
  out << "</div></section>\n";
}

void section_metrics(std::ostream& out, const Page& p) {
  const metrics::Metrics& m = p.m;
  const int nb = p.model.num_base();
  const bool holonomic = p.model.base_kind == model::BaseKind::kHolonomic;
  std::vector<int> forward, lateral, angular, joints;
  if (nb > 0) angular.push_back(0);
  if (nb > 1) forward.push_back(1);
  if (holonomic && nb > 2) lateral.push_back(2);
  for (int j = nb; j < p.model.num_variables(); ++j) joints.push_back(j);
  using VS = metrics::VariableStats;

  const std::string steady = "steady state (t \u2265 " + num(m.steady_start) + " s)";
  out << "<section id=\"metrics\"><h2>Metrics</h2>"
      << "<p>The rows of the paper's Table I on proper definitions: Euclidean position error, geodesic "
         "rotation error, derivatives by plain backward finite differences over the solved steps.</p>"
      << "<table class=\"metrics\"><thead><tr><th>metric</th><th class=\"num\">whole path</th><th class=\"num\">"
      << steady << "</th><th>unit</th></tr></thead><tbody>";
  const auto row = [&](const std::string& name, double whole, double st, const char* unit) {
    out << "<tr><td>" << name << "</td><td class=\"num\">" << num(whole) << "</td><td class=\"num\">"
        << num(st) << "</td><td class=\"unit\">" << unit << "</td></tr>";
  };
  const auto group = [&](const std::string& name) {
    out << "<tr class=\"group\"><td colspan=\"4\">" << name << "</td></tr>";
  };
  group("Table I");
  row("Position RMSE", m.whole.position_rmse, m.steady.position_rmse, "m");
  row("Rotation RMSE", m.whole.rotation_rmse, m.steady.rotation_rmse, "rad");
  row("Computation time (mean per step)", m.mean_solve_us, kNaN, "\u00b5s");
  if (nb > 0) {
    row("Max forward velocity", m.max_forward_velocity, steady_max(m, forward, &VS::max_velocity), "m/s");
    if (holonomic)
      row("Max translation velocity", m.max_translation_velocity, steady_max(m, lateral, &VS::max_velocity), "m/s");
    row("Max angular velocity", m.max_angular_velocity, steady_max(m, angular, &VS::max_velocity), "rad/s");
    row("Max forward acceleration", m.max_forward_acceleration, steady_max(m, forward, &VS::max_acceleration), "m/s\u00b2");
    if (holonomic)
      row("Max translation acceleration", m.max_translation_acceleration,
          steady_max(m, lateral, &VS::max_acceleration), "m/s\u00b2");
    row("Max angular acceleration", m.max_angular_acceleration, steady_max(m, angular, &VS::max_acceleration), "rad/s\u00b2");
    row("Max forward jerk", m.max_forward_jerk, steady_max(m, forward, &VS::max_jerk), "m/s\u00b3");
    if (holonomic)
      row("Max translation jerk", m.max_translation_jerk, steady_max(m, lateral, &VS::max_jerk), "m/s\u00b3");
    row("Max angular jerk", m.max_angular_jerk, steady_max(m, angular, &VS::max_jerk), "rad/s\u00b3");
  }
  row("Max joint velocity", m.max_joint_velocity, steady_max(m, joints, &VS::max_velocity), "rad/s");
  row("Max joint acceleration", m.max_joint_acceleration, steady_max(m, joints, &VS::max_acceleration), "rad/s\u00b2");
  row("Max joint jerk", m.max_joint_jerk, steady_max(m, joints, &VS::max_jerk), "rad/s\u00b3");
  group("Tracking and solver");
  row("Largest position error", m.whole.max_position_error, m.steady.max_position_error, "m");
  row("Largest rotation error", m.whole.max_rotation_error, m.steady.max_rotation_error, "rad");
  row("Steps", static_cast<double>(m.whole.steps), static_cast<double>(m.steady.steps), "");
  row("Median solve time per step", m.median_solve_us, kNaN, "\u00b5s");
  row("99th percentile solve time", m.p99_solve_us, kNaN, "\u00b5s");
  row("Mean iterations per step", m.mean_iterations, kNaN, "");
  row("Converged steps", static_cast<double>(m.converged_steps), kNaN, "");
  row("Steps with a bound violation", static_cast<double>(m.bound_violations), kNaN, "");
  out << "</tbody></table>";

  // Per variable.
  out << "<h3>Per variable</h3><table class=\"metrics\"><thead><tr><th rowspan=\"2\">variable</th>"
      << "<th colspan=\"3\" class=\"center\">whole path</th><th colspan=\"3\" class=\"center\">" << steady << "</th><th rowspan=\"2\">units</th></tr>"
      << "<tr><th class=\"num\">max |vel|</th><th class=\"num\">max |acc|</th><th class=\"num\">max |jerk|</th>"
         "<th class=\"num\">max |vel|</th><th class=\"num\">max |acc|</th><th class=\"num\">max |jerk|</th></tr>"
         "</thead><tbody>";
  for (int j = 0; j < p.model.num_variables(); ++j) {
    const auto idx = static_cast<std::size_t>(j);
    const VS* w = idx < m.whole.variables.size() ? &m.whole.variables[idx] : nullptr;
    const VS* s = idx < m.steady.variables.size() ? &m.steady.variables[idx] : nullptr;
    const char* unit = is_angular(p.model, j) ? "rad/s, rad/s\u00b2, rad/s\u00b3" : "m/s, m/s\u00b2, m/s\u00b3";
    out << "<tr><td>" << escape(p.model.variables[idx].name) << "</td>";
    for (const VS* v : {w, s}) {
      out << "<td class=\"num\">" << (v ? num(v->max_velocity) : "\u2013") << "</td><td class=\"num\">"
          << (v ? num(v->max_acceleration) : "\u2013") << "</td><td class=\"num\">"
          << (v ? num(v->max_jerk) : "\u2013") << "</td>";
    }
    out << "<td class=\"unit\">" << unit << "</td></tr>";
  }
  out << "</tbody></table></section>\n";
}

namespace {

/// "1 (greedy)", or N with the range of the steps' horizons: "5; horizon 5 steps", or "5; horizon 1
/// to 5 steps (shorter where fewer goals were ahead)" when it shrank (the last steps of a path).
std::string horizon_text(int lookahead, const std::vector<optim::StepResult>& steps) {
  if (lookahead <= 1) return "1 (greedy)";
  int lo = lookahead, hi = 0;
  for (const auto& s : steps) {
    lo = std::min(lo, s.horizon);
    hi = std::max(hi, s.horizon);
  }
  const std::string n = std::to_string(lookahead);
  if (hi == 0) return n;
  if (lo == hi) return n + "; horizon " + std::to_string(hi) + (hi == 1 ? " step" : " steps");
  return n + "; horizon " + std::to_string(lo) + " to " + std::to_string(hi) +
         " steps (shorter where fewer goals were ahead)";
}

}  // namespace

void section_settings(std::ostream& out, const Page& p) {
  const ReportSettings& s = p.settings;
  const auto row = [&](const std::string& name, const std::string& value) {
    out << "<tr><th>" << name << "</th><td>" << value << "</td></tr>";
  };
  out << "<section id=\"settings\"><h2>Planner settings</h2><table class=\"settings\"><tbody>";
  row("robot", escape(p.robot) +
                   (p.model.description.empty() ? "" : " <span class=\"note\">(" + escape(p.model.description) + ")</span>"));
  row("base", escape(std::string(model::to_string(p.model.base_kind))) + ", " +
                  std::to_string(p.model.num_variables()) + " variables");
  row("path", text_or_na(s.path));
  if (!s.source.empty()) row("trajectory source", escape(s.source));
  if (s.options) {
    const optim::PlannerOptions& o = *s.options;
    row("dt", num_or_na(o.dt, "s"));
    row("\u03bb<sub>e</sub> (pose error [rx, ry, rz, x, y, z])", list(o.lambda_e));
    row("\u03bb<sub>v</sub> (motion, per variable)", list(o.lambda_v));
    row("\u03bb<sub>p</sub> (posture, per variable)", list(o.lambda_p));
    row("posture", list(o.posture));
    row("\u03bb<sub>j</sub> (jerk)", num_or_na(o.lambda_j));
    row("error model", escape(std::string(optim::to_string(o.error_model))));
    row("algorithm", escape(std::string(optim::to_string(o.algorithm))));
    row("tolerance", num_or_na(o.tolerance));
    row("max iterations per step", std::to_string(o.max_iterations));
    row("lookahead (steps optimised together)", horizon_text(o.lookahead, p.steps));
    row("singularity margin",
        o.singularity_weight > 0.0
            ? "weight " + num(o.singularity_weight) + ", margin " + num(o.singularity_margin) + " rad"
            : std::string("off"));
  } else {
    row("dt", num_or_na(s.dt, "s"));
    row("planner options", kNotRecorded);
  }
  for (const auto& [name, value] : s.extra) row(escape(name), escape(value));
  out << "</tbody></table>";

  // The model's variables with their bounds and (when recorded per variable) their weights.
  const auto nv = static_cast<std::size_t>(p.model.num_variables());
  const auto per_var = [&](const Eigen::VectorXd optim::PlannerOptions::*field, std::size_t j) {
    if (!s.options) return std::string("\u2013");
    const Eigen::VectorXd& v = (*s.options).*field;
    return static_cast<std::size_t>(v.size()) == nv ? num(v[static_cast<Eigen::Index>(j)]) : std::string("\u2013");
  };
  out << "<h3>Variables</h3><table class=\"metrics\"><thead><tr><th>#</th><th>variable</th><th>kind</th>"
         "<th>position bounds</th><th>velocity bounds</th><th>max |acc|</th><th>\u03bb<sub>v</sub></th>"
         "<th>\u03bb<sub>p</sub></th><th>posture</th></tr></thead><tbody>";
  for (std::size_t j = 0; j < nv; ++j) {
    const auto& v = p.model.variables[j];
    const int i = static_cast<int>(j);
    std::string kind;
    if (i < p.model.num_base()) {
      kind = i == 0 ? "base angular velocity (rad/s)" : "base linear velocity (m/s)";
    } else {
      kind = is_angular(p.model, i) ? "revolute joint (rad)" : "prismatic joint (m)";
    }
    out << "<tr><td class=\"num\">" << j << "</td><td>" << escape(v.name) << "</td><td>" << kind
        << "</td><td class=\"num\">" << interval(v.position) << "</td><td class=\"num\">" << interval(v.velocity)
        << "</td><td class=\"num\">" << (std::isinf(v.max_acceleration) ? "\u2013" : num(v.max_acceleration))
        << "</td><td class=\"num\">" << per_var(&optim::PlannerOptions::lambda_v, j) << "</td><td class=\"num\">"
        << per_var(&optim::PlannerOptions::lambda_p, j) << "</td><td class=\"num\">"
        << per_var(&optim::PlannerOptions::posture, j) << "</td></tr>";
  }
  out << "</tbody></table></section>\n";
}

}  // namespace slithers::report::detail
