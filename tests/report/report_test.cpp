// Tests of the HTML page: structure (one polyline per series with one point per step), escaping of
// names, self-containedness, the metrics table against values computed here, and bad input.

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/report/report.hpp"
#include "synthetic.hpp"

namespace {

using namespace slithers;

std::size_t count(const std::string& haystack, const std::string& needle) {
  std::size_t n = 0;
  for (auto pos = haystack.find(needle); pos != std::string::npos; pos = haystack.find(needle, pos + 1)) ++n;
  return n;
}

struct PolylineInfo {
  std::string figure, series;
  std::size_t points = 0;        // pairs in the points attribute
  std::size_t declared = 0;      // data-points
};

/// The value of attribute `name` in the tag starting at `tag_start`, or "".
std::string attribute(const std::string& html, std::size_t tag_start, const std::string& name) {
  const std::size_t end = html.find('>', tag_start);
  const std::size_t at = html.find(" " + name + "=\"", tag_start);
  if (at == std::string::npos || at > end) return {};
  const std::size_t value = at + name.size() + 3;
  return html.substr(value, html.find('"', value) - value);
}

/// Every polyline of the page with the id of the <svg> it is in. Plain string search: libstdc++'s
/// std::regex recurses per character and overflows the stack on a long points attribute.
std::vector<PolylineInfo> polylines(const std::string& html) {
  std::vector<PolylineInfo> out;
  std::vector<std::pair<std::size_t, std::string>> svgs;
  for (auto pos = html.find("<svg class=\"plot"); pos != std::string::npos; pos = html.find("<svg class=\"plot", pos + 1))
    svgs.emplace_back(pos, attribute(html, pos, "id"));
  const std::string poly = "<polyline class=\"series\"";
  for (auto pos = html.find(poly); pos != std::string::npos; pos = html.find(poly, pos + 1)) {
    PolylineInfo p;
    for (const auto& [start, id] : svgs)
      if (start < pos) p.figure = id;
    p.series = attribute(html, pos, "data-series");
    p.declared = std::stoul(attribute(html, pos, "data-points"));
    const std::string pts = attribute(html, pos, "points");
    p.points = static_cast<std::size_t>(std::count(pts.begin(), pts.end(), ','));
    out.push_back(p);
  }
  return out;
}

/// "%.4g" with the report's minus sign, as the tables print numbers.
std::string g4(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.4g", v);
  std::string s = b;
  if (s[0] == '-') s.replace(0, 1, "\u2212");
  return s;
}

struct Case {
  model::RobotModel model;
  std::vector<optim::StepResult> steps;
  metrics::Metrics metrics;
};

Case make_case(model::RobotModel m, std::size_t n) {
  Case c{std::move(m), {}, {}};
  c.steps = slithers::testing::synthetic_helix(c.model, n);
  c.metrics = metrics::compute(c.model, c.steps, optim::zero_state(c.model));
  return c;
}

std::string render(const Case& c, const report::ReportSettings& s = {}) {
  auto html = report::render_html(c.model, c.steps, c.metrics, s);
  EXPECT_TRUE(html.ok()) << (html.ok() ? "" : html.error().message);
  return html.ok() ? *html : std::string();
}

}  // namespace

TEST(ReportHtml, EveryPolylineHasOnePointPerStep) {
  const Case c = make_case(model::husky_ur5e(), 200);
  const std::string html = render(c);
  const auto lines = polylines(html);
  // path: 3 + 2, errors: 2 x (log, linear), base: 1 + 1 (differential drive), joints: 6, solver: 2.
  EXPECT_EQ(lines.size(), 5u + 4u + 2u + 6u + 2u);
  for (const auto& p : lines) {
    EXPECT_EQ(p.points, 200u) << p.figure << " / " << p.series;
    EXPECT_EQ(p.declared, 200u) << p.figure << " / " << p.series;
  }
  std::map<std::string, int> per_figure;
  for (const auto& p : lines) ++per_figure[p.figure];
  EXPECT_EQ(per_figure["fig-path-top"], 3);
  EXPECT_EQ(per_figure["fig-path-side"], 2);
  EXPECT_EQ(per_figure["fig-pos-err-log"], 1);
  EXPECT_EQ(per_figure["fig-rot-err-lin"], 1);
  EXPECT_EQ(per_figure["fig-base-linear"], 1);
  EXPECT_EQ(per_figure["fig-base-angular"], 1);
  EXPECT_EQ(per_figure["fig-joints"], 6);
}

