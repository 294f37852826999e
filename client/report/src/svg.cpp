#include "slithers/report/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <ostream>
#include <sstream>

namespace slithers::report::svg {
namespace {

constexpr double kFontSize = 13.0;
constexpr double kCharWidth = 7.2;  // average width of a 13 px sans-serif character
constexpr double kLogFloorDefault = 1e-16;

std::string printf_string(const char* format, double value) {
  char buffer[64];
  const int n = std::snprintf(buffer, sizeof buffer, format, value);
  if (n <= 0) return "0";
  return std::string(buffer, static_cast<std::size_t>(std::min<int>(n, static_cast<int>(sizeof buffer) - 1)));
}

std::string with_minus_sign(std::string text) {
  if (!text.empty() && text.front() == '-') text.replace(0, 1, "\u2212");
  return text;
}

bool close_to(double a, double b, double scale) { return std::abs(a - b) <= 1e-9 * scale; }

}  // namespace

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
  std::string s = printf_string("%.2f", value);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

double nice_number(double x, bool round) {
  if (!(x > 0.0) || !std::isfinite(x)) return 1.0;
  const double exponent = std::floor(std::log10(x));
  const double power = std::pow(10.0, exponent);
  const double fraction = x / power;
  double nice = 10.0;
  if (round) {
    if (fraction < 1.5) nice = 1.0;
    else if (fraction < 3.0) nice = 2.0;
    else if (fraction < 7.0) nice = 5.0;
  } else {
    if (fraction <= 1.0 + 1e-12) nice = 1.0;
    else if (fraction <= 2.0 + 1e-12) nice = 2.0;
    else if (fraction <= 5.0 + 1e-12) nice = 5.0;
  }
  return nice * power;
}

double nice_step(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo)) return 0.0;
  const int n = std::max(target, 2);
  return nice_number((hi - lo) / static_cast<double>(n - 1), true);
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {};
  if (!(hi > lo)) return {lo};
  const double step = nice_step(lo, hi, target);
  const double scale = std::max({std::abs(lo), std::abs(hi), step});
  const double first = std::ceil(lo / step - 1e-9) * step;
  std::vector<double> ticks;
  for (int i = 0; i < 1000; ++i) {
    double v = first + static_cast<double>(i) * step;
    if (v > hi && !close_to(v, hi, scale)) break;
    if (close_to(v, 0.0, scale)) v = 0.0;  // no "-0" and no 1e-17 residue
    ticks.push_back(v);
  }
  return ticks;
}

std::vector<double> log_ticks(double lo, double hi, int max_ticks) {
  if (!(lo > 0.0) || !(hi > lo) || !std::isfinite(hi)) return {};
  const int k0 = static_cast<int>(std::ceil(std::log10(lo) - 1e-9));
  const int k1 = static_cast<int>(std::floor(std::log10(hi) + 1e-9));
  if (k1 < k0) return {};
  const int count = k1 - k0 + 1;
  int every = 1;
  const int limit = std::max(max_ticks, 2);
  for (const int e : {1, 2, 3, 4, 5, 10, 20, 50, 100}) {
    every = e;
    if ((count + e - 1) / e <= limit) break;
  }
  std::vector<double> ticks;
  // Align the thinned decades on multiples of `every` (10^-12, 10^-8, ... rather than 10^-13, ...).
  for (int k = k0; k <= k1; ++k) {
    if (((k % every) + every) % every == 0) ticks.push_back(std::pow(10.0, k));
  }
  return ticks;
}

