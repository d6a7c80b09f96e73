// Benchmark pictures made from the written files: traces, a heat map with trajectories, filmstrips.
#include <fmt/format.h>

#include <cmath>
#include <map>

#include "vtmotion/benchmark.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/charts.hpp"
#include "vtmotion/check.hpp"
#include "vtmotion/filmstrip.hpp"
#include "vtmotion/heatmap.hpp"
#include "vtmotion/metrics.hpp"
#include "vtmotion/view_page.hpp"

namespace vtmotion {

namespace fs = std::filesystem;

namespace {

const char* colour_of(const std::string& m) {
  if (m == "source") return "#222222";
  if (m == "copy") return "#9a9a9a";
  if (m == "ik") return "#4a90d9";
  if (m == "vt") return "#ff7f0e";
  return "#8e6bbf";
}

const BenchRow* find_row(const std::vector<BenchRow>& rows, const std::string& body, const std::string& motion,
                         const std::string& method) {
  for (const auto& r : rows)
    if (r.kind == "suite" && r.body == body && r.motion == motion && r.method == method && r.ok) return &r;
  return nullptr;
}

const BenchMotion* first_walk(const BenchOptions& o) {
  for (const auto& m : o.motions)
    if (m.name.rfind("walk", 0) == 0) return &m;
  return o.motions.empty() ? nullptr : &o.motions.front();
}

// Left ankle height over the scaled source floor and plant drift during the source's left-foot contacts.
void traces(const BenchOptions& o, const std::vector<BenchRow>& rows, const std::string& body, const BenchMotion& motion,
            BenchReport& rep) {
  const MeasuredMotion src = measure_motion(read_bvh(motion.file));
  const Contacts contacts = detect_contacts(src);
  const FootJointContacts* ankle = nullptr;
  for (const auto& j : contacts.joints)
    if (j.joint == "LeftFoot") ankle = &j;
  if (!ankle) return;
  LineChart height, drift;
  height.title = fmt::format("Left ankle height above the floor: {} on {}", motion.name, body);
  height.x_label = drift.x_label = "time (s)";
  height.y_label = "height (H of each figure)";
  drift.title = fmt::format("Left foot plant drift during the source's contacts: {} on {}", motion.name, body);
  drift.y_label = "distance from the plant (L)";
  const auto runs = contact_runs(ankle->contact, src.frame_time);
  for (const auto& [a, b] : runs) {
    height.bands.emplace_back(a * src.frame_time, b * src.frame_time);
    drift.bands.emplace_back(a * src.frame_time, b * src.frame_time);
  }
  height.band_label = drift.band_label = "source contact (left ankle)";
  auto add = [&](const std::string& name, const MeasuredMotion& m, double ratio) {
    LineSeries h{name, colour_of(name), {}, {}, name == "source"}, d{name, colour_of(name), {}, {}, name == "source"};
    const int j = m.ankle[0];
    const double floor = ratio * ankle->floor;
    std::vector<int> run_of(static_cast<std::size_t>(m.frame_count()), -1);
    for (std::size_t r = 0; r < runs.size(); ++r)
      for (int f = runs[r].first; f <= runs[r].second && f < m.frame_count(); ++f) run_of[f] = static_cast<int>(r);
    for (int f = m.first_frame; f < m.frame_count() && f < src.frame_count(); ++f) {
      const double t = f * m.frame_time;
      h.x.push_back(t);
      h.y.push_back((m.height_of(m.position(f, j)) - floor) / m.height);
      d.x.push_back(t);
      const int r = run_of[f];
      d.y.push_back(r < 0 ? std::numeric_limits<double>::quiet_NaN()
                          : m.horizontal(m.position(f, j) - m.position(runs[r].first, j)).norm() / m.leg_length);
    }
    height.series.push_back(std::move(h));
    drift.series.push_back(std::move(d));
  };
  std::string used;
  for (const char* method : {"copy", "ik", "vt"}) {
    const BenchRow* r = find_row(rows, body, motion.name, method);
    if (!r) continue;
    const MeasuredMotion out = measure_motion(read_bvh(o.out_dir / r->output));
    add(method, out, out.leg_length / src.leg_length);
    used += std::string(used.empty() ? "" : ", ") + method;
  }
  if (height.series.empty()) return;
  // The source in its own units (its L and H), as a reference.
  add("source", src, 1.0);
  rep.files.emplace_back("plots/trace_foot_height.svg", draw_line_chart(height));
  rep.files.emplace_back("plots/trace_plant_drift.svg", draw_line_chart(drift));
  rep.markdown += fmt::format("\n## Traces: {} on {} ({})\n\n![foot height](plots/trace_foot_height.svg)\n"
                              "![plant drift](plots/trace_plant_drift.svg)\n",
                              motion.name, body, used);
}

void heatmap(const BenchOptions& o, const std::vector<BenchRow>& rows, const BenchFigureOptions& fo, const BenchMotion& motion,
             BenchReport& rep) {
  const JointHistogram* h = fo.model->find(fo.heatmap_joint);
  if (!h || h->total() == 0) return;
  CheckOptions co;
  co.keep_trajectories = true;
  co.humanoid_test = false;
  const FeasibleRegions regions = build_feasible_regions(*fo.model, co.region);
  auto trajectory = [&](const MotionFile& m) {
    const CheckResult c = check_motion(m, *fo.model, regions, co);
    for (const auto& j : c.joints)
      if (j.joint == fo.heatmap_joint) return std::make_pair(j.trajectory, j.outside_share);
    return std::make_pair(std::vector<std::array<double, 2>>{}, 0.0);
  };
  HeatmapInput in;
  in.joint = h->joint;
  in.refs = h->refs;
  in.buildable = h->buildable;
  in.bin_deg = fo.model->bin_deg();
  in.zeta_bins = fo.model->zeta_bins();
  in.omega_bins = fo.model->omega_bins();
  in.counts = h->counts;
  const FeasibleRegion region(*h, *fo.model, co.region);
  in.inside = region.inside();
  const auto [src_traj, src_out] = trajectory(read_bvh(motion.file));
  in.more_trajectories.push_back({fmt::format("source {} ({:.1f}% outside; filled dot = first, open = last)", motion.name,
                                              100 * src_out),
                                  "#111111", src_traj});
  for (const char* method : {"ik", "vt"}) {
    const BenchRow* r = find_row(rows, fo.heatmap_body, motion.name, method);
    if (!r) continue;
    const auto [t, out] = trajectory(read_bvh(o.out_dir / r->output));
    in.more_trajectories.push_back({fmt::format("{} on {} ({:.1f}% outside)", method, fo.heatmap_body, 100 * out),
                                    colour_of(method), t});
  }
  if (in.more_trajectories.size() < 2) return;
  const std::string file = "plots/heatmap_" + bench_file_stem(fo.heatmap_joint) + ".svg";
  rep.files.emplace_back(file, draw_heatmap(in).svg);
  rep.markdown += fmt::format("\n## {} on {}: the source's, `ik`'s and `vt`'s trajectories over the learned region\n\n![]({})\n",
                              fo.heatmap_joint, fo.heatmap_body, file);
}

void filmstrips(const BenchOptions& o, const std::vector<BenchRow>& rows, const BenchMotion& motion, BenchReport& rep) {
  std::string md;
  const MotionFile src = read_bvh(motion.file);
  for (const auto& body : o.bodies) {
    std::vector<SvgPicture> pics;
    for (const char* method : {"source", "copy", "vt"}) {
      FilmstripOptions f;
      f.views = {FilmstripView::Front};
      f.figure_height_px = 120;
      Filmstrip strip;
      if (std::string(method) == "source") {
        const BenchRow* any = find_row(rows, body.name, motion.name, "vt");
        if (!any) any = find_row(rows, body.name, motion.name, "copy");
        if (!any) break;
        const MotionFile out = read_bvh(o.out_dir / any->output);
        f.frames = evenly_spaced_frames(out.motion.frame_count, 8);
        f.title = "source: " + motion.name;
        strip = draw_filmstrip(src.skeleton, src.motion, f);
      } else {
        const BenchRow* r = find_row(rows, body.name, motion.name, method);
        if (!r) continue;
        const MotionFile out = read_bvh(o.out_dir / r->output);
        f.frames = evenly_spaced_frames(out.motion.frame_count, 8);
        f.title = std::string(method) + " on " + body.name;
        strip = draw_filmstrip(out.skeleton, out.motion, f);
      }
      pics.push_back({strip.svg, strip.width_px, strip.height_px});
    }
    if (pics.size() < 2) continue;
    const std::string file = "filmstrips/" + bench_file_stem(body.name) + ".svg";
    rep.files.emplace_back(file, stack_vertically(pics));
    md += fmt::format("- [{}]({})\n", body.name, file);
  }
  if (!md.empty())
    rep.markdown += fmt::format("\n## Filmstrips: {} with source, `copy` and `vt` in rows\n\n{}", motion.name, md);
}

// One viewer page per body: the walk's source, copy and vt side by side, playing in sync.
void pages(const BenchOptions& o, const std::vector<BenchRow>& rows, const BenchFigureOptions& fo, const BenchMotion& motion,
           BenchReport& rep) {
  std::string md;
  ViewPageOptions vo;
  vo.three_dir = fo.three_dir;
  vo.model = fo.model;
  for (const auto& body : o.bodies) {
    std::vector<ViewMotion> vm;
    for (const char* method : {"copy", "vt"}) {
      const BenchRow* r = find_row(rows, body.name, motion.name, method);
      if (!r) continue;
      vm.push_back({std::string(method) + " on " + body.name, read_bvh(o.out_dir / r->output), nullptr, std::nullopt});
    }
    if (vm.empty()) continue;
    vm.insert(vm.begin(), ViewMotion{"source: " + motion.name, read_bvh(motion.file), nullptr, std::nullopt});
    vo.title = motion.name + " on " + body.name;
    const std::string file = "pages/" + bench_file_stem(body.name) + ".html";
    rep.files.emplace_back(file, build_view_page(vm, vo).html);
    md += fmt::format("- [{}]({})\n", body.name, file);
  }
  if (!md.empty())
    rep.markdown += fmt::format("\n## Viewer pages: {} with source, `copy` and `vt` playing side by side\n\n{}", motion.name, md);
}

}  // namespace

void bench_figures(const BenchOptions& o, const std::vector<BenchRow>& rows, const BenchFigureOptions& fo, BenchReport& rep) {
  const BenchMotion* walk = first_walk(o);
  if (!walk) return;
  std::string body = fo.trace_body;
  if (!find_row(rows, body, walk->name, "vt") && !find_row(rows, body, walk->name, "copy")) {
    body.clear();
    for (const auto& b : o.bodies)
      if (find_row(rows, b.name, walk->name, "vt") || find_row(rows, b.name, walk->name, "copy")) {
        body = b.name;
        break;
      }
  }
  if (!body.empty()) traces(o, rows, body, *walk, rep);
  if (fo.model) {
    BenchFigureOptions h = fo;
    if (!find_row(rows, h.heatmap_body, walk->name, "vt")) h.heatmap_body = body;
    heatmap(o, rows, h, *walk, rep);
  }
  filmstrips(o, rows, *walk, rep);
  if (!fo.three_dir.empty()) pages(o, rows, fo, *walk, rep);
}

}  // namespace vtmotion
