#include "vtmotion/foot_contact.hpp"
#include "vtmotion/statistics.hpp"

#include <algorithm>
#include <cmath>

#include "vtmotion/error.hpp"

namespace vtmotion {

double FootContact::share() const {
  if (in_contact.empty()) return 0;
  return static_cast<double>(std::count(in_contact.begin(), in_contact.end(), 1)) / in_contact.size();
}

namespace {

}  // namespace

std::vector<FootContact> detect_foot_contacts(const std::vector<std::string>& names, const std::vector<int>& type_of,
                                              const std::vector<std::vector<Eigen::Vector3d>>& positions,
                                              const Eigen::Vector3d& up, double body_height, double frame_time,
                                              const std::vector<char>& skip, const FootContactOptions& o,
                                              std::vector<double>* floor_out) {
  if (!(body_height > 0) || !(frame_time > 0)) throw Error("contacts: body height and frame time must be positive");
  const std::size_t joints = positions.size();
  const int frames = joints ? static_cast<int>(positions[0].size()) : 0;
  int types = 0;
  for (int t : type_of) types = std::max(types, t + 1);
  std::vector<std::vector<double>> pooled(static_cast<std::size_t>(types));
  for (std::size_t k = 0; k < joints; ++k)
    for (int f = 0; f < frames; ++f)
      if (!(f < static_cast<int>(skip.size()) && skip[f])) pooled[type_of[k]].push_back(positions[k][f].dot(up));
  std::vector<double> floor(static_cast<std::size_t>(types));
  for (int t = 0; t < types; ++t) floor[t] = pooled[t].empty() ? 0.0 : percentile(pooled[t], o.floor_percentile);
  if (floor_out) *floor_out = floor;

  const int merge = static_cast<int>(std::lround(o.merge_gap_s / frame_time));
  const int min_len = std::max(1, static_cast<int>(std::lround(o.min_duration_s / frame_time)));
  std::vector<FootContact> out;
  for (std::size_t k = 0; k < joints; ++k) {
    FootContact c;
    c.joint = names[k];
    c.in_contact.assign(static_cast<std::size_t>(frames), 0);
    const auto& p = positions[k];
    auto skipped = [&](int f) { return f < static_cast<int>(skip.size()) && skip[f]; };
    auto speed = [&](int f) {  // central difference, one-sided at the ends and next to skipped frames
      const int a = (f > 0 && !skipped(f - 1)) ? f - 1 : f;
      const int b = (f + 1 < frames && !skipped(f + 1)) ? f + 1 : f;
      if (a == b) return 0.0;
      return (p[b] - p[a]).norm() / ((b - a) * frame_time) / body_height;
    };
    bool on = false;
    for (int f = 0; f < frames; ++f) {
      if (skipped(f)) {
        on = false;
        continue;
      }
      const double h = (p[f].dot(up) - floor[type_of[k]]) / body_height;
      const double v = speed(f);
      on = on ? (h < o.exit_height && v < o.exit_speed) : (h < o.enter_height && v < o.enter_speed);
      c.in_contact[f] = on ? 1 : 0;
    }
    // Runs, gaps merged, short runs dropped.
    std::vector<std::pair<int, int>> runs;
    for (int f = 0; f < frames;) {
      if (!c.in_contact[f]) {
        ++f;
        continue;
      }
      int e = f;
      while (e < frames && c.in_contact[e]) ++e;
      if (!runs.empty() && f - runs.back().second < merge) {
        bool gap_skipped = false;
        for (int g = runs.back().second; g < f; ++g) gap_skipped |= skipped(g);
        if (!gap_skipped) {
          runs.back().second = e;
          f = e;
          continue;
        }
      }
      runs.emplace_back(f, e);
      f = e;
    }
    std::fill(c.in_contact.begin(), c.in_contact.end(), 0);
    for (const auto& r : runs)
      if (r.second - r.first >= min_len) {
        c.runs.push_back(r);
        for (int f = r.first; f < r.second; ++f) c.in_contact[f] = 1;
      }
    out.push_back(std::move(c));
  }
  return out;
}

bool first_frame_is_added_pose(const std::vector<std::vector<Eigen::Vector3d>>& positions, double body_height) {
  if (positions.size() < 4 || positions[0].empty() || !(body_height > 0)) return false;
  auto mean_move = [&](int a, int b) {
    double s = 0;
    for (std::size_t j = 0; j < positions[a].size(); ++j) s += (positions[a][j] - positions[b][j]).norm();
    return s / positions[a].size() / body_height;
  };
  const double jump = mean_move(0, 1);
  const double next = std::max(mean_move(1, 2), mean_move(2, 3));
  return jump > 0.1 && jump > 10 * next;
}

}  // namespace vtmotion