std::string tick_label(double value, double step) {
  if (!std::isfinite(value)) return "";
  const double scale = std::max(std::abs(step), 1e-300);
  if (std::abs(value) < 1e-9 * scale) return "0";
  const double magnitude = std::max(std::abs(value), std::abs(step));
  if (step > 0.0 && (step < 1e-4 || magnitude >= 1e6)) {
    // Exponent form with enough digits to tell neighbouring ticks apart.
    const int digits = std::clamp(static_cast<int>(std::floor(std::log10(magnitude)) -
                                                   std::floor(std::log10(step))), 0, 12);
    char format[16];
    std::snprintf(format, sizeof format, "%%.%de", digits);
    std::string s = printf_string(format, value);
    // Trim zeros of the mantissa: 2.50e-05 -> 2.5e-05.
    const auto e = s.find('e');
    if (e != std::string::npos) {
      std::string mantissa = s.substr(0, e);
      if (mantissa.find('.') != std::string::npos) {
        while (mantissa.back() == '0') mantissa.pop_back();
        if (mantissa.back() == '.') mantissa.pop_back();
      }
      s = mantissa + s.substr(e);
    }
    return with_minus_sign(s);
  }
  int decimals = 0;
  if (step > 0.0) decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  // A step of 0.25 or 2.5 needs one more decimal than its power of ten.
  if (step > 0.0) {
    const double scaled = step * std::pow(10.0, decimals);
    if (std::abs(scaled - std::round(scaled)) > 1e-6) ++decimals;
  }
  char format[16];
  std::snprintf(format, sizeof format, "%%.%df", std::min(decimals, 12));
  return with_minus_sign(printf_string(format, value));
}

std::string log_tick_label(double decade) {
  if (!(decade > 0.0) || !std::isfinite(decade)) return "";
  const int k = static_cast<int>(std::lround(std::log10(decade)));
  if (k == 0) return "1";
  if (k == 1) return "10";
  if (k == -1) return "0.1";
  return "10<tspan dy=\"-5\" font-size=\"9\">" + with_minus_sign(std::to_string(k)) + "</tspan>";
}

// ---------------------------------------------------------------------------------------------
// Scale

Scale::Scale(Kind kind, double d0, double d1, double r0, double r1)
    : kind_(kind), d0_(d0), d1_(d1), r0_(r0), r1_(r1) {}

Scale Scale::linear(double d0, double d1, double r0, double r1) {
  if (!std::isfinite(d0) || !std::isfinite(d1)) { d0 = 0.0; d1 = 1.0; }
  if (d0 > d1) std::swap(d0, d1);
  if (!(d1 > d0)) {
    const double w = d0 == 0.0 ? 1.0 : 0.1 * std::abs(d0);
    d0 -= w;
    d1 += w;
  }
  return Scale(Kind::kLinear, d0, d1, r0, r1);
}

Scale Scale::log(double d0, double d1, double r0, double r1) {
  if (!(d0 > 0.0) || !(d1 > d0) || !std::isfinite(d1)) {
    d0 = kLogFloorDefault;
    d1 = 1.0;
  }
  return Scale(Kind::kLog, d0, d1, r0, r1);
}

double Scale::operator()(double value) const {
  double f = 0.0;
  if (kind_ == Kind::kLinear) {
    f = (value - d0_) / (d1_ - d0_);
  } else {
    if (!(value > d0_)) return r0_;  // floor: zero, negatives and tiny values sit on the edge
    f = (std::log10(value) - std::log10(d0_)) / (std::log10(d1_) - std::log10(d0_));
  }
  return r0_ + f * (r1_ - r0_);
}

std::vector<double> Scale::ticks(int target) const {
  if (kind_ == Kind::kLog) return log_ticks(d0_, d1_, target + 2);
  return nice_ticks(d0_, d1_, target);
}

std::string Scale::label(double tick, int target) const {
  if (kind_ == Kind::kLog) return log_tick_label(tick);
  return escape(tick_label(tick, nice_step(d0_, d1_, target)));
}

// ---------------------------------------------------------------------------------------------
// Domains

