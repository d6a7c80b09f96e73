// Reference joints: the rule gives exactly the paper's Table I on the CMU MotionBuilder skeleton.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <cstdio>
#include <algorithm>

#include "test_data.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/vector_torsion.hpp"

using namespace vtmotion;

namespace {

// Shared files, or the project's identical copies of some of them when ../shared is absent (test_data.hpp).
std::filesystem::path shared(const std::string& rel) {
  return rel.rfind("data/", 0) == 0 ? testing_data::data_file(rel.substr(5)) : std::filesystem::path(VTMOTION_SHARED_DIR) / rel;
}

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
  // 05_03 (subject 05) is also in examples/, so this runs without ../shared.
  for (const char* f : {"data/cmu-mb/05_01.bvh", "data/cmu-mb/49_02.bvh", "data/other-rigs/Xia_normal.bvh", "data/cmu-mb/05_03.bvh"}) {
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
  const auto canon = canonical_reference_joints(m.skeleton, map, ReferenceTable::paper);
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
  const auto all = analysed_joints(m.skeleton, map, ReferenceTable::paper);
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
  js.push_back(joint("Waist", 1, {0, 1e-7, 0}));                 // 8 zero-length (1e-7 < 1e-4 * 190)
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
  const Table canon = named(m.skeleton, canonical_reference_joints(m.skeleton, map, ReferenceTable::paper));
  EXPECT_EQ(canon.at("Spine"), (std::array<std::string, 3>{"Hips", "LeftUpLeg", "LeftLeg"}));
}

// Any tree: the rule never crashes, references are distinct, never the joint itself, never
// zero-length, and "buildable" means exactly "all three are ancestors".
TEST(ReferenceJoints, RandomTreesAreWellFormed) {
  std::mt19937 rng(5);
  int analysed = 0, verify_only = 0;
  for (int t = 0; t < 300; ++t) {
    const int n = 1 + static_cast<int>(rng() % 40);
    std::vector<Joint> js(n);
    for (int i = 0; i < n; ++i) {
      static const char* const kSuffix[3] = {"_L", "_R", ""};
      char name[32];
      std::snprintf(name, sizeof name, "j%d%s", i, kSuffix[rng() % 3]);
      js[i].name = name;
      js[i].parent = i == 0 ? -1 : static_cast<int>(rng() % i);
      js[i].offset = rng() % 4 == 0 ? Eigen::Vector3d::Zero()
                                    : Eigen::Vector3d(double(rng() % 7) - 3, double(rng() % 7) - 3, double(rng() % 7) - 3);
    }
    // Depth-first order is required: sort by building the DFS order.
    std::vector<std::vector<int>> kids(n);
    for (int i = 1; i < n; ++i) kids[js[i].parent].push_back(i);
    std::vector<int> order, stack{0};
    while (!stack.empty()) {
      const int j = stack.back();
      stack.pop_back();
      order.push_back(j);
      for (auto it = kids[j].rbegin(); it != kids[j].rend(); ++it) stack.push_back(*it);
    }
    std::vector<int> pos(n);
    for (int k = 0; k < n; ++k) pos[order[k]] = k;
    std::vector<Joint> dfs(n);
    for (int k = 0; k < n; ++k) {
      dfs[k] = js[order[k]];
      dfs[k].parent = js[order[k]].parent < 0 ? -1 : pos[js[order[k]].parent];
    }
    const Skeleton sk(dfs);
    const auto zero = zero_length_joints(sk);
    const HumanoidMapping map = map_humanoid(sk);
    for (const auto& r : analysed_joints(sk, map, ReferenceTable::paper)) {
      ASSERT_GE(r.joint, 1);
      ASSERT_FALSE(zero[r.joint]);
      bool all_anc = true;
      for (int k = 0; k < 3; ++k) {
        ASSERT_NE(r.refs[k], r.joint);
        ASSERT_GE(r.refs[k], 0);
        ASSERT_FALSE(zero[r.refs[k]]);
        bool anc = false;
        for (int p = sk.parent(r.joint); p >= 0; p = sk.parent(p)) anc = anc || p == r.refs[k];
        all_anc = all_anc && anc;
      }
      ASSERT_NE(r.refs[0], r.refs[1]);
      ASSERT_NE(r.refs[1], r.refs[2]);
      ASSERT_NE(r.refs[0], r.refs[2]);
      ASSERT_EQ(r.buildable, all_anc);
      ++analysed;
      verify_only += r.buildable ? 0 : 1;
    }
  }
  EXPECT_GT(analysed, 1000);
  EXPECT_GT(verify_only, 100);
}

#ifdef VTMOTION_CLI
namespace {
std::string run_cli(const std::string& args, int* rc) {
  const std::string cmd = std::string(VTMOTION_CLI) + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t got;
  while ((got = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, got);
  *rc = pclose(p);
  return out;
}
}  // namespace

TEST(ReferenceJoints, CliRefsAndAngles) {
  const auto path = shared("data/cmu-mb/02_01.bvh");
  REQUIRE_SHARED(path);
  int rc = 0;
  const auto j = nlohmann::json::parse(run_cli("refs --json " + path.string(), &rc));
  ASSERT_EQ(rc, 0);
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 20u);
  EXPECT_EQ(j[0]["joint"], "Head");
  EXPECT_EQ(j[1]["joint"], "Neck1");
  EXPECT_EQ(j[1]["canonical"], "Neck");
  EXPECT_EQ(j[3]["joint"], "Spine");
  EXPECT_EQ(j[3]["refs"], nlohmann::json({"Hips", "RightUpLeg", "RightLeg"}));
  EXPECT_EQ(j[3]["buildable"], false);
  EXPECT_EQ(j[0]["buildable"], true);
  EXPECT_EQ(j[19]["joint"], "RightHandIndex1");
  // ASF/AMC input through load_motion: joints named after the bones.
  const auto asf = shared("data/cmu-asfamc/02.asf"), amc = shared("data/cmu-asfamc/02_01.amc");
  if (std::filesystem::exists(asf)) {
    const auto ja = nlohmann::json::parse(run_cli("refs --json --table canonical " + asf.string() + " " + amc.string(), &rc));
    ASSERT_EQ(rc, 0);
    ASSERT_EQ(ja.size(), 18u);
    EXPECT_EQ(ja[10]["joint"], "lfemur");
    EXPECT_EQ(ja[10]["refs"], nlohmann::json({"root", "upperback", "rfemur"}));  // the conditioned table's LeftUpLeg
    const std::string a = run_cli("angles " + asf.string() + " " + amc.string() + " --frames 0:1 --canonical", &rc);
    ASSERT_EQ(rc, 0);
    EXPECT_NE(a.find("\n0,LeftUpLeg,"), std::string::npos);
  }
  const std::string csv = run_cli("angles " + path.string() + " --frames 10:12", &rc);
  ASSERT_EQ(rc, 0);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "frame,joint,zeta,omega");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 20);
  EXPECT_NE(csv.find("\n10,Spine,"), std::string::npos);
  EXPECT_NE(csv.find("\n11,RightToeBase,"), std::string::npos);
  // A profile file: the mapping of cmu-mb's paper joints plus an override.
  const auto prof = std::filesystem::temp_directory_path() / "vt_cli_profile_test.json";
  {
    std::ofstream(prof) << R"({"name": "mine", "joints": {"Hips": "Hips", "Spine": "Spine", "Spine1": "Spine1",
                           "LeftUpLeg": "LeftUpLeg", "LeftLeg": "LeftLeg"},
                           "references": {"Spine": ["Hips", "LeftUpLeg", "LeftLeg"]}})";
  }
  const auto jp = nlohmann::json::parse(run_cli("refs --json --table paper --profile " + prof.string() + " " + path.string(), &rc));
  std::filesystem::remove(prof);
  ASSERT_EQ(rc, 0);
  ASSERT_EQ(jp.size(), 3u);  // Spine (overridden), LeftUpLeg, LeftLeg have all references mapped
  EXPECT_EQ(jp[0]["joint"], "Spine");
  EXPECT_EQ(jp[0]["refs"], nlohmann::json({"Hips", "LeftUpLeg", "LeftLeg"}));
  run_cli("angles /nonexistent.bvh", &rc);
  EXPECT_NE(rc, 0);
  run_cli("refs " + path.string() + " --profile nosuchprofile", &rc);
  EXPECT_NE(rc, 0);
}
#endif