TEST(ReportHtml, JointsAreNamedInTheLegend) {
  const Case c = make_case(model::husky_ur5e(), 30);
  const std::string html = render(c);
  for (const char* name : {"shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"}) {
    EXPECT_NE(html.find("data-series=\"" + std::string(name) + "\""), std::string::npos) << name;
    EXPECT_NE(html.find("dy=\"0.35em\">" + std::string(name) + "</text>"), std::string::npos) << name;
  }
}

TEST(ReportHtml, HolonomicBaseHasLateralVelocityAndTranslationRows) {
  const Case c = make_case(model::holonomic_ur5e(), 40);
  const std::string html = render(c);
  const auto lines = polylines(html);
  std::size_t linear = 0;
  for (const auto& p : lines) if (p.figure == "fig-base-linear") ++linear;
  EXPECT_EQ(linear, 2u);
  EXPECT_NE(html.find("lateral vy (base_vy)"), std::string::npos);
  EXPECT_NE(html.find("Max translation velocity"), std::string::npos);
  EXPECT_NE(html.find("Max translation jerk"), std::string::npos);
  const Case nh = make_case(model::husky_ur5e(), 40);
  EXPECT_EQ(render(nh).find("Max translation velocity"), std::string::npos);
}

TEST(ReportHtml, FixedBaseHasNoBaseFigures) {
  model::RobotModel m;
  m.name = "ur5e_fixed";
  m.base_kind = model::BaseKind::kFixed;
  model::append_ur5e_arm(m, lie::Vec3::Zero());
  ASSERT_EQ(m.num_variables(), 6);
  const Case c = make_case(m, 25);
  const std::string html = render(c);
  EXPECT_EQ(html.find("id=\"fig-base-linear\""), std::string::npos);
  EXPECT_NE(html.find("Fixed base: no base velocities."), std::string::npos);
  for (const auto& p : polylines(html)) EXPECT_EQ(p.points, 25u) << p.figure;
}

TEST(ReportHtml, MetricsTableShowsValuesComputedHere) {
  const Case c = make_case(model::husky_ur5e(), 200);
  // Independent RMSE of the synthetic errors.
  double se = 0.0, sr = 0.0;
  for (const auto& s : c.steps) {
    se += s.position_error * s.position_error;
    sr += s.rotation_error * s.rotation_error;
  }
  const double pos_rmse = std::sqrt(se / 200.0), rot_rmse = std::sqrt(sr / 200.0);
  ASSERT_NEAR(c.metrics.whole.position_rmse, pos_rmse, 1e-12);
  const std::string html = render(c);
  const auto row = [&](const std::string& name) {
    const auto at = html.find("<td>" + name + "</td>");
    EXPECT_NE(at, std::string::npos) << name;
    return at == std::string::npos ? std::string() : html.substr(at, html.find("</tr>", at) - at);
  };
  EXPECT_NE(row("Position RMSE").find(">" + g4(pos_rmse) + "<"), std::string::npos) << row("Position RMSE");
  EXPECT_NE(row("Rotation RMSE").find(">" + g4(rot_rmse) + "<"), std::string::npos) << row("Rotation RMSE");
  EXPECT_NE(row("Max joint velocity").find(">" + g4(c.metrics.max_joint_velocity) + "<"), std::string::npos);
  EXPECT_NE(row("Max angular jerk").find(">" + g4(c.metrics.max_angular_jerk) + "<"), std::string::npos);
  for (const char* name : {"Computation time (mean per step)", "Max forward velocity", "Max angular velocity",
                           "Max forward acceleration", "Max angular acceleration", "Max forward jerk",
                           "Max joint acceleration", "Max joint jerk"})
    EXPECT_FALSE(row(name).empty()) << name;
  EXPECT_NE(html.find("steady state (t \u2265 2 s)"), std::string::npos);
}