void Extent::add(double v) {
  if (!std::isfinite(v)) return;
  if (empty) {
    lo = hi = v;
    empty = false;
  } else {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
}

void Extent::add(const std::vector<double>& values) {
  for (const double v : values) add(v);
}

Extent nice_domain(Extent data, int target, double pad) {
  if (data.empty) return {0.0, 1.0, false};
  if (!(data.hi > data.lo)) {
    const double w = data.lo == 0.0 ? 1.0 : 0.1 * std::abs(data.lo);
    data.lo -= w;
    data.hi += w;
  }
  const double width = data.hi - data.lo;
  data.lo -= pad * width;
  data.hi += pad * width;
  const double step = nice_step(data.lo, data.hi, target);
  if (step > 0.0) {
    data.lo = std::floor(data.lo / step + 1e-9) * step;
    data.hi = std::ceil(data.hi / step - 1e-9) * step;
  }
  return data;
}

Extent log_domain(const std::vector<double>& values, int max_decades) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = 0.0;
  for (const double v : values) {
    if (!(v > 0.0) || !std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (!(hi > 0.0)) return {kLogFloorDefault, 1.0, false};
  double k1 = std::ceil(std::log10(hi) - 1e-9);
  double k0 = std::floor(std::log10(lo) + 1e-9);
  if (k1 <= k0) k0 = k1 - 1.0;
  k0 = std::max(k0, k1 - static_cast<double>(std::max(max_decades, 1)));
  return {std::pow(10.0, k0), std::pow(10.0, k1), false};
}

// ---------------------------------------------------------------------------------------------
// Pieces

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

namespace {

/// What sets the two axes apart. They are one drawing transposed: "along" is a pixel position on
/// the axis (x for the x axis, y for the y axis), "across" the other coordinate.
struct AxisSide {
  std::string_view css_class;         ///< "x-axis" or "y-axis"
  bool vertical = false;              ///< the y axis
  double tick_from = 0.0, tick_to = 0.0;  ///< tick marks, across: outside the box edge
  double label = 0.0;                 ///< tick labels' anchor, across
  std::string_view label_attributes;  ///< written after the label's x and y
};

/// <line> from (along1, across1) to (along2, across2), written x1 x2 y1 y2.
void axis_line(std::ostream& out, std::string_view css_class, bool vertical, double along1, double along2,
               double across1, double across2) {
  out << "<line class=\"" << css_class << "\" x1=\"" << coord(vertical ? across1 : along1) << "\" x2=\""
      << coord(vertical ? across2 : along2) << "\" y1=\"" << coord(vertical ? along1 : across1) << "\" y2=\""
      << coord(vertical ? along2 : across2) << "\"/>";
}

/// Per tick a grid line across the box, a mark and a label; then the axis line on the box edge
/// (bottom or left) and `title_markup`.
std::string axis(const Scale& scale, const Box& box, const AxisSide& side, int target,
                 const std::string& title_markup) {
  const bool v = side.vertical;
  const double across_from = v ? box.left : box.top, across_to = v ? box.right() : box.bottom();
  const double along_from = v ? box.top : box.left, along_to = v ? box.bottom() : box.right();
  const double edge = v ? box.left : box.bottom();
  std::ostringstream out;
  out << "<g class=\"axis " << side.css_class << "\" font-size=\"" << coord(kFontSize) << "\">";
  for (const double t : scale.ticks(target)) {
    const double at = scale(t);
    axis_line(out, "grid", v, at, at, across_from, across_to);
    axis_line(out, "tick", v, at, at, side.tick_from, side.tick_to);
    out << "<text class=\"tick-label\" x=\"" << coord(v ? side.label : at) << "\" y=\""
        << coord(v ? at : side.label) << "\"" << side.label_attributes << ">" << scale.label(t, target)
        << "</text>";
  }
  axis_line(out, "domain", v, along_from, along_to, edge, edge);
  out << title_markup << "</g>";
  return out.str();
}

}  // namespace

std::string x_axis(const Scale& x, const Box& box, std::string_view title, int target) {
  std::ostringstream t;
  t << "<text class=\"axis-title\" x=\"" << coord(box.left + box.width / 2.0) << "\" y=\""
    << coord(box.bottom() + 38.0) << "\" text-anchor=\"middle\">" << escape(title) << "</text>";
  return axis(x, box,
              {.css_class = "x-axis", .vertical = false, .tick_from = box.bottom(), .tick_to = box.bottom() + 5.0,
               .label = box.bottom() + 19.0, .label_attributes = " text-anchor=\"middle\""},
              target, t.str());
}

std::string y_axis(const Scale& y, const Box& box, std::string_view title, int target) {
  const double tx = box.left - 60.0, ty = box.top + box.height / 2.0;
  std::ostringstream t;
  t << "<text class=\"axis-title\" x=\"" << coord(tx) << "\" y=\"" << coord(ty)
    << "\" text-anchor=\"middle\" transform=\"rotate(-90 " << coord(tx) << ' ' << coord(ty) << ")\">"
    << escape(title) << "</text>";
  return axis(y, box,
              {.css_class = "y-axis", .vertical = true, .tick_from = box.left - 5.0, .tick_to = box.left,
               .label = box.left - 8.0, .label_attributes = " dy=\"0.35em\" text-anchor=\"end\""},
              target, t.str());
}

namespace {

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