// CC_Base: exporter noise (1e-5..2e-4 cm offsets) counts as zero-length; real bones do not.
TEST(ReferenceJoints, CcBaseNearZeroOffsetsAreZeroLength) {
  const auto path = shared("data/cmu-ccbase/002_01.bvh");
  REQUIRE_SHARED(path);
  const MotionFile m = read_bvh(path);
  const auto zero = zero_length_joints(m.skeleton);
  std::vector<std::string> z;
  for (int i = 0; i < m.skeleton.joint_count(); ++i)
    if (zero[i]) z.push_back(m.skeleton.joint(i).name);
  EXPECT_EQ(z.size(), 14u);
  for (const char* name : {"CC_Base_Pelvis", "CC_Base_L_ThighTwist01", "CC_Base_R_CalfTwist01", "CC_Base_L_ForearmTwist01",
                           "CC_Base_FacialBone", "CC_Base_R_ElbowShareBone"})
    EXPECT_NE(std::find(z.begin(), z.end(), name), z.end()) << name;
  for (const char* name : {"CC_Base_Teeth01", "CC_Base_L_Thigh", "CC_Base_Waist", "CC_Base_R_Pinky3"})
    EXPECT_EQ(std::find(z.begin(), z.end(), name), z.end()) << name;
  // The thighs' r1 is the hip itself, not the zero-length pelvis 7e-5 cm away.
  const auto refs = reference_joints(m.skeleton);
  const Table t = named(m.skeleton, refs);
  EXPECT_EQ(t.at("CC_Base_L_Thigh"), (std::array<std::string, 3>{"CC_Base_Hip", "CC_Base_Waist", "CC_Base_Spine01"}));
  EXPECT_EQ(t.at("CC_Base_Waist"), (std::array<std::string, 3>{"CC_Base_Hip", "CC_Base_R_Thigh", "CC_Base_R_Calf"}));
}
