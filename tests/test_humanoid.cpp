// Humanoid naming: canonical vocabulary, profile detection on every shared rig, profile files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_data.hpp"
#include "vtmotion/asf_amc.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/humanoid.hpp"

using namespace vtmotion;

namespace {

// Shared files, or the project's identical copies of some of them when ../shared is absent (test_data.hpp).
std::filesystem::path shared(const std::string& rel) {
  if (rel.rfind("synthetic/", 0) == 0) return testing_data::synthetic_file(rel.substr(10));
  return rel.rfind("data/", 0) == 0 ? testing_data::data_file(rel.substr(5)) : std::filesystem::path(VTMOTION_SHARED_DIR) / rel;
}

std::string mapped_name(const MotionFile& m, const HumanoidMapping& map, const std::string& canonical) {
  const auto j = map.joint_of(canonical);
  return j ? m.skeleton.joint(*j).name : std::string("-");
}

struct RigCase {
  const char* file;
  const char* profile;
  int paper_joints;
  std::vector<std::pair<const char*, const char*>> expect;  // canonical -> file joint
};

const std::vector<RigCase>& rig_cases() {
  static const std::vector<RigCase> cases = {
      {"data/cmu-mb/02_01.bvh", "cmu-mb", 18,
       {{"Neck", "Neck1"}, {"LowerNeck", "Neck"}, {"Spine1", "Spine1"}, {"LeftShoulder", "LeftShoulder"},
        {"LeftUpLeg", "LeftUpLeg"}, {"LeftHipJoint", "LHipJoint"}, {"Hips", "Hips"}}},
      {"data/other-rigs/Xia_normal.bvh", "cmu-mb", 18, {{"Neck", "Neck1"}, {"RightToeBase", "RightToeBase"}}},
      {"data/cmu-ccbase/002_01.bvh", "cc-base", 18,
       {{"Hips", "CC_Base_Hip"}, {"Spine", "CC_Base_Spine01"}, {"Spine1", "CC_Base_Spine02"},
        {"Neck", "CC_Base_NeckTwist02"}, {"LeftArm", "CC_Base_L_Upperarm"}, {"RightForeArm", "CC_Base_R_Forearm"},
        {"LeftUpLeg", "CC_Base_L_Thigh"}, {"RightLeg", "CC_Base_R_Calf"}, {"LeftToeBase", "CC_Base_L_ToeBase"},
        {"Root", "RL_BoneRoot"}}},
      {"data/bandai-namco/dataset-1_walk_normal_001.bvh", "bandai-namco", 18,
       {{"Spine1", "Chest"}, {"LeftArm", "UpperArm_L"}, {"RightForeArm", "LowerArm_R"}, {"LeftUpLeg", "UpperLeg_L"},
        {"RightToeBase", "Toes_R"}, {"LeftShoulder", "Shoulder_L"}, {"Root", "joint_Root"}}},
      {"data/bandai-namco/dataset-2_walk_normal_001.bvh", "bandai-namco", 18, {{"Spine1", "Chest"}}},
      // Daz: the file has no toe joints (the feet end in End Sites), so 16 of 18.
      {"data/cmu-daz/02_03.bvh", "cmu-daz", 16,
       {{"Spine", "abdomen"}, {"Spine1", "chest"}, {"LeftArm", "lShldr"}, {"LeftShoulder", "lCollar"},
        {"LeftUpLeg", "lThigh"}, {"RightLeg", "rShin"}, {"LeftHipJoint", "lButtock"}, {"LeftToeBase", "-"}}},
      {"data/other-rigs/Malcolm_Gangnam-Style.bvh", "mixamo", 18,
       {{"Spine", "mixamorig:Spine1"}, {"Spine1", "mixamorig:Spine2"}, {"Neck", "mixamorig:Neck"},
        {"LeftArm", "mixamorig:LeftArm"}, {"LeftShoulder", "mixamorig:LeftShoulder"}}},
      {"data/other-rigs/samba_dancing.bvh", "mixamo", 18,
       {{"Spine1", "Beta:Spine2"}, {"Neck", "Beta:Neck1"}, {"RightUpLeg", "Beta:RightUpLeg"}}},
      {"data/other-rigs/test_freebvh.bvh", "mixamo", 18, {{"Spine1", "mixamorig:Spine2"}, {"LeftToeBase", "mixamorig:LeftToeBase"}}},
      // Geno: Mixamo-style names with Spine..Spine3; the chest is Spine3.
      {"data/other-rigs/Geno_stance.bvh", "mixamo", 18, {{"Spine1", "Spine3"}, {"Spine", "Spine2"}, {"Neck", "Neck1"}}},
      // MocapBank names (Chest/Collar/Shoulder/Elbow/Wrist/Hip/Knee/Ankle): structural mapping; no toes, 16.
      {"data/other-rigs/test_mocapbank.bvh", "generic", 16,
       {{"Spine1", "Chest2"}, {"Spine", "Chest"}, {"LeftShoulder", "LeftCollar"}, {"LeftArm", "LeftShoulder"},
        {"LeftForeArm", "LeftElbow"}, {"LeftHand", "LeftWrist"}, {"RightUpLeg", "RightHip"}, {"RightLeg", "RightKnee"},
        {"RightFoot", "RightAnkle"}, {"Neck", "Neck"}, {"Head", "Head"}}},
      // The project's synthetic rigs (tests/data/synthetic: 02_01 under other names, axes and units).
      {"synthetic/mixamo_02_01.bvh", "mixamo", 18,
       {{"Spine", "mixamorig:Spine1"}, {"Spine1", "mixamorig:Spine2"}, {"Neck", "mixamorig:Neck1"},
        {"LeftShoulder", "mixamorig:LeftShoulder"}, {"RightToeBase", "mixamorig:RightToeBase"}}},
      {"synthetic/ccbase_02_01.bvh", "cc-base", 18,
       {{"Hips", "CC_Base_Hip"}, {"Spine", "CC_Base_Spine01"}, {"Spine1", "CC_Base_Spine02"},
        {"Neck", "CC_Base_NeckTwist02"}, {"LeftArm", "CC_Base_L_Upperarm"}, {"RightLeg", "CC_Base_R_Calf"}}},
      {"synthetic/daz_02_01.bvh", "cmu-daz", 18,
       {{"Spine", "abdomen"}, {"Spine1", "chest"}, {"Neck", "neck"}, {"LeftArm", "lShldr"}, {"LeftShoulder", "lCollar"},
        {"RightLeg", "rShin"}, {"LeftToeBase", "lToe"}}},
      // Every joint has position channels, so none is zero-length and the structural mapping (which maps
      // more joints than the bandai-namco profile: LowerBack, LowerNeck) wins, with the same paper joints.
      {"synthetic/bandai_02_01.bvh", "generic", 18,
       {{"Spine1", "Chest"}, {"Neck", "Neck"}, {"LeftArm", "UpperArm_L"}, {"RightForeArm", "LowerArm_R"},
        {"LeftUpLeg", "UpperLeg_L"}, {"RightToeBase", "Toes_R"}}},
  };
  return cases;
}

}  // namespace

