// Canonical humanoid names, built-in rig profiles and the mapping of a skeleton onto them.
//
// Detection (map_humanoid without a profile) tries every built-in profile and a structural
// "generic" mapping, and keeps the best by, in order: (1) paper joints mapped, (2) paper joints on
// which it agrees with the structural mapping, (3) joints mapped in all, (4) built-in order.
//
// Name matching (names.cpp): a "namespace:" part and the prefixes CC_Base_, Bip01_, mixamorig_ are
// stripped; names are split into lower-case tokens at '_', '.', ' ', '-' and camelCase boundaries;
// a first or last token l/left/r/right (or a glued "left"/"right" start) is the side; two names
// match when their keys (tokens joined) are equal or their side and stem (the other tokens) are.
//
// Structural ("generic") mapping, for rigs no profile names (Geno, MocapBank Chest/Collar/Elbow
// names, ...): the hands (hand/wrist), feet (foot/ankle) and the head are found by name and side;
// everything else by the hierarchy, always skipping zero-length joints:
//   ForeArm = nearest ancestor of Hand, Arm = nearest ancestor of ForeArm;
//   Leg = nearest ancestor of Foot, UpLeg = nearest ancestor of Leg;
//   ToeBase = the foot's child (through zero-length joints) named like a toe, else its largest;
//   Spine1 (the chest) = lowest common ancestor of LeftArm and RightArm;
//   Left/RightShoulder (clavicle) = the joint just below Spine1 on the way to the arm;
//   Hips = lowest common ancestor of the up-legs and Spine1;
//   Spine = the joint between Spine1 and Hips nearest Spine1, LowerBack the next one;
//   Neck = of the joints between Spine1 and Head, the middle one (upper middle for two: CMU's
//   Neck1, Mixamo Beta's Neck1, CC_Base's NeckTwist02: the paper's Neck is mid-neck).
#include "vtmotion/humanoid.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "humanoid/names.hpp"
#include "vtmotion/error.hpp"

namespace vtmotion {

using detail::NameParts;
using detail::same_joint_name;
using detail::split_name;

// ---------------------------------------------------------------------------------------------
// Vocabulary

const std::vector<std::string>& paper_joint_order() {
  static const std::vector<std::string> order = {
      "Head",        "Neck",         "Spine1",    "Spine",      "LeftArm",   "RightArm",
      "LeftForeArm", "RightForeArm", "LeftHand",  "RightHand",  "LeftUpLeg", "RightUpLeg",
      "LeftLeg",     "RightLeg",     "LeftFoot",  "RightFoot",  "LeftToeBase", "RightToeBase"};
  return order;
}

const std::vector<std::string>& canonical_joint_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = paper_joint_order();
    for (const char* s : {"Hips", "Root", "LowerBack", "LowerNeck", "LeftShoulder", "RightShoulder", "LeftHipJoint",
                          "RightHipJoint", "LeftFingerBase", "RightFingerBase", "LeftToeEnd", "RightToeEnd", "HeadEnd",
                          "LeftEye", "RightEye"})
      n.emplace_back(s);
    for (const char* side : {"Left", "Right"})
      for (const char* finger : {"Thumb", "Index", "Middle", "Ring", "Pinky"})
        for (int k = 1; k <= 3; ++k) n.push_back(std::string(side) + "Hand" + finger + std::to_string(k));
    return n;
  }();
  return names;
}

bool is_paper_joint(std::string_view canonical) {
  const auto& p = paper_joint_order();
  return std::find(p.begin(), p.end(), canonical) != p.end();
}

std::string mirrored_canonical(std::string_view c) {
  if (c.rfind("Left", 0) == 0) return "Right" + std::string(c.substr(4));
  if (c.rfind("Right", 0) == 0) return "Left" + std::string(c.substr(5));
  return std::string(c);
}

Side side_of_name(std::string_view name) { return split_name(name).side; }

