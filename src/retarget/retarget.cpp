#include "vtmotion/retarget.hpp"
#include "vtmotion/statistics.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "vtmotion/body_scale.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/rotation.hpp"
#include "vtmotion/humanoid_test.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/rest_calibration.hpp"
#include "vtmotion/retarget_costs.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace vtmotion {

std::optional<RetargetMethod> parse_retarget_method(std::string_view t) {
  if (t == "copy") return RetargetMethod::copy;
  if (t == "ik") return RetargetMethod::ik;
  if (t == "vt") return RetargetMethod::vt;
  return std::nullopt;
}

std::string_view to_string(RetargetMethod m) {
  switch (m) {
    case RetargetMethod::copy: return "copy";
    case RetargetMethod::ik: return "ik";
    case RetargetMethod::vt: return "vt";
  }
  return "?";
}

void parse_weights(const std::string& spec, RetargetWeights& w) {
  const std::pair<const char*, double*> fields[] = {
      {"pose", &w.pose},         {"contact", &w.contact},     {"floor", &w.floor},
      {"root", &w.root},         {"end_effector", &w.end_effector}, {"feasibility", &w.feasibility},
      {"velocity", &w.velocity}, {"acceleration", &w.acceleration}, {"root_velocity", &w.root_velocity},
      {"prior", &w.prior}};
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    std::string names;
    for (const auto& f : fields) names += std::string(names.empty() ? "" : ", ") + f.first;
    if (eq == std::string::npos) throw Error("weights: \"" + item + "\" is not NAME=VALUE (names: " + names + ")");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    double v = 0;
    try {
      std::size_t used = 0;
      v = std::stod(value, &used);
      if (used != value.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw Error("weights: \"" + value + "\" is not a number");
    }
    if (!std::isfinite(v) || v < 0) throw Error("weights: " + key + " must be finite and >= 0");
    bool found = false;
    for (const auto& f : fields)
      if (key == f.first) {
        *f.second = v;
        found = true;
      }
    if (!found) throw Error("weights: unknown term \"" + key + "\" (names: " + names + ")");
  }
}

