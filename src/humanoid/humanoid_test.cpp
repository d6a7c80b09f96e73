// The humanoid test (humanoid_test.hpp): legs down, arms on either side, plausible proportions.
#include "vtmotion/humanoid_test.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <optional>

#include "vtmotion/error.hpp"
#include "vtmotion/kinematics.hpp"

namespace vtmotion {

namespace {

constexpr double kPi = 3.14159265358979323846;

// printf-formatted text (numbers in messages).
template <typename... A>
std::string text(const char* format, A... args) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, args...);
  return buf;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / kPi;
}

struct Limbs {
  const Skeleton& sk;
  const HumanoidMapping& map;
  std::string missing;  // canonical names not mapped, comma-separated
  int joint(const std::string& canonical) {
    const auto j = map.joint_of(canonical);
    if (j) return *j;
    missing += (missing.empty() ? "" : ", ") + canonical;
    return -1;
  }
  std::string name(int j) const { return sk.joint(j).name; }
};

// Length of the bone chain from joint `from` down to joint `to` (sum of |offset| of the joints after
// `from` on the path); nullopt when `to` is not below `from`.
std::optional<double> chain_length(const Skeleton& sk, int from, int to) {
  double len = 0;
  for (int j = to; j != from; j = sk.parent(j)) {
    if (j < 0) return std::nullopt;
    len += sk.joint(j).offset.norm();
  }
  return len;
}

// The arm's length: Arm -> Hand, or Arm -> ForeArm plus the ForeArm's longest child or end site.
double arm_length(const Skeleton& sk, const HumanoidMapping& map, int arm, int fore, const char* hand_name) {
  const auto hand = map.joint_of(hand_name);
  if (hand)
    if (const auto l = chain_length(sk, arm, *hand)) return *l;
  double upper = chain_length(sk, arm, fore).value_or(0.0), lower = 0;
  for (int c : sk.children(fore)) lower = std::max(lower, sk.joint(c).offset.norm());
  for (const auto& e : sk.joint(fore).end_sites) lower = std::max(lower, e.norm());
  return upper + lower;
}

}  // namespace

std::string humanoid_posture_failure(const Skeleton& sk, const HumanoidMapping& map,
                                     const std::vector<Eigen::Vector3d>& p) {
  Limbs l{sk, map, {}};
  const int up_leg[2] = {l.joint("LeftUpLeg"), l.joint("RightUpLeg")};
  const int leg[2] = {l.joint("LeftLeg"), l.joint("RightLeg")};
  const int foot[2] = {l.joint("LeftFoot"), l.joint("RightFoot")};
  const int arm[2] = {l.joint("LeftArm"), l.joint("RightArm")};
  const int fore[2] = {l.joint("LeftForeArm"), l.joint("RightForeArm")};
  const int head = l.joint("Head");
  if (!l.missing.empty())
    return "the rig has no " + l.missing + " (the mapping found " + std::to_string(mapped_paper_joints(map)) +
           " of the 18 paper joints" + (map.profile.empty() ? std::string() : ", profile " + map.profile) + ")";
  if (static_cast<int>(p.size()) != sk.joint_count()) throw Error("humanoid test: positions do not match the skeleton");
  const char* side[2] = {"left", "right"};
  auto chain = [&](int a, int b) { return l.name(a) + " -> " + l.name(b); };

  const Eigen::Vector3d pelvis = 0.5 * (p[up_leg[0]] + p[up_leg[1]]);
  const Eigen::Vector3d trunk = p[head] - pelvis;
  const double trunk_length = trunk.norm();
  if (!(trunk_length > 0) || !std::isfinite(trunk_length))
    return "the head (" + l.name(head) + ") sits on the pelvis (the midpoint of " + l.name(up_leg[0]) + " and " +
           l.name(up_leg[1]) + ")";
  const Eigen::Vector3d up = trunk / trunk_length;
  const Eigen::Vector3d across = p[up_leg[0]] - p[up_leg[1]];
  const Eigen::Vector3d left_raw = across - across.dot(up) * up;
  if (!(left_raw.norm() >= kHumanoidMinHipWidth * trunk_length))
    return "the hip joints " + l.name(up_leg[0]) + " and " + l.name(up_leg[1]) + " are " +
           text("%.1f%%", 100.0 * left_raw.norm() / trunk_length) + " of the pelvis-to-head length apart across the trunk" +
           text(" (at least %.0f%%)", 100.0 * kHumanoidMinHipWidth);
  const Eigen::Vector3d left = left_raw.normalized();

  // Legs point down.
  for (int s = 0; s < 2; ++s) {
    const double a = angle_deg(p[foot[s]] - p[up_leg[s]], -up);
    if (!(a <= kHumanoidMaxLegAngleDeg))
      return std::string("the ") + side[s] + " leg (" + chain(up_leg[s], foot[s]) + ") points " + text("%.0f", a) +
             " degrees away from down (the direction from the head, " + l.name(head) + ", to the pelvis" +
             text("; at most %.0f)", kHumanoidMaxLegAngleDeg);
  }
  // Arms on either side of the trunk, above the pelvis.
  for (int s = 0; s < 2; ++s) {
    const Eigen::Vector3d d = p[arm[s]] - pelvis;
    if (!(d.dot(left) * (s == 0 ? 1.0 : -1.0) > 0))
      return std::string("the ") + side[s] + " arm (" + l.name(arm[s]) + ") is not on the " + side[s] +
             " of the trunk (the side of " + l.name(up_leg[s]) + ")";
    if (!(d.dot(up) > 0)) return std::string("the ") + side[s] + " arm (" + l.name(arm[s]) + ") is below the pelvis";
  }
  // Proportions from bone lengths.
  double leg_length[2], arm_len[2];
  for (int s = 0; s < 2; ++s) {
    const auto a = chain_length(sk, up_leg[s], leg[s]), b = chain_length(sk, leg[s], foot[s]);
    if (!a || !b)
      return std::string("the ") + side[s] + " leg's joints " + l.name(up_leg[s]) + ", " + l.name(leg[s]) + ", " +
             l.name(foot[s]) + " are not one chain";
    leg_length[s] = *a + *b;
    if (!chain_length(sk, arm[s], fore[s]))
      return std::string("the ") + side[s] + " arm's joints " + l.name(arm[s]) + " and " + l.name(fore[s]) +
             " are not one chain";
    arm_len[s] = arm_length(sk, map, arm[s], fore[s], s == 0 ? "LeftHand" : "RightHand");
  }
  for (int s = 0; s < 2; ++s) {
    const double r = leg_length[s] / trunk_length;
    if (!(r >= kHumanoidLegTrunkRatio[0] && r <= kHumanoidLegTrunkRatio[1]))
      return std::string("the ") + side[s] + " leg (" + chain(up_leg[s], foot[s]) + ") is " + text("%.2f", r) +
             " times the pelvis-to-head length" +
             text(" (from %.1f to %.1f)", kHumanoidLegTrunkRatio[0], kHumanoidLegTrunkRatio[1]);
    const double q = arm_len[s] / leg_length[s];
    if (!(q <= kHumanoidMaxArmLegRatio))
      return std::string("the ") + side[s] + " arm (from " + l.name(arm[s]) + ") is " + text("%.2f", q) +
             " times as long as the " + side[s] + " leg" + text(" (at most %.2f)", kHumanoidMaxArmLegRatio);
  }
  const auto asymmetric = [](double a, double b) { return !(std::max(a, b) <= kHumanoidMaxSideRatio * std::min(a, b)); };
  if (asymmetric(leg_length[0], leg_length[1]))
    return "the legs differ in length: " + chain(up_leg[0], foot[0]) + text(" is %.4g, ", leg_length[0]) +
           chain(up_leg[1], foot[1]) + text(" %.4g", leg_length[1]) + text(" (at most %.2f times)", kHumanoidMaxSideRatio);
  if (asymmetric(arm_len[0], arm_len[1]))
    return "the arms differ in length: from " + l.name(arm[0]) + text(" %.4g, ", arm_len[0]) + "from " + l.name(arm[1]) +
           text(" %.4g", arm_len[1]) + text(" (at most %.2f times)", kHumanoidMaxSideRatio);
  return {};
}

