#include "vtmotion/charts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vtmotion/error.hpp"
#include "vtmotion/svg.hpp"

namespace vtmotion {
namespace {

std::string tick_label(double v, double step) {
  if (v == 0) return "0";
  const int decimals = step >= 1 ? 0 : std::min(8, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  return svg::number(v, decimals);
}

struct Axis {
  double lo = 0, hi = 1;
  std::vector<double> ticks;
};

Axis make_axis(double lo, double hi, bool include_zero) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0, hi = 1;
  if (include_zero) lo = std::min(lo, 0.0), hi = std::max(hi, 0.0);
  if (hi - lo < 1e-300) hi = lo + (lo == 0 ? 1 : std::abs(lo) * 0.1);
  Axis a;
  a.ticks = nice_ticks(lo, hi, 5);
  a.lo = std::min(lo, a.ticks.front());
  a.hi = std::max(hi, a.ticks.back());
  return a;
}

void legend(svg::Writer& w, double x, double y, const std::vector<std::pair<std::string, std::string>>& items) {
  for (const auto& [name, colour] : items) {
    w.rect(x, y - 9, 12, 10, svg::attr("fill", colour));
    w.text(x + 16, y, name, " font-size=\"11\"");
    x += 28 + 6.5 * static_cast<double>(name.size());
  }
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int count) {
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / std::max(1, count);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  double step = p;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) {
      step = m * p;
      break;
    }
  std::vector<double> t;
  for (double v = std::floor(lo / step) * step; v <= hi + step * 0.999; v += step) {
    t.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
    if (t.size() > 100) break;
  }
  return t;
}

std::string draw_bar_chart(const BarChart& c) {
  for (const auto& s : c.series)
    if (s.values.size() != c.groups.size())
      throw Error("bar chart \"" + c.title + "\": series \"" + s.name + "\" has " + std::to_string(s.values.size()) +
                  " values for " + std::to_string(c.groups.size()) + " groups");
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& s : c.series)
    for (double v : s.values)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  const Axis ax = make_axis(lo, hi, c.include_zero);
  const double group_w = std::max(40.0, 14.0 * static_cast<double>(c.series.size()) + 16.0);
  const double x0 = 70, y0 = 40, plot_h = 220;
  const double plot_w = group_w * static_cast<double>(std::max<std::size_t>(1, c.groups.size()));
  const double width = x0 + plot_w + 20, height = y0 + plot_h + 110;
  auto yf = [&](double v) { return y0 + plot_h * (1.0 - (v - ax.lo) / (ax.hi - ax.lo)); };
  svg::Writer w(width, height, " font-family=\"sans-serif\" font-size=\"12\"");
  w.rect(0, 0, width, height, svg::attr("fill", "#ffffff"));
  w.text(x0, 18, c.title, " font-weight=\"bold\"");
  std::vector<std::pair<std::string, std::string>> items;
  for (const auto& s : c.series) items.emplace_back(s.name, s.colour);
  legend(w, x0, 33, items);
  const double step = ax.ticks.size() > 1 ? ax.ticks[1] - ax.ticks[0] : 1;
  for (double t : ax.ticks) {
    w.line(x0, yf(t), x0 + plot_w, yf(t), " stroke=\"#ddd\"");
    w.text(x0 - 6, yf(t) + 4, tick_label(t, step), " text-anchor=\"end\" font-size=\"11\"");
  }
  {
    const double xl = 16, yl = y0 + plot_h / 2;
    w.text(xl, yl, c.unit, " text-anchor=\"middle\" transform=\"rotate(-90 " + svg::number(xl, 0) + " " + svg::number(yl, 0) + ")\"");
  }
  const double bar_w = (group_w - 16.0) / static_cast<double>(std::max<std::size_t>(1, c.series.size()));
  for (std::size_t g = 0; g < c.groups.size(); ++g) {
    const double gx = x0 + group_w * static_cast<double>(g) + 8;
    for (std::size_t k = 0; k < c.series.size(); ++k) {
      const double v = c.series[k].values[g];
      const double bx = gx + bar_w * static_cast<double>(k);
      if (!std::isfinite(v)) {
        w.text(bx + bar_w / 2, yf(0) - 3, "n/a", " font-size=\"7\" text-anchor=\"middle\" fill=\"#888\"");
        continue;
      }
      const double ya = yf(std::max(v, 0.0)), yb = yf(std::min(v, 0.0));
      w.rect(bx, ya, std::max(1.0, bar_w - 1), std::max(0.5, yb - ya),
             svg::attr("fill", c.series[k].colour) + svg::attr("data-value", svg::number(v, 6)));
    }
    const double tx = x0 + group_w * (static_cast<double>(g) + 0.5), ty = y0 + plot_h + 10;
    w.text(tx, ty, c.groups[g],
           " font-size=\"11\" text-anchor=\"end\" transform=\"rotate(-40 " + svg::number(tx, 1) + " " + svg::number(ty, 1) + ")\"");
  }
  w.line(x0, yf(0), x0 + plot_w, yf(0), " stroke=\"#222\"");
  w.line(x0, y0, x0, y0 + plot_h, " stroke=\"#222\"");
  return w.finish();
}