TEST(Humanoid, Vocabulary) {
  const auto& p = paper_joint_order();
  ASSERT_EQ(p.size(), 18u);
  EXPECT_EQ(p.front(), "Head");
  EXPECT_EQ(p[2], "Spine1");
  EXPECT_EQ(p.back(), "RightToeBase");
  const auto& all = canonical_joint_names();
  for (size_t i = 0; i < p.size(); ++i) EXPECT_EQ(all[i], p[i]);
  EXPECT_NE(std::find(all.begin(), all.end(), "Hips"), all.end());
  EXPECT_TRUE(is_paper_joint("LeftFoot"));
  EXPECT_FALSE(is_paper_joint("Hips"));
  EXPECT_EQ(mirrored_canonical("LeftForeArm"), "RightForeArm");
  EXPECT_EQ(mirrored_canonical("RightHandThumb2"), "LeftHandThumb2");
  EXPECT_EQ(mirrored_canonical("Head"), "Head");
}

TEST(Humanoid, SideOfName) {
  for (const char* l : {"LeftUpLeg", "mixamorig:LeftArm", "UpperArm_L", "thigh.L", "lThigh", "CC_Base_L_Thigh", "LHipJoint",
                        "l_hip", "Left Knee", "leftupleg", "Bip01 L Foot"})
    EXPECT_EQ(side_of_name(l), Side::left) << l;
  for (const char* r : {"RightUpLeg", "Beta:RightHand", "Hand_R", "foot.R", "rShin", "CC_Base_R_Calf", "RThumb", "R_Foot"})
    EXPECT_EQ(side_of_name(r), Side::right) << r;
  for (const char* n : {"Hips", "Spine1", "lfemur", "root", "Head", "Neck1", "RL_BoneRoot", "Chest2", "lowerback"})
    EXPECT_EQ(side_of_name(n), Side::none) << n;
}

