// The benchmark report from rows alone: pooled tables, verdicts, the commercial comparison, plots.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "vtmotion/benchmark.hpp"
#include "vtmotion/charts.hpp"

namespace vtmotion {

namespace {

struct Metric {
  const char* column;
  const char* title;
  const char* unit;
  int decimals;
  double scale;      // shown value = value * scale
  bool lower_better;
  double match_slack;  // "matches": within 5% or this much (in the column's own unit) of the other
};

const std::vector<Metric>& table_metrics() {
  static const std::vector<Metric> m = {
      {"drift_mean_L", "plant drift, mean", "L", 4, 1, true, 0.0001},
      {"sliding_mean_H_per_s", "foot sliding, mean", "H/s", 4, 1, true, 0.0001},
      {"penetration_max_H", "floor penetration, max", "H", 4, 1, true, 0.0001},
      {"floor_offset_abs_H", "|floor offset|", "H", 4, 1, true, 0.0001},
      {"pose_thigh_mean_deg", "pose fidelity, thigh", "degrees", 2, 1, true, 0.05},
      {"pose_shin_mean_deg", "pose fidelity, shin", "degrees", 2, 1, true, 0.05},
      {"pose_upper_arm_mean_deg", "pose fidelity, upper arm", "degrees", 2, 1, true, 0.05},
      {"pose_forearm_mean_deg", "pose fidelity, forearm", "degrees", 2, 1, true, 0.05},
      {"pose_hand_mean_deg", "pose fidelity, hand", "degrees", 2, 1, true, 0.05},
      {"pose_foot_mean_deg", "pose fidelity, foot", "degrees", 2, 1, true, 0.05},
      {"pose_spine_mean_deg", "pose fidelity, spine", "degrees", 2, 1, true, 0.05},
      {"hands_error_mean_H", "hands error, mean", "H", 4, 1, true, 0.0001},
      {"bone_length_error_H", "bone length error", "H", 5, 1, true, 0.00001},
      {"jerk_ratio", "jerk ratio (output / source)", "ratio", 2, 1, true, 0.01},
      {"model_newly_outside_share", "newly outside (shipped model)", "% of joint-frames", 2, 100, true, 0.0001},
      {"model2_newly_outside_share", "newly outside (held-out model)", "% of joint-frames", 2, 100, true, 0.0001},
  };
  return m;
}

const char* method_colour(const std::string& m) {
  if (m == "copy") return "#9a9a9a";
  if (m == "ik") return "#4a90d9";
  if (m == "vt") return "#d9534f";
  if (m == "commercial") return "#5cb85c";
  return "#8e6bbf";
}

std::string cell(double v, int decimals) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : "-"; }

// Rows with derived columns added (the absolute floor offset).
std::vector<BenchRow> with_derived(std::vector<BenchRow> rows) {
  for (auto& r : rows) {
    const double f = r.value("floor_offset_H");
    r.columns.emplace_back("floor_offset_abs_H", std::isfinite(f) ? std::abs(f) : f);
  }
  return rows;
}

template <class T>
std::vector<std::string> ordered_unique(const std::vector<T>& rows, std::string T::*field) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const auto& r : rows)
    if (seen.insert(r.*field).second) out.push_back(r.*field);
  return out;
}

const PooledRow* find_pooled(const std::vector<PooledRow>& p, const std::string& kind, const std::string& body,
                             const std::string& method) {
  for (const auto& r : p)
    if (r.kind == kind && r.body == body && r.method == method) return &r;
  return nullptr;
}

// "vt beats B on metric on every body" with the exceptions named.
std::string verdict(const std::vector<PooledRow>& pooled, const std::vector<std::string>& bodies, const std::string& kind,
                    const std::string& a, const std::string& b, const Metric& m, bool match_is_enough = false) {
  int better = 0, compared = 0;
  std::vector<std::string> worse;
  for (const auto& body : bodies) {
    const PooledRow* ra = find_pooled(pooled, kind, body, a);
    const PooledRow* rb = find_pooled(pooled, kind, body, b);
    if (!ra || !rb) continue;
    const double va = ra->value(m.column), vb = rb->value(m.column);
    if (!std::isfinite(va) || !std::isfinite(vb)) continue;
    ++compared;
    const bool ok = match_is_enough ? va <= vb * 1.05 + m.match_slack : va < vb;
    if (ok) ++better;
    else worse.push_back(fmt::format("{} ({} {} against {} {})", body, cell(va * m.scale, m.decimals), a,
                                     cell(vb * m.scale, m.decimals), b));
  }
  std::string s = fmt::format("- **{}**: `{}` {} `{}` on {} of {} bodies", m.title, a,
                              match_is_enough ? "matches or beats" : "beats", b, better, compared);
  if (!worse.empty()) {
    s += "; NOT on ";
    for (std::size_t i = 0; i < worse.size(); ++i) s += (i ? ", " : "") + worse[i];
  }
  return s + ".\n";
}