std::string stack_vertically(const std::vector<SvgPicture>& pictures) {
  double w = 0, h = 0;
  for (const auto& p : pictures) w = std::max(w, p.width), h += p.height;
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" +
                    svg::number(w, 0) + "\" height=\"" + svg::number(h, 0) + "\" viewBox=\"0 0 " + svg::number(w, 0) + " " +
                    svg::number(h, 0) + "\">\n";
  double y = 0;
  for (const auto& p : pictures) {
    std::string s = p.svg;
    const auto at = s.find("<svg");
    if (at == std::string::npos) continue;
    s = s.substr(at);
    s.insert(4, " y=\"" + svg::number(y, 1) + "\"");  // nested svg elements take x and y
    out += s;
    if (out.back() != '\n') out += '\n';
    y += p.height;
  }
  return out + "</svg>\n";
}

std::string draw_line_chart(const LineChart& c) {
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  for (const auto& s : c.series) {
    if (s.x.size() != s.y.size())
      throw Error("line chart \"" + c.title + "\": series \"" + s.name + "\" has " + std::to_string(s.x.size()) +
                  " x and " + std::to_string(s.y.size()) + " y values");
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xlo = std::min(xlo, s.x[i]), xhi = std::max(xhi, s.x[i]);
      ylo = std::min(ylo, s.y[i]), yhi = std::max(yhi, s.y[i]);
    }
  }
  const Axis ax = make_axis(xlo, xhi, false), ay = make_axis(ylo, yhi, false);
  const double x0 = 70, y0 = 44, plot_w = c.width - x0 - 20, plot_h = c.height - y0 - 50;
  auto xf = [&](double v) { return x0 + plot_w * (v - ax.lo) / (ax.hi - ax.lo); };
  auto yf = [&](double v) { return y0 + plot_h * (1.0 - (v - ay.lo) / (ay.hi - ay.lo)); };
  svg::Writer w(c.width, c.height, " font-family=\"sans-serif\" font-size=\"12\"");
  w.rect(0, 0, c.width, c.height, svg::attr("fill", "#ffffff"));
  w.text(x0, 18, c.title, " font-weight=\"bold\"");
  for (const auto& [a, b] : c.bands)
    w.rect(xf(a), y0, std::max(0.5, xf(b) - xf(a)), plot_h, " fill=\"#e8e8e8\"");
  std::vector<std::pair<std::string, std::string>> items;
  if (!c.bands.empty() && !c.band_label.empty()) items.emplace_back(c.band_label, "#e8e8e8");
  for (const auto& s : c.series) items.emplace_back(s.name, s.colour);
  legend(w, x0, 35, items);
  const double xs = ax.ticks.size() > 1 ? ax.ticks[1] - ax.ticks[0] : 1;
  const double ys = ay.ticks.size() > 1 ? ay.ticks[1] - ay.ticks[0] : 1;
  for (double t : ay.ticks) {
    w.line(x0, yf(t), x0 + plot_w, yf(t), " stroke=\"#ddd\"");
    w.text(x0 - 6, yf(t) + 4, tick_label(t, ys), " text-anchor=\"end\" font-size=\"11\"");
  }
  for (double t : ax.ticks) w.text(xf(t), y0 + plot_h + 16, tick_label(t, xs), " text-anchor=\"middle\" font-size=\"11\"");
  w.text(x0 + plot_w / 2, y0 + plot_h + 34, c.x_label, " text-anchor=\"middle\"");
  {
    const double xl = 16, yl = y0 + plot_h / 2;
    w.text(xl, yl, c.y_label, " text-anchor=\"middle\" transform=\"rotate(-90 " + svg::number(xl, 0) + " " + svg::number(yl, 0) + ")\"");
  }
  w.rect(x0, y0, plot_w, plot_h, " fill=\"none\" stroke=\"#222\"");
  for (const auto& s : c.series) {
    std::string d;
    bool pen = false;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        pen = false;
        continue;
      }
      d += pen ? 'L' : 'M';
      svg::append_number(d, xf(s.x[i]), 1);
      d += ' ';
      svg::append_number(d, yf(s.y[i]), 1);
      pen = true;
    }
    if (!d.empty())
      w.path(d, svg::attr("stroke", s.colour) + " fill=\"none\" stroke-width=\"1.4\"" +
                    (s.dashed ? " stroke-dasharray=\"5 3\"" : ""));
  }
  return w.finish();
}

}  // namespace vtmotion
