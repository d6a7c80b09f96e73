#pragma once
// Plain SVG charts for reports: grouped bars (one group per body, one bar per method) and line charts
// (traces over time). Plain data in, SVG text out; nothing here knows about motions.
#include <string>
#include <vector>

namespace vtmotion {

struct ChartSeries {
  std::string name;
  std::string colour;          // "#rrggbb"
  std::vector<double> values;  // bars: one per group; NaN = no bar (written as "n/a")
};

struct BarChart {
  std::string title;
  std::string unit;                 // axis label, e.g. "L" or "degrees"
  std::vector<std::string> groups;  // x axis
  std::vector<ChartSeries> series;  // bars side by side within a group
  bool include_zero = true;         // the y axis starts at 0 (or ends at it for negative data)
};
// Throws Error when a series has not one value per group.
std::string draw_bar_chart(const BarChart& chart);

struct LineSeries {
  std::string name;
  std::string colour;
  std::vector<double> x, y;  // same size; a NaN in y breaks the line
  bool dashed = false;
};

struct LineChart {
  std::string title, x_label, y_label;
  std::vector<LineSeries> series;
  // Shaded x intervals behind the lines (for example the source's contact runs), with a legend label.
  std::vector<std::pair<double, double>> bands;
  std::string band_label;
  double width = 760, height = 260;
};
// Throws Error when a series has different x and y sizes.
std::string draw_line_chart(const LineChart& chart);

// SVG documents stacked top to bottom in one document (each keeps its own coordinates).
struct SvgPicture {
  std::string svg;
  double width = 0, height = 0;
};
std::string stack_vertically(const std::vector<SvgPicture>& pictures);

// "Nice" axis ticks covering [lo, hi]: about `count` round numbers (1, 2, 5 times a power of ten).
std::vector<double> nice_ticks(double lo, double hi, int count = 5);

}  // namespace vtmotion
