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

std::vector<std::pair<int, int>> contact_runs(const std::vector<char>& flags, double frame_time, double max_gap_seconds) {
  std::vector<std::pair<int, int>> runs;
  const int n = static_cast<int>(flags.size());
  for (int f = 0; f < n;) {
    if (!flags[f]) {
      ++f;
      continue;
    }
    int e = f;
    while (e + 1 < n && flags[e + 1]) ++e;
    const int gap_frames = runs.empty() ? 0 : f - runs.back().second - 1;
    // A gap of g missing frames lasts g frame times.
    if (!runs.empty() && gap_frames * frame_time < max_gap_seconds - 1e-12) runs.back().second = e;
    else runs.emplace_back(f, e);
    f = e + 1;
  }
  return runs;
}

std::vector<FootContact> detect_foot_contacts(const std::vector<std::string>& names, const std::vector<int>& type_of,
                                              const std::vector<std::vector<Eigen::Vector3d>>& positions,
                                              const Eigen::Vector3d& up, double body_height, double frame_time,
                                              const std::vector<char>& skip, const FootContactOptions& o,
                                              std::vector<double>* floor_out) {
  if (!(body_height > 0) || !(frame_time > 0)) throw Error("contacts: body height and frame time must be positive");
  const std::size_t joints = positions.size();
  const int frames = joints ? static_cast<int>(positions[0].size()) : 0;
  auto skipped = [&](int f) { return f < static_cast<int>(skip.size()) && skip[f]; };
  int types = 0;
  for (int t : type_of) types = std::max(types, t + 1);
  std::vector<std::vector<double>> pooled(static_cast<std::size_t>(types));
  for (std::size_t k = 0; k < joints; ++k)
    for (int f = 0; f < frames; ++f)
      if (!skipped(f)) pooled[type_of[k]].push_back(positions[k][f].dot(up));
  std::vector<double> floor(static_cast<std::size_t>(types));
  for (int t = 0; t < types; ++t) floor[t] = pooled[t].empty() ? 0.0 : percentile(pooled[t], o.floor_percentile);
  if (floor_out) *floor_out = floor;

  std::vector<FootContact> out;
  for (std::size_t k = 0; k < joints; ++k) {
    FootContact c;
    c.joint = names[k];
    c.in_contact.assign(static_cast<std::size_t>(frames), 0);
    const auto& p = positions[k];
    auto speed = [&](int f) {  // central difference, one-sided at the ends and next to skipped frames
      const int a = (f > 0 && !skipped(f - 1)) ? f - 1 : f;
      const int b = (f + 1 < frames && !skipped(f + 1)) ? f + 1 : f;
      if (a == b) return 0.0;
      return (p[b] - p[a]).norm() / ((b - a) * frame_time) / body_height;
    };
    for (int f = 0; f < frames; ++f) {
      if (skipped(f)) continue;
      const double h = (p[f].dot(up) - floor[type_of[k]]) / body_height;
      c.in_contact[f] = h < o.height && speed(f) < o.speed ? 1 : 0;
    }
    for (const auto& [first, last] : contact_runs(c.in_contact, frame_time)) c.runs.emplace_back(first, last + 1);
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