TEST(ReportHtml, SettingsAreShown) {
  const Case c = make_case(model::husky_ur5e(), 20);
  optim::PlannerOptions o;
  o.dt = 0.1;
  auto resolved = optim::resolve(o, c.model);
  ASSERT_TRUE(resolved.ok());
  report::ReportSettings s;
  s.options = *resolved;
  s.path = "vertical_helix";
  s.extra = {{"server", "localhost:50051"}};
  const std::string html = render(c, s);
  EXPECT_NE(html.find("<td>geodesic</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>newton</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>0.1&nbsp;s</td>"), std::string::npos);
  EXPECT_NE(html.find("[25, 25, 25, 25, 25, 25]"), std::string::npos);
  EXPECT_NE(html.find("<th>server</th><td>localhost:50051</td>"), std::string::npos);
  EXPECT_NE(html.find("SLITHERS plan: husky_ur5e / vertical_helix"), std::string::npos);
  // Without options (a report from a CSV) the fields say so instead of inventing values.
  const std::string bare = render(c);
  EXPECT_EQ(count(bare, "<th>planner options</th><td><span class=\"na\">not recorded</span></td>"), 1u);
  EXPECT_EQ(bare.find("[25, 25, 25, 25, 25, 25]"), std::string::npos);
  EXPECT_EQ(count(html, "<th>lookahead (steps optimised together)</th><td>1 (greedy)</td>"), 1u);
  EXPECT_EQ(bare.find("lookahead"), std::string::npos);
  EXPECT_EQ(count(html, "<th>singularity margin</th><td>off</td>"), 1u);
  optim::PlannerOptions margin;
  margin.dt = 0.1;
  margin.singularity_weight = 1000.0;
  margin.singularity_margin = 0.1;
  s.options = *optim::resolve(margin, c.model);
  EXPECT_EQ(count(render(c, s), "<th>singularity margin</th><td>weight 1000, margin 0.1 rad</td>"), 1u);
}

TEST(ReportHtml, SettingsStateTheHorizonUsed) {
  Case c = make_case(model::husky_ur5e(), 20);
  optim::PlannerOptions o;
  o.dt = 0.1;
  o.lookahead = 5;
  auto resolved = optim::resolve(o, c.model);
  ASSERT_TRUE(resolved.ok()) << resolved.error().message;
  report::ReportSettings s;
  s.options = *resolved;
  // As a plan's last steps have it: the horizon shrinks to the goals left.
  for (std::size_t i = 0; i < c.steps.size(); ++i) c.steps[i].horizon = static_cast<int>(std::min<std::size_t>(5, c.steps.size() - i));
  EXPECT_EQ(count(render(c, s), "<th>lookahead (steps optimised together)</th><td>5; horizon 1 to 5 steps (shorter "
                                "where fewer goals were ahead)</td>"),
            1u);
  for (auto& step : c.steps) step.horizon = 5;
  EXPECT_EQ(count(render(c, s), "<th>lookahead (steps optimised together)</th><td>5; horizon 5 steps</td>"), 1u);
}

TEST(ReportHtml, NamesAreEscaped) {
  model::RobotModel m = model::husky_ur5e();
  m.name = "bot<script>alert(1)</script>";
  m.description = "a & b";
  m.variables[3].name = "lift\"<b>";
  const Case c = make_case(m, 10);
  report::ReportSettings s;
  s.path = "<img src=x onerror=alert(2)>";
  s.extra = {{"<k>", "<v>"}};
  const std::string html = render(c, s);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<img"), std::string::npos);
  EXPECT_EQ(html.find("lift\"<b>"), std::string::npos);
  EXPECT_EQ(html.find("<k>"), std::string::npos);
  EXPECT_NE(html.find("bot&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(html.find("data-series=\"lift&quot;&lt;b&gt;\""), std::string::npos);
  EXPECT_NE(html.find("&lt;img src=x onerror=alert(2)&gt;"), std::string::npos);
  EXPECT_NE(html.find("a &amp; b"), std::string::npos);
}