HumanoidTest test_humanoid(const Skeleton& sk, const HumanoidMapping& map, const Motion* motion) {
  HumanoidTest t;
  const std::string rest = humanoid_posture_failure(sk, map, sk.rest_positions());
  if (rest.empty()) {
    t.humanoid = true;
    t.source = "rest pose";
    return t;
  }
  t.reason = "at rest: " + rest;
  if (rest.rfind("the rig has no ", 0) == 0) {  // a mapping without limbs: no posture can help
    t.reason = rest;
    return t;
  }
  if (!motion || motion->frame_count < 1 || motion->channel_count != sk.channel_count()) return t;
  std::vector<int> frames = {0};
  const int n = motion->frame_count;
  for (int k = 1; k <= kHumanoidExtraFrames && n > 1; ++k) {
    const int f = static_cast<int>((static_cast<long long>(n - 1) * k) / kHumanoidExtraFrames);
    if (f != frames.back()) frames.push_back(f);
  }
  std::string first_failure;
  for (int f : frames) {
    const std::string why = humanoid_posture_failure(sk, map, world_positions(sk, *motion, FrameRange{f, f + 1, 1}));
    if (why.empty()) {
      t.humanoid = true;
      t.source = "frame " + std::to_string(f);
      return t;
    }
    if (first_failure.empty()) first_failure = why;
  }
  t.reason = first_failure == rest ? "at rest and in frame 0: " + rest : t.reason + "; in frame 0: " + first_failure;
  if (frames.size() > 1) t.reason += "; nor in " + std::to_string(frames.size() - 1) + " other frames";
  return t;
}

namespace {
std::string refusal_message(const MotionFile& motion, const HumanoidTest& t) {
  return motion.source + ": not a humanoid (" + t.reason +
         "); give a rig profile (--profile generic, or a profile file) to map it anyway";
}
std::string refusal_of(const MotionFile& motion, const HumanoidMapping& mapping) {
  const HumanoidTest t = test_humanoid(motion.skeleton, mapping, &motion.motion);
  return t.humanoid ? std::string() : refusal_message(motion, t);
}
}  // namespace

void require_humanoid(const MotionFile& motion, const HumanoidMapping& mapping) {
  const HumanoidTest t = test_humanoid(motion.skeleton, mapping, &motion.motion);
  if (!t.humanoid) throw NotHumanoidError(motion.source, t.reason, refusal_message(motion, t));
}

HumanoidMapping map_humanoid_if_tested(const MotionFile& motion, const RigProfile* profile, std::string& refusal) {
  refusal.clear();
  HumanoidMapping m = map_humanoid(motion.skeleton, profile);
  if (profile) return m;
  refusal = refusal_of(motion, m);
  if (refusal.empty()) return m;
  HumanoidMapping none;
  none.prefix = m.prefix;
  none.canonical_of_joint.assign(motion.skeleton.joint_count(), "");
  return none;
}

HumanoidMapping map_tested_humanoid(const MotionFile& motion, const RigProfile* profile) {
  HumanoidMapping m = map_humanoid(motion.skeleton, profile);
  if (!profile) require_humanoid(motion, m);
  return m;
}

}  // namespace vtmotion
