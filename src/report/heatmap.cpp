#include "vtmotion/heatmap.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "vtmotion/error.hpp"
#include "vtmotion/svg.hpp"

namespace vtmotion {
namespace {

bool finite2(const std::array<double, 2>& p) { return std::isfinite(p[0]) && std::isfinite(p[1]); }

std::array<double, 2> normalised(const std::array<double, 2>& p) {
  double w = std::fmod(p[1], 360.0);
  if (w < 0) w += 360.0;
  return {std::clamp(p[0], 0.0, 180.0), w};
}

// Short count labels: 1, 10, 100, 1000, 10k, 100k, 1M, ...
std::string count_label(double v) {
  if (v < 10000.0) return svg::number(v, 0);
  if (v < 1e6) return svg::number(v / 1e3, v < 1e5 ? 1 : 0) + "k";
  if (v < 1e9) return svg::number(v / 1e6, v < 1e7 ? 1 : 0) + "M";
  return svg::number(v / 1e9, 1) + "G";
}

// Percentages with one decimal, two below 1% (so a small region does not read "0%").
// Appends "<cmd>x y" to a path.
void point(std::string& d, char cmd, double x, double y, int decimals = 0) {
  d += cmd;
  svg::append_number(d, x, decimals);
  d += ' ';
  svg::append_number(d, y, decimals);
}

std::string percent(double share) {
  const double v = 100.0 * share;
  return svg::number(v, std::abs(v) < 1.0 ? 2 : 1) + "%";
}

// Pixel geometry of one plot.
struct Frame {
  double x0, y0;    // top-left corner of the plot area
  double pz, pw;    // pixels per degree
  double x(double zeta) const { return std::round(x0 + std::clamp(zeta, 0.0, 180.0) * pz); }
  double y(double omega) const { return std::round(y0 + (360.0 - std::clamp(omega, 0.0, 360.0)) * pw); }
  double xf(double zeta) const { return x0 + zeta * pz; }  // unrounded, for trajectories
  double yf(double omega) const { return y0 + (360.0 - omega) * pw; }
};

}  // namespace

int heat_level(std::uint64_t count, std::uint64_t max_count, int levels) {
  if (count == 0 || max_count == 0 || levels <= 0) return -1;
  if (count >= max_count) return levels - 1;
  const double t = std::log1p(static_cast<double>(count)) / std::log1p(static_cast<double>(max_count));
  return std::clamp(static_cast<int>(std::floor(t * levels)), 0, levels - 1);
}

std::array<std::uint8_t, 3> heat_colour(double t) {
  if (!(t >= 0.0)) t = 0.0;
  if (t > 1.0) t = 1.0;
  // Stops: deep blue, cyan, green, yellow, orange, red.
  static constexpr double stops[][4] = {{0.00, 40, 60, 200},  {0.22, 30, 170, 230}, {0.45, 80, 195, 90},
                                        {0.68, 250, 220, 40}, {0.84, 245, 130, 30}, {1.00, 200, 20, 25}};
  int k = 0;
  while (k < 4 && t > stops[k + 1][0]) ++k;
  const double u = (t - stops[k][0]) / (stops[k + 1][0] - stops[k][0]);
  std::array<std::uint8_t, 3> c{};
  for (int i = 0; i < 3; ++i)
    c[i] = static_cast<std::uint8_t>(std::lround(stops[k][i + 1] + u * (stops[k + 1][i + 1] - stops[k][i + 1])));
  return c;
}

std::vector<OutlineSegment> region_outline(const std::vector<std::uint8_t>& inside, int zb, int nb, double bin) {
  std::vector<OutlineSegment> out;
  if (zb <= 0 || nb <= 0 || static_cast<long long>(inside.size()) != static_cast<long long>(zb) * nb) return out;
  auto in = [&](int z, int w) { return inside[static_cast<size_t>(z) * nb + ((w % nb) + nb) % nb] != 0; };
  auto zeta_at = [&](int j) { return std::min(j * bin, 180.0); };
  auto omega_at = [&](int k) { return std::min(k * bin, 360.0); };
  // Lines of constant omega (grid line k), running along zeta.
  for (int k = 0; k <= nb; ++k) {
    int start = -1;
    for (int z = 0; z <= zb; ++z) {
      bool edge = false;
      if (z < zb) {
        if (k == 0) edge = in(z, 0) && !in(z, nb - 1);
        else if (k == nb) edge = in(z, nb - 1) && !in(z, 0);
        else edge = in(z, k - 1) != in(z, k);
      }
      if (edge && start < 0) start = z;
      if (!edge && start >= 0) {
        out.push_back({zeta_at(start), omega_at(k), zeta_at(z), omega_at(k)});
        start = -1;
      }
    }
  }
  // Lines of constant zeta (grid line j), running along omega.
  const bool pole_neighbours = nb % 2 == 0;
  for (int j = 0; j <= zb; ++j) {
    int start = -1;
    for (int w = 0; w <= nb; ++w) {
      bool edge = false;
      if (w < nb) {
        if (j == 0) edge = pole_neighbours && in(0, w) && !in(0, w + nb / 2);
        else if (j == zb) edge = pole_neighbours && in(zb - 1, w) && !in(zb - 1, w + nb / 2);
        else edge = in(j - 1, w) != in(j, w);
      }
      if (edge && start < 0) start = w;
      if (!edge && start >= 0) {
        out.push_back({zeta_at(j), omega_at(start), zeta_at(j), omega_at(w)});
        start = -1;
      }
    }
  }
  return out;
}

std::vector<std::vector<std::array<double, 2>>> split_trajectory(const std::vector<std::array<double, 2>>& points) {
  std::vector<std::vector<std::array<double, 2>>> pieces;
  std::vector<std::array<double, 2>> cur;
  auto flush = [&] {
    if (!cur.empty()) pieces.push_back(std::move(cur));
    cur.clear();
  };
  bool have_prev = false;
  std::array<double, 2> p{};
  for (const auto& raw : points) {
    if (!finite2(raw)) {
      flush();
      have_prev = false;
      continue;
    }
    const std::array<double, 2> q = normalised(raw);
    if (have_prev && std::abs(q[1] - p[1]) > 180.0) {
      const bool up = q[1] < p[1];  // crossing 360 going up, else crossing 0 going down
      const double q_unwrapped = up ? q[1] + 360.0 : q[1] - 360.0;
      const double border = up ? 360.0 : 0.0;
      const double t = (border - p[1]) / (q_unwrapped - p[1]);
      const double zc = p[0] + t * (q[0] - p[0]);
      cur.push_back({zc, border});
      flush();
      cur.push_back({zc, 360.0 - border});
    }
    cur.push_back(q);
    p = q;
    have_prev = true;
  }
  flush();
  return pieces;
}

Heatmap draw_heatmap(const HeatmapInput& in, const HeatmapOptions& opt) {
  if (in.zeta_bins <= 0 || in.omega_bins <= 0 || !(in.bin_deg > 0.0))
    throw Error("heat map of " + in.joint + ": bad grid");
  const size_t cells = static_cast<size_t>(in.zeta_bins) * in.omega_bins;
  if (in.counts.size() != cells) throw Error("heat map of " + in.joint + ": counts do not match the grid");
  if (!in.inside.empty() && in.inside.size() != cells)
    throw Error("heat map of " + in.joint + ": feasible cells do not match the grid");
  if (!in.core_inside.empty() && in.core_inside.size() != cells)
    throw Error("heat map of " + in.joint + ": core cells do not match the grid");
  if (!(opt.px_per_zeta_deg > 0.0) || !(opt.px_per_omega_deg > 0.0) || opt.colour_levels < 1 || opt.colour_levels > 1024)
    throw Error("heat map: bad options");
  Heatmap hm;
  for (auto c : in.counts) {
    hm.max_count = std::max(hm.max_count, c);
    hm.total += c;
  }
  const int levels = opt.colour_levels;
  const double plot_w = 180.0 * opt.px_per_zeta_deg, plot_h = 360.0 * opt.px_per_omega_deg;
  const Frame fr{58.0, 52.0, opt.px_per_zeta_deg, opt.px_per_omega_deg};
  const double bar_x = fr.x0 + plot_w + 18.0, bar_w = 14.0;
  const double width = std::ceil(bar_x + bar_w + 58.0);
  // Captions under the plot: the pieces joined by " · ", wrapped onto more lines when they would run past
  // the picture's right edge (about 6.4 px per character at 12 px).
  std::vector<std::string> caption;
  {
    std::vector<std::string> pieces;
    if (in.share_of_square || in.share_of_sphere) {
      std::string cap = "feasible";
      if (in.mass) cap += " (" + svg::number(100.0 * *in.mass, 2) + "% of mass)";
      cap += ":";
      if (in.share_of_square) cap += " " + percent(*in.share_of_square) + " of square";
      if (in.share_of_square && in.share_of_sphere) cap += ",";
      if (in.share_of_sphere) cap += " " + percent(*in.share_of_sphere) + " of sphere";
      pieces.push_back(cap);
    }
    if (!in.tolerance_label.empty()) pieces.push_back(in.tolerance_label);
    pieces.push_back("n = " + std::to_string(hm.total));
    auto chars = [](const std::string& t) {
      std::size_t n = 0;
      for (unsigned char c : t) n += (c & 0xC0) != 0x80;
      return n;
    };
    const std::size_t max_chars = static_cast<std::size_t>((width - fr.x0) / 6.4);
    for (const auto& piece : pieces) {
      if (!caption.empty() && chars(caption.back()) + 3 + chars(piece) <= max_chars) caption.back() += " \u00b7 " + piece;
      else caption.push_back(piece);
    }
  }
  const double extra = 14.0 * static_cast<double>(caption.size() - 1);
  // Key lines under the caption: one per trajectory drawn, and one for the markers.
  std::size_t key_lines = in.trajectory.empty() ? 0 : 1;
  for (const auto& t : in.more_trajectories) key_lines += t.points.empty() ? 0 : 1;
  const std::size_t trajectory_keys = key_lines;
  key_lines += in.markers.empty() ? 0 : 1;
  const double height =
      std::ceil(fr.y0 + plot_h + 78.0 + extra + 14.0 * static_cast<double>(key_lines > 1 ? key_lines - 1 : 0));
  const double bottom = fr.y0 + plot_h;

  svg::Writer w(width, height, " font-family=\"sans-serif\" font-size=\"12\"");
  w.rect(0, 0, width, height, svg::attr("fill", "#ffffff"));

  // Title: the joint and its references.
  w.text(fr.x0, 20, in.joint, " font-size=\"16\" font-weight=\"bold\"");
  std::string refs;
  static const char* kRefNames[] = {"r1 ", "r2 ", "r3 "};
  for (int k = 0; k < 3; ++k) {
    if (in.refs[k].empty()) continue;
    if (!refs.empty()) refs += " \u00b7 ";
    refs += kRefNames[k] + in.refs[k];
  }
  if (!in.buildable) refs += refs.empty() ? "verify-only" : " (verify-only)";
  if (!refs.empty()) w.text(fr.x0, 38, refs, " fill=\"#444\"");

  // Cells: one path per colour level, one "rectangle" per run of equal colour along zeta.
  std::vector<std::string> paths(levels);
  for (int om = 0; om < in.omega_bins; ++om) {
    const double y_top = fr.y(std::min((om + 1) * in.bin_deg, 360.0)), y_bot = fr.y(om * in.bin_deg);
    if (y_bot <= y_top) continue;
    int z = 0;
    while (z < in.zeta_bins) {
      const int lv = heat_level(in.counts[static_cast<size_t>(z) * in.omega_bins + om], hm.max_count, levels);
      int z1 = z + 1;
      while (z1 < in.zeta_bins && heat_level(in.counts[static_cast<size_t>(z1) * in.omega_bins + om], hm.max_count, levels) == lv) ++z1;
      if (lv >= 0) {
        const double xa = fr.x(z * in.bin_deg), xb = fr.x(z1 * in.bin_deg);
        if (xb > xa) {
          std::string& d = paths[lv];
          d += 'M';
          svg::append_number(d, xa, 0);
          d += ' ';
          svg::append_number(d, y_top, 0);
          d += 'h';
          svg::append_number(d, xb - xa, 0);
          d += 'v';
          svg::append_number(d, y_bot - y_top, 0);
          d += 'h';
          svg::append_number(d, xa - xb, 0);
          d += 'z';
          ++hm.runs;
        }
      }
      z = z1;
    }
  }
  w.open("g", " class=\"cells\" shape-rendering=\"crispEdges\"");
  for (int lv = 0; lv < levels; ++lv) {
    if (paths[lv].empty()) continue;
    const auto c = heat_colour((lv + 0.5) / levels);
    w.path(paths[lv], svg::attr("fill", svg::hex_colour(c[0], c[1], c[2])));
    ++hm.colours_used;
  }
  w.close();

  // Feasible region outline: the core solid; with a tolerance, the widened region dashed around it and
  // the band between them shaded.
  auto outline_path = [&](const std::vector<std::uint8_t>& mask, int* count) {
    const auto segs = region_outline(mask, in.zeta_bins, in.omega_bins, in.bin_deg);
    if (count) *count = static_cast<int>(segs.size());
    std::string d;
    for (const auto& s : segs) {
      d += 'M';
      svg::append_number(d, fr.x(s.zeta0), 0);
      d += ' ';
      svg::append_number(d, fr.y(s.omega0), 0);
      if (s.omega0 == s.omega1) {
        d += 'H';
        svg::append_number(d, fr.x(s.zeta1), 0);
      } else {
        d += 'V';
        svg::append_number(d, fr.y(s.omega1), 0);
      }
    }
    return d;
  };
  const bool band = !in.inside.empty() && !in.core_inside.empty() && in.core_inside != in.inside;
  if (band) {
    std::string d;
    for (int z = 0; z < in.zeta_bins; ++z)
      for (int c = 0; c < in.omega_bins;) {
        const auto cell = [&](int k) {
          const size_t i = static_cast<size_t>(z) * in.omega_bins + k;
          return in.inside[i] != 0 && in.core_inside[i] == 0;
        };
        if (!cell(c)) {
          ++c;
          continue;
        }
        int e = c;
        while (e < in.omega_bins && cell(e)) ++e;
        // omega increases upward: the run [c, e) spans y from omega e*bin down to c*bin.
        d += 'M';
        svg::append_number(d, fr.x(z * in.bin_deg), 0);
        d += ' ';
        svg::append_number(d, fr.y(e * in.bin_deg), 0);
        d += 'H';
        svg::append_number(d, fr.x((z + 1) * in.bin_deg), 0);
        d += 'V';
        svg::append_number(d, fr.y(c * in.bin_deg), 0);
        d += 'H';
        svg::append_number(d, fr.x(z * in.bin_deg), 0);
        d += 'Z';
        c = e;
      }
    if (!d.empty()) w.path(d, " class=\"tolerance-band\" fill=\"#7a7a7a\" fill-opacity=\"0.18\"");
    const std::string widened = outline_path(in.inside, nullptr);
    if (!widened.empty())
      w.path(widened, " class=\"tolerance-outline\" fill=\"none\" stroke=\"#333\" stroke-width=\"1.2\" "
                      "stroke-dasharray=\"4 3\"");
  }
  if (!in.inside.empty()) {
    const std::string d = outline_path(band ? in.core_inside : in.inside, &hm.outline_segments);
    if (!d.empty())
      w.path(d, " class=\"outline\" fill=\"none\" stroke=\"#111\" stroke-width=\"1.5\" stroke-linecap=\"square\"");
  }
  hm.tolerance_band = band;

  // Plot frame, ticks and axis labels.
  w.rect(fr.x0, fr.y0, plot_w, plot_h, " fill=\"none\" stroke=\"#222\" shape-rendering=\"crispEdges\"");
  std::string ticks;
  for (int z = 0; z <= 180; z += 30) {
    const double x = fr.x(z);
    point(ticks, 'M', x, bottom);
    ticks += "v5";
    w.text(x, bottom + 17, std::to_string(z), " text-anchor=\"middle\"");
  }
  for (int o = 0; o <= 360; o += 60) {
    const double y = fr.y(o);
    point(ticks, 'M', fr.x0, y);
    ticks += "h-5";
    w.text(fr.x0 - 8, y + 4, std::to_string(o), " text-anchor=\"end\"");
  }
  w.path(ticks, " stroke=\"#222\" fill=\"none\"");
  w.text(fr.x0 + plot_w / 2, bottom + 34, "\u03b6 vector angle (degrees)", " text-anchor=\"middle\"");
  {
    const double xl = 16, yl = fr.y0 + plot_h / 2;
    w.text(xl, yl, "\u03c9 torsion angle (degrees)",
           " text-anchor=\"middle\" transform=\"rotate(-90 " + svg::number(xl, 0) + " " + svg::number(yl, 0) + ")\"");
  }

  // Trajectory overlays (Fig. 5): the main one in red, then the others in their colours.
  std::vector<HeatmapTrajectory> overlays;
  if (!in.trajectory.empty()) overlays.push_back({in.trajectory_label, "#e3001b", in.trajectory});
  for (const auto& t : in.more_trajectories)
    if (!t.points.empty()) overlays.push_back(t);
  for (const auto& overlay : overlays) {
    const std::string colour = svg::escape(overlay.colour);
    const auto pieces = split_trajectory(overlay.points);
    hm.trajectory_pieces += static_cast<int>(pieces.size());
    std::string d;
    for (const auto& piece : pieces) {
      double lx = 0, ly = 0;
      for (size_t i = 0; i < piece.size(); ++i) {
        const double x = fr.xf(piece[i][0]), y = fr.yf(piece[i][1]);
        const bool last = i + 1 == piece.size();
        if (i > 0 && !last && std::abs(x - lx) < 0.6 && std::abs(y - ly) < 0.6) continue;  // below a pixel
        d += i == 0 ? 'M' : 'L';
        svg::append_number(d, x, 1);
        d += ' ';
        svg::append_number(d, y, 1);
        if (piece.size() == 1) d += "h0";
        lx = x;
        ly = y;
      }
    }
    if (!d.empty())
      w.path(d, " class=\"trajectory\" fill=\"none\" stroke=\"" + colour +
                    "\" stroke-width=\"1.6\" stroke-linejoin=\"round\" stroke-linecap=\"round\" stroke-opacity=\"0.85\"");
    if (!pieces.empty()) {
      const auto& s = pieces.front().front();
      w.circle(fr.xf(s[0]), fr.yf(s[1]), 3.5, " fill=\"" + colour + "\" stroke=\"#fff\" stroke-width=\"1\"");
      const auto& e = pieces.back().back();
      w.circle(fr.xf(e[0]), fr.yf(e[1]), 3.5, " fill=\"#fff\" stroke=\"" + colour + "\" stroke-width=\"1.5\"");
    }
  }

  // Numbered markers (Fig. 5's red dots), joined in order.
  if (!in.markers.empty()) {
    std::string d;
    bool pen_down = false;
    for (const auto& m : in.markers) {
      if (!finite2({m.zeta_deg, m.omega_deg})) {
        pen_down = false;
        continue;
      }
      d += pen_down ? 'L' : 'M';
      svg::append_number(d, fr.xf(std::clamp(m.zeta_deg, 0.0, 180.0)), 1);
      d += ' ';
      svg::append_number(d, fr.yf(std::clamp(m.omega_deg, 0.0, 360.0)), 1);
      pen_down = true;
    }
    if (!d.empty())
      w.path(d, " class=\"marker-line\" fill=\"none\" stroke=\"#e3001b\" stroke-width=\"1.4\" stroke-opacity=\"0.8\"");
    for (const auto& m : in.markers) {
      if (!finite2({m.zeta_deg, m.omega_deg})) continue;
      const double x = fr.xf(std::clamp(m.zeta_deg, 0.0, 180.0)), y = fr.yf(std::clamp(m.omega_deg, 0.0, 360.0));
      w.circle(x, y, 4.0,
               m.filled ? " class=\"marker inside\" fill=\"#e3001b\" stroke=\"#fff\" stroke-width=\"1.2\""
                        : " class=\"marker outside\" fill=\"#fff\" stroke=\"#e3001b\" stroke-width=\"2\"");
      if (!m.label.empty())
        w.text(x + 6, y - 5, m.label,
               " class=\"marker-label\" font-size=\"12\" font-weight=\"bold\" fill=\"#000\" stroke=\"#fff\" "
               "stroke-width=\"3\" paint-order=\"stroke\"");
      ++hm.markers_drawn;
    }
  }

  // Colour bar with count labels (log scale).
  {
    const double top = fr.y0, bar_h = plot_h;
    std::string bar;
    w.open("g", " shape-rendering=\"crispEdges\"");
    for (int lv = 0; lv < levels; ++lv) {
      const double ya = std::round(top + bar_h * (1.0 - static_cast<double>(lv + 1) / levels));
      const double yb = std::round(top + bar_h * (1.0 - static_cast<double>(lv) / levels));
      const auto c = heat_colour((lv + 0.5) / levels);
      w.rect(bar_x, ya, bar_w, yb - ya, svg::attr("fill", svg::hex_colour(c[0], c[1], c[2])));
    }
    w.rect(bar_x, top, bar_w, bar_h, " fill=\"none\" stroke=\"#222\"");
    w.rect(bar_x, bottom + 10, bar_w, 10, " fill=\"#fff\" stroke=\"#222\"");
    w.close();
    w.text(bar_x + bar_w + 5, bottom + 19, "0", " font-size=\"11\"");
    if (hm.max_count > 0) {
      const double lmax = std::log1p(static_cast<double>(hm.max_count));
      auto y_of = [&](double v) { return top + bar_h * (1.0 - std::log1p(v) / lmax); };
      const double y_max = y_of(static_cast<double>(hm.max_count));
      double last_y = 1e9;
      std::string tick;
      for (double v = 1; v < static_cast<double>(hm.max_count); v *= 10) {
        const double y = y_of(v);
        if (last_y - y < 13 || y - y_max < 13) continue;
        point(tick, 'M', bar_x + bar_w, y, 1);
        tick += "h3";
        w.text(bar_x + bar_w + 5, y + 4, count_label(v), " font-size=\"11\"");
        last_y = y;
      }
      point(tick, 'M', bar_x + bar_w, y_max, 1);
      tick += "h3";
      w.text(bar_x + bar_w + 5, y_max + 4, count_label(static_cast<double>(hm.max_count)), " font-size=\"11\"");
      w.path(tick, " stroke=\"#222\"");
    }
    w.text(bar_x - 2, top - 6, "frames", " font-size=\"11\" fill=\"#444\"");
  }

  // Captions under the plot.
  for (std::size_t i = 0; i < caption.size(); ++i) w.text(fr.x0, bottom + 54 + 14.0 * i, caption[i], " fill=\"#222\"");
  for (std::size_t k = 0; k < overlays.size(); ++k) {
    const double y = bottom + 67 + extra + 14.0 * static_cast<double>(k);
    std::string key;
    point(key, 'M', fr.x0, y);
    key += "h18";
    w.path(key, " stroke=\"" + svg::escape(overlays[k].colour) + "\" stroke-width=\"2\"");
    w.text(fr.x0 + 24, y + 4,
           (overlays[k].label.empty() ? std::string("trajectory") : overlays[k].label) + " (" +
               std::to_string(overlays[k].points.size()) + " frames" +
               (k == 0 ? std::string("; filled dot = first, open = last)") : std::string(")")),
           " fill=\"#222\" font-size=\"11\"");
  }
  if (!in.markers.empty()) {
    const double ky = bottom + 67.0 + extra + 14.0 * static_cast<double>(trajectory_keys);
    w.circle(fr.x0 + 5, ky, 4.0, " fill=\"#e3001b\" stroke=\"#fff\" stroke-width=\"1.2\"");
    w.circle(fr.x0 + 17, ky, 4.0, " fill=\"#fff\" stroke=\"#e3001b\" stroke-width=\"2\"");
    w.text(fr.x0 + 26, ky + 4,
           (in.markers_label.empty() ? std::string("points") : in.markers_label) + " (filled = inside, open = outside)",
           " fill=\"#222\" font-size=\"11\"");
  }
  hm.svg = w.finish();
  return hm;
}

std::string heatmap_file_name(const std::string& joint) {
  std::string s;
  for (unsigned char c : joint) s += (std::isalnum(c) || c == '-' || c == '_') ? static_cast<char>(c) : '_';
  if (s.empty()) s.push_back('_');
  s += ".svg";
  return s;
}

std::string heatmap_index_html(const std::string& title, const std::vector<std::string>& notes,
                               const std::vector<HeatmapIndexEntry>& entries) {
  using svg::escape;
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n<title>" + escape(title) +
      "</title>\n<style>\nbody{font-family:sans-serif;margin:16px;color:#222}\n"
      ".grid{display:flex;flex-wrap:wrap;gap:12px}\nfigure{margin:0;border:1px solid #ddd;padding:6px}\n"
      "figure img{display:block;width:390px;height:auto}\nfigcaption{font-size:13px;max-width:390px}\n"
      ".refs{color:#555}\n</style>\n</head>\n<body>\n<h1>" +
      escape(title) + "</h1>\n";
  for (const auto& n : notes) h += "<p>" + escape(n) + "</p>\n";
  h += "<div class=\"grid\">\n";
  for (const auto& e : entries) {
    h += "<figure id=\"" + escape(e.joint) + "\">\n<a href=\"" + escape(e.file) + "\"><img src=\"" + escape(e.file) +
         "\" alt=\"" + escape(e.joint) + " heat map\"/></a>\n<figcaption><b>" + escape(e.joint) + "</b>";
    std::string refs;
    for (const auto& r : e.refs)
      if (!r.empty()) refs += (refs.empty() ? "" : ", ") + escape(r);
    if (!refs.empty()) h += " <span class=\"refs\">(" + refs + (e.buildable ? "" : "; verify-only") + ")</span>";
    h += "<br/>";
    if (e.share_of_square || e.share_of_sphere) {
      h += "feasible: ";
      if (e.share_of_square) h += escape(percent(*e.share_of_square)) + " of square";
      if (e.share_of_square && e.share_of_sphere) h += ", ";
      if (e.share_of_sphere) h += escape(percent(*e.share_of_sphere)) + " of sphere";
      h += "; ";
    }
    h += "n = " + std::to_string(e.total) + "</figcaption>\n</figure>\n";
  }
  h += "</div>\n</body>\n</html>\n";
  return h;
}

}  // namespace vtmotion