std::string pooled_table(const std::vector<PooledRow>& pooled, const std::string& kind, const std::vector<std::string>& bodies,
                         const std::vector<std::string>& methods) {
  std::string md = "| body | method | cases |";
  std::string sep = "|---|---|---:|";
  for (const auto& m : table_metrics()) {
    md += fmt::format(" {} ({}) |", m.title, std::string(m.unit) == "% of joint-frames" ? "%" : m.unit);
    sep += "---:|";
  }
  md += "\n" + sep + "\n";
  for (const auto& body : bodies)
    for (const auto& method : methods) {
      const PooledRow* r = find_pooled(pooled, kind, body, method);
      if (!r) continue;
      md += fmt::format("| {} | {} | {}{} |", body, method, r->cases - r->failed,
                        r->failed ? fmt::format(" ({} failed)", r->failed) : "");
      for (const auto& m : table_metrics()) md += " " + cell(r->value(m.column) * m.scale, m.decimals) + " |";
      md += "\n";
    }
  return md;
}

}  // namespace

BenchReport bench_report(const std::vector<BenchRow>& input_rows, const BenchReportInfo& info) {
  const std::vector<BenchRow> rows = with_derived(input_rows);
  const std::vector<PooledRow> pooled = pool_bench_rows(rows);
  BenchReport rep;
  std::string& md = rep.markdown;
  md += "# Retargeting benchmark\n\n";
  md += "Every output was written as BVH and scored from the written files against its source (`vtmotion score`, "
        "DOMAIN 6): lengths in the output's leg length L and body height H, pose fidelity in degrees between "
        "bone directions, outside shares judged by two models. Pooled: the mean over motions; maxima pooled by "
        "their maximum. `-` = not measured.\n\n";
  if (!info.command.empty()) md += "Command: `" + info.command + "`\n\n";
  for (const auto& n : info.notes) md += n + "\n\n";

  std::vector<BenchRow> suite, commercial;
  for (const auto& r : rows) (r.kind == "suite" ? suite : commercial).push_back(r);
  const std::vector<std::string> bodies = ordered_unique(suite, &BenchRow::body);
  std::vector<std::string> methods = ordered_unique(rows, &BenchRow::method);
  int failed = 0;
  for (const auto& r : rows) failed += r.ok ? 0 : 1;
  md += fmt::format("{} cases: {} suite ({} bodies x {} motions), {} commercial; {} failed.\n\n", rows.size(), suite.size(),
                    bodies.size(), ordered_unique(suite, &BenchRow::motion).size(), commercial.size(), failed);

  const auto& metrics = table_metrics();
  auto metric = [&](const char* column) -> const Metric& {
    for (const auto& m : metrics)
      if (std::string(m.column) == column) return m;
    return metrics.front();
  };
  if (!suite.empty()) {
    md += "## Pooled per body and method\n\n" + pooled_table(pooled, "suite", bodies, methods) + "\n";
    md += "## Verdicts\n\n";
    md += verdict(pooled, bodies, "suite", "vt", "copy", metric("drift_mean_L"));
    md += verdict(pooled, bodies, "suite", "vt", "copy", metric("floor_offset_abs_H"));
    md += verdict(pooled, bodies, "suite", "vt", "copy", metric("penetration_max_H"));
    md += verdict(pooled, bodies, "suite", "vt", "ik", metric("model_newly_outside_share"), true);
    md += verdict(pooled, bodies, "suite", "vt", "ik", metric("model2_newly_outside_share"), true);
    md += "\n";
    // Cases whose goals pull against nature.
    std::vector<std::string> conflict;
    for (const auto& b : bodies)
      if (b.find(',') != std::string::npos) conflict.push_back(b);
    if (!conflict.empty()) {
      md += "Cases whose goals pull against nature (" ;
      for (std::size_t i = 0; i < conflict.size(); ++i) md += (i ? "; " : "") + conflict[i];
      md += "): compare their hands error, fidelity and outside shares with the body without the conflicting goal.\n\n";
    }
  }
  if (!commercial.empty()) {
    const std::string body = commercial.front().body;
    const std::vector<std::string> trials = ordered_unique(commercial, &BenchRow::motion);
    md += fmt::format("## Against a commercial retargeter ({} trials on CC_Base)\n\n", trials.size());
    md += "The commercial files are scored as given (their frame rate, time offset, heading and root OFFSET found by "
          "`score`); our methods retarget the same cmu-mb sources onto the CC_Base skeleton of each trial's file.\n\n";
    std::vector<std::string> cm = methods;
    md += "### Pooled\n\n" + pooled_table(pooled, "commercial", {body}, cm) + "\n";
    md += "### Verdicts\n\n";
    for (const char* c : {"drift_mean_L", "floor_offset_abs_H", "penetration_max_H"})
      md += verdict(pooled, {body}, "commercial", "vt", "commercial", metric(c));
    for (const char* c : {"pose_thigh_mean_deg", "pose_shin_mean_deg", "pose_foot_mean_deg", "pose_upper_arm_mean_deg",
                          "pose_forearm_mean_deg", "pose_hand_mean_deg", "pose_spine_mean_deg"})
      md += verdict(pooled, {body}, "commercial", "vt", "commercial", metric(c), true);
    md += "\n### Per trial\n\n| trial | method | drift (L) | max penetration (H) | floor offset (H) | thigh | shin | upper arm | "
          "forearm | newly outside (%) | time offset (s) | heading (deg) | contacts L/R | note |\n"
          "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
    for (const auto& t : trials)
      for (const auto& r : commercial) {
        if (r.motion != t) continue;
        std::string note;
        if (!r.ok) note = "failed: " + r.error;
        else {
          const double l = r.value("contact_share_left"), rr = r.value("contact_share_right");
          if (l == 0 || rr == 0)
            note = fmt::format("no contacts on the {} foot under the flat-floor rule (uneven ground?)", l == 0 ? "left" : "right");
        }
        md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {}/{} | {} |\n", t, r.method,
                          cell(r.value("drift_mean_L"), 4), cell(r.value("penetration_max_H"), 4),
                          cell(r.value("floor_offset_H"), 4), cell(r.value("pose_thigh_mean_deg"), 1),
                          cell(r.value("pose_shin_mean_deg"), 1), cell(r.value("pose_upper_arm_mean_deg"), 1),
                          cell(r.value("pose_forearm_mean_deg"), 1), cell(100 * r.value("model_newly_outside_share"), 2),
                          cell(r.value("time_offset_s"), 4), cell(r.value("heading_deg"), 0),
                          cell(r.value("contact_share_left"), 2), cell(r.value("contact_share_right"), 2), note);
      }
    md += "\n";
  }
  if (failed) {
    md += "## Failed cases\n\n";
    for (const auto& r : rows)
      if (!r.ok) md += fmt::format("- {} / {} / {}: {}\n", r.body, r.motion, r.method, r.error);
    md += "\n";
  }

  // Plots: per metric, methods side by side per body (the commercial trials pooled as one more body).
  std::vector<std::pair<std::string, std::string>> groups;  // (kind, body)
  for (const auto& b : bodies) groups.emplace_back("suite", b);
  if (!commercial.empty()) groups.emplace_back("commercial", commercial.front().body);
  md += "## Plots\n\n";
  for (const auto& m : metrics) {
    BarChart c;
    c.title = m.title;
    c.unit = m.unit;
    for (const auto& g : groups) c.groups.push_back(g.second);
    for (const auto& method : methods) {
      ChartSeries s{method, method_colour(method), {}};
      bool any = false;
      for (const auto& [kind, body] : groups) {
        const PooledRow* r = find_pooled(pooled, kind, body, method);
        const double v = r ? r->value(m.column) * m.scale : std::numeric_limits<double>::quiet_NaN();
        any = any || std::isfinite(v);
        s.values.push_back(v);
      }
      if (any) c.series.push_back(std::move(s));
    }
    if (c.series.empty()) continue;
    const std::string file = std::string("plots/") + m.column + ".svg";
    rep.files.emplace_back(file, draw_bar_chart(c));
    md += fmt::format("![{}]({})\n", m.title, file);
  }
  md += "\nEvery row (one per body, motion and method, every metric): `results.csv`.\n";
  return rep;
}

}  // namespace vtmotion