namespace {
bool canonical_on_side(std::string_view c) { return c.rfind("Left", 0) == 0 || c.rfind("Right", 0) == 0; }
std::string_view without_side(std::string_view c) {
  if (c.rfind("Left", 0) == 0) return c.substr(4);
  if (c.rfind("Right", 0) == 0) return c.substr(5);
  return c;
}
// Rank of a child on a side: fingers first in the order of DOMAIN 6, everything else after them.
int sided_child_rank(std::string_view c) {
  constexpr std::string_view kFingers[] = {"HandMiddle1", "HandIndex1", "FingerBase", "HandRing1", "HandPinky1",
                                           "HandThumb1"};
  const std::string_view stem = without_side(c);
  for (int r = 0; r < static_cast<int>(std::size(kFingers)); ++r)
    if (stem == kFingers[r]) return r;
  return static_cast<int>(std::size(kFingers));
}
}  // namespace

int preferred_bone_child(std::string_view joint, const std::vector<std::string>& children) {
  int best = -1;
  auto better = [&](int a, int b) {  // is child a preferred over child b
    const bool sa = canonical_on_side(children[a]), sb = canonical_on_side(children[b]);
    if (sa != sb) return !sa;
    if (sa) {
      const int ra = sided_child_rank(children[a]), rb = sided_child_rank(children[b]);
      if (ra != rb) return ra < rb;
    }
    return children[a] < children[b];
  };
  for (int i = 0; i < static_cast<int>(children.size()); ++i)
    if (best < 0 || better(i, best)) best = i;
  if (best >= 0 && children.size() > 1 && !canonical_on_side(joint) && canonical_on_side(children[best])) return -1;
  return best;
}

