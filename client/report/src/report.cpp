#include "slithers/report/report.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <limits>
#include <ostream>
#include <sstream>

#include "slithers/core/io/file.hpp"
#include "slithers/report/svg.hpp"

namespace slithers::report {
namespace {

using svg::escape;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kNotRecorded = "<span class=\"na\">not recorded</span>";

// ---------------------------------------------------------------------------------------------
// Formatting

/// 4 significant digits, Unicode minus, "–" for NaN (a metric that does not apply).
std::string num(double v, int significant = 4) {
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
  return "[" + num(i.lower) + ", " + num(i.upper) + "]";
}

// ---------------------------------------------------------------------------------------------
// The trajectory as columns

struct Columns {
  std::size_t n = 0;
  std::vector<double> t, goal_x, goal_y, goal_z, ee_x, ee_y, ee_z, base_x, base_y, base_z;
  std::vector<double> pos_err, rot_err, solve_us, iterations;
  std::vector<std::vector<double>> u;  ///< per variable
};

Columns columns_of(const model::RobotModel& model, const std::vector<optim::StepResult>& steps) {
  Columns c;
  c.n = steps.size();
  const auto nv = static_cast<std::size_t>(model.num_variables());
  c.u.assign(nv, {});
  for (auto& v : c.u) v.reserve(c.n);
  for (const auto& s : steps) {
    c.t.push_back(s.t);
    const lie::Vec3& g = s.world_T_goal.translation();
    const lie::Vec3& e = s.world_T_ee.translation();
    const lie::Vec3& b = s.world_T_base.translation();
    c.goal_x.push_back(g.x());
    c.goal_y.push_back(g.y());
    c.goal_z.push_back(g.z());
    c.ee_x.push_back(e.x());
    c.ee_y.push_back(e.y());
    c.ee_z.push_back(e.z());
    c.base_x.push_back(b.x());
    c.base_y.push_back(b.y());
    c.base_z.push_back(b.z());
    c.pos_err.push_back(s.position_error);
    c.rot_err.push_back(s.rotation_error);
    c.solve_us.push_back(s.solve_time_us);
    c.iterations.push_back(static_cast<double>(s.iterations));
    for (std::size_t j = 0; j < nv; ++j) c.u[j].push_back(s.u[static_cast<Eigen::Index>(j)]);
  }
  return c;
}

svg::Series series(std::string name, std::string id, std::size_t color, const std::vector<double>& x,
                   const std::vector<double>& y, std::string dash = "") {
  svg::Series s;
  s.name = std::move(name);
  s.id = std::move(id);
  const auto& p = svg::palette();
  s.color = p[color % p.size()];
  s.dash = std::move(dash);
  if (!s.dash.empty()) s.width = 1.3;
  s.x = x;
  s.y = y;
  return s;
}

std::string figure(const svg::Figure& f, const std::string& caption) {
  return "<figure>" + svg::render(f) + "<figcaption>" + caption + "</figcaption></figure>\n";
}

/// Variable kind for units: angular (rad) or linear (m) quantity.
bool is_angular(const model::RobotModel& model, int index) {
  if (index < model.num_base()) return index == 0;  // base: omega first, then linear velocities
  const int joint = index - model.num_base();
  return joint >= model.num_joints() ||
         model.joints[static_cast<std::size_t>(joint)].type == model::JointType::kRevolute;
}

std::string base_label(const model::RobotModel& model, int index) {
  const std::string& name = model.variables[static_cast<std::size_t>(index)].name;
  if (index == 0) return "angular \u03c9 (" + name + ")";
  if (model.base_kind == model::BaseKind::kHolonomic)
    return (index == 1 ? "forward vx (" : "lateral vy (") + name + ")";
  return "forward v (" + name + ")";
}

// ---------------------------------------------------------------------------------------------
// Sections

struct Page {
  const model::RobotModel& model;
  const std::vector<optim::StepResult>& steps;
  const metrics::Metrics& m;
  const ReportSettings& settings;
  Columns c;
  std::string robot, title;
};

svg::Figure base_figure(const Page& p, std::string id, std::string title, std::string x_title,
                        std::string y_title) {
  svg::Figure f;
  f.id = std::move(id);
  f.title = std::move(title);
  f.x_title = std::move(x_title);
  f.y_title = std::move(y_title);
  f.max_points = p.settings.max_points;
  return f;
}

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

void section_path(std::ostream& out, const Page& p) {
  const Columns& c = p.c;
  out << "<section id=\"path\"><h2>Path</h2><div class=\"grid\">";
  {
    svg::Figure f = base_figure(p, "fig-path-top", "Top view (x\u2013y)", "x (m)", "y (m)");
    f.equal_aspect = true;
    f.height = 440.0;
    // Reached under desired: where they coincide the dashes lie on the solid line.
    f.series.push_back(series("mobile base", "base-xy", 1, c.base_x, c.base_y));
    f.series.push_back(series("reached end effector", "ee-xy", 5, c.ee_x, c.ee_y));
    f.series.back().width = 3.0;
    f.series.push_back(series("desired end effector", "goal-xy", 7, c.goal_x, c.goal_y, "6 4"));
    f.markers.push_back({"first goal", c.goal_x.front(), c.goal_y.front(), "#009e73", "ring"});
    f.markers.push_back({"base after step 0", c.base_x.front(), c.base_y.front(), "#d55e00", "circle"});
    out << figure(f, "Top view, world frame, equal scale on both axes. Dashed: the goal path.");
  }
  {
    svg::Figure f = base_figure(p, "fig-path-side", "Side view (x\u2013z)", "x (m)", "z (m)");
    f.height = 440.0;
    f.series.push_back(series("reached end effector", "ee-xz", 5, c.ee_x, c.ee_z));
    f.series.back().width = 3.0;
    f.series.push_back(series("desired end effector", "goal-xz", 7, c.goal_x, c.goal_z, "6 4"));
    f.markers.push_back({"first goal", c.goal_x.front(), c.goal_z.front(), "#009e73", "ring"});
    out << figure(f, "Side view, world frame; z is stretched to show the height profile.");
  }
  out << "</div></section>\n";
}

/// One tracking-error plot. Position and rotation are drawn alike so that the two read side by
/// side: same x axis, same steady-state line, same y scale variant.
void error_figure(std::ostream& out, const Page& p, bool log, const std::string& id, std::string title,
                  std::string y_title, svg::Series s, const std::string& caption) {
  svg::Figure f = base_figure(p, id + (log ? "-log" : "-lin"), std::move(title), "t (s)", std::move(y_title));
  f.log_y = log;
  f.series.push_back(std::move(s));
  f.vlines.push_back({p.m.steady_start, "steady state \u2192"});
  out << figure(f, caption + (log ? " Zero is drawn on the bottom edge." : ""));
}

void section_errors(std::ostream& out, const Page& p) {
  const Columns& c = p.c;
  out << "<section id=\"errors\"><h2>Tracking error</h2>"
      << "<input type=\"checkbox\" id=\"errors-log\" class=\"toggle\""
      << (p.settings.log_errors ? " checked" : "") << "><label for=\"errors-log\">log scale</label>";
  for (const bool log : {true, false}) {
    out << "<div class=\"grid " << (log ? "variant-log" : "variant-lin") << "\">";
    error_figure(out, p, log, "fig-pos-err", "Position error over time", "position error (m)",
                 series("\u2016t_goal \u2212 t_ee\u2016", "pos-err", 0, c.t, c.pos_err),
                 "Euclidean distance between goal and reached position.");
    error_figure(out, p, log, "fig-rot-err", "Rotation error over time", "rotation error (rad)",
                 series("\u2016Log(R_goal\u1d40 R_ee)\u2016", "rot-err", 1, c.t, c.rot_err),
                 "Geodesic angle between goal and reached orientation.");
    out << "</div>";
  }
  out << "</section>\n";
}

void section_base(std::ostream& out, const Page& p) {
  const int nb = p.model.num_base();
  out << "<section id=\"base\"><h2>Base velocities</h2>";
  if (nb == 0) {
    out << "<p class=\"na\">Fixed base: no base velocities.</p></section>\n";
    return;
  }
  out << "<div class=\"grid\">";
  {
    svg::Figure f = base_figure(p, "fig-base-linear", "Linear base velocities", "t (s)", "velocity (m/s)");
    for (int j = 1; j < nb; ++j) {
      f.series.push_back(series(base_label(p.model, j), p.model.variables[static_cast<std::size_t>(j)].name,
                                static_cast<std::size_t>(j - 1), p.c.t, p.c.u[static_cast<std::size_t>(j)]));
    }
    out << figure(f, "In the base frame: x forward" +
                         std::string(nb > 2 ? ", y lateral." : " (differential drive)."));
  }
  {
    svg::Figure f = base_figure(p, "fig-base-angular", "Angular base velocity", "t (s)",
                                "angular velocity (rad/s)");
    f.series.push_back(series(base_label(p.model, 0), p.model.variables[0].name, 2, p.c.t, p.c.u[0]));
    out << figure(f, "About the base z axis.");
  }
  out << "</div></section>\n";
}

void section_joints(std::ostream& out, const Page& p) {
  const int nb = p.model.num_base();
  const int nv = p.model.num_variables();
  bool any_prismatic = false;
  for (const auto& j : p.model.joints) any_prismatic = any_prismatic || j.type == model::JointType::kPrismatic;
  svg::Figure f = base_figure(p, "fig-joints", "Arm joint positions", "t (s)",
                              any_prismatic ? "joint position (rad or m)" : "joint position (rad)");
  f.width = 1100.0;  // full page width: about 1:1 on a laptop screen
  f.height = 420.0;
  for (int j = nb; j < nv; ++j) {
    const std::string& name = p.model.variables[static_cast<std::size_t>(j)].name;
    f.series.push_back(series(name, name, static_cast<std::size_t>(j - nb), p.c.t, p.c.u[static_cast<std::size_t>(j)]));
  }
  out << "<section id=\"joints\"><h2>Arm joints</h2>";
  if (nv == nb) {
    out << "<p class=\"na\">The model has no arm joints.</p></section>\n";
    return;
  }
  out << figure(f, "One line per joint, named after the model's variables.") << "</section>\n";
}

void section_solver(std::ostream& out, const Page& p) {
  out << "<section id=\"solver\"><h2>Solver</h2><div class=\"grid\">";
  {
    svg::Figure f = base_figure(p, "fig-solve-time", "Solve time per step", "t (s)", "solve time (\u00b5s)");
    f.series.push_back(series("solve time", "solve-time", 4, p.c.t, p.c.solve_us));
    out << figure(f, "Wall time of each step's solve.");
  }
  {
    svg::Figure f = base_figure(p, "fig-iterations", "Iterations per step", "t (s)", "iterations");
    f.series.push_back(series("iterations", "iterations", 3, p.c.t, p.c.iterations));
    out << figure(f, "Solver iterations of each step.");
  }
  out << "</div></section>\n";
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

const char* const kStyle = R"css(
:root{--fg:#1d1d1f;--muted:#666;--line:#d9d9de;--bg:#fff;--panel:#f7f7f9}
*{box-sizing:border-box}
body{margin:0;font:15px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif;color:var(--fg);background:var(--bg)}
main{max-width:1200px;margin:0 auto;padding:16px 20px 40px}
header h1{font-size:1.5rem;margin:.3em 0 .1em}
header .sub{color:var(--muted);margin:0 0 .5em}
h2{font-size:1.2rem;margin:1.6em 0 .5em;padding-bottom:.2em;border-bottom:1px solid var(--line)}
h3{font-size:1rem;margin:1.2em 0 .4em}
.grid{display:grid;grid-template-columns:repeat(auto-fit,minmax(420px,1fr));gap:12px 20px}
figure{margin:0;background:var(--bg)}
figcaption{color:var(--muted);font-size:.85rem;margin:.2em 0 0 4px}
svg.plot{display:block;width:100%;height:auto;font-family:inherit}
svg.plot text{fill:var(--fg)}
svg.plot .frame{fill:#fff;stroke:var(--line)}
svg.plot .grid{stroke:#ececf0;stroke-width:1}
svg.plot .tick,svg.plot .domain{stroke:#555;stroke-width:1}
svg.plot .axis-title{font-size:13px}
svg.plot .vline line{stroke:#999;stroke-width:1}
svg.plot .vline text{fill:var(--muted)}
.cards{display:grid;grid-template-columns:repeat(auto-fit,minmax(145px,1fr));gap:10px}
.card{background:var(--panel);border:1px solid var(--line);border-radius:6px;padding:8px 12px}
.card .label{color:var(--muted);font-size:.8rem;letter-spacing:.02em}
.card .value{font-size:1.15rem;font-variant-numeric:tabular-nums;white-space:nowrap}
.card .note{color:var(--muted);font-size:.8rem}
table{border-collapse:collapse;margin:.4em 0;font-variant-numeric:tabular-nums}
th,td{padding:3px 10px;border-bottom:1px solid var(--line);text-align:left;vertical-align:top}
thead th{background:var(--panel)}
td.num,th.num{text-align:right;white-space:nowrap}
th.center{text-align:center}
td.unit{color:var(--muted);white-space:nowrap}
tr.group td{font-weight:600;background:var(--panel)}
table.settings th{font-weight:500;color:var(--muted);white-space:nowrap}
.na,.note{color:var(--muted)}
.toggle{margin:0 4px 8px 2px;vertical-align:middle}
.toggle+label{font-size:.9rem;color:var(--muted);vertical-align:middle}
#errors-log:checked~.variant-lin{display:none}
#errors-log:not(:checked)~.variant-log{display:none}
footer{color:var(--muted);font-size:.8rem;margin-top:2em}
@media print{.toggle,.toggle+label{display:none}}
)css";

Status check_input(const model::RobotModel& model, const std::vector<optim::StepResult>& steps,
                   const ReportSettings& settings) {
  if (steps.empty()) return invalid_argument("steps: no solved steps to report (expected at least 1, got 0)");
  if (model.num_variables() < model.num_base())
    return invalid_argument("model.variables: expected at least " + std::to_string(model.num_base()) +
                            " base variables, got " + std::to_string(model.num_variables()));
  if (model.num_variables() < model.num_base() + model.num_joints())
    return invalid_argument("model.variables: expected " + std::to_string(model.num_base() + model.num_joints()) +
                            " (base + joints), got " + std::to_string(model.num_variables()));
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (steps[i].u.size() != model.num_variables())
      return invalid_argument("steps[" + std::to_string(i) + "].u: expected " +
                              std::to_string(model.num_variables()) + " values, got " +
                              std::to_string(steps[i].u.size()));
  }
  const auto names = section_names();
  for (std::size_t i = 0; i < settings.sections.size(); ++i) {
    if (std::find(names.begin(), names.end(), settings.sections[i]) == names.end()) {
      std::string expected;
      for (const auto& n : names) expected += (expected.empty() ? "" : ", ") + n;
      return invalid_argument("settings.sections[" + std::to_string(i) + "]: unknown section '" +
                              settings.sections[i] + "' (expected one of " + expected + ")");
    }
  }
  return Status::Ok();
}

void write_page(std::ostream& out, Page& p) {
  const auto wanted = [&](const char* name) {
    return p.settings.sections.empty() ||
           std::find(p.settings.sections.begin(), p.settings.sections.end(), name) != p.settings.sections.end();
  };
  out << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
      // Self-contained by construction: the browser may load nothing from anywhere.
      << "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'; "
         "script-src 'unsafe-inline'; img-src data:\">"
      << "<meta name=\"generator\" content=\"slithers report\">"
      << "<title>" << escape(p.title) << "</title><style>" << kStyle << "</style></head>\n<body><main>\n";
  const double duration = p.c.t.back() - p.c.t.front();
  out << "<header><h1>" << escape(p.title) << "</h1><p class=\"sub\">robot <b>" << escape(p.robot) << "</b>";
  if (!p.settings.path.empty()) out << " \u00b7 path <b>" << escape(p.settings.path) << "</b>";
  out << " \u00b7 " << p.c.n << " steps, t = " << num(p.c.t.front()) << "\u2013" << num(p.c.t.back()) << " s ("
      << num(duration) << " s)";
  const double dt = p.settings.options ? p.settings.options->dt : p.settings.dt;
  if (!std::isnan(dt)) out << " \u00b7 dt = " << num(dt) << " s";
  out << "</p></header>\n";
  if (wanted("summary")) section_summary(out, p);
  if (wanted("path")) section_path(out, p);
  if (wanted("errors")) section_errors(out, p);
  if (wanted("base")) section_base(out, p);
  if (wanted("joints")) section_joints(out, p);
  if (wanted("solver")) section_solver(out, p);
  if (wanted("metrics")) section_metrics(out, p);
  if (wanted("settings")) section_settings(out, p);
  out << "<footer>Generated by slithers report. Self-contained: inline SVG and CSS, no network access "
         "needed. Hover a line for its name.</footer>\n</main></body></html>\n";
}

}  // namespace

std::vector<std::string> section_names() {
  return {"summary", "path", "errors", "base", "joints", "solver", "metrics", "settings"};
}

Result<std::string> render_html(const model::RobotModel& model, const std::vector<optim::StepResult>& steps,
                                const metrics::Metrics& metrics, const ReportSettings& settings) {
  if (Status st = check_input(model, steps, settings); !st.ok()) return st.error();
  Page page{model, steps, metrics, settings, columns_of(model, steps), {}, {}};
  page.robot = settings.robot.empty() ? model.name : settings.robot;
  page.title = settings.title;
  if (page.title.empty()) {
    page.title = "SLITHERS plan: " + page.robot;
    if (!settings.path.empty()) page.title += " / " + settings.path;
  }
  std::ostringstream out;
  write_page(out, page);
  return out.str();
}

Status write_html(std::ostream& out, const model::RobotModel& model, const std::vector<optim::StepResult>& steps,
                  const metrics::Metrics& metrics, const ReportSettings& settings) {
  Result<std::string> html = render_html(model, steps, metrics, settings);
  if (!html.ok()) return html.error();
  out << *html;
  if (!out) return Error{Code::kInternal, "report: writing to the output stream failed"};
  return Status::Ok();
}

Status write_html_file(const std::string& path, const model::RobotModel& model,
                       const std::vector<optim::StepResult>& steps, const metrics::Metrics& metrics,
                       const ReportSettings& settings) {
  if (path.empty()) return invalid_argument("report path: expected a file name, got an empty string");
  Result<std::string> html = render_html(model, steps, metrics, settings);
  if (!html.ok()) return html.error();
  if (Status st = io::write_file_atomic(path, *html); !st) {
    const int e = errno;
    const Code code = e == ENOENT ? Code::kNotFound : (e == EACCES || e == EPERM) ? Code::kPermissionDenied : Code::kInternal;
    return Error{code, "report path: " + st.error().message};
  }
  return Status::Ok();
}

}  // namespace slithers::report
