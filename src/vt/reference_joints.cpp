// Reference joints (DOMAIN.md section 2, the paper's Table I) by a general rule.
//
// The rule, for every joint v that is not a root and not zero-length (humanoid.hpp: is_zero_length):
//
//  1. The hub. Starting at the root, while the current joint has exactly one child subtree that
//     contains non-zero-length joints, move into it. The joint reached is the hub: the first place
//     where the body branches (CMU: Hips; CC_Base: CC_Base_Hip under RL_BoneRoot; Bandai Namco: Hips
//     under joint_Root). The hub's branches are its child subtrees with non-zero-length joints.
//  2. Walk up from v through its ancestors, skipping zero-length joints, collecting r1, r2, r3. The
//     walk stops at the hub (the hub is taken, joints above it, the "stem", are not).
//  3. If fewer than three were found and the walk reached the hub, continue from the hub down into
//     another branch, nearest first:
//       - the trunk is the branch with the most non-zero-length joints (ties: the first);
//       - a joint outside the trunk (a leg) continues into the trunk;
//       - a joint in the trunk continues into the largest other branch; ties (the two legs) go to
//         the branch whose first joint's name reads as right-side (side_of_name), else the last;
//       - inside the branch it descends joint by joint, skipping zero-length joints, at each step
//         into the child with the largest subtree (same tie-break: right-named, else last).
//  4. A joint with three references is analysed; it is buildable when all three are its ancestors.
//
// On CMU MotionBuilder files this gives exactly Table I: Spine -> Hips, RightUpLeg, RightLeg;
// Spine1 -> Spine, Hips, RightUpLeg; LeftUpLeg -> Hips, Spine, Spine1; LeftLeg -> LeftUpLeg, Hips,
// Spine (LHipJoint, RHipJoint and LowerBack are zero-length and skipped), and the arms, neck and
// head their three nearest ancestors. Overrides from the mapping's profile (canonical names)
// replace the rule for the joints they name.
#include <algorithm>

#include "vtmotion/error.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace vtmotion {
namespace {

struct Tree {
  const Skeleton& sk;
  std::vector<bool> zero;
  std::vector<int> subtree;  // non-zero-length joints in the subtree (self included)

  explicit Tree(const Skeleton& s) : sk(s), zero(zero_length_joints(s)) {
    const int n = s.joint_count();
    subtree.assign(n, 0);
    for (int i = n - 1; i >= 0; --i) {
      subtree[i] += zero[i] ? 0 : 1;
      if (s.parent(i) >= 0) subtree[s.parent(i)] += subtree[i];
    }
  }
  // Children whose subtree holds at least one non-zero-length joint.
  std::vector<int> branches(int j) const {
    std::vector<int> out;
    for (int c : sk.children(j))
      if (subtree[c] > 0) out.push_back(c);
    return out;
  }
  bool right_named(int branch) const {
    for (int j = branch; j >= 0;) {
      const Side s = side_of_name(sk.joint(j).name);
      if (s != Side::none) return s == Side::right;
      if (!zero[j]) return false;
      const auto b = branches(j);
      j = b.size() == 1 ? b[0] : -1;
    }
    return false;
  }
  // Largest by subtree; ties: right-named, then the last.
  int pick(const std::vector<int>& cands) const {
    int best = -1;
    for (int c : cands) {
      if (best < 0 || subtree[c] > subtree[best]) {
        best = c;
      } else if (subtree[c] == subtree[best]) {
        const bool rb = right_named(best), rc = right_named(c);
        if (rc || !rb) best = c;
      }
    }
    return best;
  }
};

bool is_ancestor(const Skeleton& sk, int a, int j) {
  for (int p = sk.parent(j); p >= 0; p = sk.parent(p))
    if (p == a) return true;
  return false;
}

}  // namespace