std::optional<int> HumanoidMapping::joint_of(std::string_view canonical) const {
  for (size_t i = 0; i < canonical_of_joint.size(); ++i)
    if (canonical_of_joint[i] == canonical) return static_cast<int>(i);
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
// Zero-length joints

double zero_length_tolerance(const Skeleton& skeleton) { return kZeroLengthRelative * skeleton.rest_height(); }

bool is_zero_length(const Skeleton& skeleton, int joint, double tolerance) {
  const Joint& j = skeleton.joint(joint);
  if (j.parent < 0) return false;
  if (skeleton.layout(joint).has_position()) return false;  // position channels can move it off its parent
  const double n = j.offset.norm();
  return n == 0.0 || n <= tolerance;
}

std::vector<bool> zero_length_joints(const Skeleton& skeleton) {
  const double tol = zero_length_tolerance(skeleton);
  std::vector<bool> z(skeleton.joint_count());
  for (int i = 0; i < skeleton.joint_count(); ++i) z[i] = is_zero_length(skeleton, i, tol);
  return z;
}

// ---------------------------------------------------------------------------------------------
// Built-in profiles

namespace {

using JointList = std::vector<std::pair<std::string, std::vector<std::string>>>;

// Adds "Left<canon>" -> left names and "Right<canon>" -> right names.
void sided(JointList& l, const std::string& canon, std::vector<std::string> left, std::vector<std::string> right) {
  l.push_back({"Left" + canon, std::move(left)});
  l.push_back({"Right" + canon, std::move(right)});
}

RigProfile cmu_mb() {
  RigProfile p;
  p.name = "cmu-mb";
  auto& j = p.joints;
  j = {{"Hips", {"Hips"}},   {"LowerBack", {"LowerBack"}}, {"Spine", {"Spine"}}, {"Spine1", {"Spine1"}},
       {"Neck", {"Neck1", "Neck"}}, {"LowerNeck", {"Neck"}}, {"Head", {"Head"}}};
  for (const char* s : {"Shoulder", "Arm", "ForeArm", "Hand", "FingerBase", "UpLeg", "Leg", "Foot", "ToeBase"})
    sided(j, s, {std::string("Left") + s}, {std::string("Right") + s});
  sided(j, "HipJoint", {"LHipJoint"}, {"RHipJoint"});
  sided(j, "HandIndex1", {"LeftHandIndex1"}, {"RightHandIndex1"});
  sided(j, "HandThumb1", {"LThumb"}, {"RThumb"});
  return p;
}

RigProfile cmu_asf() {
  RigProfile p;
  p.name = "cmu-asf";
  auto& j = p.joints;
  // A BVH joint is where an ASF bone starts (DOMAIN.md section 7).
  j = {{"Hips", {"root"}},   {"LowerBack", {"lowerback"}}, {"Spine", {"upperback"}}, {"Spine1", {"thorax"}},
       {"LowerNeck", {"lowerneck"}}, {"Neck", {"upperneck"}}, {"Head", {"head"}}};
  const std::vector<std::pair<const char*, const char*>> bones = {
      {"HipJoint", "hipjoint"}, {"UpLeg", "femur"}, {"Leg", "tibia"},       {"Foot", "foot"},
      {"ToeBase", "toes"},      {"Shoulder", "clavicle"}, {"Arm", "humerus"}, {"ForeArm", "radius"},
      {"Hand", "wrist"},        {"FingerBase", "hand"},   {"HandIndex1", "fingers"}, {"HandThumb1", "thumb"}};
  for (const auto& [canon, bone] : bones) sided(j, canon, {std::string("l") + bone}, {std::string("r") + bone});
  return p;
}

RigProfile cmu_daz() {
  RigProfile p;
  p.name = "cmu-daz";
  auto& j = p.joints;
  j = {{"Hips", {"hip"}}, {"Spine", {"abdomen"}}, {"Spine1", {"chest"}}, {"Neck", {"neck"}}, {"Head", {"head"}}};
  const std::vector<std::pair<const char*, const char*>> names = {
      {"HipJoint", "Buttock"}, {"UpLeg", "Thigh"},   {"Leg", "Shin"},   {"Foot", "Foot"},  {"ToeBase", "Toe"},
      {"Shoulder", "Collar"},  {"Arm", "Shldr"},     {"ForeArm", "ForeArm"}, {"Hand", "Hand"}, {"Eye", "Eye"}};
  for (const auto& [canon, n] : names) sided(j, canon, {std::string("l") + n}, {std::string("r") + n});
  for (const auto& [canon, daz] : std::vector<std::pair<std::string, std::string>>{
           {"Thumb", "Thumb"}, {"Index", "Index"}, {"Middle", "Mid"}, {"Ring", "Ring"}, {"Pinky", "Pinky"}})
    for (const std::string k : {"1", "2", "3"}) sided(j, "Hand" + canon + k, {"l" + daz + k}, {"r" + daz + k});
  return p;
}

RigProfile bandai_namco() {
  RigProfile p;
  p.name = "bandai-namco";
  auto& j = p.joints;
  j = {{"Root", {"joint_Root"}}, {"Hips", {"Hips"}}, {"Spine", {"Spine"}}, {"Spine1", {"Chest"}},
       {"Neck", {"Neck"}},       {"Head", {"Head"}}};
  const std::vector<std::pair<const char*, const char*>> names = {
      {"Shoulder", "Shoulder"}, {"Arm", "UpperArm"},   {"ForeArm", "LowerArm"}, {"Hand", "Hand"},
      {"UpLeg", "UpperLeg"},    {"Leg", "LowerLeg"},   {"Foot", "Foot"},        {"ToeBase", "Toes"}};
  for (const auto& [canon, n] : names) sided(j, canon, {std::string(n) + "_L"}, {std::string(n) + "_R"});
  return p;
}

RigProfile cc_base() {
  RigProfile p;
  p.name = "cc-base";
  auto& j = p.joints;
  // Names after the "CC_Base_" prefix is stripped.
  j = {{"Root", {"RL_BoneRoot"}}, {"Hips", {"Hip"}},   {"LowerBack", {"Waist"}}, {"Spine", {"Spine01"}},
       {"Spine1", {"Spine02"}},   {"Neck", {"NeckTwist02", "NeckTwist01"}}, {"LowerNeck", {"NeckTwist01"}},
       {"Head", {"Head"}}};
  const std::vector<std::pair<const char*, const char*>> names = {
      {"Shoulder", "Clavicle"}, {"Arm", "Upperarm"}, {"ForeArm", "Forearm"}, {"Hand", "Hand"}, {"UpLeg", "Thigh"},
      {"Leg", "Calf"},          {"Foot", "Foot"},    {"ToeBase", "ToeBase"}, {"Eye", "Eye"}};
  for (const auto& [canon, n] : names) sided(j, canon, {std::string("L_") + n}, {std::string("R_") + n});
  for (const auto& [canon, n] : std::vector<std::pair<const char*, const char*>>{
           {"Thumb", "Thumb"}, {"Index", "Index"}, {"Middle", "Mid"}, {"Ring", "Ring"}, {"Pinky", "Pinky"}})
    for (int k = 1; k <= 3; ++k)
      sided(j, std::string("Hand") + canon + std::to_string(k), {"L_" + std::string(n) + std::to_string(k)},
            {"R_" + std::string(n) + std::to_string(k)});
  return p;
}

RigProfile mixamo() {
  RigProfile p;
  p.name = "mixamo";
  auto& j = p.joints;
  // Spine1 is the chest (where the shoulders attach): Spine2 on Mixamo rigs, Spine3 on some.
  j = {{"Hips", {"Hips"}},
       {"Spine1", {"Spine3", "Spine2", "Spine1"}},
       {"Spine", {"Spine2", "Spine1", "Spine"}},
       {"LowerBack", {"Spine1", "Spine"}},
       {"Neck", {"Neck1", "Neck"}},
       {"LowerNeck", {"Neck"}},
       {"Head", {"Head"}},
       {"HeadEnd", {"HeadTop_End", "HeadEnd"}}};
  for (const char* s : {"Shoulder", "Arm", "ForeArm", "Hand", "UpLeg", "Leg", "Foot", "ToeBase", "Eye"})
    sided(j, s, {std::string("Left") + s}, {std::string("Right") + s});
  sided(j, "ToeEnd", {"LeftToe_End", "LeftToeBaseEnd"}, {"RightToe_End", "RightToeBaseEnd"});
  for (const char* finger : {"Thumb", "Index", "Middle", "Ring", "Pinky"})
    for (int k = 1; k <= 3; ++k) {
      const std::string n = std::string("Hand") + finger + std::to_string(k);
      sided(j, n, {"Left" + n}, {"Right" + n});
    }
  return p;
}

RigProfile generic() {
  RigProfile p;
  p.name = "generic";  // no names: the structural mapping
  return p;
}

// ---------------------------------------------------------------------------------------------
// Mapping

struct RigView {
  const Skeleton& sk;
  std::vector<bool> zero;
  std::vector<NameParts> parts;
  std::vector<int> depth;
  std::vector<int> subtree;  // non-zero-length joints in the subtree, self included

  explicit RigView(const Skeleton& s) : sk(s), zero(zero_length_joints(s)) {
    const int n = s.joint_count();
    parts.reserve(n);
    for (const auto& j : s.joints()) parts.push_back(split_name(j.name));
    depth.assign(n, 0);
    for (int i = 0; i < n; ++i) depth[i] = s.parent(i) < 0 ? 0 : depth[s.parent(i)] + 1;
    subtree.assign(n, 0);
    for (int i = n - 1; i >= 0; --i) {
      subtree[i] += zero[i] ? 0 : 1;
      if (s.parent(i) >= 0) subtree[s.parent(i)] += subtree[i];
    }
  }
  // Nearest proper ancestor that is not zero-length (roots are never zero-length); -1 if none.
  int up(int j) const {
    if (j < 0) return -1;
    int p = sk.parent(j);
    while (p >= 0 && zero[p]) p = sk.parent(p);
    return p;
  }
  bool is_ancestor(int a, int j) const {  // a is a proper ancestor of j
    for (int p = j >= 0 ? sk.parent(j) : -1; p >= 0; p = sk.parent(p))
      if (p == a) return true;
    return false;
  }
  int lca(int a, int b) const {
    if (a < 0) return b;
    if (b < 0) return a;
    while (depth[a] > depth[b]) a = sk.parent(a);
    while (depth[b] > depth[a]) b = sk.parent(b);
    while (a != b) {
      a = sk.parent(a);
      b = sk.parent(b);
    }
    return a;
  }
  int non_zero_self_or_up(int j) const { return j >= 0 && zero[j] ? up(j) : j; }
};

using Assignment = std::map<std::string, int>;  // canonical -> joint

Assignment map_with_profile(const RigView& v, const RigProfile& profile) {
  Assignment out;
  std::vector<bool> used(v.sk.joint_count(), false);
  // Canonical names in vocabulary order first (paper joints first), then any others the profile has.
  std::vector<const std::pair<std::string, std::vector<std::string>>*> entries;
  for (const auto& c : canonical_joint_names())
    for (const auto& e : profile.joints)
      if (e.first == c) entries.push_back(&e);
  for (const auto& e : profile.joints)
    if (std::find(entries.begin(), entries.end(), &e) == entries.end()) entries.push_back(&e);
  for (const auto* e : entries) {
    if (out.count(e->first)) continue;
    int zero_match = -1, match = -1;
    for (const auto& cand : e->second) {
      const NameParts cp = split_name(cand);
      for (int i = 0; i < v.sk.joint_count() && match < 0; ++i) {
        if (used[i] || !same_joint_name(v.parts[i], cp)) continue;
        if (v.zero[i]) {
          if (zero_match < 0) zero_match = i;
        } else {
          match = i;
        }
      }
      if (match >= 0) break;
    }
    const int j = match >= 0 ? match : zero_match;
    if (j >= 0) {
      out[e->first] = j;
      used[j] = true;
    }
  }
  return out;
}

// A joint found by name and side: synonyms are stems; "l"/"r" glued to a synonym also counts.
int find_by_name(const RigView& v, std::initializer_list<std::string_view> synonyms, Side side) {
  int best = -1;
  for (int i = 0; i < v.sk.joint_count(); ++i) {
    const NameParts& p = v.parts[i];
    bool ok = false;
    for (std::string_view s : synonyms) {
      if (side == Side::none) {
        ok = ok || (p.side == Side::none && p.key == s);
      } else {
        ok = ok || (p.side == side && p.stem == s);
        const char c = side == Side::left ? 'l' : 'r';
        ok = ok || (p.side == Side::none && p.key.size() == s.size() + 1 && p.key[0] == c && p.key.compare(1, s.size(), s) == 0);
      }
    }
    if (!ok) continue;
    // Prefer non-zero-length, then the highest in the hierarchy, then the first.
    if (best < 0 || (v.zero[best] && !v.zero[i]) ||
        (v.zero[best] == v.zero[i] && v.depth[i] < v.depth[best]))
      best = i;
  }
  return best;
}

Assignment map_structural(const RigView& v) {
  Assignment out;
  auto put = [&](const std::string& c, int j) {
    if (j < 0) return;
    for (const auto& [k, x] : out)
      if (x == j) return;  // one canonical name per joint
    out[c] = j;
  };
  int arm[2] = {-1, -1}, upleg[2] = {-1, -1};
  for (int s = 0; s < 2; ++s) {
    const Side side = s == 0 ? Side::left : Side::right;
    const std::string pre = s == 0 ? "Left" : "Right";
    const int hand = find_by_name(v, {"hand", "wrist"}, side);
    if (hand >= 0) {
      const int fore = v.up(hand), a = v.up(fore);
      if (fore >= 0 && a >= 0) {
        put(pre + "Hand", hand);
        put(pre + "ForeArm", fore);
        put(pre + "Arm", a);
        arm[s] = a;
      }
    }
    const int foot = find_by_name(v, {"foot", "ankle"}, side);
    if (foot >= 0) {
      const int leg = v.up(foot), ul = v.up(leg);
      if (leg >= 0 && ul >= 0) {
        put(pre + "Foot", foot);
        put(pre + "Leg", leg);
        put(pre + "UpLeg", ul);
        upleg[s] = ul;
      }
      // Toe: a non-zero-length descendant reached through zero-length joints.
      std::vector<int> cands;
      std::vector<int> stack(v.sk.children(foot).begin(), v.sk.children(foot).end());
      while (!stack.empty()) {
        const int c = stack.back();
        stack.pop_back();
        if (v.zero[c]) {
          for (int g : v.sk.children(c)) stack.push_back(g);
        } else {
          cands.push_back(c);
        }
      }
      std::sort(cands.begin(), cands.end());
      int toe = -1;
      for (int pass = 0; pass < 2 && toe < 0; ++pass)
        for (int c : cands) {
          const bool named = v.parts[c].key.find("toe") != std::string::npos;
          if (pass == 0 && !named) continue;
          if (toe < 0 || v.subtree[c] > v.subtree[toe]) toe = c;
        }
      put(pre + "ToeBase", toe);
    }
  }
  int chest = -1;
  if (arm[0] >= 0 && arm[1] >= 0) {
    chest = v.non_zero_self_or_up(v.lca(arm[0], arm[1]));
    if (chest == arm[0] || chest == arm[1]) chest = -1;
  }
  if (chest >= 0) {
    put("Spine1", chest);
    for (int s = 0; s < 2; ++s) {
      int c = arm[s];
      while (c >= 0 && v.sk.parent(c) != chest && v.sk.parent(c) >= 0) c = v.sk.parent(c);
      if (c >= 0 && c != arm[s] && v.sk.parent(c) == chest) put(s == 0 ? "LeftShoulder" : "RightShoulder", c);
    }
  }
  int hips = v.lca(v.lca(upleg[0], upleg[1]), chest);
  if (hips >= 0 && (upleg[0] >= 0 || upleg[1] >= 0 || chest >= 0)) {
    hips = v.non_zero_self_or_up(hips);
    if (hips >= 0 && hips != chest && hips != upleg[0] && hips != upleg[1]) {
      put("Hips", hips);
      if (chest >= 0 && v.is_ancestor(hips, chest)) {
        std::vector<int> between;
        for (int p = v.up(chest); p >= 0 && p != hips; p = v.up(p)) between.push_back(p);
        if (!between.empty()) put("Spine", between[0]);
        if (between.size() >= 2) put("LowerBack", between[1]);
      }
    }
  }
  if (chest >= 0) {
    int head = -1;
    for (int i = 0; i < v.sk.joint_count(); ++i) {
      if (v.parts[i].side != Side::none || v.parts[i].key != "head" || !v.is_ancestor(chest, i)) continue;
      if (head < 0 || (v.zero[head] && !v.zero[i])) head = i;
    }
    if (head < 0) {
      const int h = find_by_name(v, {"head"}, Side::none);
      if (h >= 0 && v.is_ancestor(chest, h)) head = h;
    }
    if (head >= 0) {
      put("Head", head);
      std::vector<int> necks;  // nearest the head first
      for (int p = v.up(head); p >= 0 && p != chest; p = v.up(p)) necks.push_back(p);
      if (!necks.empty() && v.is_ancestor(chest, necks.back())) {
        put("Neck", necks[(necks.size() - 1) / 2]);
        if (necks.size() >= 2) put("LowerNeck", necks.back());
      }
    }
  }
  const int root = 0;
  if (v.sk.joint_count() > 0 && (out.count("Hips") == 0 || out["Hips"] != root)) put("Root", root);
  return out;
}

int paper_count(const Assignment& a) {
  int n = 0;
  for (const auto& p : paper_joint_order()) n += a.count(p) ? 1 : 0;
  return n;
}

HumanoidMapping to_mapping(const RigView& v, const Assignment& a, const RigProfile* rig) {
  HumanoidMapping m;
  m.rig = rig;
  m.profile = rig ? rig->name : "";
  m.canonical_of_joint.assign(v.sk.joint_count(), "");
  for (const auto& [c, j] : a) m.canonical_of_joint[j] = c;
  // The prefix: the most common stripped prefix.
  std::map<std::string, int> count;
  for (const auto& p : v.parts) ++count[p.prefix];
  int best = 0;
  for (const auto& [p, n] : count)
    if (n > best) {
      best = n;
      m.prefix = p;
    }
  return m;
}

}  // namespace

const std::vector<RigProfile>& builtin_profiles() {
  static const std::vector<RigProfile> profiles = {cmu_mb(), cmu_asf(), cmu_daz(), bandai_namco(), cc_base(), mixamo(),
                                                   generic()};
  return profiles;
}

const RigProfile* find_builtin_profile(std::string_view name) {
  for (const auto& p : builtin_profiles())
    if (p.name == name) return &p;
  return nullptr;
}

HumanoidMapping map_humanoid(const Skeleton& skeleton, const RigProfile* profile) {
  const RigView v(skeleton);
  if (profile) {
    const Assignment a = profile->joints.empty() ? map_structural(v) : map_with_profile(v, *profile);
    return to_mapping(v, a, profile);
  }
  const Assignment structural = map_structural(v);
  const RigProfile* best_rig = nullptr;
  Assignment best;
  std::tuple<int, int, int> best_score{-1, -1, -1};
  for (const auto& p : builtin_profiles()) {
    const Assignment a = p.joints.empty() ? structural : map_with_profile(v, p);
    int agree = 0;
    for (const auto& c : paper_joint_order()) {
      const auto x = a.find(c), y = structural.find(c);
      agree += (x != a.end() && y != structural.end() && x->second == y->second) ? 1 : 0;
    }
    const std::tuple<int, int, int> score{paper_count(a), agree, static_cast<int>(a.size())};
    if (score > best_score) {
      best_score = score;
      best = a;
      best_rig = &p;
    }
  }
  if (std::get<0>(best_score) <= 0) best_rig = nullptr;
  HumanoidMapping m = to_mapping(v, best_rig ? best : Assignment{}, best_rig);
  return m;
}

int mapped_paper_joints(const HumanoidMapping& mapping) {
  int n = 0;
  for (const auto& p : paper_joint_order()) n += mapping.joint_of(p) ? 1 : 0;
  return n;
}

std::vector<std::string> joint_labels(const Skeleton& skeleton, const HumanoidMapping* mapping) {
  std::vector<std::string> out(skeleton.joint_count());
  for (int i = 0; i < skeleton.joint_count(); ++i) {
    const bool mapped = mapping && i < static_cast<int>(mapping->canonical_of_joint.size()) &&
                        !mapping->canonical_of_joint[i].empty();
    out[i] = mapped ? mapping->canonical_of_joint[i] : skeleton.joint(i).name;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Profile files

namespace {

SourceLocation location_of(const std::string& text, std::size_t byte, const std::string& file) {
  SourceLocation loc{file, 1, 1};
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++loc.line;
      loc.column = 1;
    } else {
      ++loc.column;
    }
  }
  return loc;
}

bool is_canonical(const std::string& c) {
  const auto& n = canonical_joint_names();
  return std::find(n.begin(), n.end(), c) != n.end();
}

}  // namespace

namespace {
RigProfile profile_from_json(const nlohmann::json& j, const std::string& file_name);
}  // namespace

RigProfile parse_profile(const std::string& text, const std::string& file_name) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw ParseError(location_of(text, e.byte > 0 ? e.byte - 1 : 0, file_name), "invalid JSON in profile");
  }
  try {
    return profile_from_json(j, file_name);
  } catch (const nlohmann::json::exception& e) {
    // A value of the wrong type where no check names it ("name": 3): nlohmann's words, without its tag.
    std::string why = e.what();
    if (const auto end = why.find("] "); why.starts_with("[json.exception.") && end != std::string::npos) why.erase(0, end + 2);
    throw ParseError({file_name, 0, 0}, "not a rig profile: " + why);
  }
}

