// The SVG module's text formats (escaping, coordinates) and the figure that composes the pieces.

#include "slithers/report/svg.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "svg_detail.hpp"

namespace slithers::report::svg {

std::string escape(std::string_view text) {
  std::string out;
  out.reserve(text.size() + text.size() / 8);
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: {
        const auto u = static_cast<unsigned char>(c);
        if (u < 0x20 && c != '\t' && c != '\n' && c != '\r') break;  // not allowed in XML
        if (u == 0x7f) break;
        out += c;
      }
    }
  }
  return out;
}

std::string coord(double value) {
  if (!std::isfinite(value)) return "0";
  std::string s = detail::printf_string("%.2f", value);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

// ---------------------------------------------------------------------------------------------
// Figure

std::string render(const Figure& f) {
  constexpr double kMarginLeft = 78.0, kMarginRight = 16.0, kMarginBottom = 48.0, kMarginTop = 8.0;
  std::vector<LegendEntry> entries;
  for (const auto& s : f.series) entries.push_back({s.name, s.color, s.dash, false});
  for (const auto& m : f.markers) entries.push_back({m.name, m.color, "", true});
  const double legend_width = f.width - kMarginLeft - kMarginRight;
  const double lh = legend_height(entries, legend_width);

  Box box;
  box.left = kMarginLeft;
  box.top = kMarginTop + lh + (lh > 0.0 ? 6.0 : 0.0);
  box.width = std::max(f.width - kMarginLeft - kMarginRight, 10.0);
  box.height = std::max(f.height - box.top - kMarginBottom, 10.0);

  Extent xe, ye;
  std::vector<double> all_y;
  for (const auto& s : f.series) {
    xe.add(s.x);
    ye.add(s.y);
    if (f.log_y) all_y.insert(all_y.end(), s.y.begin(), s.y.end());
  }
  for (const auto& m : f.markers) {
    xe.add(m.x);
    ye.add(m.y);
    if (f.log_y) all_y.push_back(m.y);
  }

  Extent xd = nice_domain(xe, 6, f.equal_aspect ? 0.04 : 0.0);
  Extent yd;
  if (f.log_y) {
    yd = log_domain(all_y, f.log_max_decades);
  } else {
    yd = nice_domain(ye, 6, 0.04);
  }
  if (f.equal_aspect && !f.log_y) {
    // Widen the tighter axis so that one data unit spans the same number of pixels on both.
    const double ppu = std::min(box.width / (xd.hi - xd.lo), box.height / (yd.hi - yd.lo));
    const double xw = box.width / ppu, yw = box.height / ppu;
    const double xc = (xd.lo + xd.hi) / 2.0, yc = (yd.lo + yd.hi) / 2.0;
    xd = {xc - xw / 2.0, xc + xw / 2.0, false};
    yd = {yc - yw / 2.0, yc + yw / 2.0, false};
  }
  const Scale xs = Scale::linear(xd.lo, xd.hi, box.left, box.right());
  const Scale ys = f.log_y ? Scale::log(yd.lo, yd.hi, box.bottom(), box.top)
                           : Scale::linear(yd.lo, yd.hi, box.bottom(), box.top);

  const std::string id = escape(f.id);
  std::ostringstream out;
  out << "<svg class=\"plot" << (f.css_class.empty() ? "" : " " + escape(f.css_class)) << "\" id=\"" << id
      << "\" viewBox=\"0 0 " << coord(f.width) << ' ' << coord(f.height)
      << "\" preserveAspectRatio=\"xMidYMid meet\" role=\"img\" aria-label=\"" << escape(f.title)
      << "\" data-scale-y=\"" << (f.log_y ? "log" : "linear") << "\">";
  out << "<title>" << escape(f.title) << "</title>";
  out << "<defs><clipPath id=\"" << id << "-clip\"><rect x=\"" << coord(box.left) << "\" y=\""
      << coord(box.top) << "\" width=\"" << coord(box.width) << "\" height=\"" << coord(box.height)
      << "\"/></clipPath></defs>";
  out << "<rect class=\"frame\" x=\"" << coord(box.left) << "\" y=\"" << coord(box.top) << "\" width=\""
      << coord(box.width) << "\" height=\"" << coord(box.height) << "\"/>";
  out << x_axis(xs, box, f.x_title) << y_axis(ys, box, f.y_title);
  for (const auto& v : f.vlines) {
    if (!std::isfinite(v.x) || v.x < xs.domain_lo() || v.x > xs.domain_hi()) continue;
    const std::string px = coord(xs(v.x));
    out << "<g class=\"vline\"><line x1=\"" << px << "\" x2=\"" << px << "\" y1=\"" << coord(box.top)
        << "\" y2=\"" << coord(box.bottom()) << "\" stroke-dasharray=\"4 3\"/><text x=\""
        << coord(xs(v.x) + 4.0) << "\" y=\"" << coord(box.top + 12.0) << "\" font-size=\"11\">"
        << escape(v.label) << "</text></g>";
  }
  out << "<g class=\"data\" clip-path=\"url(#" << id << "-clip)\">";
  for (const auto& s : f.series) out << polyline(s, xs, ys, f.max_points);
  for (const auto& m : f.markers) out << marker(m, xs, ys);
  out << "</g>";
  out << legend(entries, box.left, kMarginTop, legend_width);
  out << "</svg>";
  return out.str();
}

const std::vector<std::string>& palette() {
  static const std::vector<std::string> colors = {
      "#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00", "#56b4e9", "#7f7f7f", "#000000",
      "#8c564b", "#bcbd22", "#17becf", "#9467bd"};
  return colors;
}

}  // namespace slithers::report::svg
