// Foot contacts on the source, contact runs, plant drift and foot sliding (DOMAIN.md section 6).
#include <algorithm>
#include <cmath>

#include "metrics/internal.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/metrics.hpp"

namespace vtmotion {

namespace metrics_detail {

// Velocity of a joint at frame f by central differences over the motion frames [first, last]
// (one-sided at the ends), file units per second.
Eigen::Vector3d joint_velocity(const MeasuredMotion& m, int joint, int f) {
  const int first = m.first_frame, last = m.frame_count() - 1;
  const int a = std::max(first, f - 1), b = std::min(last, f + 1);
  if (b <= a) return Eigen::Vector3d::Zero();
  return (m.position(b, joint) - m.position(a, joint)) / ((b - a) * m.frame_time);
}

}  // namespace metrics_detail

using metrics_detail::joint_velocity;

Contacts detect_contacts(const MeasuredMotion& m, const ContactThresholds& t) {
  Contacts c;
  c.height_threshold = t.height * m.height;
  c.speed_threshold = t.speed * m.height;
  const int frames = m.frame_count(), first = m.first_frame;
  auto floor_of = [&](const std::array<int, 2>& joints) {
    std::vector<double> h;
    for (int s = 0; s < 2; ++s)
      if (joints[s] >= 0)
        for (int f = first; f < frames; ++f) h.push_back(m.height_of(m.position(f, joints[s])));
    return percentile(std::move(h), t.floor_percentile);
  };
  c.ankle_floor = floor_of(m.ankle);
  c.toe_floor = floor_of(m.toe);
  {
    std::vector<double> h;
    for (int s = 0; s < 2; ++s) h.insert(h.end(), m.sole_height[s].begin() + first, m.sole_height[s].end());
    c.sole_floor = percentile(std::move(h), t.floor_percentile);
  }
  const char* side_name[2] = {"Left", "Right"};
  for (int toe = 0; toe < 2; ++toe)
    for (int s = 0; s < 2; ++s) {
      const int j = toe ? m.toe[s] : m.ankle[s];
      if (j < 0) continue;
      FootJointContacts fc;
      fc.joint = std::string(side_name[s]) + (toe ? "ToeBase" : "Foot");
      fc.joint_index = j;
      fc.side = s;
      fc.toe = toe != 0;
      fc.floor = toe ? c.toe_floor : c.ankle_floor;
      fc.contact.assign(frames, 0);
      int n = 0;
      for (int f = first; f < frames; ++f) {
        const double above = m.height_of(m.position(f, j)) - fc.floor;
        const double speed = joint_velocity(m, j, f).norm();
        if (above < c.height_threshold && speed < c.speed_threshold) {
          fc.contact[f] = 1;
          ++n;
        }
      }
      fc.share = static_cast<double>(n) / m.motion_frames();
      c.joints.push_back(std::move(fc));
    }
  for (int s = 0; s < 2; ++s) {
    c.foot[s].assign(frames, 0);
    for (const auto& fc : c.joints)
      if (fc.side == s)
        for (int f = 0; f < frames; ++f) c.foot[s][f] = static_cast<char>(c.foot[s][f] || fc.contact[f]);
    c.foot_share[s] = static_cast<double>(std::count(c.foot[s].begin(), c.foot[s].end(), 1)) / m.motion_frames();
  }
  return c;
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

PlantFigures plant_figures(const MeasuredMotion& m, const std::vector<int>& joints,
                           const std::vector<std::vector<char>>& flags) {
  if (joints.size() != flags.size()) throw Error("plant_figures: one list of contact flags per joint expected");
  PlantFigures p;
  std::vector<double> drifts, speeds;
  for (std::size_t k = 0; k < joints.size(); ++k) {
    const int j = joints[k];
    if (static_cast<int>(flags[k].size()) != m.frame_count())
      throw Error("plant_figures: contact flags do not cover the motion's frames");
    for (const auto& [a, b] : contact_runs(flags[k], m.frame_time)) {
      const Eigen::Vector3d start = m.horizontal(m.position(a, j));
      double d = 0;
      for (int f = a; f <= b; ++f) d = std::max(d, (m.horizontal(m.position(f, j)) - start).norm());
      drifts.push_back(d / m.leg_length);
    }
    // Speed during contact: the horizontal step between consecutive frames that are both in contact.
    for (int f = m.first_frame + 1; f < m.frame_count(); ++f)
      if (flags[k][f] && flags[k][f - 1])
        speeds.push_back(m.horizontal(m.position(f, j) - m.position(f - 1, j)).norm() / m.frame_time / m.height);
  }
  p.runs = static_cast<int>(drifts.size());
  p.contact_steps = static_cast<int>(speeds.size());
  if (!drifts.empty()) {
    double s = 0;
    for (double d : drifts) s += d;
    p.drift_mean = s / drifts.size();
    p.drift_max = *std::max_element(drifts.begin(), drifts.end());
  }
  if (!speeds.empty()) {
    double s = 0;
    for (double v : speeds) s += v;
    p.sliding_mean = s / speeds.size();
    p.sliding_p95 = percentile(speeds, 95.0);
  }
  return p;
}

}  // namespace vtmotion
