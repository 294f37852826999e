// The figure sections: path views, tracking errors, base velocities, arm joints, solver effort.

#include "page.hpp"

#include <cstddef>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "slithers/report/svg.hpp"

namespace slithers::report::detail {
namespace {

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

std::string base_label(const model::RobotModel& model, int index) {
  const std::string& name = model.variables[static_cast<std::size_t>(index)].name;
  if (index == 0) return "angular \u03c9 (" + name + ")";
  if (model.base_kind == model::BaseKind::kHolonomic)
    return (index == 1 ? "forward vx (" : "lateral vy (") + name + ")";
  return "forward v (" + name + ")";
}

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

}  // namespace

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

}  // namespace slithers::report::detail