namespace {

using Clock = std::chrono::steady_clock;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// Columns: p, the part of s perpendicular to p, p x s. nullopt when s is (nearly) parallel to p.
std::optional<Mat3> triad(const Vec3& p_in, const Vec3& s_in) {
  const double pn = p_in.norm();
  if (!(pn > 0)) return std::nullopt;
  const Vec3 p = p_in / pn;
  Vec3 s = s_in - s_in.dot(p) * p;
  const double sn = s.norm();
  if (!(sn > 1e-6 * std::max(1.0, s_in.norm()))) return std::nullopt;
  s /= sn;
  Mat3 f;
  f.col(0) = p;
  f.col(1) = s;
  f.col(2) = p.cross(s);
  return f;
}

Mat3 minimal_rotation(const Vec3& from, const Vec3& to) {
  return Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix();
}

struct Posture {
  std::vector<Vec3> position;
  std::vector<Mat3> rotation;
};

Posture posture_of(const Skeleton& s, const double* channels) {
  KinematicsWorkspace<double> ws;
  forward_kinematics(s, channels, ws);
  return {ws.world_position, ws.world_from_joint_rotation};
}

Posture rest_posture(const Skeleton& s) {
  std::vector<double> zero(static_cast<std::size_t>(s.channel_count()), 0.0);
  // Rest: offsets only, even for joints with position channels.
  Posture p;
  p.position = s.rest_positions();
  p.rotation.assign(static_cast<std::size_t>(s.joint_count()), Mat3::Identity());
  return p;
}

// The posture that calibrates a rig: its rest pose when that is standing, else frame 0 of its motion.
Posture reference_posture(const MotionFile& m, const HumanoidMapping& mapping, std::string& which, RestBodyFrame& body) {
  Posture rest = rest_posture(m.skeleton);
  body = rest_body_frame(rest.position, mapping);
  which = "rest pose";
  if (body.standing || m.motion.frame_count == 0) return rest;
  Posture f0 = posture_of(m.skeleton, m.motion.frame(0).data());
  RestBodyFrame b0 = rest_body_frame(f0.position, mapping);
  if (!b0.standing) return rest;
  body = b0;
  which = "frame 0";
  return f0;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

bool is_sided(const std::string& c) { return c.rfind("Left", 0) == 0 || c.rfind("Right", 0) == 0; }


void check_finite(const MotionFile& m) {
  for (std::size_t i = 0; i < m.motion.values.size(); ++i)
    if (!std::isfinite(m.motion.values[i])) {
      const auto f = i / static_cast<std::size_t>(std::max(1, m.motion.channel_count));
      throw Error(m.source + ": frame " + std::to_string(f) + " has a value that is not a finite number");
    }
}

// One target joint whose rotation is solved.
struct Slot {
  int joint = -1;         // target joint
  int source_joint = -1;  // source joint of the same canonical name
  std::string canonical;
  int primary_child = -1;  // target joint of the primary mapped child (-1: a leaf)
  int source_primary_child = -1;
  Vec3 bone_a = Vec3::Zero();  // rest vector from the joint to its primary child, joint frame
  int parent_slot = -1;        // owner of the parent joint, -1 when fixed
  bool use_left_axis = false;  // the secondary axis of its frame is the body's left, else forward
  bool body_frames = false;    // its reference frames are the bodies' (no usable bone to its primary child)
  // Reference frames (world) at the reference postures: target and source.
  Mat3 target_ref_frame = Mat3::Identity(), source_ref_frame = Mat3::Identity();
  bool has_frames = false;
};

}  // namespace

RetargetResult retarget(const MotionFile& source, const MotionFile& target, const RetargetOptions& opt) {
  const auto t_start = Clock::now();
  check_finite(source);
  const Skeleton& ss = source.skeleton;
  const Skeleton& ts = target.skeleton;
  const HumanoidMapping ms = map_humanoid(ss, opt.source_profile);
  const HumanoidMapping mt = map_humanoid(ts, opt.target_profile);
  // What must match: hips, legs and feet, spine and head.
  {
    std::vector<std::string> miss_s, miss_t;
    for (const char* c : {"Hips", "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg", "RightFoot", "Spine",
                          "Head"}) {
      if (!ms.joint_of(c)) miss_s.emplace_back(c);
      if (!mt.joint_of(c)) miss_t.emplace_back(c);
    }
    if (!miss_s.empty() || !miss_t.empty()) {
      std::string msg = "cannot retarget: ";
      if (!miss_s.empty()) msg += "no source joint (" + source.source + ") maps to " + join(miss_s);
      if (!miss_s.empty() && !miss_t.empty()) msg += "; ";
      if (!miss_t.empty()) msg += "no target joint (" + target.source + ") maps to " + join(miss_t);
      throw Error(msg + " (give the rig's mapping with a profile file)");
    }
  }
  // Mapped is not enough: a quadruped maps its front legs as arms. Without an explicit profile each side
  // must pass the humanoid test (humanoid_test.hpp).
  if (!opt.source_profile) require_humanoid(source, ms);
  if (!opt.target_profile) require_humanoid(target, mt);
  if (!ts.layout(0).has_position())
    throw Error("the target's root joint \"" + ts.joint(0).name + "\" has no position channels: it cannot be moved");
  const BodyMeasures bs = body_measures(ss, ms), bt = body_measures(ts, mt);
  const double ratio = bt.leg_length / bs.leg_length;
  const double H = bt.body_height;

  RetargetResult result;
  RetargetSummary& sum = result.summary;
  sum.method = std::string(to_string(opt.method));
  sum.source_profile = ms.profile;
  sum.target_profile = mt.profile;
  sum.leg_ratio = ratio;
  sum.source_height = bs.body_height;
  sum.target_height = bt.body_height;

  // ---- Slots: target joints whose canonical name the source has, with three rotation channels.
  const int nt = ts.joint_count();
  std::vector<int> slot_of(static_cast<std::size_t>(nt), -1);
  std::vector<Slot> slots;
  for (int j = 0; j < nt; ++j) {
    const std::string& c = mt.canonical_of_joint[static_cast<std::size_t>(j)];
    const auto sj = c.empty() ? std::nullopt : ms.joint_of(c);
    if (!sj || !ts.rotation_order(j)) {
      sum.target_unmapped.push_back(ts.joint(j).name);
      continue;
    }
    Slot s;
    s.joint = j;
    s.source_joint = *sj;
    s.canonical = c;
    slot_of[static_cast<std::size_t>(j)] = static_cast<int>(slots.size());
    slots.push_back(s);
    sum.mapped.emplace_back(ts.joint(j).name, ss.joint(*sj).name);
  }
  const int slot_count = static_cast<int>(slots.size());
  // owner(j): the slot whose rotation joint j's frame follows (-1: fixed at rest).
  std::vector<int> owner(static_cast<std::size_t>(nt), -1);
  for (int j = 0; j < nt; ++j) {
    if (slot_of[j] >= 0) owner[j] = slot_of[j];
    else if (ts.parent(j) >= 0) owner[j] = owner[ts.parent(j)];
  }
  for (auto& s : slots) s.parent_slot = ts.parent(s.joint) >= 0 ? owner[ts.parent(s.joint)] : -1;

  // Point models: x(j) relative to ancestor `from` (-1: world, through the root translation).
  auto point_model = [&](int j, int from, const Vec3* end_site) {
    PointModel p;
    auto add = [&](int carrier, const Vec3& v) {
      const int o = carrier >= 0 ? owner[carrier] : -1;
      if (o < 0) {
        p.fixed += v;
        return;
      }
      for (auto& t : p.terms)
        if (t.slot == o) {
          t.a += v;
          return;
        }
      p.terms.push_back({o, v});
    };
    if (end_site) add(j, *end_site);
    int k = j;
    while (k >= 0 && k != from) {
      if (ts.parent(k) < 0) {
        p.uses_root = true;  // the root's translation is t
        break;
      }
      add(ts.parent(k), ts.joint(k).offset);
      k = ts.parent(k);
    }
    return p;
  };

  // Primary children and rest bone vectors.
  for (auto& s : slots) {
    std::vector<int> kids;
    for (int j = s.joint + 1; j < nt; ++j)
      if (slot_of[j] >= 0 && ts.parent(j) >= 0 && owner[ts.parent(j)] == slot_of[s.joint]) kids.push_back(j);
    int pick = -1;
    for (int k : kids)
      if (!is_sided(mt.canonical_of_joint[k])) {
        pick = k;
        break;
      }
    if (pick < 0 && kids.size() == 1) pick = kids[0];
    if (pick < 0 && !kids.empty() && !is_sided(s.canonical)) pick = -1;  // e.g. a chest with only sided children
    if (pick < 0 && !kids.empty() && is_sided(s.canonical)) pick = kids[0];
    if (pick < 0) continue;
    const PointModel rel = point_model(pick, s.joint, nullptr);
    if (rel.terms.size() != 1 || !(rel.terms[0].a.norm() > 0)) continue;
    s.primary_child = pick;
    s.source_primary_child = *ms.joint_of(mt.canonical_of_joint[pick]);
    s.bone_a = rel.terms[0].a;
  }

  // ---- Reference postures and frames.
  RestBodyFrame body_s, body_t;
  const Posture ref_s = reference_posture(source, ms, sum.source_reference, body_s);
  // The output keeps every joint without a slot at its rest rotation, so the target's reference posture
  // must too: a posed frame 0 (CC_Base's pelvis turned in the commercial file) would otherwise turn the
  // whole body against its hips.
  MotionFile target_reference;
  target_reference.skeleton = target.skeleton;
  target_reference.source = target.source;
  target_reference.motion.channel_count = target.motion.channel_count;
  target_reference.motion.frame_time = target.motion.frame_time;
  if (target.motion.frame_count > 0) {
    const auto f0 = target.motion.frame(0);
    target_reference.motion.values.assign(f0.begin(), f0.end());
    target_reference.motion.frame_count = 1;
    for (int j = 0; j < nt; ++j) {
      if (slot_of[static_cast<std::size_t>(j)] >= 0) continue;
      const JointLayout& l = ts.layout(j);
      for (int r = 0; r < l.rotation_count; ++r) target_reference.motion.values[l.rotation_channel[r]] = 0.0;
    }
  }
  const Posture ref_t = reference_posture(target_reference, mt, sum.target_reference, body_t);
  const Vec3 up = nearest_signed_axis(body_s.world_from_body.col(1));
  for (auto& s : slots) {
    if (s.primary_child >= 0) {
      const Vec3 pt = ref_t.position[s.primary_child] - ref_t.position[s.joint];
      const Vec3 ps = ref_s.position[s.source_primary_child] - ref_s.position[s.source_joint];
      if (pt.norm() > 0 && ps.norm() > 0) {
        s.use_left_axis = std::abs(ps.normalized().dot(body_s.world_from_body.col(2))) > 0.7;
        const int axis = s.use_left_axis ? 0 : 2;
        const auto ft = triad(pt, body_t.world_from_body.col(axis));
        const auto fs = triad(ps, body_s.world_from_body.col(axis));
        if (ft && fs) {
          s.target_ref_frame = *ft;
          s.source_ref_frame = *fs;
          s.has_frames = true;
        }
      }
    }
    // No usable bone on one rig (CMU's Hips -> LowerBack has length 0) at the root or a joint with
    // children: the bodies' frames (hip line, up), so that a target reference posture turned away from
    // the source's (a posed frame 0) does not turn the output.
    if (!s.has_frames && (s.primary_child >= 0 || s.parent_slot < 0)) {
      s.target_ref_frame = body_t.world_from_body;
      s.source_ref_frame = body_s.world_from_body;
      s.has_frames = true;
      s.body_frames = true;
    }
  }
  // world rotation corrections C = F_s F_t^T; leaves use their parent slot's.
  std::vector<Mat3> correction(static_cast<std::size_t>(slot_count), Mat3::Identity());
  for (int k = 0; k < slot_count; ++k) {
    int q = k;
    while (q >= 0 && !slots[q].has_frames) q = slots[q].parent_slot;
    if (q >= 0) correction[k] = slots[q].source_ref_frame * slots[q].target_ref_frame.transpose();
  }

  // ---- Source frames.
  const FrameRange range = resolve(opt.frames, source.motion.frame_count);
  std::vector<int> frames;
  for (int f = range.begin; f < range.end; f += range.step) frames.push_back(f);
  const int nf = static_cast<int>(frames.size());
  sum.frames = nf;
  const int ns = ss.joint_count();
  std::vector<Posture> src(static_cast<std::size_t>(nf));
  {
    KinematicsWorkspace<double> ws;
    for (int i = 0; i < nf; ++i) {
      forward_kinematics(ss, source.motion.frame(frames[i]).data(), ws);
      src[i] = {ws.world_position, ws.world_from_joint_rotation};
    }
  }
  {
    std::vector<std::vector<Vec3>> p(static_cast<std::size_t>(nf));
    for (int i = 0; i < nf; ++i) p[i] = src[i].position;
    sum.added_pose_frame = range.begin == 0 && first_frame_is_added_pose(p, bs.body_height);
  }
  std::vector<char> skip(static_cast<std::size_t>(nf), 0);
  if (sum.added_pose_frame) skip[0] = 1;
  (void)ns;

  // ---- Initial solution per frame: world rotations per slot (copy, or direction-exact) and root.
  const bool exact = opt.method != RetargetMethod::copy;
  std::vector<std::vector<Mat3>> initial(static_cast<std::size_t>(nf), std::vector<Mat3>(slot_count));
  std::vector<Vec3> source_dir(static_cast<std::size_t>(nf) * slot_count, Vec3::Zero());
  for (int i = 0; i < nf; ++i) {
    for (int k = 0; k < slot_count; ++k) {
      const Slot& s = slots[k];
      const Mat3 delta_s = src[i].rotation[s.source_joint] * ref_s.rotation[s.source_joint].transpose();
      Mat3 w = delta_s * correction[k] * ref_t.rotation[s.joint];
      if (s.primary_child >= 0) {
        const Vec3 d = src[i].position[s.source_primary_child] - src[i].position[s.source_joint];
        if (d.norm() > 0) {
          source_dir[static_cast<std::size_t>(i) * slot_count + k] = d.normalized();
          if (exact && s.has_frames && !s.body_frames) {
            const int axis = s.use_left_axis ? 0 : 2;
            const Vec3 sec = delta_s * body_s.world_from_body.col(axis);
            if (const auto fp = triad(d, sec)) w = *fp * s.target_ref_frame.transpose() * ref_t.rotation[s.joint];
          }
          if (exact) {
            const Vec3 cur = w * s.bone_a;
            if (cur.norm() > 0) w = minimal_rotation(cur.normalized(), d.normalized()) * w;
          }
        }
      }
      initial[i][k] = w;
    }
  }
  // Root: hips on the scaled source trajectory.
  const int hips_t = *mt.joint_of("Hips"), hips_s = *ms.joint_of("Hips");
  const PointModel hips_point = point_model(hips_t, -1, nullptr);
  auto eval_point = [&](const PointModel& p, const std::vector<Mat3>& w, const Vec3& t) {
    Vec3 x = p.fixed + (p.uses_root ? t : Vec3::Zero());
    for (const auto& term : p.terms) x += w[term.slot] * term.a;
    return x;
  };
  std::vector<Vec3> root_goal(static_cast<std::size_t>(nf)), t0(static_cast<std::size_t>(nf));
  for (int i = 0; i < nf; ++i) {
    root_goal[i] = ratio * src[i].position[hips_s];
    t0[i] = root_goal[i] - eval_point(hips_point, initial[i], Vec3::Zero());
  }

  // ---- Feet: contacts on the source, plant points, floor.
  struct FootJoint {
    std::string canonical;
    int target = -1, source = -1;
    int type = 0;  // 0 ankle, 1 toe
    PointModel point;
  };
  std::vector<FootJoint> feet;
  for (const char* c : {"LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase"}) {
    const auto a = mt.joint_of(c), b = ms.joint_of(c);
    if (!a || !b) continue;
    FootJoint fj;
    fj.canonical = c;
    fj.target = *a;
    fj.source = *b;
    fj.type = std::string(c).find("Toe") != std::string::npos ? 1 : 0;
    fj.point = point_model(*a, -1, nullptr);
    feet.push_back(fj);
  }
  std::vector<FootContact> contacts;
  std::vector<double> floor_s;
  {
    std::vector<std::string> names;
    std::vector<int> types;
    std::vector<std::vector<Vec3>> pos;
    for (const auto& fj : feet) {
      names.push_back(fj.canonical);
      types.push_back(fj.type);
      std::vector<Vec3> p(static_cast<std::size_t>(nf));
      for (int i = 0; i < nf; ++i) p[i] = src[i].position[fj.source];
      pos.push_back(std::move(p));
    }
    contacts = detect_foot_contacts(names, types, pos, up, bs.body_height, source.motion.frame_time * range.step, skip,
                                    opt.contact_detection, &floor_s);
  }
  // The floor under the soles: the low percentile of each frame's lowest foot point (foot joints and their
  // End Sites), both sides pooled, as DOMAIN section 6 measures penetration; scaled like the root.
  std::vector<PointModel> sole_points;  // target foot points (joints below the ankles and their End Sites)
  double floor_t = 0;
  {
    std::vector<double> soles;
    for (const char* side : {"Left", "Right"}) {
      const auto sa = ms.joint_of(std::string(side) + "Foot");
      if (!sa) continue;
      std::vector<int> sub;  // the source ankle and everything below it
      for (int j = *sa; j < ss.joint_count(); ++j) {
        int a = j;
        while (a >= 0 && a != *sa) a = ss.parent(a);
        if (a == *sa) sub.push_back(j);
      }
      for (int i = 0; i < nf; ++i) {
        if (skip[i]) continue;
        double lo = std::numeric_limits<double>::infinity();
        for (int j : sub) {
          lo = std::min(lo, src[i].position[j].dot(up));
          for (const auto& e : ss.joint(j).end_sites) lo = std::min(lo, (src[i].position[j] + src[i].rotation[j] * e).dot(up));
        }
        soles.push_back(lo);
      }
      const auto ta = mt.joint_of(std::string(side) + "Foot");
      if (!ta) continue;
      for (int j = *ta; j < nt; ++j) {
        int a = j;
        while (a >= 0 && a != *ta) a = ts.parent(a);
        if (a != *ta) continue;
        sole_points.push_back(point_model(j, -1, nullptr));
        for (const auto& e : ts.joint(j).end_sites) sole_points.push_back(point_model(j, -1, &e));
      }
    }
    if (!soles.empty()) floor_t = ratio * percentile(std::move(soles), opt.contact_detection.floor_percentile);
  }
  // The target's contact level: the same low percentile of its initial foot heights (toes when both rigs
  // have them, else ankles), moved to the scaled source level by one vertical offset of the whole motion
  // (the feet's proportions differ between rigs).
  {
    int level_type = 0;
    for (const auto& fj : feet) level_type = std::max(level_type, fj.type);
    std::vector<double> h;
    for (const auto& fj : feet)
      if (fj.type == level_type)
        for (int i = 0; i < nf; ++i)
          if (!skip[i]) h.push_back(eval_point(fj.point, initial[i], t0[i]).dot(up));
    double shift = 0;
    if (!h.empty() && opt.contacts && opt.method != RetargetMethod::copy)
      shift = ratio * floor_s[level_type] - percentile(std::move(h), opt.contact_detection.floor_percentile);
    for (int i = 0; i < nf; ++i) {
      root_goal[i] += shift * up;
      t0[i] += shift * up;
    }
    if (opt.root_height_from_source && level_type < static_cast<int>(floor_s.size())) {
      const double source_floor = floor_s[level_type];
      for (int i = 0; i < nf; ++i) {
        const double goal_height = ratio * source_floor + (src[i].position[hips_s].dot(up) - source_floor);
        root_goal[i] += (goal_height - root_goal[i].dot(up)) * up;
      }
    }
  }
  // Plants: per foot joint and frame, the goal and its weight share (1 in contact, fading outside).
  const double dt = source.motion.frame_time * range.step;
  const int ramp = std::max(1, static_cast<int>(std::lround(opt.contact_ramp_s / dt)));
  std::vector<std::vector<Vec3>> plant(feet.size(), std::vector<Vec3>(static_cast<std::size_t>(nf), Vec3::Zero()));
  std::vector<std::vector<double>> plant_share(feet.size(), std::vector<double>(static_cast<std::size_t>(nf), 0.0));
  // During a run the goal is the plant point (the mean of the initial positions over the run); around it
  // the goal is the initial trajectory plus the plant's offset at the run's boundary, faded out over
  // `ramp` frames with a C2 step, so the foot leaves and reaches its plant without a jump.
  auto fade = [](double x) {  // 1 at x = 0, 0 at x >= 1, C2
    x = std::clamp(x, 0.0, 1.0);
    return 1.0 - x * x * x * (x * (x * 6 - 15) + 10);
  };
  if (opt.contacts && opt.method != RetargetMethod::copy) {
    for (std::size_t k = 0; k < feet.size(); ++k) {
      const auto& runs = contacts[k].runs;
      std::vector<Vec3> start_offset(runs.size()), end_offset(runs.size());
      for (std::size_t r = 0; r < runs.size(); ++r) {
        const auto [b, e] = runs[r];
        Vec3 mean = Vec3::Zero();
        for (int i = b; i < e; ++i) mean += eval_point(feet[k].point, initial[i], t0[i]);
        mean /= (e - b);
        for (int i = b; i < e; ++i) {
          plant[k][i] = mean;
          plant_share[k][i] = 1;
        }
        start_offset[r] = mean - eval_point(feet[k].point, initial[b], t0[b]);
        end_offset[r] = mean - eval_point(feet[k].point, initial[e - 1], t0[e - 1]);
      }
      for (int i = 0; i < nf; ++i) {
        if (plant_share[k][i] > 0 || skip[i]) continue;
        Vec3 offset = Vec3::Zero();
        double near = 0;
        for (std::size_t r = 0; r < runs.size(); ++r) {
          if (i >= runs[r].second && i < runs[r].second + ramp) {
            const double w = fade(double(i - runs[r].second + 1) / (ramp + 1));
            offset += w * end_offset[r];
            near = std::max(near, w);
          }
          if (i < runs[r].first && i >= runs[r].first - ramp) {
            const double w = fade(double(runs[r].first - i) / (ramp + 1));
            offset += w * start_offset[r];
            near = std::max(near, w);
          }
        }
        if (near > 0) {
          plant[k][i] = eval_point(feet[k].point, initial[i], t0[i]) + offset;
          plant_share[k][i] = opt.contact_fade_weight * near;
        }
      }
    }
  }

  // ---- Output channels of one frame from world rotations and the root translation.
  Motion out;
  out.frame_count = nf;
  out.channel_count = ts.channel_count();
  out.frame_time = dt;
  out.values.assign(static_cast<std::size_t>(nf) * ts.channel_count(), 0.0);
  std::vector<std::optional<Vec3>> previous_euler(static_cast<std::size_t>(nt));
  auto write_frame = [&](int i, const std::vector<Mat3>& w, const Vec3& t) {
    double* row = out.values.data() + static_cast<std::size_t>(i) * ts.channel_count();
    for (int j = 0; j < nt; ++j) {
      const Joint& joint = ts.joint(j);
      const JointLayout& l = ts.layout(j);
      for (int a = 0; a < 3; ++a)
        if (l.position_channel[a] >= 0) row[l.position_channel[a]] = j == 0 ? t[a] : joint.offset[a];
      const int k = slot_of[j];
      if (k < 0) continue;
      const int ps = slots[k].parent_slot;
      const Mat3 local = ps >= 0 ? Mat3(w[ps].transpose() * w[k]) : w[k];
      const EulerOrder order = *ts.rotation_order(j);
      const Vec3 e = matrix_to_euler(order, local, previous_euler[j]);
      previous_euler[j] = e;
      for (int r = 0; r < 3; ++r) row[l.rotation_channel[r]] = e[r];
    }
  };

  // ---- The problem (ik, vt), built once and solved frame after frame.
  const auto t_solve = Clock::now();
  if (opt.method == RetargetMethod::copy) {
    for (int i = 0; i < nf; ++i) {
      write_frame(i, initial[i], t0[i]);
      if (opt.progress) opt.progress(i + 1, nf);
    }
  } else {
    RetargetFrameRotations rot;
    rot.initial_world_from_joint.assign(static_cast<std::size_t>(slot_count), Mat3::Identity());
    ceres::Problem::Options po;
    po.enable_fast_removal = false;
    ceres::Problem problem(po);
    Vec3 t_param = Vec3::Zero();
    std::vector<Vec3> delta(static_cast<std::size_t>(slot_count), Vec3::Zero());
    std::vector<Vec3> delta_prev(delta), delta_prev2(delta);
    Vec3 t_prev = Vec3::Zero(), root_step = Vec3::Zero();
    problem.AddParameterBlock(t_param.data(), 3);
    for (auto& d : delta) problem.AddParameterBlock(d.data(), 3);
    auto blocks_of = [&](const PointBlocks& b) {
      std::vector<double*> v;
      if (b.root_param >= 0) v.push_back(t_param.data());
      for (int s : b.slots) v.push_back(delta[s].data());
      return v;
    };
    struct Term {
      std::string name;
      ceres::ResidualBlockId id;
    };
    std::vector<Term> terms;
    // Pose.
    std::vector<Vec3> dir_goal(static_cast<std::size_t>(slot_count), Vec3::Zero());
    std::vector<double> dir_weight(static_cast<std::size_t>(slot_count), 0.0);
    for (int k = 0; k < slot_count; ++k) {
      if (slots[k].primary_child < 0) continue;
      terms.push_back({"pose", problem.AddResidualBlock(BoneDirectionCost::Create(&rot, k, slots[k].bone_a,
                                                                                  &dir_goal[k], &dir_weight[k]),
                                                        nullptr, delta[k].data())});
    }
    // Twist: each joint's frame keeps the initial solution's turn about its bone (the second direction of
    // DOMAIN 4: hip line, shoulder line, the body axes carried by the source's rotation), so that contacts
    // are met by bending, not by turning the pelvis or the chest. Leaves keep their whole orientation.
    std::vector<std::array<Vec3, 2>> twist_goal(static_cast<std::size_t>(slot_count));
    std::vector<std::array<Vec3, 2>> twist_axis(static_cast<std::size_t>(slot_count));
    std::vector<double> twist_weight(static_cast<std::size_t>(slot_count), opt.weights.pose);
    for (int k = 0; k < slot_count; ++k) {
      const Vec3 b = slots[k].primary_child >= 0 ? Vec3(slots[k].bone_a.normalized()) : Vec3::UnitY();
      const Vec3 helper = std::abs(b.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitZ();
      twist_axis[k][0] = (helper - helper.dot(b) * b).normalized();
      twist_axis[k][1] = b;
      const int axes = slots[k].primary_child >= 0 ? 1 : 2;
      for (int q = 0; q < axes; ++q)
        terms.push_back({"pose", problem.AddResidualBlock(BoneDirectionCost::Create(&rot, k, twist_axis[k][q],
                                                                                    &twist_goal[k][q], &twist_weight[k]),
                                                          nullptr, delta[k].data())});
    }
    // Contacts and floor.
    std::vector<double> contact_weight(feet.size(), 0.0);
    std::vector<Vec3> contact_goal(feet.size(), Vec3::Zero());
    for (std::size_t k = 0; k < feet.size(); ++k) {
      PointBlocks b;
      auto* cost = PointGoalCost::Create(&rot, feet[k].point, slot_count, &contact_goal[k], &contact_weight[k], H, &b);
      terms.push_back({"contact", problem.AddResidualBlock(cost, nullptr, blocks_of(b))});
    }
    double floor_weight = 0;
    for (const PointModel& p : sole_points) {
      PointBlocks b;
      auto* fc = FloorCost::Create(&rot, p, slot_count, up, floor_t, &floor_weight, H, &b);
      terms.push_back({"floor", problem.AddResidualBlock(fc, nullptr, blocks_of(b))});
    }
    // Root.
    Vec3 hips_goal = Vec3::Zero();
    double root_weight = opt.weights.root;
    {
      PointBlocks b;
      auto* cost = PointGoalCost::Create(&rot, hips_point, slot_count, &hips_goal, &root_weight, H, &b);
      terms.push_back({"root", problem.AddResidualBlock(cost, nullptr, blocks_of(b))});
    }
    // End effectors: hands (absolute) and head.
    struct Effector {
      int source = -1;
      Vec3 goal = Vec3::Zero();
      double weight = 0;
    };
    std::vector<Effector> effectors;
    effectors.reserve(3);
    for (const char* c : {"LeftHand", "RightHand"}) {
      const auto a = mt.joint_of(c), b = ms.joint_of(c);
      const double w = opt.hands_absolute ? std::max(opt.weights.end_effector, 3000.0) : opt.weights.end_effector;
      if (!a || !b || !(w > 0)) continue;
      effectors.push_back({*b, Vec3::Zero(), w});
      PointBlocks bl;
      auto* cost = PointGoalCost::Create(&rot, point_model(*a, -1, nullptr), slot_count, &effectors.back().goal,
                                         &effectors.back().weight, H, &bl);
      terms.push_back({"end_effector", problem.AddResidualBlock(cost, nullptr, blocks_of(bl))});
    }
    // Feasibility.
    if (opt.method == RetargetMethod::vt) {
      if (!opt.model) throw Error("method vt needs a region model");
      std::optional<RegionPenaltyModel> own;
      const RegionPenaltyModel* fields = opt.fields;
      if (!fields) {
        own.emplace(*opt.model, opt.region_options);
        fields = &*own;
      }
      // The model's own references (the table it was learned with), on the target.
      const std::vector<ModelJoint> model_refs = model_joints_of(ts, mt, *opt.model);
      std::vector<ReferenceJoints> refs;
      for (const ModelJoint& a : model_refs) refs.push_back(a.refs);
      const bool calibrated = is_rest_calibration(opt.model->calibration);
      RestCalibration cal;
      if (calibrated) {
        // Calibrate as `check` will calibrate the output: from the rest pose when it is standing, else
        // from the output's own frame 0 (here its initial solution), not from the target file's motion.
        Motion first;
        first.frame_count = 1;
        first.channel_count = ts.channel_count();
        first.frame_time = dt;
        first.values.assign(out.values.begin(), out.values.begin() + ts.channel_count());
        write_frame(0, initial[0], t0[0]);
        first.values.assign(out.values.begin(), out.values.begin() + ts.channel_count());
        std::fill(previous_euler.begin(), previous_euler.end(), std::nullopt);
        cal = rest_calibration(ts, mt, refs, &first, opt.model->calibration);
      }
      for (std::size_t k = 0; k < refs.size(); ++k) {
        const std::string& name = model_refs[k].name;
        auto field = fields->find(name);
        if (!field) continue;
        RegionPenaltyOptions base;
        base.margin_deg = -opt.feasibility_margin_deg;
        const RegionPenaltyOptions po2 = calibrated ? calibrated_penalty_options(cal, k, base) : base;
        // Lowest common ancestor of r3, r2, r1, v.
        const std::array<int, 4> pts = {refs[k].refs[2], refs[k].refs[1], refs[k].refs[0], refs[k].joint};
        auto ancestors = [&](int j) {
          std::vector<int> a;
          for (; j >= 0; j = ts.parent(j)) a.push_back(j);
          return a;
        };
        std::vector<int> common = ancestors(pts[0]);
        for (int q = 1; q < 4; ++q) {
          const auto a = ancestors(pts[q]);
          std::vector<int> keep;
          for (int c : common)
            if (std::find(a.begin(), a.end(), c) != a.end()) keep.push_back(c);
          common = keep;
        }
        const int lca = common.empty() ? -1 : common.front();
        std::array<PointModel, 4> models;
        for (int q = 0; q < 4; ++q) models[q] = point_model(pts[q], lca, nullptr);
        PointBlocks b;
        auto* cost = FeasibilityCost::Create(&rot, models, slot_count, field, po2, opt.weights.feasibility, &b);
        terms.push_back({"feasibility", problem.AddResidualBlock(cost, nullptr, blocks_of(b))});
        ++sum.feasibility_terms;
      }
    }
    // Smoothness and prior.
    double wv = opt.weights.velocity, wa = opt.weights.acceleration, wr = opt.weights.root_velocity;
    for (int k = 0; k < slot_count; ++k) {
      terms.push_back({"smoothness", problem.AddResidualBlock(RotationSmoothnessCost::Create(&delta_prev[k], &delta_prev2[k],
                                                                                             &wv, &wa),
                                                              nullptr, delta[k].data())});
      terms.push_back({"prior", problem.AddResidualBlock(CorrectionPriorCost::Create(opt.weights.prior), nullptr,
                                                         delta[k].data())});
    }
    terms.push_back({"smoothness", problem.AddResidualBlock(RootSmoothnessCost::Create(&t_prev, &root_step, &wr, H),
                                                            nullptr, t_param.data())});

    ceres::Solver::Options so;
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.max_num_iterations = opt.max_iterations;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    so.function_tolerance = 1e-10;
    so.gradient_tolerance = 1e-12;
    so.parameter_tolerance = 1e-10;
    ceres::Solver::Summary cs;
    std::vector<double> term_cost_frame;
    for (int i = 0; i < nf; ++i) {
      rot.initial_world_from_joint = initial[i];
      for (int k = 0; k < slot_count; ++k) {
        dir_goal[k] = source_dir[static_cast<std::size_t>(i) * slot_count + k];
        dir_weight[k] = dir_goal[k].squaredNorm() > 0 ? opt.weights.pose : 0.0;
      }
      for (int k = 0; k < slot_count; ++k)
        for (int q = 0; q < 2; ++q) twist_goal[k][q] = initial[i][k] * twist_axis[k][q];
      for (std::size_t k = 0; k < feet.size(); ++k) {
        contact_weight[k] = opt.weights.contact * plant_share[k][i];
        contact_goal[k] = plant[k][i];
      }
      hips_goal = root_goal[i];
      floor_weight = (opt.contacts && !skip[i]) ? opt.weights.floor : 0.0;
      for (auto& e : effectors) e.goal = ratio * src[i].position[e.source];
      const bool linked = i > 0 && !skip[i] && !skip[i - 1];
      wv = linked ? opt.weights.velocity : 0.0;
      wa = (linked && i > 1 && !skip[i - 2]) ? opt.weights.acceleration : 0.0;
      wr = linked ? opt.weights.root_velocity : 0.0;
      if (!linked) {
        std::fill(delta_prev.begin(), delta_prev.end(), Vec3::Zero());
        std::fill(delta_prev2.begin(), delta_prev2.end(), Vec3::Zero());
      }
      root_step = i > 0 ? Vec3(t0[i] - t0[i - 1]) : Vec3::Zero();
      // Warm start: the previous frame's corrections.
      for (int k = 0; k < slot_count; ++k) delta[k] = linked ? delta_prev[k] : Vec3::Zero();
      t_param = linked ? Vec3(t_prev + root_step) : t0[i];
      ceres::Solve(so, &problem, &cs);
      sum.solver_iterations += static_cast<int>(cs.iterations.size());
      ++sum.terminations[ceres::TerminationTypeToString(cs.termination_type)];
      for (const auto& term : terms) {
        double c = 0;
        problem.EvaluateResidualBlock(term.id, false, &c, nullptr, nullptr);
        sum.term_cost[term.name] += c;
      }
      std::vector<Mat3> w(static_cast<std::size_t>(slot_count));
      for (int k = 0; k < slot_count; ++k) {
        const double angle = delta[k].norm();
        const Mat3 r = angle > 0 ? Mat3(Eigen::AngleAxisd(angle, delta[k] / angle)) : Mat3::Identity();
        w[k] = r * initial[i][k];
      }
      write_frame(i, w, t_param);
      delta_prev2 = delta_prev;
      delta_prev = delta;
      t_prev = t_param;
      if (opt.progress) opt.progress(i + 1, nf);
    }
  }
  const auto t_end = Clock::now();
  sum.seconds_solve = std::chrono::duration<double>(t_end - t_solve).count();

  // ---- Contacts summary, measured on the output.
  {
    KinematicsWorkspace<double> ws;
    std::vector<std::vector<Vec3>> foot_pos(feet.size(), std::vector<Vec3>(static_cast<std::size_t>(nf)));
    for (int i = 0; i < nf; ++i) {
      forward_kinematics(ts, out.frame(i).data(), ws);
      for (std::size_t k = 0; k < feet.size(); ++k) foot_pos[k][i] = ws.world_position[feet[k].target];
    }
    for (std::size_t k = 0; k < feet.size(); ++k) {
      FootContactSummary c;
      c.joint = feet[k].canonical;
      c.target_joint = ts.joint(feet[k].target).name;
      c.runs = static_cast<int>(contacts[k].runs.size());
      c.intervals = contacts[k].runs;
      double speed_sum = 0;
      int speed_n = 0;
      for (const auto& run : contacts[k].runs) {
        double drift = 0;
        for (int i = run.first; i < run.second; ++i) {
          Vec3 d = foot_pos[k][i] - foot_pos[k][run.first];
          d -= d.dot(up) * up;
          drift = std::max(drift, d.norm());
          if (i > run.first) {
            Vec3 v = foot_pos[k][i] - foot_pos[k][i - 1];
            v -= v.dot(up) * up;
            speed_sum += v.norm() / dt;
            ++speed_n;
          }
        }
        c.frames += run.second - run.first;
        c.drift_mean_l += drift / bt.leg_length;
        c.drift_max_l = std::max(c.drift_max_l, drift / bt.leg_length);
      }
      if (c.runs) c.drift_mean_l /= c.runs;
      c.speed_mean_h = speed_n ? speed_sum / speed_n / H : 0.0;
      c.share = nf ? double(c.frames) / nf : 0.0;
      sum.contacts.push_back(c);
    }
  }
  result.skeleton = ts;
  result.motion = std::move(out);
  sum.seconds_total = std::chrono::duration<double>(Clock::now() - t_start).count();
  return result;
}

}  // namespace vtmotion