std::vector<ReferenceJoints> reference_joints(const Skeleton& skeleton, const HumanoidMapping* mapping) {
  const int n = skeleton.joint_count();
  const Tree t(skeleton);
  // Hub of each root.
  std::vector<int> hub_of_root(n, -1);
  for (int r = 0; r < n; ++r) {
    if (skeleton.parent(r) >= 0) continue;
    int h = r;
    for (auto b = t.branches(h); b.size() == 1; b = t.branches(h)) h = b[0];
    hub_of_root[r] = h;
  }
  std::vector<ReferenceJoints> out;
  for (int v = 0; v < n; ++v) {
    if (skeleton.parent(v) < 0 || t.zero[v]) continue;
    int root = v;
    while (skeleton.parent(root) >= 0) root = skeleton.parent(root);
    const int hub = hub_of_root[root];
    std::vector<int> refs;
    int branch_of_v = -1;  // the hub's child on v's path, once the walk reaches the hub
    for (int c = v, p = skeleton.parent(v); p >= 0 && refs.size() < 3; c = p, p = skeleton.parent(p)) {
      if (p == hub) {
        // A zero-length hub shares the position of its nearest non-zero-length ancestor.
        int h = hub;
        while (h >= 0 && t.zero[h]) h = skeleton.parent(h);
        if (h >= 0) refs.push_back(h);
        branch_of_v = c;
        break;
      }
      if (!t.zero[p]) refs.push_back(p);
    }
    if (refs.size() < 3 && branch_of_v >= 0) {
      const std::vector<int> all = t.branches(hub);
      int trunk_branch = -1;
      for (int b : all)
        if (trunk_branch < 0 || t.subtree[b] > t.subtree[trunk_branch]) trunk_branch = b;
      int next = -1;
      if (branch_of_v != trunk_branch) {
        next = trunk_branch;
      } else {
        std::vector<int> others;
        for (int b : all)
          if (b != branch_of_v) others.push_back(b);
        next = t.pick(others);
      }
      for (int j = next; j >= 0 && refs.size() < 3;) {
        if (!t.zero[j]) refs.push_back(j);
        j = t.pick(t.branches(j));
      }
    }
    if (refs.size() < 3) continue;
    ReferenceJoints r;
    r.joint = v;
    r.refs = {refs[0], refs[1], refs[2]};
    r.buildable = is_ancestor(skeleton, refs[0], v) && is_ancestor(skeleton, refs[1], v) && is_ancestor(skeleton, refs[2], v);
    out.push_back(r);
  }
  // Profile overrides (canonical names) replace the rule.
  if (mapping && mapping->rig) {
    for (const auto& o : mapping->rig->reference_overrides) {
      const auto j = mapping->joint_of(o.joint);
      if (!j || skeleton.parent(*j) < 0 || t.zero[*j]) continue;
      std::array<int, 3> refs{};
      bool ok = true;
      for (int k = 0; k < 3; ++k) {
        const auto x = mapping->joint_of(o.refs[k]);
        ok = ok && x.has_value() && *x != *j;
        if (x) refs[k] = *x;
      }
      if (!ok) continue;
      ReferenceJoints r;
      r.joint = *j;
      r.refs = refs;
      r.buildable = is_ancestor(skeleton, refs[0], *j) && is_ancestor(skeleton, refs[1], *j) && is_ancestor(skeleton, refs[2], *j);
      auto it = std::find_if(out.begin(), out.end(), [&](const ReferenceJoints& e) { return e.joint == *j; });
      if (it != out.end()) {
        *it = r;
      } else {
        out.insert(std::upper_bound(out.begin(), out.end(), r, [](const ReferenceJoints& a, const ReferenceJoints& b) { return a.joint < b.joint; }), r);
      }
    }
  }
  return out;
}

const std::vector<CanonicalReferences>& reference_table_rows(ReferenceTable table) {
  static const std::vector<CanonicalReferences> paper = {
      {"Head", {"Neck", "Spine1", "Spine"}},
      {"Neck", {"Spine1", "Spine", "Hips"}},
      {"Spine1", {"Spine", "Hips", "RightUpLeg"}},
      {"Spine", {"Hips", "RightUpLeg", "RightLeg"}},
      {"LeftArm", {"Spine1", "Spine", "Hips"}},
      {"RightArm", {"Spine1", "Spine", "Hips"}},
      {"LeftForeArm", {"LeftArm", "Spine1", "Spine"}},
      {"RightForeArm", {"RightArm", "Spine1", "Spine"}},
      {"LeftHand", {"LeftForeArm", "LeftArm", "Spine1"}},
      {"RightHand", {"RightForeArm", "RightArm", "Spine1"}},
      {"LeftUpLeg", {"Hips", "Spine", "Spine1"}},
      {"RightUpLeg", {"Hips", "Spine", "Spine1"}},
      {"LeftLeg", {"LeftUpLeg", "Hips", "Spine"}},
      {"RightLeg", {"RightUpLeg", "Hips", "Spine"}},
      {"LeftFoot", {"LeftLeg", "LeftUpLeg", "Hips"}},
      {"RightFoot", {"RightLeg", "RightUpLeg", "Hips"}},
      {"LeftToeBase", {"LeftFoot", "LeftLeg", "LeftUpLeg"}},
      {"RightToeBase", {"RightFoot", "RightLeg", "RightUpLeg"}},
  };
  // Table I's r1 and r2 everywhere (zeta unchanged); r3 moved off the nearly collinear spine onto the
  // pelvis (Hips and both hip joints, one rigid body): the other hip joint for the legs, the hip joints
  // for the trunk, the neck, the head and the clavicles (whose omega is then the trunk twist).
  static const std::vector<CanonicalReferences> conditioned = {
      {"Head", {"Neck", "LowerNeck|Spine1", "RightUpLeg"}},
      {"Neck", {"LowerNeck|Spine1", "Spine", "RightUpLeg"}},
      {"Spine1", {"Spine", "LowerBack|Hips", "RightUpLeg"}},
      {"Spine", {"LowerBack|Hips", "RightUpLeg", "LeftUpLeg"}},
      {"LeftArm", {"LeftShoulder|Spine1", "Spine", "LeftUpLeg"}},
      {"RightArm", {"RightShoulder|Spine1", "Spine", "RightUpLeg"}},
      {"LeftForeArm", {"LeftArm", "LeftShoulder|Spine1", "Spine"}},
      {"RightForeArm", {"RightArm", "RightShoulder|Spine1", "Spine"}},
      {"LeftHand", {"LeftForeArm", "LeftArm", "LeftShoulder|Spine1"}},
      {"RightHand", {"RightForeArm", "RightArm", "RightShoulder|Spine1"}},
      {"LeftUpLeg", {"Hips", "Spine", "RightUpLeg"}},
      {"RightUpLeg", {"Hips", "Spine", "LeftUpLeg"}},
      {"LeftLeg", {"LeftUpLeg", "Hips", "RightUpLeg"}},
      {"RightLeg", {"RightUpLeg", "Hips", "LeftUpLeg"}},
      {"LeftFoot", {"LeftLeg", "LeftUpLeg", "RightUpLeg"}},
      {"RightFoot", {"RightLeg", "RightUpLeg", "LeftUpLeg"}},
      {"LeftToeBase", {"LeftFoot", "LeftLeg", "RightUpLeg"}},
      {"RightToeBase", {"RightFoot", "RightLeg", "LeftUpLeg"}},
  };
  return table == ReferenceTable::paper ? paper : conditioned;
}