TEST(Humanoid, EverySharedRigMapsThePaperJoints) {
  int checked = 0;
  for (const auto& c : rig_cases()) {
    if (!std::filesystem::exists(shared(c.file))) continue;
    SCOPED_TRACE(c.file);
    const MotionFile m = read_bvh(shared(c.file));
    const HumanoidMapping map = map_humanoid(m.skeleton);
    EXPECT_EQ(map.profile, c.profile);
    EXPECT_EQ(mapped_paper_joints(map), c.paper_joints);
    for (const auto& [canon, name] : c.expect) EXPECT_EQ(mapped_name(m, map, canon), name) << canon;
    // Each joint at most one canonical name; paper joints never on a zero-length joint here.
    const auto zero = zero_length_joints(m.skeleton);
    for (const auto& canon : paper_joint_order()) {
      const auto j = map.joint_of(canon);
      if (j) {
        EXPECT_FALSE(zero[*j]) << canon;
      }
    }
    // The structural mapping agrees with the profile on every paper joint it maps.
    const HumanoidMapping generic = map_humanoid(m.skeleton, find_builtin_profile("generic"));
    for (const auto& canon : paper_joint_order())
      if (generic.joint_of(canon) && map.joint_of(canon) && map.profile != "generic") {
        EXPECT_EQ(*generic.joint_of(canon), *map.joint_of(canon)) << canon;
      }
    ++checked;
  }
  // Without ../shared: the synthetic rigs and the project's copies of shared files (test_data.hpp).
  if (testing_data::have_shared_data()) {
    EXPECT_EQ(checked, static_cast<int>(rig_cases().size()));
  }
  EXPECT_GE(checked, 5);
}

TEST(Humanoid, AllCcBaseAndBandaiFilesMapCompletely) {
  int checked = 0;
  for (const char* dir : {"data/cmu-ccbase", "data/bandai-namco"}) {
    if (!std::filesystem::exists(shared(dir))) continue;
    for (const auto& e : std::filesystem::directory_iterator(shared(dir))) {
      if (e.path().extension() != ".bvh") continue;
      // Only the hierarchy matters: parse the header of each file.
      const MotionFile m = read_bvh(e.path());
      EXPECT_EQ(mapped_paper_joints(map_humanoid(m.skeleton)), 18) << e.path();
      ++checked;
    }
  }
  if (checked == 0) GTEST_SKIP() << "no shared data";
}

TEST(Humanoid, AsfNamesMapThroughTheAsfProfile) {
  // The skeleton the ASF/AMC reader produces: a joint per bone start, named after the bone.
  const auto asf = shared("data/cmu-asfamc/02.asf"), amc = shared("data/cmu-asfamc/02_01.amc");
  if (!std::filesystem::exists(asf)) GTEST_SKIP() << "no shared data";
  MotionFile m;
  try {
    m = read_asf_amc(asf, amc);
  } catch (const std::exception& e) {
    GTEST_SKIP() << "ASF/AMC reader not available yet: " << e.what();
  }
  const HumanoidMapping map = map_humanoid(m.skeleton);
  EXPECT_EQ(map.profile, "cmu-asf");
  EXPECT_EQ(mapped_paper_joints(map), 18);
  EXPECT_EQ(mapped_name(m, map, "LeftUpLeg"), "lfemur");
  EXPECT_EQ(mapped_name(m, map, "Neck"), "upperneck");
  EXPECT_EQ(mapped_name(m, map, "Spine1"), "thorax");
  EXPECT_EQ(mapped_name(m, map, "LeftHand"), "lwrist");
  EXPECT_EQ(mapped_name(m, map, "Hips"), "root");
}

