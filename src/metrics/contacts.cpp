// Foot contacts on the source, contact runs, plant drift and foot sliding (DOMAIN.md section 6).
#include <algorithm>
#include <cmath>

#include "metrics/internal.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/metrics.hpp"

namespace vtmotion {

Contacts detect_contacts(const MeasuredMotion& m, const ContactThresholds& t) {
  Contacts c;
  c.height_threshold = t.height * m.height;
  c.speed_threshold = t.speed * m.height;
  const int frames = m.frame_count(), first = m.first_frame;
  {
    std::vector<double> h;
    for (int s = 0; s < 2; ++s) h.insert(h.end(), m.sole_height[s].begin() + first, m.sole_height[s].end());
    c.sole_floor = percentile(std::move(h), t.floor_percentile);
  }
  const char* side_name[2] = {"Left", "Right"};
  std::vector<std::string> names;
  std::vector<int> types, sides, index;
  std::vector<std::vector<Eigen::Vector3d>> positions;
  for (int toe = 0; toe < 2; ++toe)
    for (int s = 0; s < 2; ++s) {
      const int j = toe ? m.toe[s] : m.ankle[s];
      if (j < 0) continue;
      names.push_back(std::string(side_name[s]) + (toe ? "ToeBase" : "Foot"));
      types.push_back(toe);
      sides.push_back(s);
      index.push_back(j);
      std::vector<Eigen::Vector3d> p(static_cast<std::size_t>(frames));
      for (int f = 0; f < frames; ++f) p[f] = m.position(f, j);
      positions.push_back(std::move(p));
    }
  std::vector<char> skip(static_cast<std::size_t>(frames), 0);
  for (int f = 0; f < first && f < frames; ++f) skip[f] = 1;
  std::vector<double> floor;
  const std::vector<FootContact> found =
      detect_foot_contacts(names, types, positions, m.up, m.height, m.frame_time, skip, t, &floor);
  c.ankle_floor = floor.size() > 0 ? floor[0] : kNotMeasured;
  c.toe_floor = floor.size() > 1 ? floor[1] : kNotMeasured;
  for (std::size_t k = 0; k < found.size(); ++k) {
    FootJointContacts fc;
    fc.joint = names[k];
    fc.joint_index = index[k];
    fc.side = sides[k];
    fc.toe = types[k] == 1;
    fc.floor = floor[types[k]];
    fc.contact = found[k].in_contact;
    fc.share = static_cast<double>(std::count(fc.contact.begin(), fc.contact.end(), 1)) / m.motion_frames();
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
