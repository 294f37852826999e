// What is drawn inside a plot (polylines thinned to a point budget, markers) and the legend.

#include "slithers/report/svg.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "svg_detail.hpp"

namespace slithers::report::svg {

std::vector<std::size_t> thin_indices(const std::vector<double>& y, std::size_t max_points) {
  const std::size_t n = y.size();
  std::vector<std::size_t> keep;
  if (max_points == 0 || n <= max_points) {
    keep.resize(n);
    for (std::size_t i = 0; i < n; ++i) keep[i] = i;
    return keep;
  }
  // Three points per bucket (first, min, max) plus the last point.
  const std::size_t buckets = std::max<std::size_t>(1, (max_points - 1) / 3);
  keep.reserve(3 * buckets + 1);
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t begin = b * n / buckets;
    const std::size_t end = (b + 1) * n / buckets;
    if (begin >= end) continue;
    std::size_t lo = begin, hi = begin;
    for (std::size_t i = begin; i < end; ++i) {
      if (y[i] < y[lo]) lo = i;
      if (y[i] > y[hi]) hi = i;
    }
    std::size_t picks[3] = {begin, std::min(lo, hi), std::max(lo, hi)};
    for (const std::size_t p : picks) {
      if (keep.empty() || keep.back() < p) keep.push_back(p);
    }
  }
  if (keep.empty() || keep.back() != n - 1) keep.push_back(n - 1);
  return keep;
}

std::string polyline(const Series& series, const Scale& x, const Scale& y, std::size_t max_points) {
  const std::size_t n = std::min(series.x.size(), series.y.size());
  std::vector<double> xs, ys;
  xs.reserve(n);
  ys.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(series.x[i]) || !std::isfinite(series.y[i])) continue;
    xs.push_back(series.x[i]);
    ys.push_back(series.y[i]);
  }
  const std::vector<std::size_t> keep = thin_indices(ys, max_points);
  std::string points;
  points.reserve(keep.size() * 14);
  for (const std::size_t i : keep) {
    if (!points.empty()) points += ' ';
    points += coord(x(xs[i]));
    points += ',';
    points += coord(y(ys[i]));
  }
  std::ostringstream out;
  out << "<polyline class=\"series\" data-series=\"" << escape(series.id) << "\" data-points=\""
      << keep.size() << "\" fill=\"none\" stroke=\"" << escape(series.color) << "\" stroke-width=\""
      << coord(series.width) << "\" stroke-linejoin=\"round\" stroke-linecap=\"round\"";
  if (!series.dash.empty()) out << " stroke-dasharray=\"" << escape(series.dash) << "\"";
  out << " points=\"" << points << "\"><title>" << escape(series.name) << "</title></polyline>";
  return out.str();
}

std::string marker(const Marker& m, const Scale& x, const Scale& y) {
  if (!std::isfinite(m.x) || !std::isfinite(m.y)) return "";
  const std::string cx = coord(x(m.x)), cy = coord(y(m.y));
  const std::string color = escape(m.color);
  std::ostringstream out;
  out << "<g class=\"marker\" data-marker=\"" << escape(m.name) << "\"><title>" << escape(m.name)
      << "</title>";
  if (m.shape == "square") {
    out << "<rect x=\"" << coord(x(m.x) - 4.0) << "\" y=\"" << coord(y(m.y) - 4.0)
        << "\" width=\"8\" height=\"8\" fill=\"" << color << "\" stroke=\"#fff\" stroke-width=\"1\"/>";
  } else if (m.shape == "ring") {
    out << "<circle cx=\"" << cx << "\" cy=\"" << cy << "\" r=\"5\" fill=\"#fff\" stroke=\"" << color
        << "\" stroke-width=\"2\"/>";
  } else {
    out << "<circle cx=\"" << cx << "\" cy=\"" << cy << "\" r=\"4.5\" fill=\"" << color
        << "\" stroke=\"#fff\" stroke-width=\"1\"/>";
  }
  out << "</g>";
  return out.str();
}

// ---------------------------------------------------------------------------------------------
// Legend

namespace {

using detail::kFontSize;

constexpr double kCharWidth = 7.2;  // average width of a 13 px sans-serif character
constexpr double kLegendRow = 19.0;
constexpr double kLegendSwatch = 22.0;
constexpr double kLegendGap = 16.0;

double entry_width(const LegendEntry& e) {
  // Count UTF-8 code points, not bytes.
  std::size_t chars = 0;
  for (const char c : e.name) {
    if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) ++chars;
  }
  return kLegendSwatch + 6.0 + static_cast<double>(chars) * kCharWidth + kLegendGap;
}

}  // namespace

double legend_height(const std::vector<LegendEntry>& entries, double max_width) {
  if (entries.empty()) return 0.0;
  int rows = 1;
  double x = 0.0;
  for (const auto& e : entries) {
    const double w = entry_width(e);
    if (x > 0.0 && x + w > max_width) {
      ++rows;
      x = 0.0;
    }
    x += w;
  }
  return static_cast<double>(rows) * kLegendRow;
}

std::string legend(const std::vector<LegendEntry>& entries, double x, double y, double max_width,
                   double* height) {
  std::ostringstream out;
  out << "<g class=\"legend\" font-size=\"" << coord(kFontSize) << "\">";
  double cx = 0.0;
  double cy = 0.0;
  for (const auto& e : entries) {
    const double w = entry_width(e);
    if (cx > 0.0 && cx + w > max_width) {
      cx = 0.0;
      cy += kLegendRow;
    }
    const double mid = y + cy + kLegendRow / 2.0;
    const std::string color = escape(e.color);
    out << "<g class=\"legend-entry\">";
    if (e.is_marker) {
      out << "<circle cx=\"" << coord(x + cx + kLegendSwatch / 2.0) << "\" cy=\"" << coord(mid)
          << "\" r=\"4.5\" fill=\"" << color << "\"/>";
    } else {
      out << "<line x1=\"" << coord(x + cx) << "\" x2=\"" << coord(x + cx + kLegendSwatch) << "\" y1=\""
          << coord(mid) << "\" y2=\"" << coord(mid) << "\" stroke=\"" << color
          << "\" stroke-width=\"2.5\"";
      if (!e.dash.empty()) out << " stroke-dasharray=\"" << escape(e.dash) << "\"";
      out << "/>";
    }
    out << "<text x=\"" << coord(x + cx + kLegendSwatch + 6.0) << "\" y=\"" << coord(mid)
        << "\" dy=\"0.35em\">" << escape(e.name) << "</text></g>";
    cx += w;
  }
  out << "</g>";
  if (height != nullptr) *height = entries.empty() ? 0.0 : cy + kLegendRow;
  return out.str();
}

}  // namespace slithers::report::svg