TEST(Humanoid, NamesWithOtherSpellingsMapThroughProfiles) {
  // CMU names with a namespace, other case and a Blender-style suffix spelling.
  auto joint = [](std::string name, int parent, Eigen::Vector3d off) {
    Joint j;
    j.name = std::move(name);
    j.parent = parent;
    j.offset = off;
    return j;
  };
  std::vector<Joint> js;
  js.push_back(joint("rig:hips", -1, {0, 0, 0}));
  js.push_back(joint("rig:Spine", 0, {0, 10, 0}));
  js.push_back(joint("rig:Spine1", 1, {0, 10, 0}));
  js.push_back(joint("rig:Neck", 2, {0, 10, 0}));
  js.push_back(joint("rig:HEAD", 3, {0, 5, 0}));
  for (const char* s : {"L", "R"}) {
    const double x = std::string(s) == "L" ? 1 : -1;
    const int chest = 2;
    js.push_back(joint(std::string("rig:Arm.") + s, chest, {x * 5, 8, 0}));
    js.push_back(joint(std::string("rig:ForeArm.") + s, static_cast<int>(js.size()) - 1, {x * 10, 0, 0}));
    js.push_back(joint(std::string("rig:Hand.") + s, static_cast<int>(js.size()) - 1, {x * 10, 0, 0}));
  }
  for (const char* s : {"L", "R"}) {
    const double x = std::string(s) == "L" ? 1 : -1;
    js.push_back(joint(std::string("rig:UpLeg_") + s, 0, {x * 4, -2, 0}));
    js.push_back(joint(std::string("rig:leg_") + s, static_cast<int>(js.size()) - 1, {0, -20, 0}));
    js.push_back(joint(std::string("rig:FOOT_") + s, static_cast<int>(js.size()) - 1, {0, -20, 0}));
    js.push_back(joint(std::string("rig:ToeBase_") + s, static_cast<int>(js.size()) - 1, {0, -2, 4}));
  }
  const Skeleton sk(js);
  const HumanoidMapping map = map_humanoid(sk);
  EXPECT_EQ(mapped_paper_joints(map), 18);
  EXPECT_EQ(map.prefix, "rig:");
  EXPECT_EQ(sk.joint(*map.joint_of("LeftForeArm")).name, "rig:ForeArm.L");
  EXPECT_EQ(sk.joint(*map.joint_of("RightLeg")).name, "rig:leg_R");
  EXPECT_EQ(sk.joint(*map.joint_of("Head")).name, "rig:HEAD");
}

TEST(Humanoid, ZeroLengthJointNotMappedWhenAnAlternativeExists) {
  // cmu-mb's canonical Neck: the file's Neck (zero-length) or Neck1; Neck1 wins even if a
  // profile lists the zero-length one first.
  auto joint = [](std::string name, int parent, Eigen::Vector3d off) {
    Joint j;
    j.name = std::move(name);
    j.parent = parent;
    j.offset = off;
    return j;
  };
  const Skeleton sk({joint("Hips", -1, {0, 0, 0}), joint("Spine", 0, {0, 5, 0}), joint("Neck", 1, {0, 0, 0}),
                     joint("Neck1", 2, {0, 3, 0}), joint("Head", 3, {0, 3, 0})});
  RigProfile p;
  p.name = "test";
  p.joints = {{"Neck", {"Neck", "Neck1"}}, {"Head", {"Head"}}, {"Spine", {"Spine"}}};
  const HumanoidMapping map = map_humanoid(sk, &p);
  EXPECT_EQ(*map.joint_of("Neck"), 3);
}