const std::vector<CanonicalReferences>& paper_reference_table() { return reference_table_rows(ReferenceTable::paper); }

int resolve_alternatives(std::string_view name, const std::function<int(std::string_view)>& find) {
  while (true) {
    const std::size_t bar = name.find('|');
    if (const int j = find(name.substr(0, bar)); j >= 0) return j;
    if (bar == std::string_view::npos) return -1;
    name.remove_prefix(bar + 1);
  }
}

std::optional<int> resolve_reference(const HumanoidMapping& mapping, std::string_view name) {
  const int j = resolve_alternatives(name, [&](std::string_view n) { return mapping.joint_of(n).value_or(-1); });
  return j >= 0 ? std::optional<int>(j) : std::nullopt;
}

std::optional<ReferenceTable> parse_reference_table(std::string_view text) {
  if (text == "conditioned") return ReferenceTable::conditioned;
  if (text == "paper") return ReferenceTable::paper;
  return std::nullopt;
}

std::string_view to_string(ReferenceTable table) { return table == ReferenceTable::paper ? "paper" : "conditioned"; }

std::vector<ReferenceJoints> canonical_reference_joints(const Skeleton& skeleton, const HumanoidMapping& mapping,
                                                        ReferenceTable table) {
  const std::vector<bool> zero = zero_length_joints(skeleton);
  std::vector<ReferenceJoints> out;
  for (const auto& row : reference_table_rows(table)) {
    std::array<std::string, 3> names = row.refs;
    if (mapping.rig)
      for (const auto& o : mapping.rig->reference_overrides)
        if (o.joint == row.joint) names = o.refs;
    const auto j = mapping.joint_of(row.joint);
    if (!j || skeleton.parent(*j) < 0 || zero[*j]) continue;
    ReferenceJoints r;
    r.joint = *j;
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      const auto x = resolve_reference(mapping, names[k]);
      ok = ok && x.has_value() && *x != *j;
      if (x) r.refs[k] = *x;
    }
    if (!ok || r.refs[0] == r.refs[1] || r.refs[1] == r.refs[2] || r.refs[0] == r.refs[2]) continue;
    r.buildable = is_ancestor(skeleton, r.refs[0], *j) && is_ancestor(skeleton, r.refs[1], *j) &&
                  is_ancestor(skeleton, r.refs[2], *j);
    out.push_back(r);
  }
  return out;
}

std::vector<ReferenceJoints> analysed_joints(const Skeleton& skeleton, const HumanoidMapping& mapping,
                                             ReferenceTable table) {
  std::vector<ReferenceJoints> out = canonical_reference_joints(skeleton, mapping, table);
  std::vector<bool> taken(skeleton.joint_count(), false);
  for (const auto& r : out) taken[r.joint] = true;
  for (const auto& r : reference_joints(skeleton, &mapping))
    if (!taken[r.joint]) out.push_back(r);
  return out;
}

void sort_paper_first(std::vector<ReferenceJoints>& refs, const HumanoidMapping& mapping) {
  const auto& order = paper_joint_order();
  auto rank = [&](const ReferenceJoints& r) {
    if (r.joint >= 0 && r.joint < static_cast<int>(mapping.canonical_of_joint.size())) {
      const auto it = std::find(order.begin(), order.end(), mapping.canonical_of_joint[r.joint]);
      if (it != order.end()) return static_cast<int>(it - order.begin());
    }
    return static_cast<int>(order.size());
  };
  std::stable_sort(refs.begin(), refs.end(), [&](const ReferenceJoints& a, const ReferenceJoints& b) {
    const int ra = rank(a), rb = rank(b);
    if (ra != rb) return ra < rb;
    return ra == static_cast<int>(order.size()) && a.joint < b.joint;
  });
}

}  // namespace vtmotion
