// Reference joints: the rule gives exactly the paper's Table I on the CMU MotionBuilder skeleton.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "vtmotion/bvh.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/vector_torsion.hpp"

using namespace vtmotion;

namespace {

std::filesystem::path shared(const std::string& rel) { return std::filesystem::path(VTMOTION_SHARED_DIR) / rel; }

#define REQUIRE_SHARED(path)                                                              \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data not found: " << (path)

using Table = std::map<std::string, std::array<std::string, 3>>;

Table named(const Skeleton& sk, const std::vector<ReferenceJoints>& refs) {
  Table t;
  for (const auto& r : refs)
    t[sk.joint(r.joint).name] = {sk.joint(r.refs[0]).name, sk.joint(r.refs[1]).name, sk.joint(r.refs[2]).name};
  return t;
}

// Table I in the file's names (the paper's Neck is the file's Neck1).
const Table kTableI = {
    {"Head", {"Neck1", "Spine1", "Spine"}},
    {"Neck1", {"Spine1", "Spine", "Hips"}},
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

void expect_table_i(const MotionFile& m) {
  const auto refs = reference_joints(m.skeleton);
  const Table t = named(m.skeleton, refs);
  for (const auto& [joint, r] : kTableI) {
    ASSERT_TRUE(t.count(joint)) << joint << " is not analysed";
    EXPECT_EQ(t.at(joint), r) << joint;
  }
  // Besides the 18: the two index fingers (their FingerBase parents are zero-length).
  EXPECT_EQ(t.size(), 20u);
  EXPECT_EQ(t.at("LeftHandIndex1"), (std::array<std::string, 3>{"LeftHand", "LeftForeArm", "LeftArm"}));
  EXPECT_EQ(t.at("RightHandIndex1"), (std::array<std::string, 3>{"RightHand", "RightForeArm", "RightArm"}));
  // Verify-only: exactly the joints whose references leave their ancestry.
  for (const auto& r : refs) {
    const std::string& name = m.skeleton.joint(r.joint).name;
    const bool verify_only = name == "Spine" || name == "Spine1" || name == "LeftUpLeg" || name == "RightUpLeg" ||
                             name == "LeftLeg" || name == "RightLeg";
    EXPECT_EQ(r.buildable, !verify_only) << name;
  }
}

}  // namespace

TEST(ReferenceJoints, TableIOnCmuMotionBuilder) {
  const auto path = shared("data/cmu-mb/02_01.bvh");
  REQUIRE_SHARED(path);
  const MotionFile m = read_bvh(path);
  std::vector<std::string> zero;
  const auto z = zero_length_joints(m.skeleton);
  for (int i = 0; i < m.skeleton.joint_count(); ++i)
    if (z[i]) zero.push_back(m.skeleton.joint(i).name);
  EXPECT_EQ(zero, (std::vector<std::string>{"LHipJoint", "RHipJoint", "LowerBack", "Neck", "LeftShoulder", "LeftFingerBase",
                                            "LThumb", "RightShoulder", "RightFingerBase", "RThumb"}));
  expect_table_i(m);
}

TEST(ReferenceJoints, TableIOnOtherCmuSubjects) {
  // Every cmu-mb file shares the skeleton layout; check a few subjects, and Xia (CMU skeleton).
  int checked = 0;
  for (const char* f : {"data/cmu-mb/05_01.bvh", "data/cmu-mb/49_02.bvh", "data/other-rigs/Xia_normal.bvh"}) {
    if (!std::filesystem::exists(shared(f))) continue;
    SCOPED_TRACE(f);
    expect_table_i(read_bvh(shared(f)));
    ++checked;
  }
  if (checked == 0) GTEST_SKIP() << "no shared files";
}

TEST(ReferenceJoints, CanonicalTableEqualsRuleOnCmu) {
  const auto path = shared("data/cmu-mb/02_01.bvh");
  REQUIRE_SHARED(path);
  const MotionFile m = read_bvh(path);
  const HumanoidMapping map = map_humanoid(m.skeleton);
  ASSERT_EQ(map.profile, "cmu-mb");
  const auto canon = canonical_reference_joints(m.skeleton, map);
  ASSERT_EQ(canon.size(), 18u);
  const Table t = named(m.skeleton, canon);
  EXPECT_EQ(t, kTableI);
  // Paper order.
  for (size_t k = 0; k < canon.size(); ++k) EXPECT_EQ(map.canonical_of_joint[canon[k].joint], paper_joint_order()[k]);
  auto rule = reference_joints(m.skeleton, &map);
  sort_paper_first(rule, map);
  for (size_t k = 0; k < 18; ++k) {
    EXPECT_EQ(rule[k].joint, canon[k].joint);
    EXPECT_EQ(rule[k].refs, canon[k].refs);
    EXPECT_EQ(rule[k].buildable, canon[k].buildable);
  }
  const auto all = analysed_joints(m.skeleton, map);
  EXPECT_EQ(all.size(), 20u);
}

// A hand-made skeleton exercising the stem/hub, the trunk and the right-named tie-break when the
// right leg comes first, and a zero-length joint below the tolerance.
TEST(ReferenceJoints, RuleOnHandMadeRig) {
  auto joint = [](std::string name, int parent, Eigen::Vector3d off) {
    Joint j;
    j.name = std::move(name);
    j.parent = parent;
    j.offset = off;
    j.channels = {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
    return j;
  };
  std::vector<Joint> js;
  js.push_back(joint("Root", -1, {0, 0, 0}));                   // 0 stem
  js.push_back(joint("Pelvis", 0, {0, 100, 0}));                 // 1 hub
  js.push_back(joint("R_Thigh", 1, {-10, 0, 0}));                // 2
  js.push_back(joint("R_Knee", 2, {0, -45, 0}));                 // 3
  js.push_back(joint("R_Ankle", 3, {0, -45, 0}));                // 4
  js.push_back(joint("L_Thigh", 1, {10, 0, 0}));                 // 5
  js.push_back(joint("L_Knee", 5, {0, -45, 0}));                 // 6
  js.push_back(joint("L_Ankle", 6, {0, -45, 0}));                // 7
  js.push_back(joint("Waist", 1, {0, 1e-7, 0}));                 // 8 zero-length (1e-7 < 1e-5 * 190)
  js.push_back(joint("Belly", 8, {0, 20, 0}));                   // 9
  js.push_back(joint("Chest", 9, {0, 20, 0}));                   // 10
  js.push_back(joint("Neck", 10, {0, 20, 0}));                   // 11
  js.push_back(joint("Head", 11, {0, 10, 0}));                   // 12
  js[12].end_sites.push_back({0, 10, 0});
  for (int i : {4, 7}) js[i].end_sites.push_back({0, -5, 5});
  const Skeleton sk(js);
  const auto t = named(sk, reference_joints(sk));
  EXPECT_EQ(t.count("Pelvis"), 0u);  // only the stem above it
  EXPECT_EQ(t.count("Waist"), 0u);   // zero-length
  EXPECT_EQ(t.at("Belly"), (std::array<std::string, 3>{"Pelvis", "R_Thigh", "R_Knee"}));
  EXPECT_EQ(t.at("Chest"), (std::array<std::string, 3>{"Belly", "Pelvis", "R_Thigh"}));
  EXPECT_EQ(t.at("Neck"), (std::array<std::string, 3>{"Chest", "Belly", "Pelvis"}));
  EXPECT_EQ(t.at("L_Thigh"), (std::array<std::string, 3>{"Pelvis", "Belly", "Chest"}));
  EXPECT_EQ(t.at("R_Knee"), (std::array<std::string, 3>{"R_Thigh", "Pelvis", "Belly"}));
  EXPECT_EQ(t.at("L_Ankle"), (std::array<std::string, 3>{"L_Knee", "L_Thigh", "Pelvis"}));
  // The stem (Root) is never a reference of a joint below the hub.
  for (const auto& [j, r] : t)
    for (const auto& x : r) EXPECT_NE(x, "Root") << j;
}

TEST(ReferenceJoints, ProfileOverridesReplaceTheRule) {
  const auto path = shared("data/cmu-mb/02_01.bvh");
  REQUIRE_SHARED(path);
  const MotionFile m = read_bvh(path);
  RigProfile p = *find_builtin_profile("cmu-mb");
  p.reference_overrides.push_back({"Spine", {"Hips", "LeftUpLeg", "LeftLeg"}});
  const HumanoidMapping map = map_humanoid(m.skeleton, &p);
  const Table rule = named(m.skeleton, reference_joints(m.skeleton, &map));
  EXPECT_EQ(rule.at("Spine"), (std::array<std::string, 3>{"Hips", "LeftUpLeg", "LeftLeg"}));
  EXPECT_EQ(rule.at("Spine1"), (std::array<std::string, 3>{"Spine", "Hips", "RightUpLeg"}));
  const Table canon = named(m.skeleton, canonical_reference_joints(m.skeleton, map));
  EXPECT_EQ(canon.at("Spine"), (std::array<std::string, 3>{"Hips", "LeftUpLeg", "LeftLeg"}));
}
