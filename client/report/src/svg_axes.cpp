// Axes: "nice" ticks and their labels, linear and log scales, data domains, and the two axes.

#include "slithers/report/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <ostream>
#include <sstream>

#include "svg_detail.hpp"

namespace slithers::report::svg {
namespace {

using detail::printf_string;

constexpr double kLogFloorDefault = 1e-16;

std::string with_minus_sign(std::string text) {
  if (!text.empty() && text.front() == '-') text.replace(0, 1, "\u2212");
  return text;
}

bool close_to(double a, double b, double scale) { return std::abs(a - b) <= 1e-9 * scale; }

}  // namespace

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
// Axes

namespace {

using detail::kFontSize;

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

}  // namespace slithers::report::svg