TEST(ReportHtml, IsSelfContained) {
  const Case c = make_case(model::husky_ur5e(), 50);
  const std::string html = render(c);
  EXPECT_EQ(html.find("http:"), std::string::npos);
  EXPECT_EQ(html.find("https:"), std::string::npos);
  EXPECT_EQ(html.find(" src="), std::string::npos);
  EXPECT_EQ(html.find(" href="), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
  // Every url() is a fragment reference inside the page (the clip paths).
  const std::regex url_re("url\\(([^)]*)\\)");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), url_re); it != std::sregex_iterator(); ++it)
    EXPECT_EQ((*it)[1].str().front(), '#') << (*it)[0];
  EXPECT_NE(html.find("Content-Security-Policy"), std::string::npos);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
}

TEST(ReportHtml, SectionsSelectTheContent) {
  const Case c = make_case(model::husky_ur5e(), 20);
  report::ReportSettings s;
  s.sections = {"joints"};
  const std::string html = render(c, s);
  EXPECT_NE(html.find("id=\"fig-joints\""), std::string::npos);
  EXPECT_EQ(html.find("id=\"fig-path-top\""), std::string::npos);
  EXPECT_EQ(html.find("id=\"metrics\""), std::string::npos);
  EXPECT_EQ(polylines(html).size(), 6u);
}

TEST(ReportHtml, LogScaleToggle) {
  const Case c = make_case(model::husky_ur5e(), 20);
  EXPECT_NE(render(c).find("id=\"errors-log\" class=\"toggle\" checked"), std::string::npos);
  report::ReportSettings s;
  s.log_errors = false;
  EXPECT_EQ(render(c, s).find("id=\"errors-log\" class=\"toggle\" checked"), std::string::npos);
}

TEST(ReportHtml, LongTrajectoriesAreThinned) {
  const Case c = make_case(model::husky_ur5e(), 5000);
  report::ReportSettings s;
  s.max_points = 1000;
  s.sections = {"errors"};
  for (const auto& p : polylines(render(c, s))) {
    EXPECT_LE(p.points, 1000u);
    EXPECT_GE(p.points, 300u);
    EXPECT_EQ(p.points, p.declared);
  }
}

TEST(ReportErrors, EmptyTrajectory) {
  const model::RobotModel m = model::husky_ur5e();
  auto r = report::render_html(m, {}, metrics::Metrics{}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Code::kInvalidArgument);
  EXPECT_NE(r.error().message.find("steps"), std::string::npos) << r.error().message;
}

TEST(ReportErrors, StepOfTheWrongSizeNamesTheStep) {
  Case c = make_case(model::husky_ur5e(), 10);
  c.steps[3].u = Eigen::VectorXd::Zero(7);
  std::ostringstream out;
  const Status st = report::write_html(out, c.model, c.steps, c.metrics, {});
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, Code::kInvalidArgument);
  EXPECT_EQ(st.error().message, "steps[3].u: expected 8 values, got 7");
  EXPECT_TRUE(out.str().empty());
}

TEST(ReportErrors, UnknownSection) {
  const Case c = make_case(model::husky_ur5e(), 10);
  report::ReportSettings s;
  s.sections = {"path", "plots"};
  auto r = report::render_html(c.model, c.steps, c.metrics, s);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("settings.sections[1]: unknown section 'plots'"), std::string::npos)
      << r.error().message;
}

TEST(ReportFile, WritesTheSameBytesAsRender) {
  const Case c = make_case(model::husky_ur5e(), 30);
  const auto dir = std::filesystem::temp_directory_path() / ("slithers_report_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "plan.html").string();
  ASSERT_TRUE(report::write_html_file(path, c.model, c.steps, c.metrics, {}).ok());
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes, render(c));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  std::filesystem::remove_all(dir);
}

TEST(ReportFile, MissingDirectoryIsNotFound) {
  const Case c = make_case(model::husky_ur5e(), 5);
  const Status st = report::write_html_file("/nonexistent-dir-slithers/plan.html", c.model, c.steps, c.metrics, {});
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, Code::kNotFound);
  EXPECT_NE(st.error().message.find("/nonexistent-dir-slithers/plan.html"), std::string::npos) << st.error().message;
  const Status empty = report::write_html_file("", c.model, c.steps, c.metrics, {});
  EXPECT_EQ(empty.error().code, Code::kInvalidArgument);
}
