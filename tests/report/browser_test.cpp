// The report checked in a real browser: plans the paper's vertical helix (husky_ur5e, dt = 0.1 s,
// T = 20 s: 200 steps) with the core planner, renders the report, opens it in headless Chromium
// and checks what the browser made of it:
//  - no script error, no blocked resource (the page's CSP reports any attempt to load one);
//  - every figure's <svg> is laid out at a readable size at laptop width (1280 px), no horizontal
//    overflow, tick labels of a readable height;
//  - every polyline has as many points as the plan has steps, and the visible ones a non-empty
//    bounding box inside their figure;
//  - a screenshot is written (PNG of the window size, not blank).
// The checks run in a script injected into <head> of a copy of the report; it writes its findings
// into a <pre id="report-check"> that --dump-dom returns. Exit code 77 (ctest SKIP) when Chromium
// is not installed. Artifacts (report, DOM, screenshot) stay in the build tree for inspection.

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers/report/report.hpp"

namespace {

namespace fs = std::filesystem;
using namespace slithers;

constexpr int kWidth = 1280;
constexpr int kScreenshotHeight = 900;

std::string chromium() {
  // SLITHERS_CHROMIUM overrides the browser (a path that does not exist skips the test).
  if (const char* env = std::getenv("SLITHERS_CHROMIUM"); env != nullptr && *env != '\0')
    return fs::exists(env) ? std::string(env) : std::string();
  const std::string configured = SLITHERS_CHROMIUM;
  if (!configured.empty() && configured.find("NOTFOUND") == std::string::npos && fs::exists(configured))
    return configured;
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(p)) return p;
  return {};
}

fs::path artifacts() {
  const fs::path dir = SLITHERS_REPORT_ARTIFACTS;
  fs::create_directories(dir);
  return dir;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Runs headless Chromium on `html` with the given extra arguments; stdout/stderr to files.
int run_chromium(const fs::path& html, const std::string& args, const fs::path& out, const fs::path& err) {
  const fs::path profile = artifacts() / ("profile-" + out.stem().string());
  fs::remove_all(profile);
  fs::create_directories(profile);
  const std::string cmd =
      "timeout 120 " + quote(chromium()) +
      " --headless --no-sandbox --disable-gpu --no-first-run --disable-background-networking"
      " --disable-component-update --disable-sync --disable-quic --disable-dev-shm-usage"
      " --disable-extensions --hide-scrollbars --user-data-dir=" + quote(profile.string()) + " " + args +
      " " + quote("file://" + fs::absolute(html).string()) + " > " + quote(out.string()) + " 2> " +
      quote(err.string());
  const int rc = std::system(cmd.c_str());
  fs::remove_all(profile);
  return rc;
}

/// The check script: collects errors from the start, measures after load.
const char* const kCheckScript = R"js(<script>
(function(){
  var errors = [];
  window.addEventListener('error', function(e){
    errors.push('error ' + (e.message || ('resource ' + (e.target && (e.target.src || e.target.href || e.target.tagName)))));
  }, true);
  window.addEventListener('securitypolicyviolation', function(e){ errors.push('csp ' + e.blockedURI + ' ' + e.violatedDirective); });
  window.addEventListener('load', function(){
    var lines = [];
    errors.forEach(function(e){ lines.push(e.replace(/\s+/g, '_')); });
    var de = document.documentElement;
    lines.push('doc ' + de.scrollWidth + ' ' + de.clientWidth + ' ' + document.querySelectorAll('section').length);
    document.querySelectorAll('svg.plot').forEach(function(s){
      var r = s.getBoundingClientRect();
      var visible = s.getClientRects().length > 0 && r.width > 0;
      var vb = s.viewBox.baseVal;
      lines.push('svg ' + s.id + ' ' + (visible ? 1 : 0) + ' ' + r.width.toFixed(1) + ' ' + r.height.toFixed(1) + ' ' + vb.width + ' ' + vb.height);
      var label = s.querySelector('.tick-label');
      if (visible && label) lines.push('label ' + s.id + ' ' + label.getBoundingClientRect().height.toFixed(1));
      s.querySelectorAll('polyline.series').forEach(function(p){
        var b = visible ? p.getBBox() : {x:0, y:0, width:0, height:0};
        lines.push('polyline ' + s.id + ' ' + p.dataset.series + ' ' + p.points.numberOfItems + ' ' + (visible ? 1 : 0) + ' ' +
                   b.x.toFixed(1) + ' ' + b.y.toFixed(1) + ' ' + b.width.toFixed(1) + ' ' + b.height.toFixed(1));
      });
    });
    lines.push('tables ' + document.querySelectorAll('table').length + ' ' + document.querySelectorAll('td').length);
    var pre = document.createElement('pre');
    pre.id = 'report-check';
    pre.textContent = lines.join('\n');
    document.body.appendChild(pre);
  });
})();
</script>)js";

