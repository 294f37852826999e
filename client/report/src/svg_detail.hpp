#pragma once
// Private to the SVG module: what more than one of its sources uses. svg.cpp has the text formats
// and composes a figure; svg_axes.cpp the ticks, scales, domains and axes; svg_marks.cpp what is
// drawn inside the plot (polylines, markers) and the legend.

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <string>

namespace slithers::report::svg::detail {

inline constexpr double kFontSize = 13.0;

inline std::string printf_string(const char* format, double value) {
  char buffer[64];
  const int n = std::snprintf(buffer, sizeof buffer, format, value);
  if (n <= 0) return "0";
  return std::string(buffer, static_cast<std::size_t>(std::min<int>(n, static_cast<int>(sizeof buffer) - 1)));
}

}  // namespace slithers::report::svg::detail