namespace {
RigProfile profile_from_json(const nlohmann::json& j, const std::string& file_name) {
  const SourceLocation here{file_name, 0, 0};
  if (!j.is_object()) throw ParseError(here, "a profile is a JSON object with \"joints\"");
  RigProfile p;
  p.name = j.value("name", std::string("custom"));
  if (!j.contains("joints") || !j["joints"].is_object())
    throw ParseError(here, "a profile needs \"joints\": {canonical name: joint name or [names]}");
  for (const auto& [canon, names] : j["joints"].items()) {
    if (!is_canonical(canon)) throw ParseError(here, "unknown canonical joint name \"" + canon + "\" in \"joints\"");
    std::vector<std::string> list;
    if (names.is_string()) {
      list.push_back(names.get<std::string>());
    } else if (names.is_array() && !names.empty()) {
      for (const auto& n : names) {
        if (!n.is_string()) throw ParseError(here, "joint names of \"" + canon + "\" must be strings");
        list.push_back(n.get<std::string>());
      }
    } else {
      throw ParseError(here, "\"" + canon + "\" needs a joint name or a non-empty list of names");
    }
    p.joints.emplace_back(canon, std::move(list));
  }
  if (j.contains("references")) {
    if (!j["references"].is_object()) throw ParseError(here, "\"references\" must be an object");
    for (const auto& [canon, refs] : j["references"].items()) {
      if (!is_canonical(canon)) throw ParseError(here, "unknown canonical joint name \"" + canon + "\" in \"references\"");
      if (!refs.is_array() || refs.size() != 3)
        throw ParseError(here, "references of \"" + canon + "\" must be a list of three canonical names");
      ReferenceOverride o;
      o.joint = canon;
      for (int k = 0; k < 3; ++k) {
        if (!refs[k].is_string() || !is_canonical(refs[k].get<std::string>()))
          throw ParseError(here, "references of \"" + canon + "\" must be canonical joint names");
        o.refs[k] = refs[k].get<std::string>();
      }
      p.reference_overrides.push_back(std::move(o));
    }
  }
  return p;
}
}  // namespace

RigProfile read_profile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError({path.string(), 0, 0}, "cannot open profile file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_profile(ss.str(), path.string());
}

}  // namespace vtmotion