struct SvgInfo {
  bool visible = false;
  double width = 0, height = 0, vb_width = 0, vb_height = 0, label_height = 0;
};
struct PolyInfo {
  std::string figure, series;
  std::size_t points = 0;
  bool visible = false;
  double x = 0, y = 0, w = 0, h = 0;
};
struct Findings {
  std::vector<std::string> errors;
  std::map<std::string, SvgInfo> svgs;
  std::vector<PolyInfo> polylines;
  double scroll_width = 0, client_width = 0;
  int sections = 0, tables = 0, cells = 0;
  bool found = false;
};

Findings parse(const std::string& dom) {
  Findings f;
  const auto begin = dom.find("<pre id=\"report-check\">");
  if (begin == std::string::npos) return f;
  const auto text_begin = dom.find('>', begin) + 1;
  const auto end = dom.find("</pre>", text_begin);
  f.found = true;
  std::istringstream in(dom.substr(text_begin, end - text_begin));
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string kind;
    ls >> kind;
    if (kind == "error" || kind == "csp") {
      f.errors.push_back(line);
    } else if (kind == "doc") {
      ls >> f.scroll_width >> f.client_width >> f.sections;
    } else if (kind == "svg") {
      std::string id;
      int vis = 0;
      SvgInfo s;
      ls >> id >> vis >> s.width >> s.height >> s.vb_width >> s.vb_height;
      s.visible = vis != 0;
      f.svgs[id] = s;
    } else if (kind == "label") {
      std::string id;
      double h = 0;
      ls >> id >> h;
      f.svgs[id].label_height = h;
    } else if (kind == "polyline") {
      PolyInfo p;
      int vis = 0;
      ls >> p.figure >> p.series >> p.points >> vis >> p.x >> p.y >> p.w >> p.h;
      p.visible = vis != 0;
      f.polylines.push_back(p);
    } else if (kind == "tables") {
      ls >> f.tables >> f.cells;
    }
  }
  return f;
}

class ReportBrowser : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto model = model::husky_ur5e();
    auto shared = model::make_shared_model(model);
    ASSERT_TRUE(shared.ok()) << shared.error().message;
    path::GeneratorParams params;  // the paper's T = 20 s, dt = 0.1 s
    auto path = path::generate("vertical_helix", params);
    ASSERT_TRUE(path.ok()) << path.error().message;
    auto options = optim::resolve(optim::PlannerOptions{}, model);
    ASSERT_TRUE(options.ok()) << options.error().message;
    const optim::State start = optim::zero_state(model);
    auto steps = optim::plan_all(*shared, *path, *options, start);
    ASSERT_TRUE(steps.ok()) << steps.error().message;
    steps_ = steps->size();
    const auto metrics = metrics::compute(model, *steps, start);
    report::ReportSettings settings;
    settings.options = *options;
    settings.path = "vertical_helix";
    settings.source = "core planner (report_browser_test)";
    auto html = report::render_html(model, *steps, metrics, settings);
    ASSERT_TRUE(html.ok()) << html.error().message;
    report_ = artifacts() / "vertical_helix.html";
    std::ofstream(report_, std::ios::binary) << *html;

    // A copy with the check script as the first element of <head>.
    std::string checked = *html;
    const auto head = checked.find("<head>");
    ASSERT_NE(head, std::string::npos);
    checked.insert(head + 6, kCheckScript);
    const fs::path check_html = artifacts() / "vertical_helix_check.html";
    std::ofstream(check_html, std::ios::binary) << checked;

    const fs::path dom = artifacts() / "vertical_helix_dom.html", err = artifacts() / "dump-dom.stderr";
    dom_rc_ = run_chromium(check_html, "--window-size=" + std::to_string(kWidth) + ",900 --virtual-time-budget=10000 --dump-dom",
                           dom, err);
    findings_ = parse(read_file(dom));
    screenshot_ = artifacts() / "vertical_helix.png";
    fs::remove(screenshot_);
    shot_rc_ = run_chromium(report_, "--window-size=" + std::to_string(kWidth) + "," +
                                         std::to_string(kScreenshotHeight) + " --screenshot=" +
                                         quote(screenshot_.string()),
                            artifacts() / "screenshot.stdout", artifacts() / "screenshot.stderr");
  }

  static inline std::size_t steps_ = 0;
  static inline fs::path report_, screenshot_;
  static inline int dom_rc_ = -1, shot_rc_ = -1;
  static inline Findings findings_;
};

