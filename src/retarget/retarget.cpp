#include "vtmotion/retarget.hpp"
#include "vtmotion/statistics.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <functional>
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
#include "vtmotion/pose_from_positions.hpp"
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

// The joints above the hips (CC_Base's RL_BoneRoot, Bandai Namco's joint_Root) keep the target's own
// convention: their channels as in the target's frame 0 (its rest without frames), except the position of
// the mover, the lowest joint at or above the hips with three position channels, which carries the motion.
// A mover above the hips carries it rigidly (CC_Base: the root stays on the floor under the hips, turned as
// iClone turns it); the hips as mover (Bandai Namco) leave the root where the target's frames hold it.
struct AboveHips {
  std::vector<double> row;            // channel values of the target's frame 0 (zeros without frames)
  std::vector<char> above;            // per joint: a strict ancestor of the hips
  std::vector<Mat3> world_rotation;   // per joint, at `row`
  int mover = -1;
  Vec3 hips_at = Vec3::Zero();        // the hips' world position at `row`
  Mat3 mover_frame = Mat3::Identity();  // world rotation of the mover's parent at `row`
};

AboveHips above_hips(const MotionFile& target, int hips) {
  const Skeleton& ts = target.skeleton;
  AboveHips a;
  a.row.assign(static_cast<std::size_t>(ts.channel_count()), 0.0);
  if (target.motion.frame_count > 0 && target.motion.channel_count == ts.channel_count()) {
    const auto f0 = target.motion.frame(0);
    a.row.assign(f0.begin(), f0.end());
  }
  a.above.assign(static_cast<std::size_t>(ts.joint_count()), 0);
  for (int j = ts.parent(hips); j >= 0; j = ts.parent(j)) a.above[j] = 1;
  auto full_position = [&](int j) {
    const JointLayout& l = ts.layout(j);
    return l.position_channel[0] >= 0 && l.position_channel[1] >= 0 && l.position_channel[2] >= 0;
  };
  for (int j = hips; j >= 0 && a.mover < 0; j = ts.parent(j))
    if (full_position(j)) a.mover = j;
  if (a.mover < 0)
    throw Error("no target joint at or above the hips (\"" + ts.joint(hips).name +
                "\") has three position channels: the body cannot be moved");
  // Joints below the mover down to the hips keep frame 0's rotations but their own OFFSETs.
  for (int j = hips; j >= 0 && j != a.mover; j = ts.parent(j)) {
    const JointLayout& l = ts.layout(j);
    for (int k = 0; k < 3; ++k)
      if (l.position_channel[k] >= 0) a.row[l.position_channel[k]] = ts.joint(j).offset[k];
  }
  const Posture p = posture_of(ts, a.row.data());
  a.world_rotation = p.rotation;
  a.hips_at = p.position[hips];
  if (ts.parent(a.mover) >= 0) a.mover_frame = p.rotation[ts.parent(a.mover)];
  return a;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// Source channel values enter here: NaN, infinities and values beyond any physical range (more than 1e7
// degrees or file units in magnitude: one value of 1e300 wrecked a second of motion) are errors naming the
// frame, the joint and the channel.
constexpr double kMaxPhysicalMagnitude = 1e7;

void check_values(const MotionFile& m) {
  const Skeleton& sk = m.skeleton;
  const int channels = std::max(1, m.motion.channel_count);
  for (std::size_t i = 0; i < m.motion.values.size(); ++i) {
    const double v = m.motion.values[i];
    if (std::isfinite(v) && std::abs(v) <= kMaxPhysicalMagnitude) continue;
    const int f = static_cast<int>(i / static_cast<std::size_t>(channels));
    const int c = static_cast<int>(i % static_cast<std::size_t>(channels));
    std::string where = "channel " + std::to_string(c);
    for (int j = 0; j < sk.joint_count(); ++j) {
      const Joint& joint = sk.joint(j);
      const int k = c - joint.first_channel;
      if (k >= 0 && k < static_cast<int>(joint.channels.size()))
        where = "joint " + joint.name + ", " + std::string(to_string(joint.channels[k])) + " (channel " + std::to_string(c) + ")";
    }
    std::ostringstream value;
    value << v;
    throw Error(m.source + ": frame " + std::to_string(f) + ", " + where + ": " +
                (std::isfinite(v) ? "the value " + value.str() + " is beyond any physical range (|value| > 1e7 degrees or file units)"
                                  : std::string("the value is not a finite number")));
  }
}

// One target joint whose rotation is solved.
struct Slot {
  int joint = -1;         // target joint
  int source_joint = -1;  // source joint of the same canonical name (-1: a bridge)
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
  // A bridge (no source joint): the slots it carries, with their rest vectors from it in its frame.
  bool bridge = false;
  std::vector<std::pair<int, Vec3>> carried;
};

// ---- Stage 1: the two rigs, mapped, tested and measured.
struct Rigs {
  const MotionFile& source;
  const MotionFile& target;
  HumanoidMapping ms, mt;
  BodyMeasures bs, bt;
  double ratio = 1;  // target L / source L
  int hips_s = -1, hips_t = -1;
  AboveHips above;
  const Skeleton& ss() const { return source.skeleton; }
  const Skeleton& ts() const { return target.skeleton; }
};

Rigs check_rigs(const MotionFile& source, const MotionFile& target, const RetargetOptions& opt) {
  check_values(source);
  Rigs r{source, target, map_humanoid(source.skeleton, opt.source_profile), map_humanoid(target.skeleton, opt.target_profile),
         {}, {}, 1, -1, -1, {}};
  // What must match: hips, legs and feet, spine and head.
  std::vector<std::string> miss_s, miss_t;
  for (const char* c : {"Hips", "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg", "RightFoot", "Spine", "Head"}) {
    if (!r.ms.joint_of(c)) miss_s.emplace_back(c);
    if (!r.mt.joint_of(c)) miss_t.emplace_back(c);
  }
  if (!miss_s.empty() || !miss_t.empty()) {
    std::string msg = "cannot retarget: ";
    if (!miss_s.empty()) msg += "no source joint (" + source.source + ") maps to " + join(miss_s);
    if (!miss_s.empty() && !miss_t.empty()) msg += "; ";
    if (!miss_t.empty()) msg += "no target joint (" + target.source + ") maps to " + join(miss_t);
    throw Error(msg + " (give the rig's mapping with a profile file)");
  }
  // Mapped is not enough: a quadruped maps its front legs as arms. Without an explicit profile each side
  // must pass the humanoid test (humanoid_test.hpp).
  if (!opt.source_profile) require_humanoid(source, r.ms);
  if (!opt.target_profile) require_humanoid(target, r.mt);
  r.hips_s = *r.ms.joint_of("Hips");
  r.hips_t = *r.mt.joint_of("Hips");
  r.above = above_hips(target, r.hips_t);
  r.bs = body_measures(source.skeleton, r.ms);
  r.bt = body_measures(target.skeleton, r.mt);
  r.ratio = r.bt.leg_length / r.bs.leg_length;
  return r;
}

// ---- Stage 2: slots, the target joints whose rotations are solved.
struct SlotTable {
  std::vector<Slot> slots;
  std::vector<int> slot_of;  // per target joint, its slot or -1
  std::vector<int> owner;    // per target joint, the slot whose rotation its frame follows (-1: fixed)
  std::vector<char> mapped;  // per target joint: a slot with a source joint
  int count() const { return static_cast<int>(slots.size()); }
};

// Target joints whose canonical name the source has, with three rotation channels; and bridges: the
// topmost joint without a source counterpart (but with rotation channels) between a slot and the slots
// below it (Bandai Namco's HipJoint_L between Hips and UpperLeg_L, CC_Base's Pelvis), turned so that the
// slots below it land where the source puts them. Without a bridge such a joint would keep its rest
// rotation, and a rest pose that is not a posture would carry the legs away from the hips.
SlotTable build_slots(const Rigs& r, RetargetSummary& sum) {
  const Skeleton& ts = r.ts();
  const int nt = ts.joint_count();
  SlotTable t;
  t.slot_of.assign(static_cast<std::size_t>(nt), -1);
  t.owner.assign(static_cast<std::size_t>(nt), -1);
  t.mapped.assign(static_cast<std::size_t>(nt), 0);
  for (int j = 0; j < nt; ++j) {
    const std::string& c = r.mt.canonical_of_joint[static_cast<std::size_t>(j)];
    t.mapped[j] = !c.empty() && r.ms.joint_of(c) && ts.rotation_order(j);
  }
  std::function<bool(int)> has_mapped_below = [&](int j) {
    for (int c : ts.children(j))
      if (t.mapped[c] || has_mapped_below(c)) return true;
    return false;
  };
  for (int j = 0; j < nt; ++j) {
    const int parent = ts.parent(j);
    const int parent_owner = parent >= 0 ? t.owner[parent] : -1;
    Slot s;
    s.joint = j;
    s.canonical = r.mt.canonical_of_joint[static_cast<std::size_t>(j)];
    if (t.mapped[j]) {
      s.source_joint = *r.ms.joint_of(s.canonical);
      sum.mapped.emplace_back(ts.joint(j).name, r.ss().joint(s.source_joint).name);
    } else if (ts.rotation_order(j) && parent_owner >= 0 && t.slots[parent_owner].source_joint >= 0 && has_mapped_below(j)) {
      s.bridge = true;
      sum.target_bridges.push_back(ts.joint(j).name);
    } else {
      sum.target_unmapped.push_back(ts.joint(j).name);
      t.owner[j] = parent_owner;
      continue;
    }
    t.slot_of[j] = t.count();
    t.owner[j] = t.count();
    t.slots.push_back(s);
  }
  for (auto& s : t.slots) s.parent_slot = ts.parent(s.joint) >= 0 ? t.owner[ts.parent(s.joint)] : -1;
  return t;
}

// x(j) relative to ancestor `from` (-1: world, through t, the hips' world position), as a sum of rest
// vectors carried by the slots' world rotations (retarget_costs.hpp); an End Site of j when given.
PointModel point_model(const Rigs& r, const SlotTable& t, int j, int from, const Vec3* end_site = nullptr) {
  const Skeleton& ts = r.ts();
  PointModel p;
  auto add = [&](int carrier, const Vec3& v) {
    const int o = carrier >= 0 ? t.owner[carrier] : -1;
    if (o < 0) {
      p.fixed += v;
      return;
    }
    for (auto& term : p.terms)
      if (term.slot == o) {
        term.a += v;
        return;
      }
    p.terms.push_back({o, v});
  };
  if (end_site) add(j, *end_site);
  for (int k = j; k >= 0 && k != from; k = ts.parent(k)) {
    if (k == r.hips_t || ts.parent(k) < 0) {
      p.uses_root = true;
      break;
    }
    add(ts.parent(k), ts.joint(k).offset);
  }
  return p;
}

Vec3 eval_point(const PointModel& p, const std::vector<Mat3>& w, const Vec3& t) {
  Vec3 x = p.fixed + (p.uses_root ? t : Vec3::Zero());
  for (const auto& term : p.terms) x += w[term.slot] * term.a;
  return x;
}

// Each slot's bone: to the child preferred_bone_child picks among the slots with a source joint that its
// rotation carries directly; a bridge also keeps all of those with their rest vectors.
void choose_bones(const Rigs& r, SlotTable& t) {
  const Skeleton& ts = r.ts();
  for (auto& s : t.slots) {
    std::vector<int> kids;
    for (int j = s.joint + 1; j < ts.joint_count(); ++j)
      if (t.mapped[j] && ts.parent(j) >= 0 && t.owner[ts.parent(j)] == t.slot_of[s.joint]) kids.push_back(j);
    if (s.bridge)
      for (int k : kids) {
        const PointModel rel = point_model(r, t, k, s.joint);
        if (rel.terms.size() == 1) s.carried.emplace_back(k, rel.terms[0].a);
      }
    std::vector<std::string> kid_names;
    for (int k : kids) kid_names.push_back(r.mt.canonical_of_joint[k]);
    const int chosen = preferred_bone_child(s.canonical, kid_names);
    if (chosen < 0) continue;
    const int pick = kids[chosen];
    const PointModel rel = point_model(r, t, pick, s.joint);
    if (rel.terms.size() != 1 || !(rel.terms[0].a.norm() > 0)) continue;
    s.primary_child = pick;
    s.source_primary_child = *r.ms.joint_of(r.mt.canonical_of_joint[pick]);
    s.bone_a = rel.terms[0].a;
  }
}

// ---- Stage 3: reference postures, the slots' reference frames and the world corrections.
struct References {
  Posture source, target;
  RestBodyFrame body_s, body_t;
  Vec3 up = Vec3::UnitY();
  std::vector<Mat3> correction;  // per slot, C = F_s F_t^T (leaves use their parent slot's)
};

References reference_frames(const Rigs& r, SlotTable& t, RetargetSummary& sum) {
  const Skeleton& ts = r.ts();
  References ref;
  ref.source = reference_posture(r.source, r.ms, sum.source_reference, ref.body_s);
  // The output keeps every joint without a slot below the hips at its rest rotation, so the target's
  // reference posture must too: a posed frame 0 (CC_Base's pelvis turned in the commercial file) would
  // otherwise turn the whole body against its hips. The joints above the hips keep frame 0's.
  MotionFile target_reference;
  target_reference.skeleton = r.target.skeleton;
  target_reference.source = r.target.source;
  target_reference.motion.channel_count = r.target.motion.channel_count;
  target_reference.motion.frame_time = r.target.motion.frame_time;
  if (r.target.motion.frame_count > 0) {
    const auto f0 = r.target.motion.frame(0);
    target_reference.motion.values.assign(f0.begin(), f0.end());
    target_reference.motion.frame_count = 1;
    for (int j = 0; j < ts.joint_count(); ++j) {
      if (t.slot_of[j] >= 0 || r.above.above[j]) continue;
      const JointLayout& l = ts.layout(j);
      for (int k = 0; k < l.rotation_count; ++k) target_reference.motion.values[l.rotation_channel[k]] = 0.0;
    }
  }
  ref.target = reference_posture(target_reference, r.mt, sum.target_reference, ref.body_t);
  ref.up = nearest_signed_axis(ref.body_s.world_from_body.col(1));
  for (auto& s : t.slots) {
    if (s.bridge) continue;  // carried by its parent slot, then turned (initial solution)
    if (s.primary_child >= 0) {
      const Vec3 pt = ref.target.position[s.primary_child] - ref.target.position[s.joint];
      const Vec3 ps = ref.source.position[s.source_primary_child] - ref.source.position[s.source_joint];
      if (pt.norm() > 0 && ps.norm() > 0) {
        s.use_left_axis = std::abs(ps.normalized().dot(ref.body_s.world_from_body.col(2))) > 0.7;
        const int axis = s.use_left_axis ? 0 : 2;
        const auto ft = triad(pt, ref.body_t.world_from_body.col(axis));
        const auto fs = triad(ps, ref.body_s.world_from_body.col(axis));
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
      s.target_ref_frame = ref.body_t.world_from_body;
      s.source_ref_frame = ref.body_s.world_from_body;
      s.has_frames = true;
      s.body_frames = true;
    }
  }
  ref.correction.assign(t.slots.size(), Mat3::Identity());
  for (int k = 0; k < t.count(); ++k) {
    int q = k;
    while (q >= 0 && !t.slots[q].has_frames) q = t.slots[q].parent_slot;
    if (q >= 0) ref.correction[k] = t.slots[q].source_ref_frame * t.slots[q].target_ref_frame.transpose();
  }
  return ref;
}

// ---- Stage 4: the source's frames, posed.
struct SourceFrames {
  FrameRange range;
  double dt = 0;                 // output frame time
  std::vector<Posture> posture;  // per output frame
  std::vector<char> skip;        // frames that are not motion (the cgspeed T-pose frame 0)
  int count() const { return static_cast<int>(posture.size()); }
};

SourceFrames source_frames(const Rigs& r, const RetargetOptions& opt, RetargetSummary& sum) {
  SourceFrames s;
  s.range = resolve(opt.frames, r.source.motion.frame_count);
  s.dt = r.source.motion.frame_time * s.range.step;
  KinematicsWorkspace<double> ws;
  for (int f = s.range.begin; f < s.range.end; f += s.range.step) {
    forward_kinematics(r.ss(), r.source.motion.frame(f).data(), ws);
    s.posture.push_back({ws.world_position, ws.world_from_joint_rotation});
  }
  sum.frames = s.count();
  std::vector<std::vector<Vec3>> p(s.posture.size());
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = s.posture[i].position;
  sum.added_pose_frame = s.range.begin == 0 && first_frame_is_added_pose(p, r.bs.body_height);
  s.skip.assign(s.posture.size(), 0);
  if (sum.added_pose_frame) s.skip[0] = 1;
  return s;
}

// ---- Stage 5: the initial solution per frame: world rotations per slot (copied, or direction-exact for
// ik and vt) and the root on the scaled source trajectory.
struct Initial {
  std::vector<std::vector<Mat3>> rotation;  // [frame][slot], world
  std::vector<Vec3> source_dir;             // [frame * slots + slot]: the goal direction of the slot's bone
  std::vector<Vec3> root_goal, t;           // per frame: the hips' goal and world position
  Vec3 ground = Vec3::Zero();               // the scaling's fixed point
  // Source points scaled by the leg-length ratio about the ground point under the source's hips at the
  // first motion frame (heights about the floor's level, as DOMAIN 6 scales the floor), so that where the
  // capture's origin was does not move the output.
  double ratio = 1;
  Vec3 scaled(const Vec3& x) const { return ground + ratio * (x - ground); }
  Vec3& dir(int frame, int slot, int slots) { return source_dir[static_cast<std::size_t>(frame) * slots + slot]; }
};

// A bridge's world rotation at frame i: carried by its parent slot as in the target's reference posture,
// then turned (best fit, best_rotation) so that each slot it carries lies where the source puts that joint
// relative to the parent slot's joint, scaled by the leg-length ratio. `dir` receives the goal direction
// of its primary bone.
Mat3 bridge_rotation(const Rigs& r, const SlotTable& t, const References& ref, const Posture& src,
                     const std::vector<Mat3>& w, int k, Vec3& dir) {
  const Slot& s = t.slots[k];
  const Slot& a = t.slots[s.parent_slot];
  const Mat3 carried = w[s.parent_slot] * ref.target.rotation[a.joint].transpose() * ref.target.rotation[s.joint];
  Vec3 at = Vec3::Zero();  // the bridge's joint relative to its parent slot's joint
  for (const auto& term : point_model(r, t, s.joint, a.joint).terms) at += w[term.slot] * term.a;
  std::vector<Vec3> from, to;
  for (const auto& [j, rest] : s.carried) {
    const int sj = *r.ms.joint_of(r.mt.canonical_of_joint[j]);
    from.push_back(carried * rest);
    to.push_back(r.ratio * (src.position[sj] - src.position[a.source_joint]) - at);
    if (j == s.primary_child && to.back().norm() > 0) dir = to.back().normalized();
  }
  return best_rotation(from, to) * carried;
}

// A mapped slot's world rotation at one frame: the source's rotation change since its reference posture,
// corrected between the rigs' reference frames; for ik and vt then turned (smallest turn) so that its
// bone points exactly along the source's, its twist from the second direction (DOMAIN 4).
Mat3 slot_rotation(const SlotTable& t, const References& ref, const Posture& src, int k, bool exact, Vec3& dir) {
  const Slot& s = t.slots[k];
  const Mat3 delta_s = src.rotation[s.source_joint] * ref.source.rotation[s.source_joint].transpose();
  Mat3 w = delta_s * ref.correction[k] * ref.target.rotation[s.joint];
  if (s.primary_child < 0) return w;
  const Vec3 d = src.position[s.source_primary_child] - src.position[s.source_joint];
  if (!(d.norm() > 0)) return w;
  dir = d.normalized();
  if (!exact) return w;
  if (s.has_frames && !s.body_frames) {
    const int axis = s.use_left_axis ? 0 : 2;
    const Vec3 sec = delta_s * ref.body_s.world_from_body.col(axis);
    if (const auto fp = triad(d, sec)) w = *fp * s.target_ref_frame.transpose() * ref.target.rotation[s.joint];
  }
  const Vec3 cur = w * s.bone_a;
  if (cur.norm() > 0) w = minimal_rotation(cur.normalized(), d.normalized()) * w;
  return w;
}

Initial initial_solution(const Rigs& r, const SlotTable& t, const References& ref, const SourceFrames& sf,
                         bool exact) {
  const int nf = sf.count(), n = t.count();
  Initial in;
  in.ratio = r.ratio;
  in.rotation.assign(static_cast<std::size_t>(nf), std::vector<Mat3>(static_cast<std::size_t>(n), Mat3::Identity()));
  in.source_dir.assign(static_cast<std::size_t>(nf) * n, Vec3::Zero());
  for (int i = 0; i < nf; ++i)
    for (int k = 0; k < n; ++k)
      in.rotation[i][k] = t.slots[k].bridge ? bridge_rotation(r, t, ref, sf.posture[i], in.rotation[i], k, in.dir(i, k, n))
                                            : slot_rotation(t, ref, sf.posture[i], k, exact, in.dir(i, k, n));
  for (int i = 0; i < nf; ++i)
    if (!sf.skip[i]) {
      const Vec3 h = sf.posture[i].position[r.hips_s];
      in.ground = h - h.dot(ref.up) * ref.up;
      break;
    }
  in.root_goal.resize(static_cast<std::size_t>(nf));
  in.t.resize(static_cast<std::size_t>(nf));
  for (int i = 0; i < nf; ++i) in.t[i] = in.root_goal[i] = in.scaled(sf.posture[i].position[r.hips_s]);
  return in;
}

// ---- Stage 6: the feet: the source's contacts (the one rule, foot_contact.hpp), the floor under the
// soles, the target's contact level, and the plant goals.
struct FootJoint {
  std::string canonical;
  int target = -1, source = -1;
  int type = 0;  // 0 ankle, 1 toe
  PointModel point;
};

struct FootPlan {
  std::vector<FootJoint> feet;
  std::vector<FootContact> contacts;     // per foot joint, on the source's frames
  std::vector<double> source_floor;      // per joint type, source units
  std::vector<PointModel> sole_points;   // target foot points (joints below the ankles and their End Sites)
  double floor = 0;                      // the output's floor (the source's sole floor scaled)
  std::vector<std::vector<Vec3>> plant;  // [foot joint][frame]: the goal
  std::vector<std::vector<double>> plant_share;  // [foot joint][frame]: its share of the contact weight
};

void detect_source_contacts(const Rigs& r, const SlotTable& t, const References& ref, const SourceFrames& sf,
                            const RetargetOptions& opt, FootPlan& fp) {
  for (const char* c : {"LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase"}) {
    const auto a = r.mt.joint_of(c), b = r.ms.joint_of(c);
    if (!a || !b) continue;
    fp.feet.push_back({c, *a, *b, std::string(c).find("Toe") != std::string::npos ? 1 : 0, point_model(r, t, *a, -1)});
  }
  std::vector<std::string> names;
  std::vector<int> types;
  std::vector<std::vector<Vec3>> pos;
  for (const auto& fj : fp.feet) {
    names.push_back(fj.canonical);
    types.push_back(fj.type);
    std::vector<Vec3> p(static_cast<std::size_t>(sf.count()));
    for (int i = 0; i < sf.count(); ++i) p[i] = sf.posture[i].position[fj.source];
    pos.push_back(std::move(p));
  }
  fp.contacts = detect_foot_contacts(names, types, pos, ref.up, r.bs.body_height, sf.dt, sf.skip, opt.contact_detection,
                                     &fp.source_floor);
}

// The floor under the soles: the low percentile of each frame's lowest foot point (foot joints and their
// End Sites), both sides pooled, as DOMAIN section 6 measures penetration; scaled like the root.
void sole_floor(const Rigs& r, const SlotTable& t, const References& ref, const SourceFrames& sf,
                const RetargetOptions& opt, FootPlan& fp) {
  const Skeleton& ss = r.ss();
  const Skeleton& ts = r.ts();
  auto below = [](const Skeleton& sk, int top) {  // top and everything below it
    std::vector<int> sub;
    for (int j = top; j < sk.joint_count(); ++j) {
      int a = j;
      while (a >= 0 && a != top) a = sk.parent(a);
      if (a == top) sub.push_back(j);
    }
    return sub;
  };
  std::vector<double> soles;
  for (const char* side : {"Left", "Right"}) {
    const auto sa = r.ms.joint_of(std::string(side) + "Foot");
    if (!sa) continue;
    const std::vector<int> sub = below(ss, *sa);
    for (int i = 0; i < sf.count(); ++i) {
      if (sf.skip[i]) continue;
      const Posture& p = sf.posture[i];
      double lo = std::numeric_limits<double>::infinity();
      for (int j : sub) {
        lo = std::min(lo, p.position[j].dot(ref.up));
        for (const auto& e : ss.joint(j).end_sites) lo = std::min(lo, (p.position[j] + p.rotation[j] * e).dot(ref.up));
      }
      soles.push_back(lo);
    }
    const auto ta = r.mt.joint_of(std::string(side) + "Foot");
    if (!ta) continue;
    for (int j : below(ts, *ta)) {
      fp.sole_points.push_back(point_model(r, t, j, -1));
      for (const auto& e : ts.joint(j).end_sites) fp.sole_points.push_back(point_model(r, t, j, -1, &e));
    }
  }
  if (!soles.empty()) fp.floor = r.ratio * percentile(std::move(soles), opt.contact_detection.floor_percentile);
}

// The target's contact level: the same low percentile of its initial foot heights (toes when both rigs
// have them, else ankles), moved to the scaled source level by one vertical offset of the whole motion
// (the feet's proportions differ between rigs); optionally the hips' goal height is the source's own.
void contact_level(const Rigs& r, const References& ref, const SourceFrames& sf, const RetargetOptions& opt,
                   const FootPlan& fp, Initial& in) {
  const Vec3& up = ref.up;
  int level_type = 0;
  for (const auto& fj : fp.feet) level_type = std::max(level_type, fj.type);
  std::vector<double> h;
  for (const auto& fj : fp.feet)
    if (fj.type == level_type)
      for (int i = 0; i < sf.count(); ++i)
        if (!sf.skip[i]) h.push_back(eval_point(fj.point, in.rotation[i], in.t[i]).dot(up));
  double shift = 0;
  if (!h.empty() && opt.contacts && opt.method != RetargetMethod::copy)
    shift = r.ratio * fp.source_floor[level_type] - percentile(std::move(h), opt.contact_detection.floor_percentile);
  for (int i = 0; i < sf.count(); ++i) {
    in.root_goal[i] += shift * up;
    in.t[i] += shift * up;
  }
  if (opt.root_height_from_source && level_type < static_cast<int>(fp.source_floor.size())) {
    const double source_floor = fp.source_floor[level_type];
    for (int i = 0; i < sf.count(); ++i) {
      const double goal_height = r.ratio * source_floor + (sf.posture[i].position[r.hips_s].dot(up) - source_floor);
      in.root_goal[i] += (goal_height - in.root_goal[i].dot(up)) * up;
    }
  }
}

// Plants: per foot joint and frame, the goal and its weight share (1 in contact, fading outside). During a
// run the goal is the plant point (the mean of the initial positions over the run); around it, over `ramp`
// frames, the goal blends from the plant point to the foot's own initial path and the weight fades, both
// with the same C2 step w (1 at the run's boundary, 0 at the ramp's end): goal = w plant + (1 - w) path.
// The foot then leaves its plant with zero velocity and acceleration; a goal that jumped onto the path's
// velocity at release (the path plus a fading offset) gave a jerk at every heel-off (Xia's walk onto the
// CMU skeleton: jerk ratio 5.2 with ik).
void plant_goals(const SourceFrames& sf, const RetargetOptions& opt, const Initial& in, FootPlan& fp) {
  const int nf = sf.count();
  const int ramp = std::max(1, static_cast<int>(std::lround(opt.contact_ramp_s / sf.dt)));
  fp.plant.assign(fp.feet.size(), std::vector<Vec3>(static_cast<std::size_t>(nf), Vec3::Zero()));
  fp.plant_share.assign(fp.feet.size(), std::vector<double>(static_cast<std::size_t>(nf), 0.0));
  if (!opt.contacts || opt.method == RetargetMethod::copy) return;
  auto fade = [](double x) {  // 1 at x = 0, 0 at x >= 1, C2
    x = std::clamp(x, 0.0, 1.0);
    return 1.0 - x * x * x * (x * (x * 6 - 15) + 10);
  };
  for (std::size_t k = 0; k < fp.feet.size(); ++k) {
    auto at = [&](int i) { return eval_point(fp.feet[k].point, in.rotation[i], in.t[i]); };
    const auto& runs = fp.contacts[k].runs;
    std::vector<Vec3> mean(runs.size(), Vec3::Zero());
    for (std::size_t q = 0; q < runs.size(); ++q) {
      const auto [b, e] = runs[q];
      for (int i = b; i < e; ++i) mean[q] += at(i);
      mean[q] /= (e - b);
      for (int i = b; i < e; ++i) {
        fp.plant[k][i] = mean[q];
        fp.plant_share[k][i] = 1;
      }
    }
    for (int i = 0; i < nf; ++i) {
      if (fp.plant_share[k][i] > 0 || sf.skip[i]) continue;
      // Between two runs closer than two ramps both pull, their shares summed (at most 1).
      double near = 0;
      Vec3 plant = Vec3::Zero();
      for (std::size_t q = 0; q < runs.size(); ++q) {
        double w = 0;
        if (i >= runs[q].second && i < runs[q].second + ramp) w = fade(double(i - runs[q].second + 1) / (ramp + 1));
        if (i < runs[q].first && i >= runs[q].first - ramp) w = fade(double(runs[q].first - i) / (ramp + 1));
        near += w;
        plant += w * mean[q];
      }
      if (near > 0) {
        const double share = std::min(1.0, near);
        fp.plant[k][i] = at(i) + share * (plant / near - at(i));
        fp.plant_share[k][i] = share;
      }
    }
  }
}

// ---- Stage 7: output channels of one frame from the slots' world rotations and the hips' position.
class ChannelWriter {
 public:
  ChannelWriter(const Rigs& r, const SlotTable& t, int frames, double frame_time) : r_(r), t_(t) {
    out_.frame_count = frames;
    out_.channel_count = r.ts().channel_count();
    out_.frame_time = frame_time;
    out_.values.assign(static_cast<std::size_t>(frames) * out_.channel_count, 0.0);
    previous_.assign(static_cast<std::size_t>(r.ts().joint_count()), std::nullopt);
  }
  // Joints above the hips as in the target's frame 0 (the mover moved so that the hips are at `t`); joints
  // below without a slot at their OFFSETs and rest rotations; slots' Euler angles nearest the previous
  // written frame's.
  void write(int i, const std::vector<Mat3>& w, const Vec3& t) {
    const Skeleton& ts = r_.ts();
    const AboveHips& above = r_.above;
    double* row = out_.values.data() + static_cast<std::size_t>(i) * out_.channel_count;
    for (int j = 0; j < ts.joint_count(); ++j) {
      const JointLayout& l = ts.layout(j);
      for (int c = 0; c < 3; ++c) {
        if (l.position_channel[c] >= 0)
          row[l.position_channel[c]] = above.above[j] ? above.row[l.position_channel[c]] : ts.joint(j).offset[c];
        if (above.above[j] && c < l.rotation_count) row[l.rotation_channel[c]] = above.row[l.rotation_channel[c]];
      }
      if (j == above.mover) {
        const Vec3 move = above.mover_frame.transpose() * (t - above.hips_at);
        for (int c = 0; c < 3; ++c) row[l.position_channel[c]] = above.row[l.position_channel[c]] + move[c];
      }
      const int k = t_.slot_of[j];
      if (k < 0) continue;
      const int ps = t_.slots[k].parent_slot, parent = ts.parent(j);
      const Mat3 local = ps >= 0       ? Mat3(w[ps].transpose() * w[k])
                         : parent >= 0 ? Mat3(above.world_rotation[parent].transpose() * w[k])
                                       : w[k];
      const Vec3 e = matrix_to_euler(*ts.rotation_order(j), local, previous_[j]);
      previous_[j] = e;
      for (int q = 0; q < 3; ++q) row[l.rotation_channel[q]] = e[q];
    }
  }
  // The channels of frame i as written, and the Euler history forgotten (a trial write).
  std::vector<double> frame(int i) const {
    const auto b = out_.values.begin() + static_cast<std::ptrdiff_t>(i) * out_.channel_count;
    return std::vector<double>(b, b + out_.channel_count);
  }
  void forget_history() { std::fill(previous_.begin(), previous_.end(), std::nullopt); }
  Motion take() { return std::move(out_); }

 private:
  const Rigs& r_;
  const SlotTable& t_;
  Motion out_;
  std::vector<std::optional<Vec3>> previous_;
};

// ---- Stage 8: the problem (ik, vt), built once and solved frame after frame.
class FrameSolver {
 public:
  FrameSolver(const Rigs& r, const SlotTable& t, const References& ref, const SourceFrames& sf, const Initial& in,
              const FootPlan& fp, const RetargetOptions& opt, ChannelWriter& writer, RetargetSummary& sum)
      : r_(r), t_(t), ref_(ref), sf_(sf), in_(in), fp_(fp), opt_(opt), writer_(writer), sum_(sum), problem_(options()) {
    const int n = t.count();
    rot_.initial_world_from_joint.assign(static_cast<std::size_t>(n), Mat3::Identity());
    delta_.assign(static_cast<std::size_t>(n), Vec3::Zero());
    delta_prev_ = delta_prev2_ = delta_;
    problem_.AddParameterBlock(t_param_.data(), 3);
    for (auto& d : delta_) problem_.AddParameterBlock(d.data(), 3);
    add_pose_terms();
    add_feet_terms();
    add_root_and_effector_terms();
    if (opt.method == RetargetMethod::vt) add_feasibility_terms();
    add_smoothness_terms();
  }

  void solve_all() {
    for (int i = 0; i < sf_.count(); ++i) {
      set_goals(i);
      solve(i);
      if (opt_.progress) opt_.progress(i + 1, sf_.count());
    }
  }

 private:
  static ceres::Problem::Options options() {
    ceres::Problem::Options po;
    po.enable_fast_removal = false;
    return po;
  }
  std::vector<double*> blocks_of(const PointBlocks& b) {
    std::vector<double*> v;
    if (b.root_param >= 0) v.push_back(t_param_.data());
    for (int s : b.slots) v.push_back(delta_[s].data());
    return v;
  }
  void add(const char* name, ceres::ResidualBlockId id) { terms_.push_back({name, id}); }

  // Pose: mapped bone directions; twist: each joint's frame keeps the initial solution's turn about its
  // bone (the second direction of DOMAIN 4: hip line, shoulder line, the body axes carried by the source's
  // rotation), so that contacts are met by bending, not by turning the pelvis or the chest. Leaves keep
  // their whole orientation.
  void add_pose_terms() {
    const int n = t_.count();
    dir_goal_.assign(static_cast<std::size_t>(n), Vec3::Zero());
    dir_weight_.assign(static_cast<std::size_t>(n), 0.0);
    twist_goal_.resize(static_cast<std::size_t>(n));
    twist_axis_.resize(static_cast<std::size_t>(n));
    twist_weight_.assign(static_cast<std::size_t>(n), opt_.weights.pose);
    for (int k = 0; k < n; ++k) {
      const Slot& s = t_.slots[k];
      if (s.primary_child >= 0)
        add("pose", problem_.AddResidualBlock(BoneDirectionCost::Create(&rot_, k, s.bone_a, &dir_goal_[k], &dir_weight_[k]),
                                              nullptr, delta_[k].data()));
    }
    for (int k = 0; k < n; ++k) {
      const Slot& s = t_.slots[k];
      const Vec3 b = s.primary_child >= 0 ? Vec3(s.bone_a.normalized()) : Vec3::UnitY();
      const Vec3 helper = std::abs(b.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitZ();
      twist_axis_[k][0] = (helper - helper.dot(b) * b).normalized();
      twist_axis_[k][1] = b;
      const int axes = s.primary_child >= 0 ? 1 : 2;
      for (int q = 0; q < axes; ++q)
        add("pose", problem_.AddResidualBlock(
                        BoneDirectionCost::Create(&rot_, k, twist_axis_[k][q], &twist_goal_[k][q], &twist_weight_[k]),
                        nullptr, delta_[k].data()));
    }
  }

  // Contacts (planted foot joints at their plant points) and the floor (foot points not below it).
  void add_feet_terms() {
    const double H = r_.bt.body_height;
    contact_weight_.assign(fp_.feet.size(), 0.0);
    contact_goal_.assign(fp_.feet.size(), Vec3::Zero());
    for (std::size_t k = 0; k < fp_.feet.size(); ++k) {
      PointBlocks b;
      auto* cost = PointGoalCost::Create(&rot_, fp_.feet[k].point, t_.count(), &contact_goal_[k], &contact_weight_[k], H, &b);
      add("contact", problem_.AddResidualBlock(cost, nullptr, blocks_of(b)));
    }
    for (const PointModel& p : fp_.sole_points) {
      PointBlocks b;
      auto* cost = FloorCost::Create(&rot_, p, t_.count(), ref_.up, fp_.floor, &floor_weight_, H, &b);
      add("floor", problem_.AddResidualBlock(cost, nullptr, blocks_of(b)));
    }
  }

  // Root: the hips on the scaled trajectory. End effectors: hands at their scaled goals (absolute).
  void add_root_and_effector_terms() {
    const double H = r_.bt.body_height;
    root_weight_ = opt_.weights.root;
    {
      PointBlocks b;
      auto* cost = PointGoalCost::Create(&rot_, point_model(r_, t_, r_.hips_t, -1), t_.count(), &hips_goal_, &root_weight_, H, &b);
      add("root", problem_.AddResidualBlock(cost, nullptr, blocks_of(b)));
    }
    effectors_.reserve(2);
    for (const char* c : {"LeftHand", "RightHand"}) {
      const auto a = r_.mt.joint_of(c), b = r_.ms.joint_of(c);
      const double w = opt_.hands_absolute ? std::max(opt_.weights.end_effector, 3000.0) : opt_.weights.end_effector;
      if (!a || !b || !(w > 0)) continue;
      effectors_.push_back({*b, Vec3::Zero(), w});
      PointBlocks bl;
      auto* cost = PointGoalCost::Create(&rot_, point_model(r_, t_, *a, -1), t_.count(), &effectors_.back().goal,
                                         &effectors_.back().weight, H, &bl);
      add("end_effector", problem_.AddResidualBlock(cost, nullptr, blocks_of(bl)));
    }
  }

  // Feasibility (vt): each reference joint's region penalty on the points of its four joints, relative to
  // their lowest common ancestor; calibrated as `check` will calibrate the output.
  void add_feasibility_terms() {
    const Skeleton& ts = r_.ts();
    if (!opt_.model) throw Error("method vt needs a region model");
    const RegionPenaltyModel* fields = opt_.fields;
    if (!fields) {
      own_fields_.emplace(*opt_.model, opt_.region_options);
      fields = &*own_fields_;
    }
    // The model's own references (the table it was learned with), on the target.
    const std::vector<ModelJoint> model_refs = model_joints_of(ts, r_.mt, *opt_.model);
    std::vector<ReferenceJoints> refs;
    for (const ModelJoint& a : model_refs) refs.push_back(a.refs);
    const bool calibrated = is_rest_calibration(opt_.model->calibration);
    RestCalibration cal;
    if (calibrated) {
      // From the rest pose when it is standing, else from the output's own frame 0 (here its initial
      // solution), not from the target file's motion.
      Motion first;
      first.frame_count = 1;
      first.channel_count = ts.channel_count();
      first.frame_time = sf_.dt;
      writer_.write(0, in_.rotation[0], in_.t[0]);
      first.values = writer_.frame(0);
      writer_.forget_history();
      cal = rest_calibration(ts, r_.mt, refs, &first, opt_.model->calibration);
    }
    auto ancestors = [&](int j) {
      std::vector<int> a;
      for (; j >= 0; j = ts.parent(j)) a.push_back(j);
      return a;
    };
    for (std::size_t k = 0; k < refs.size(); ++k) {
      auto field = fields->find(model_refs[k].name);
      if (!field) continue;
      RegionPenaltyOptions base;
      base.margin_deg = -opt_.feasibility_margin_deg;
      const RegionPenaltyOptions po = calibrated ? calibrated_penalty_options(cal, k, base) : base;
      const std::array<int, 4> pts = {refs[k].refs[2], refs[k].refs[1], refs[k].refs[0], refs[k].joint};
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
      for (int q = 0; q < 4; ++q) models[q] = point_model(r_, t_, pts[q], lca);
      PointBlocks b;
      auto* cost = FeasibilityCost::Create(&rot_, models, t_.count(), field, po, opt_.weights.feasibility, &b);
      add("feasibility", problem_.AddResidualBlock(cost, nullptr, blocks_of(b)));
      ++sum_.feasibility_terms;
    }
  }

  // Smoothness of the corrections and of the root's step, and the weak pull of each correction to zero.
  void add_smoothness_terms() {
    wv_ = opt_.weights.velocity;
    wa_ = opt_.weights.acceleration;
    wr_ = opt_.weights.root_velocity;
    for (int k = 0; k < t_.count(); ++k) {
      add("smoothness", problem_.AddResidualBlock(RotationSmoothnessCost::Create(&delta_prev_[k], &delta_prev2_[k], &wv_, &wa_),
                                                  nullptr, delta_[k].data()));
      add("prior", problem_.AddResidualBlock(CorrectionPriorCost::Create(opt_.weights.prior), nullptr, delta_[k].data()));
    }
    add("smoothness", problem_.AddResidualBlock(RootSmoothnessCost::Create(&t_prev_, &root_step_, &wr_, r_.bt.body_height),
                                                nullptr, t_param_.data()));
  }

  // The goals and weights of frame i, and the warm start (the previous frame's corrections).
  void set_goals(int i) {
    const int n = t_.count();
    const auto& skip = sf_.skip;
    rot_.initial_world_from_joint = in_.rotation[i];
    for (int k = 0; k < n; ++k) {
      dir_goal_[k] = in_.source_dir[static_cast<std::size_t>(i) * n + k];
      dir_weight_[k] = dir_goal_[k].squaredNorm() > 0 ? opt_.weights.pose : 0.0;
      for (int q = 0; q < 2; ++q) twist_goal_[k][q] = in_.rotation[i][k] * twist_axis_[k][q];
    }
    for (std::size_t k = 0; k < fp_.feet.size(); ++k) {
      contact_weight_[k] = opt_.weights.contact * fp_.plant_share[k][i];
      contact_goal_[k] = fp_.plant[k][i];
    }
    hips_goal_ = in_.root_goal[i];
    floor_weight_ = (opt_.contacts && !skip[i]) ? opt_.weights.floor : 0.0;
    for (auto& e : effectors_) e.goal = in_.scaled(sf_.posture[i].position[e.source]);
    const bool linked = i > 0 && !skip[i] && !skip[i - 1];
    wv_ = linked ? opt_.weights.velocity : 0.0;
    wa_ = (linked && i > 1 && !skip[i - 2]) ? opt_.weights.acceleration : 0.0;
    wr_ = linked ? opt_.weights.root_velocity : 0.0;
    if (!linked) {
      std::fill(delta_prev_.begin(), delta_prev_.end(), Vec3::Zero());
      std::fill(delta_prev2_.begin(), delta_prev2_.end(), Vec3::Zero());
    }
    root_step_ = i > 0 ? Vec3(in_.t[i] - in_.t[i - 1]) : Vec3::Zero();
    for (int k = 0; k < n; ++k) delta_[k] = linked ? delta_prev_[k] : Vec3::Zero();
    t_param_ = linked ? Vec3(t_prev_ + root_step_) : in_.t[i];
  }

  void solve(int i) {
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.max_num_iterations = opt_.max_iterations;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    so.function_tolerance = 1e-10;
    so.gradient_tolerance = 1e-12;
    so.parameter_tolerance = 1e-10;
    ceres::Solver::Summary cs;
    ceres::Solve(so, &problem_, &cs);
    sum_.solver_iterations += static_cast<int>(cs.iterations.size());
    ++sum_.terminations[ceres::TerminationTypeToString(cs.termination_type)];
    if (cs.termination_type == ceres::NO_CONVERGENCE) ++sum_.unconverged_frames;
    for (const auto& term : terms_) {
      double c = 0;
      problem_.EvaluateResidualBlock(term.id, false, &c, nullptr, nullptr);
      sum_.term_cost[term.name] += c;
    }
    std::vector<Mat3> w(static_cast<std::size_t>(t_.count()));
    for (int k = 0; k < t_.count(); ++k) {
      const double angle = delta_[k].norm();
      const Mat3 turn = angle > 0 ? Mat3(Eigen::AngleAxisd(angle, delta_[k] / angle)) : Mat3::Identity();
      w[k] = turn * in_.rotation[i][k];
    }
    writer_.write(i, w, t_param_);
    delta_prev2_ = delta_prev_;
    delta_prev_ = delta_;
    t_prev_ = t_param_;
  }

  struct Term {
    std::string name;
    ceres::ResidualBlockId id;
  };
  struct Effector {
    int source = -1;
    Vec3 goal = Vec3::Zero();
    double weight = 0;
  };
  const Rigs& r_;
  const SlotTable& t_;
  const References& ref_;
  const SourceFrames& sf_;
  const Initial& in_;
  const FootPlan& fp_;
  const RetargetOptions& opt_;
  ChannelWriter& writer_;
  RetargetSummary& sum_;
  std::optional<RegionPenaltyModel> own_fields_;
  // Parameters and the values the cost functors read (by pointer) for the frame being solved.
  RetargetFrameRotations rot_;
  Vec3 t_param_ = Vec3::Zero(), t_prev_ = Vec3::Zero(), root_step_ = Vec3::Zero(), hips_goal_ = Vec3::Zero();
  std::vector<Vec3> delta_, delta_prev_, delta_prev2_;
  std::vector<Vec3> dir_goal_;
  std::vector<double> dir_weight_;
  std::vector<std::array<Vec3, 2>> twist_goal_, twist_axis_;
  std::vector<double> twist_weight_;
  std::vector<double> contact_weight_;
  std::vector<Vec3> contact_goal_;
  std::vector<Effector> effectors_;
  double floor_weight_ = 0, root_weight_ = 0, wv_ = 0, wa_ = 0, wr_ = 0;
  ceres::Problem problem_;
  std::vector<Term> terms_;
};

// ---- Stage 9: the contacts the solver planted, for the summary (their drift on the output is measured
// by the scoring code on the written file, metrics.hpp).
void contact_summary(const Rigs& r, const FootPlan& fp, int frames, RetargetSummary& sum) {
  for (std::size_t k = 0; k < fp.feet.size(); ++k) {
    FootContactSummary c;
    c.joint = fp.feet[k].canonical;
    c.target_joint = r.ts().joint(fp.feet[k].target).name;
    c.runs = static_cast<int>(fp.contacts[k].runs.size());
    c.intervals = fp.contacts[k].runs;
    for (const auto& run : fp.contacts[k].runs) c.frames += run.second - run.first;
    c.share = frames ? double(c.frames) / frames : 0.0;
    sum.contacts.push_back(c);
  }
}

}  // namespace

RetargetResult retarget(const MotionFile& source, const MotionFile& target, const RetargetOptions& opt) {
  const auto t_start = Clock::now();
  const Rigs rigs = check_rigs(source, target, opt);
  RetargetResult result;
  RetargetSummary& sum = result.summary;
  sum.method = std::string(to_string(opt.method));
  sum.source_profile = rigs.ms.profile;
  sum.target_profile = rigs.mt.profile;
  sum.leg_ratio = rigs.ratio;
  sum.source_height = rigs.bs.body_height;
  sum.target_height = rigs.bt.body_height;
  sum.max_iterations = opt.max_iterations;

  SlotTable slots = build_slots(rigs, sum);
  choose_bones(rigs, slots);
  const References refs = reference_frames(rigs, slots, sum);
  const SourceFrames frames = source_frames(rigs, opt, sum);
  Initial initial = initial_solution(rigs, slots, refs, frames, opt.method != RetargetMethod::copy);
  FootPlan feet;
  detect_source_contacts(rigs, slots, refs, frames, opt, feet);
  sole_floor(rigs, slots, refs, frames, opt, feet);
  contact_level(rigs, refs, frames, opt, feet, initial);
  plant_goals(frames, opt, initial, feet);

  ChannelWriter writer(rigs, slots, frames.count(), frames.dt);
  const auto t_solve = Clock::now();
  if (opt.method == RetargetMethod::copy) {
    for (int i = 0; i < frames.count(); ++i) {
      writer.write(i, initial.rotation[i], initial.t[i]);
      if (opt.progress) opt.progress(i + 1, frames.count());
    }
  } else {
    FrameSolver solver(rigs, slots, refs, frames, initial, feet, opt, writer, sum);
    solver.solve_all();
  }
  sum.seconds_solve = std::chrono::duration<double>(Clock::now() - t_solve).count();
  contact_summary(rigs, feet, frames.count(), sum);
  result.skeleton = target.skeleton;
  result.motion = writer.take();
  sum.seconds_total = std::chrono::duration<double>(Clock::now() - t_start).count();
  return result;
}

}  // namespace vtmotion
