#include "vtmotion/filmstrip.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vtmotion/error.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/svg.hpp"

namespace vtmotion {
namespace {

constexpr const char* kAxisName = "XYZ";

Eigen::Vector3d extent_of(const Eigen::Vector3d* points, size_t count) {
  if (count == 0) return Eigen::Vector3d::Zero();
  Eigen::Vector3d lo = points[0], hi = points[0];
  for (size_t k = 1; k < count; ++k) {
    lo = lo.cwiseMin(points[k]);
    hi = hi.cwiseMax(points[k]);
  }
  return hi - lo;
}

const char* view_name(FilmstripView v) { return v == FilmstripView::Front ? "front" : "side"; }

}  // namespace

int up_axis_of(const Skeleton& skeleton, const Eigen::Vector3d* posed_extent) {
  const std::vector<Eigen::Vector3d> all = skeleton.rest_positions();
  std::vector<Eigen::Vector3d> rest;  // the body's points (never a far root's)
  for (int i = 0; i < skeleton.joint_count(); ++i) {
    if (!skeleton.in_body(i)) continue;
    rest.push_back(all[i]);
    for (const auto& e : skeleton.joint(i).end_sites) rest.push_back(all[i] + e);
  }
  const Eigen::Vector3d r = extent_of(rest.data(), rest.size());
  int tallest = 1;
  for (int axis : {0, 2})
    if (r[axis] > r[tallest]) tallest = axis;
  if (tallest == 1 || !(r[tallest] >= 1.5 * r[1])) return 1;
  if (posed_extent && !((*posed_extent)[tallest] >= 2.0 * (*posed_extent)[1])) return 1;
  return tallest;
}

std::array<int, 2> horizontal_axes(int up_axis) {
  switch (up_axis) {
    case 0: return {1, 2};
    case 2: return {0, 1};
    default: return {0, 2};
  }
}

std::vector<int> evenly_spaced_frames(int frame_count, int count) {
  std::vector<int> out;
  if (frame_count <= 0 || count <= 0) return out;
  if (frame_count <= count) {
    for (int f = 0; f < frame_count; ++f) out.push_back(f);
    return out;
  }
  if (count == 1) return {0};
  for (int k = 0; k < count; ++k) {
    const int f = static_cast<int>(std::lround(static_cast<double>(k) * (frame_count - 1) / (count - 1)));
    if (out.empty() || out.back() != f) out.push_back(f);
  }
  return out;
}

Filmstrip draw_filmstrip(const Skeleton& sk, const Motion& motion, const FilmstripOptions& options) {
  if (motion.frame_count <= 0 || sk.joint_count() == 0) throw Error("filmstrip: the motion has no frames or joints");
  if (motion.channel_count != sk.channel_count()) throw Error("filmstrip: motion and skeleton channel counts differ");
  if (options.views.empty()) throw Error("filmstrip: no views asked for");
  if (!(options.figure_height_px > 0.0) || !std::isfinite(options.figure_height_px))
    throw Error("filmstrip: figure height must be positive");
  Filmstrip out;
  out.frames = options.frames.empty() ? evenly_spaced_frames(motion.frame_count, 8) : options.frames;
  if (static_cast<int>(out.frames.size()) > options.max_frames)
    throw Error("filmstrip: " + std::to_string(out.frames.size()) + " frames asked for, at most " +
                std::to_string(options.max_frames) + " (use a step, A:B:STEP)");
  for (int f : out.frames)
    if (f < 0 || f >= motion.frame_count)
      throw Error("filmstrip: frame " + std::to_string(f) + " is outside 0.." + std::to_string(motion.frame_count - 1));
  if (options.highlight_joint && (*options.highlight_joint < 0 || *options.highlight_joint >= sk.joint_count()))
    throw Error("filmstrip: highlight joint index out of range");

  const int n = sk.joint_count();
  const int columns = static_cast<int>(out.frames.size());

  std::vector<bool> in_limb(n, false);
  if (options.highlight_joint)
    for (int i = 0; i < n; ++i)
      in_limb[i] = i == *options.highlight_joint || (sk.parent(i) >= 0 && in_limb[sk.parent(i)]);
  int end_count = 0;
  for (int i = 0; i < n; ++i) end_count += static_cast<int>(sk.joint(i).end_sites.size());
  if (!options.end_sites) end_count = 0;
  std::vector<char> body_end;  // per end-site point: its joint is in the body (Skeleton::in_body)
  for (int i = 0; i < n && end_count > 0; ++i)
    for (size_t k = 0; k < sk.joint(i).end_sites.size(); ++k) body_end.push_back(sk.in_body(i));

  // World points of every shown frame: joints first, then end sites.
  const int per_frame = n + end_count;
  std::vector<Eigen::Vector3d> points(static_cast<size_t>(columns) * per_frame);
  {
    KinematicsWorkspace<double> ws;
    ws.resize(n);
    std::vector<Eigen::Vector3d> ends;
    for (int c = 0; c < columns; ++c) {
      forward_kinematics_fast(sk, motion.frame(out.frames[c]).data(), ws);
      Eigen::Vector3d* row = points.data() + static_cast<size_t>(c) * per_frame;
      std::copy(ws.world_position.begin(), ws.world_position.end(), row);
      if (end_count > 0) {
        end_site_positions(sk, ws, ends);
        std::copy(ends.begin(), ends.end(), row + n);
      }
    }
  }
  for (const auto& p : points)
    if (!p.allFinite()) throw Error("filmstrip: forward kinematics gave a non-finite position");

  // Candidate links (from, to) as point indices; bones are those of constant, non-zero length.
  struct Bone {
    int from, to;
    bool highlighted;
  };
  std::vector<Bone> links;
  for (int i = 0; i < n; ++i)
    if (sk.parent(i) >= 0) links.push_back({sk.parent(i), i, in_limb[sk.parent(i)]});
  if (end_count > 0) {
    int e = n;
    for (int i = 0; i < n; ++i)
      for (size_t k = 0; k < sk.joint(i).end_sites.size(); ++k) links.push_back({i, e++, in_limb[i]});
  }
  std::vector<Bone> bones;
  for (const Bone& l : links) {
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    for (int c = 0; c < columns; ++c) {
      const Eigen::Vector3d* row = points.data() + static_cast<size_t>(c) * per_frame;
      const double len = (row[l.to] - row[l.from]).norm();
      lo = std::min(lo, len);
      hi = std::max(hi, len);
    }
    if (hi > 0.0 && hi - lo <= 0.05 * hi) bones.push_back(l);
  }
  std::stable_partition(bones.begin(), bones.end(), [](const Bone& b) { return !b.highlighted; });
  std::vector<bool> drawn(per_frame, false);
  for (const Bone& b : bones) drawn[b.from] = drawn[b.to] = true;
  std::vector<int> dots;  // joints drawn as dots: the ends of bones (a lone root when there are none)
  for (int i = 0; i < n; ++i)
    if (drawn[i]) dots.push_back(i);
  if (bones.empty()) {
    drawn[0] = true;
    dots.push_back(0);
  }
  out.centre_joint = dots.front();
  out.bones_per_figure = static_cast<int>(bones.size());
  out.joints_per_figure = static_cast<int>(dots.size());

  Eigen::Vector3d posed_extent = Eigen::Vector3d::Zero();
  {
    std::vector<Eigen::Vector3d> shown;
    for (int c = 0; c < columns; ++c) {
      shown.clear();
      const Eigen::Vector3d* row = points.data() + static_cast<size_t>(c) * per_frame;
      for (int k = 0; k < per_frame; ++k)
        if (drawn[k] && (k >= n ? body_end[k - n] : sk.in_body(k))) shown.push_back(row[k]);
      posed_extent += extent_of(shown.data(), shown.size()) / columns;
    }
  }
  out.up_axis = options.up_axis ? *options.up_axis : up_axis_of(sk, &posed_extent);
  if (out.up_axis < 0 || out.up_axis > 2) throw Error("filmstrip: up axis must be 0, 1 or 2");
  const int up = out.up_axis;
  const std::array<int, 2> hz = horizontal_axes(up);

  out.floor = std::numeric_limits<double>::infinity();
  out.top = -std::numeric_limits<double>::infinity();
  double half_width = 0.0;  // largest horizontal distance from the centre joint, any view, any frame
  const int rows = static_cast<int>(options.views.size());
  out.centre_h.assign(rows, std::vector<double>(columns, 0.0));
  const int centre = out.centre_joint;
  for (int c = 0; c < columns; ++c) {
    const Eigen::Vector3d* row = points.data() + static_cast<size_t>(c) * per_frame;
    for (int r = 0; r < rows; ++r) out.centre_h[r][c] = row[centre][hz[options.views[r] == FilmstripView::Front ? 0 : 1]];
    for (int k = 0; k < per_frame; ++k) {
      if (!drawn[k]) continue;
      out.floor = std::min(out.floor, row[k][up]);
      out.top = std::max(out.top, row[k][up]);
      for (int a : hz) half_width = std::max(half_width, std::abs(row[k][a] - row[centre][a]));
    }
  }
  double extent = out.top - out.floor;
  if (!(extent > 1e-12 * std::max(1.0, std::abs(out.top)))) extent = std::max(2.0 * half_width, 1.0);
  out.scale_px_per_unit = options.figure_height_px / extent;
  // Wide creatures (a crab, an elephant seen from the side): keep a cell at most 1.5 figure heights wide.
  if (half_width > 0.0) out.scale_px_per_unit = std::min(out.scale_px_per_unit, 0.75 * options.figure_height_px / half_width);
  const double s = out.scale_px_per_unit;

  // Layout (pixels).
  const double left = 72.0, title_h = options.title.empty() ? 8.0 : 26.0, label_h = 34.0;
  const double pad_top = 12.0, pad_bottom = 16.0;
  const double cell_w = std::max(2.0 * half_width * s + 24.0, 96.0);
  const double row_h = options.figure_height_px + pad_top + pad_bottom;
  out.width_px = std::ceil(left + cell_w * columns + 8.0);
  out.height_px = std::ceil(title_h + label_h + row_h * rows + 4.0);
  for (int c = 0; c < columns; ++c) out.cell_center_x.push_back(left + cell_w * (c + 0.5));
  for (int r = 0; r < rows; ++r) out.row_floor_y.push_back(title_h + label_h + row_h * r + pad_top + options.figure_height_px);

  svg::Writer w(out.width_px, out.height_px, " font-family=\"sans-serif\"");
  w.raw(
      "<style>.bone{stroke:#3a3a3a;stroke-width:2;stroke-linecap:round}.joint{fill:#3a3a3a}"
      ".hl{stroke:#d62728;fill:#d62728}.floor{stroke:#9a8f80;stroke-width:1.5}.frame{stroke:#ddd;fill:none}"
      "text{font-size:12px;fill:#222}.small{font-size:10px;fill:#555}</style>\n");
  w.rect(0, 0, out.width_px, out.height_px, svg::attr("fill", "#ffffff"));
  if (!options.title.empty()) w.text(8, 18, options.title, " style=\"font-size:14px\"");
  const double joint_r = 2.6;
  for (int c = 0; c < columns; ++c) {
    const int f = out.frames[c];
    const double t = f * motion.frame_time;
    if (static_cast<size_t>(c) < options.column_labels.size()) {
      for (int line = 0; line < 2; ++line) {
        std::string_view text = options.column_labels[c][line];
        const bool red = !text.empty() && text.front() == '!';
        if (red) text.remove_prefix(1);
        std::string attrs = " text-anchor=\"middle\"";
        if (line == 1) attrs += " class=\"small\"";
        if (red) attrs += " style=\"fill:#d62728;font-weight:bold\"";
        w.text(out.cell_center_x[c], title_h + 14 + 14 * line, text, attrs);
      }
      continue;
    }
    w.text(out.cell_center_x[c], title_h + 14, "frame " + std::to_string(f), " text-anchor=\"middle\"");
    w.text(out.cell_center_x[c], title_h + 28, svg::number(t, 3) + " s", " text-anchor=\"middle\" class=\"small\"");
  }
  for (int r = 0; r < rows; ++r) {
    const FilmstripView view = options.views[r];
    const int h = hz[view == FilmstripView::Front ? 0 : 1];
    const double y_floor = out.row_floor_y[r];
    const double y_top = title_h + label_h + row_h * r;
    w.text(8, y_top + row_h * 0.5 - 4, view_name(view));
    w.text(8, y_top + row_h * 0.5 + 10, std::string(1, kAxisName[h]) + "-" + kAxisName[up] + " (" + kAxisName[h] + " \u2192)",
           " class=\"small\"");
    for (int c = 0; c < columns; ++c) {
      const double x0 = left + cell_w * c;
      w.rect(x0 + 2, y_top + 2, cell_w - 4, row_h - 4, " class=\"frame\"");
      w.line(x0 + 6, y_floor, x0 + cell_w - 6, y_floor, " class=\"floor\"");
      const Eigen::Vector3d* pts = points.data() + static_cast<size_t>(c) * per_frame;
      const double cx = out.cell_center_x[c], rh = out.centre_h[r][c];
      auto px = [&](const Eigen::Vector3d& p) { return cx + s * (p[h] - rh); };
      auto py = [&](const Eigen::Vector3d& p) { return y_floor - s * (p[up] - out.floor); };
      w.open("g", " class=\"figure\"" + svg::attr("data-frame", std::to_string(out.frames[c])) +
                      svg::attr("data-view", view_name(view)));
      for (const Bone& b : bones)
        w.line(px(pts[b.from]), py(pts[b.from]), px(pts[b.to]), py(pts[b.to]),
               b.highlighted ? " class=\"bone hl\"" : " class=\"bone\"");
      for (int d : dots) w.circle(px(pts[d]), py(pts[d]), joint_r, in_limb[d] ? " class=\"joint hl\"" : " class=\"joint\"");
      w.close();
    }
  }
  if (options.highlight_joint)
    w.text(out.width_px - 8, 18, "highlighted: " + sk.joint(*options.highlight_joint).name,
           " text-anchor=\"end\" style=\"fill:#d62728\"");
  out.svg = w.finish();
  return out;
}

}  // namespace vtmotion