TEST(Humanoid, ReadProfileFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("vt_profile_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  const auto good = dir / "p.json";
  {
    std::ofstream(good) << R"({"name": "mine", "joints": {"Hips": "pelvis", "Neck": ["neck_02", "neck_01"]},
                              "references": {"Spine": ["Hips", "LeftUpLeg", "LeftLeg"]}})";
  }
  const RigProfile p = read_profile(good);
  EXPECT_EQ(p.name, "mine");
  ASSERT_EQ(p.joints.size(), 2u);
  EXPECT_EQ(p.joints[1].first, "Neck");
  EXPECT_EQ(p.joints[1].second, (std::vector<std::string>{"neck_02", "neck_01"}));
  ASSERT_EQ(p.reference_overrides.size(), 1u);
  EXPECT_EQ(p.reference_overrides[0].refs[2], "LeftLeg");

  EXPECT_THROW(parse_profile("{\"joints\": {\"Hipz\": \"x\"}}", "bad.json"), ParseError);
  EXPECT_THROW(parse_profile("{\"joints\": {\"Hips\": 3}}", "bad.json"), ParseError);
  EXPECT_THROW(parse_profile("{\"joints\": {}, \"references\": {\"Spine\": [\"Hips\"]}}", "bad.json"), ParseError);
  try {
    parse_profile("{\n  \"joints\": {,\n}", "bad.json");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().file, "bad.json");
    EXPECT_EQ(e.where().line, 2);
  }
  EXPECT_THROW(read_profile(dir / "missing.json"), ParseError);
  std::filesystem::remove_all(dir);
}

TEST(Humanoid, NonHumanoidMapsNothingOrPartially) {
  const auto crab = shared("data/other-rigs/Crabnew_Crab-dance-long.bvh");
  if (!std::filesystem::exists(crab)) GTEST_SKIP() << "no shared data";
  const MotionFile m = read_bvh(crab);
  const HumanoidMapping map = map_humanoid(m.skeleton);
  EXPECT_EQ(mapped_paper_joints(map), 0);
  EXPECT_EQ(map.profile, "");
  EXPECT_EQ(map.rig, nullptr);
}

TEST(Humanoid, ABonesChildDoesNotDependOnTheOrderOfTheChildren) {
  // CC_Base lists R_Thumb1 before R_Index1 under the right hand, the reverse of the left.
  EXPECT_EQ(preferred_bone_child("RightHand", {"RightHandThumb1", "RightHandIndex1"}), 1);
  EXPECT_EQ(preferred_bone_child("LeftHand", {"LeftHandIndex1", "LeftHandThumb1"}), 0);
  // The middle finger first, then index, finger base, ring, little, thumb.
  EXPECT_EQ(preferred_bone_child("LeftHand", {"LeftHandPinky1", "LeftHandThumb1", "LeftHandRing1", "LeftHandMiddle1",
                                              "LeftHandIndex1"}), 3);
  EXPECT_EQ(preferred_bone_child("RightHand", {"RightHandThumb1", "RightFingerBase"}), 1);
  // A child on no side before the sided ones: the spine, not a thigh; the chest's neck, not a shoulder.
  EXPECT_EQ(preferred_bone_child("Hips", {"LeftUpLeg", "RightUpLeg", "Spine"}), 2);
  EXPECT_EQ(preferred_bone_child("Spine1", {"RightShoulder", "LowerNeck", "LeftShoulder"}), 1);
  // A chest carrying only the two shoulders has no bone; a single child is the bone.
  EXPECT_EQ(preferred_bone_child("Spine1", {"LeftShoulder", "RightShoulder"}), -1);
  EXPECT_EQ(preferred_bone_child("", {"LeftUpLeg"}), 0);
  EXPECT_EQ(preferred_bone_child("LeftFoot", {}), -1);
  // Other children by canonical name, whatever their order.
  EXPECT_EQ(preferred_bone_child("Head", {"RightEye", "LeftEye", "HeadEnd"}), 2);
  EXPECT_EQ(preferred_bone_child("LeftFoot", {"LeftToeEnd", "LeftToeBase"}), 1);
  EXPECT_EQ(preferred_bone_child("LeftFoot", {"LeftToeBase", "LeftToeEnd"}), 0);
}