TEST_F(ReportBrowser, PageLoadsWithoutErrors) {
  ASSERT_EQ(dom_rc_, 0) << "chromium --dump-dom failed; see " << (artifacts() / "dump-dom.stderr");
  ASSERT_TRUE(findings_.found) << "the check script did not run (no <pre id=report-check> in the DOM)";
  for (const auto& e : findings_.errors) ADD_FAILURE() << e;
  EXPECT_EQ(findings_.sections, 8);
  EXPECT_EQ(findings_.tables, 4);
  EXPECT_GT(findings_.cells, 100);
}

TEST_F(ReportBrowser, FitsALaptopWidth) {
  ASSERT_TRUE(findings_.found);
  EXPECT_LE(findings_.scroll_width, findings_.client_width) << "horizontal overflow at " << kWidth << " px";
  EXPECT_GE(findings_.client_width, kWidth - 20);
}

TEST_F(ReportBrowser, EveryFigureIsLaidOutAtAReadableSize) {
  ASSERT_TRUE(findings_.found);
  const std::set<std::string> expected = {
      "fig-path-top",     "fig-path-side",   "fig-pos-err-log", "fig-rot-err-log", "fig-pos-err-lin",
      "fig-rot-err-lin",  "fig-base-linear", "fig-base-angular", "fig-joints",     "fig-solve-time",
      "fig-iterations"};
  std::set<std::string> got;
  for (const auto& [id, s] : findings_.svgs) got.insert(id);
  EXPECT_EQ(got, expected);
  for (const auto& [id, s] : findings_.svgs) {
    const bool hidden_variant = id.size() > 4 && id.compare(id.size() - 4, 4, "-lin") == 0;
    EXPECT_EQ(s.visible, !hidden_variant) << id << " (log scale is the default; linear is hidden)";
    if (!s.visible) continue;
    EXPECT_GE(s.width, 400.0) << id;
    EXPECT_LE(s.width, kWidth) << id;
    // Kept its aspect ratio (viewBox width : height).
    EXPECT_NEAR(s.height / s.width, s.vb_height / s.vb_width, 0.02) << id;
    // Tick labels (12 user units) are ~9-20 px tall on screen: readable, not blown up.
    EXPECT_GE(s.label_height, 9.0) << id;
    EXPECT_LE(s.label_height, 20.0) << id;
  }
}

TEST_F(ReportBrowser, EveryPolylineHasOnePointPerStep) {
  ASSERT_TRUE(findings_.found);
  ASSERT_EQ(steps_, 200u);
  // path 3 + 2, errors 2 x 2, base 2, joints 6, solver 2.
  EXPECT_EQ(findings_.polylines.size(), 19u);
  for (const auto& p : findings_.polylines) {
    EXPECT_EQ(p.points, steps_) << p.figure << " / " << p.series;
    if (!p.visible) continue;
    const SvgInfo& s = findings_.svgs[p.figure];
    EXPECT_GT(p.w + p.h, 1.0) << p.figure << " / " << p.series << ": empty bounding box";
    EXPECT_GE(p.x, -1.0) << p.figure << " / " << p.series;
    EXPECT_GE(p.y, -1.0) << p.figure << " / " << p.series;
    EXPECT_LE(p.x + p.w, s.vb_width + 1.0) << p.figure << " / " << p.series;
    EXPECT_LE(p.y + p.h, s.vb_height + 1.0) << p.figure << " / " << p.series;
  }
}

TEST_F(ReportBrowser, ScreenshotIsWritten) {
  ASSERT_EQ(shot_rc_, 0) << "chromium --screenshot failed; see " << (artifacts() / "screenshot.stderr");
  ASSERT_TRUE(fs::exists(screenshot_));
  const std::string png = read_file(screenshot_);
  ASSERT_GE(png.size(), 24u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned>(static_cast<unsigned char>(png[at])) << 24) |
           (static_cast<unsigned>(static_cast<unsigned char>(png[at + 1])) << 16) |
           (static_cast<unsigned>(static_cast<unsigned char>(png[at + 2])) << 8) |
           static_cast<unsigned>(static_cast<unsigned char>(png[at + 3]));
  };
  EXPECT_EQ(be32(16), static_cast<unsigned>(kWidth));
  EXPECT_EQ(be32(20), static_cast<unsigned>(kScreenshotHeight));
  // A blank page compresses to a few kB; text, plots and cards take far more.
  EXPECT_GT(png.size(), 30000u) << "screenshot looks blank";
}

}  // namespace

int main(int argc, char** argv) {
  if (chromium().empty()) {
    std::cout << "FAILED: chromium is not installed (scripts/install-deps.sh browser installs it)\n";
    return 1;
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
