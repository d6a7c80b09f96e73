// Scoring an output motion against its source (DOMAIN.md section 6): time base, up axis and heading
// alignment, and every metric computed from the two files.
#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>

#include "metrics/internal.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/check.hpp"
#include "vtmotion/humanoid_test.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/metrics.hpp"

namespace vtmotion {

namespace metrics_detail {

SourceSample sample_at(const MeasuredMotion& m, double seconds) {
  const double x = seconds / m.frame_time;
  const int last = m.frame_count() - 1;
  SourceSample s;
  if (x <= m.first_frame) {
    s.i = m.first_frame;
    s.a = 0;
  } else if (x >= last) {
    s.i = last;
    s.a = 0;
  } else {
    s.i = static_cast<int>(std::floor(x));
    s.a = x - s.i;
    if (s.a > 1.0 - 1e-9) {  // rounding: a time on a frame
      ++s.i;
      s.a = 0;
    } else if (s.a < 1e-9) {
      s.a = 0;
    }
  }
  return s;
}

Eigen::Vector3d position_at(const MeasuredMotion& m, const SourceSample& s, int joint) {
  if (s.a == 0) return m.position(s.i, joint);
  return (1.0 - s.a) * m.position(s.i, joint) + s.a * m.position(s.i + 1, joint);
}

TimeBase time_base(const MeasuredMotion& source, const MeasuredMotion& output, double offset) {
  TimeBase tb;
  tb.offset = offset;
  const double t0 = source.first_frame * source.frame_time, t1 = (source.frame_count() - 1) * source.frame_time;
  const double eps = 1e-9 * std::max(source.frame_time, output.frame_time);
  tb.first = -1;
  for (int k = output.first_frame; k < output.frame_count(); ++k) {
    const double t = k * output.frame_time + offset;
    if (t < t0 - eps || t > t1 + eps) continue;
    if (tb.first < 0) tb.first = k;
    tb.last = k;
    tb.samples.push_back(sample_at(source, t));
  }
  if (tb.first < 0) tb.first = 0, tb.last = -1;
  return tb;
}

}  // namespace metrics_detail

using metrics_detail::cat;
using metrics_detail::fixed;
using metrics_detail::position_at;
using metrics_detail::SourceSample;
using metrics_detail::TimeBase;

namespace {

struct BonePair {
  int group;
  const char* parent;
  const char* child;
};
const char* const kGroups[] = {"thigh", "shin", "foot", "upper arm", "forearm", "hand", "spine", "neck-head"};
constexpr int kHandGroup = 5;
const BonePair kBones[] = {{0, "LeftUpLeg", "LeftLeg"},   {0, "RightUpLeg", "RightLeg"},  {1, "LeftLeg", "LeftFoot"},
                           {1, "RightLeg", "RightFoot"},  {2, "LeftFoot", "LeftToeBase"}, {2, "RightFoot", "RightToeBase"},
                           {3, "LeftArm", "LeftForeArm"}, {3, "RightArm", "RightForeArm"}, {4, "LeftForeArm", "LeftHand"},
                           {4, "RightForeArm", "RightHand"}, {6, "Hips", "Spine1"},        {7, "Neck", "Head"}};

// A bone's end: a joint, or (child -1) the hand's End Site of that side (MeasuredMotion::hand_end).
struct MappedBone {
  int group;
  int src_parent, src_child, out_parent, out_child;
  int side = -1;
};

// The hand's bone (DOMAIN 6): hand to its middle, else index finger's first joint, else the finger base,
// whichever both rigs have; else each rig's first of those, or its hand's End Site.
void add_hand_bones(const MeasuredMotion& s, const MeasuredMotion& o, std::vector<MappedBone>& out) {
  const char* side_name[2] = {"Left", "Right"};
  const char* tips[] = {"HandMiddle1", "HandIndex1", "FingerBase"};
  for (int side = 0; side < 2; ++side) {
    if (s.hand[side] < 0 || o.hand[side] < 0) continue;
    auto tip_of = [&](const MeasuredMotion& m, const char* t) { return m.mapping.joint_of(std::string(side_name[side]) + t); };
    int sc = -2, oc = -2;  // -2: none yet
    for (const char* t : tips)
      if (tip_of(s, t) && tip_of(o, t)) {
        sc = *tip_of(s, t);
        oc = *tip_of(o, t);
        break;
      }
    auto own = [&](const MeasuredMotion& m) {
      for (const char* t : tips)
        if (tip_of(m, t)) return *tip_of(m, t);
      return m.hand_end[side].empty() ? -2 : -1;
    };
    if (sc == -2) {
      sc = own(s);
      oc = own(o);
    }
    if (sc == -2 || oc == -2) continue;
    out.push_back({kHandGroup, s.hand[side], sc, o.hand[side], oc, side});
  }
}

std::vector<MappedBone> mapped_bones(const MeasuredMotion& s, const MeasuredMotion& o) {
  std::vector<MappedBone> out;
  for (const auto& b : kBones) {
    const auto sp = s.mapping.joint_of(b.parent), sc = s.mapping.joint_of(b.child);
    const auto op = o.mapping.joint_of(b.parent), oc = o.mapping.joint_of(b.child);
    if (sp && sc && op && oc) out.push_back({b.group, *sp, *sc, *op, *oc});
  }
  add_hand_bones(s, o, out);
  return out;
}

// Where a bone ends at output frame k (a joint, or the hand's End Site).
Eigen::Vector3d bone_end(const MeasuredMotion& m, int frame, int child, int side) {
  return child >= 0 ? m.position(frame, child) : m.hand_end[side][frame];
}
Eigen::Vector3d bone_end_at(const MeasuredMotion& m, const SourceSample& smp, int child, int side) {
  if (child >= 0) return position_at(m, smp, child);
  if (smp.a == 0) return m.hand_end[side][smp.i];
  return (1.0 - smp.a) * m.hand_end[side][smp.i] + smp.a * m.hand_end[side][smp.i + 1];
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

// Facing direction: (left minus right UpLeg) x up, in the ground plane; zero when undefined.
Eigen::Vector3d heading(const Eigen::Vector3d& left, const Eigen::Vector3d& right, const Eigen::Vector3d& up) {
  Eigen::Vector3d h = (left - right).cross(up);
  h -= h.dot(up) * up;
  const double n = h.norm();
  return n > 0 ? Eigen::Vector3d(h / n) : Eigen::Vector3d::Zero();
}

// The signed angle (radians) about up that turns heading `from` onto `to`; 0 when either is undefined.
double heading_turn(const Eigen::Vector3d& from, const Eigen::Vector3d& to, const Eigen::Vector3d& up) {
  if (!(from.norm() > 0) || !(to.norm() > 0)) return 0;
  return std::atan2(from.cross(to).dot(up), from.dot(to));
}

// world_source_from_world_output: the output's up onto the source's, then its heading at the first
// compared frame onto the source's there, by the nearest quarter turn or exactly. Returns the heading
// angle applied (degrees) through `heading_deg`.
Eigen::Matrix3d alignment(const MeasuredMotion& s, const MeasuredMotion& o, const TimeBase& tb, HeadingAlignment mode,
                          double& heading_deg) {
  const Eigen::Matrix3d up_rot = Eigen::Quaterniond::FromTwoVectors(o.up, s.up).toRotationMatrix();
  const SourceSample& s0 = tb.samples.front();
  const int k0 = tb.first;
  const Eigen::Vector3d hs = heading(position_at(s, s0, s.upleg[0]), position_at(s, s0, s.upleg[1]), s.up);
  const Eigen::Vector3d ho = heading(up_rot * o.position(k0, o.upleg[0]), up_rot * o.position(k0, o.upleg[1]), s.up);
  double yaw = heading_turn(ho, hs, s.up);
  if (mode == HeadingAlignment::quarter_turns) yaw = std::round(yaw / (M_PI / 2)) * (M_PI / 2);
  heading_deg = yaw * 180.0 / M_PI;
  return Eigen::AngleAxisd(yaw, s.up).toRotationMatrix() * up_rot;
}

// Mean over the compared frames of |the angle between the source's heading and the aligned output's|.
double heading_error_deg(const MeasuredMotion& s, const MeasuredMotion& o, const TimeBase& tb, const Eigen::Matrix3d& src_from_out) {
  double sum = 0;
  int n = 0;
  for (int r = 0; r < tb.count(); ++r) {
    const int k = tb.first + r;
    const SourceSample& smp = tb.samples[r];
    const Eigen::Vector3d hs = heading(position_at(s, smp, s.upleg[0]), position_at(s, smp, s.upleg[1]), s.up);
    const Eigen::Vector3d ho =
        heading(src_from_out * o.position(k, o.upleg[0]), src_from_out * o.position(k, o.upleg[1]), s.up);
    if (!(hs.norm() > 0) || !(ho.norm() > 0)) continue;
    sum += std::abs(heading_turn(ho, hs, s.up)) * 180.0 / M_PI;
    ++n;
  }
  return n ? sum / n : kNotMeasured;
}

// Mean angle (degrees) between mapped bone directions over the compared frames, per group and pooled.
struct PoseAngles {
  std::vector<std::vector<double>> per_group;
  double mean = kNotMeasured;
};
PoseAngles pose_angles(const MeasuredMotion& s, const MeasuredMotion& o, const std::vector<MappedBone>& bones,
                       const TimeBase& tb, const Eigen::Matrix3d& src_from_out) {
  PoseAngles p;
  p.per_group.resize(std::size(kGroups));
  double sum = 0;
  long long n = 0;
  for (int r = 0; r < tb.count(); ++r) {
    const int k = tb.first + r;
    const SourceSample& smp = tb.samples[r];
    for (const auto& b : bones) {
      const Eigen::Vector3d ds = bone_end_at(s, smp, b.src_child, b.side) - position_at(s, smp, b.src_parent);
      const Eigen::Vector3d dout = src_from_out * (bone_end(o, k, b.out_child, b.side) - o.position(k, b.out_parent));
      if (!(ds.norm() > 0) || !(dout.norm() > 0)) continue;
      const double a = angle_deg(ds, dout);
      p.per_group[b.group].push_back(a);
      sum += a;
      ++n;
    }
  }
  if (n > 0) p.mean = sum / n;
  return p;
}

double mean_of(const std::vector<double>& v) {
  if (v.empty()) return kNotMeasured;
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}
double max_of(const std::vector<double>& v) { return v.empty() ? kNotMeasured : *std::max_element(v.begin(), v.end()); }

MotionSummary summary_of(const MeasuredMotion& m) {
  MotionSummary s;
  s.file = m.name;
  s.profile = m.mapping.profile;
  s.frames = m.frame_count();
  s.motion_frames = m.motion_frames();
  s.frame_time = m.frame_time;
  s.tpose_dropped = m.tpose_dropped;
  s.first_frame = m.first_frame;
  s.tpose_check = m.tpose_reason;
  s.root_offset_added = m.root_offset_added;
  s.up_axis = m.up_axis;
  s.leg_length = m.leg_length;
  s.height = m.height;
  return s;
}

}  // namespace

// Defined in outside.cpp.
namespace metrics_detail {
OutsideFigures outside_figures(const MeasuredMotion& s, const MeasuredMotion& o, const TimeBase& tb,
                               const RegionModel& model, const FeasibleRegions& regions, const std::string& name);
}

ScoreResult score_motion(const MeasuredMotion& s, const MeasuredMotion& o, const ScoreOptions& opt) {
  ScoreResult r;
  r.source = summary_of(s);
  r.output = summary_of(o);
  for (const auto* m : {&s, &o})
    if (m->tpose_dropped)
      r.notes.push_back(cat(m == &s ? "source" : "output", ": ", m->first_frame == 1 ? "frame 0 is an added T-pose" : "frames 0 to 1 are added rest frames",
                            ", left out (", m->tpose_reason, ")"));
  if (s.root_offset_added) r.notes.push_back("source: root positions read as OFFSET + channels");
  if (o.root_offset_added) r.notes.push_back("output: root positions read as OFFSET + channels");

  // The figures assume human bodies: say so when a rig fails the humanoid test (unless a profile was given).
  for (const auto* m : {&s, &o}) {
    if ((m == &s ? opt.source : opt.output).profile) continue;
    const HumanoidTest t = test_humanoid(m->file.skeleton, m->mapping, &m->file.motion);
    if (!t.humanoid)
      r.warnings.push_back(cat(m == &s ? "source" : "output", " ", m->name, ": not a humanoid (", t.reason,
                               "): lengths in L and H and the pose groups assume a human body"));
  }

  const std::vector<MappedBone> bones = mapped_bones(s, o);
  if (bones.empty()) throw Error(cat(o.name, ": no bone maps onto the source ", s.name));

  // Time base: the given offset, or the one (on a grid of half source frames) with the closest poses.
  TimeBase tb;
  Eigen::Matrix3d src_from_out;
  double heading_deg = 0;
  // The offset is searched with the heading aligned exactly (when the output is, whichever way it faces);
  // the figures then use the alignment asked for.
  auto try_offset = [&](double offset, TimeBase& t, Eigen::Matrix3d& rot, double& hd) {
    t = metrics_detail::time_base(s, o, offset);
    if (t.count() < 4) return kNotMeasured;
    rot = alignment(s, o, t, HeadingAlignment::exact, hd);
    return pose_angles(s, o, bones, t, rot).mean;
  };
  if (opt.time_offset) {
    if (!std::isfinite(*opt.time_offset)) throw Error("the time offset must be a finite number of seconds");
    try_offset(*opt.time_offset, tb, src_from_out, heading_deg);
  } else {
    r.time_offset_searched = true;
    const double step = s.frame_time / 2;
    const int steps = static_cast<int>(std::floor(opt.offset_search_seconds / step + 1e-9));
    double best = std::numeric_limits<double>::infinity();
    int best_k = 0;
    for (int i = 0; i <= 2 * steps; ++i) {
      // 0, +step, -step, +2 step, ...: ties keep the smallest offset.
      const int k = (i + 1) / 2 * (i % 2 ? 1 : -1);
      TimeBase t;
      Eigen::Matrix3d rot;
      double hd = 0;
      const double e = try_offset(k * step, t, rot, hd);
      if (std::isfinite(e) && e < best - 1e-12) {
        best = e;
        best_k = k;
        tb = std::move(t);
        src_from_out = rot;
        heading_deg = hd;
      }
    }
    if (steps > 0 && std::abs(best_k) == steps && std::isfinite(best))
      r.warnings.push_back(cat("the best time offset, ", fixed(best_k * step, 4), " s, lies at the edge of the window searched (+-",
                               opt.offset_search_seconds, " s): the output may start elsewhere in the source (a retarget "
                               "of frames A:B starts at frame A), and the figures may compare the wrong times; give "
                               "the time offset"));
  }
  if (tb.count() < 4)
    throw Error(cat(o.name, ": only ", std::max(0, tb.count()), " output frames fall within the source's time (offset ",
                    tb.offset, " s); scoring needs at least 4"));
  src_from_out = alignment(s, o, tb, opt.heading, heading_deg);
  r.time_offset = tb.offset;
  r.heading_deg = heading_deg;
  r.heading_error_deg = heading_error_deg(s, o, tb, src_from_out);
  r.first_output_frame = tb.first;
  r.compared_frames = tb.count();

  // Contacts on the source, drift and sliding.
  const Contacts c = detect_contacts(s, opt.contacts);
  r.contact_share = c.foot_share;
  for (int side = 0; side < 2; ++side)
    if (c.foot_share[side] == 0) r.notes.push_back(cat("source: no contacts on the ", side ? "right" : "left", " foot"));
  {
    std::vector<int> sj, oj;
    std::vector<std::vector<char>> sf, of;
    for (const auto& fc : c.joints) {
      const auto oi = o.mapping.joint_of(fc.joint);
      sj.push_back(fc.joint_index);
      sf.push_back(fc.contact);
      if (!oi) {
        r.notes.push_back(cat("output: no ", fc.joint, ": its drift and sliding are not measured"));
        continue;
      }
      std::vector<char> flags(o.frame_count(), 0);
      for (int i = 0; i < tb.count(); ++i) flags[tb.first + i] = fc.contact[tb.samples[i].nearest()];
      oj.push_back(*oi);
      of.push_back(std::move(flags));
    }
    r.source_plant = plant_figures(s, sj, sf);
    r.output_plant = plant_figures(o, oj, of);
  }

  // Floor: the source's sole floor scaled by the leg-length ratio.
  {
    const double ratio = o.leg_length / s.leg_length;
    r.source_floor = c.sole_floor;
    r.output_floor = c.sole_floor * ratio;
    const bool toes = s.toe[0] >= 0 && s.toe[1] >= 0 && o.toe[0] >= 0 && o.toe[1] >= 0;
    const std::array<int, 2>& level_joints = toes ? o.toe : o.ankle;
    const double level_floor = (toes ? c.toe_floor : c.ankle_floor) * ratio;
    if (!toes) r.notes.push_back("floor offset measured at the ankles (no toe joints on both rigs)");
    std::vector<double> depth, sole, level;
    for (int k = tb.first; k <= tb.last; ++k) {
      const double lo = std::min(o.sole_height[0][k], o.sole_height[1][k]);
      depth.push_back(std::max(0.0, r.output_floor - lo) / o.height);
      for (int side = 0; side < 2; ++side) {
        sole.push_back(o.sole_height[side][k]);
        level.push_back(o.height_of(o.position(k, level_joints[side])));
      }
    }
    r.penetration_mean = mean_of(depth);
    r.penetration_max = max_of(depth);
    r.floor_offset = (percentile(level, opt.contacts.floor_percentile) - level_floor) / o.height;
    r.floor_offset_sole = (percentile(sole, opt.contacts.floor_percentile) - r.output_floor) / o.height;
  }

  // End effectors: hands and head relative to the hips, scaled by the ratio of body heights.
  {
    const double scale = o.height / s.height;
    const Eigen::Matrix3d out_from_src = src_from_out.transpose();
    std::vector<double> hands, head;
    auto effector = [&](int sj, int oj, std::vector<double>& out) {
      if (sj < 0 || oj < 0) return;
      for (int i = 0; i < tb.count(); ++i) {
        const int k = tb.first + i;
        const SourceSample& smp = tb.samples[i];
        const Eigen::Vector3d goal =
            o.position(k, o.hips) + scale * (out_from_src * (position_at(s, smp, sj) - position_at(s, smp, s.hips)));
        out.push_back((o.position(k, oj) - goal).norm() / o.height);
      }
    };
    for (int side = 0; side < 2; ++side) effector(s.hand[side], o.hand[side], hands);
    effector(s.head, o.head, head);
    r.hands_error_mean = mean_of(hands);
    r.hands_error_max = max_of(hands);
    r.head_error_mean = mean_of(head);
    r.head_error_max = max_of(head);
  }

  // Bone lengths: local translations against the target's offsets (the output's own without a target).
  {
    const Skeleton& osk = o.file.skeleton;
    const Skeleton& ref = opt.target ? *opt.target : osk;
    std::vector<std::string> missing;
    std::vector<Eigen::Vector3d> ref_offset(osk.joint_count());
    for (int j = 0; j < osk.joint_count(); ++j) {
      const auto rj = ref.find(osk.joint(j).name);
      if (!rj) missing.push_back(osk.joint(j).name);
      else ref_offset[j] = ref.joint(*rj).offset;
    }
    if (!missing.empty()) {
      std::string list;
      for (std::size_t i = 0; i < missing.size() && i < 5; ++i) list += (i ? ", " : "") + missing[i];
      if (missing.size() > 5) list += cat(" and ", missing.size() - 5, " more");
      throw Error(cat(o.name, ": joints the target skeleton does not have: ", list));
    }
    double worst = 0;
    int worst_joint = -1;
    for (int j = 0; j < osk.joint_count(); ++j) {
      if (osk.parent(j) < 0) continue;
      const Joint& jt = osk.joint(j);
      const JointLayout& l = osk.layout(j);
      for (int k = o.first_frame; k < o.frame_count(); ++k) {
        const auto row = o.file.motion.frame(k);
        const Eigen::Vector3d t = local_translation(jt, l, row.data());
        const double d = (t - ref_offset[j]).norm();
        if (d > worst) {
          worst = d;
          worst_joint = j;
        }
      }
    }
    r.bone_length_error = worst / o.height;
    if (worst_joint >= 0) r.bone_length_worst_joint = osk.joint(worst_joint).name;
  }

  // Pose fidelity per bone group.
  {
    const PoseAngles p = pose_angles(s, o, bones, tb, src_from_out);
    for (std::size_t g = 0; g < std::size(kGroups); ++g) {
      BoneGroupFidelity f;
      f.group = kGroups[g];
      f.samples = static_cast<int>(p.per_group[g].size());
      f.mean_deg = mean_of(p.per_group[g]);
      f.p95_deg = percentile(p.per_group[g], 95.0);
      r.pose.push_back(std::move(f));
    }
    double limbs = 0;
    long long n = 0;
    for (const char* g : {"thigh", "shin", "upper arm", "forearm"})
      for (std::size_t i = 0; i < std::size(kGroups); ++i)
        if (kGroups[i] == std::string_view(g)) {
          for (double a : p.per_group[i]) limbs += a;
          n += static_cast<long long>(p.per_group[i].size());
        }
    if (n > 0 && limbs / n > kSameMotionPoseBoundDeg)
      r.warnings.push_back(cat("the limbs' pose error is ", fixed(limbs / n, 1), " degrees (thigh, shin, upper arm and "
                               "forearm), above ", kSameMotionPoseBoundDeg, ": the two files do not look like the "
                               "same motion, and the figures compare different motions"));
  }

  // Outside share with each model given.
  {
    const std::pair<const RegionModel*, const std::string*> models[] = {{opt.model, &opt.model_name},
                                                                        {opt.model2, &opt.model2_name}};
    const FeasibleRegions* given[] = {opt.regions, opt.regions2};
    for (int i = 0; i < 2; ++i) {
      if (!models[i].first) continue;
      std::optional<FeasibleRegions> built;
      const FeasibleRegions* regions = given[i];
      if (!regions) regions = &built.emplace(build_feasible_regions(*models[i].first));
      r.outside.push_back(metrics_detail::outside_figures(s, o, tb, *models[i].first, *regions, *models[i].second));
    }
  }

  // Jerk: third differences of the mapped joints' positions at the output's frame times.
  {
    std::vector<std::pair<int, int>> joints;  // (source, output)
    std::vector<std::string> names = paper_joint_order();
    names.insert(names.begin(), "Hips");
    for (const auto& nm : names) {
      const auto sj = s.mapping.joint_of(nm), oj = o.mapping.joint_of(nm);
      if (sj && oj) joints.emplace_back(*sj, *oj);
    }
    const double dt3 = std::pow(o.frame_time, 3);
    double js = 0, jo = 0;
    long long n = 0;
    for (int i = 0; i + 3 < tb.count(); ++i) {
      const int k = tb.first + i;
      for (const auto& [sj, oj] : joints) {
        const Eigen::Vector3d so = position_at(s, tb.samples[i + 3], sj) - 3.0 * position_at(s, tb.samples[i + 2], sj) +
                                   3.0 * position_at(s, tb.samples[i + 1], sj) - position_at(s, tb.samples[i], sj);
        const Eigen::Vector3d oo =
            o.position(k + 3, oj) - 3.0 * o.position(k + 2, oj) + 3.0 * o.position(k + 1, oj) - o.position(k, oj);
        js += so.norm() / dt3 / s.height;
        jo += oo.norm() / dt3 / o.height;
        ++n;
      }
    }
    if (n > 0) {
      r.jerk_source = js / n;
      r.jerk_output = jo / n;
      r.jerk_ratio = r.jerk_source > 0 ? r.jerk_output / r.jerk_source : kNotMeasured;
    }
  }
  return r;
}

ScoreResult score_files(const std::vector<std::string>& source, const std::vector<std::string>& output,
                        const ScoreOptions& options) {
  const MeasuredMotion s = read_measured_motion(source, options.source);
  const MeasuredMotion o = read_measured_motion(output, options.output);
  return score_motion(s, o, options);
}

std::vector<ScoreRow> score_pairs(const std::vector<ScorePair>& pairs, const ScoreOptions& options, int threads) {
  ScoreOptions opt = options;
  std::optional<FeasibleRegions> r1, r2;
  if (opt.model && !opt.regions) opt.regions = &r1.emplace(build_feasible_regions(*opt.model));
  if (opt.model2 && !opt.regions2) opt.regions2 = &r2.emplace(build_feasible_regions(*opt.model2));
  std::vector<ScoreRow> rows(pairs.size());
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min<int>(threads, static_cast<int>(pairs.size())));
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i = next++; i < pairs.size(); i = next++) {
      ScoreRow& row = rows[i];
      row.pair = pairs[i];
      try {
        row.result = score_files(pairs[i].source, pairs[i].output, opt);
        row.ok = true;
      } catch (const std::exception& e) {
        row.ok = false;
        row.error = e.what();
      }
    }
  };
  if (threads == 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(work);
    for (auto& th : pool) th.join();
  }
  return rows;
}

}  // namespace vtmotion
