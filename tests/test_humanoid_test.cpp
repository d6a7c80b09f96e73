// The humanoid test (humanoid_test.hpp): synthetic rigs built here (a standing humanoid, the same names
// on a quadruped, a Bandai-style rest pose along X, a Z-up rig, wrong proportions), every humanoid file
// of the shared data, the Truebones crab and elephant, and the commands that refuse a non-humanoid.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "vtmotion/asf_amc.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/humanoid_test.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/validate.hpp"

namespace vtmotion {
namespace {

namespace fs = std::filesystem;

// ---- synthetic rigs, written as BVH text ----

struct RigJoint {
  std::string name;
  int parent;
  Eigen::Vector3d offset;
};

// CMU-style names, cm, standing T-pose: legs 82, pelvis (midpoint of the UpLegs) to head 60, arms 53.
std::vector<RigJoint> standing_humanoid() {
  std::vector<RigJoint> j = {{"Hips", -1, {0, 90, 0}},
                             {"LeftUpLeg", 0, {9, -5, 0}},
                             {"LeftLeg", 1, {0, -42, 0}},
                             {"LeftFoot", 2, {0, -40, 0}},
                             {"LeftToeBase", 3, {0, -5, 12}},
                             {"RightUpLeg", 0, {-9, -5, 0}},
                             {"RightLeg", 5, {0, -42, 0}},
                             {"RightFoot", 6, {0, -40, 0}},
                             {"RightToeBase", 7, {0, -5, 12}},
                             {"Spine", 0, {0, 10, 0}},
                             {"Spine1", 9, {0, 20, 0}},
                             {"Neck", 10, {0, 15, 0}},
                             {"Head", 11, {0, 10, 0}},
                             {"LeftShoulder", 10, {3, 12, 0}},
                             {"LeftArm", 13, {14, 0, 0}},
                             {"LeftForeArm", 14, {28, 0, 0}},
                             {"LeftHand", 15, {25, 0, 0}},
                             {"RightShoulder", 10, {-3, 12, 0}},
                             {"RightArm", 17, {-14, 0, 0}},
                             {"RightForeArm", 18, {-28, 0, 0}},
                             {"RightHand", 19, {-25, 0, 0}}};
  return j;
}

int index_of(const std::vector<RigJoint>& rig, const std::string& name) {
  for (size_t i = 0; i < rig.size(); ++i)
    if (rig[i].name == name) return static_cast<int>(i);
  ADD_FAILURE() << "no joint " << name;
  return 0;
}
void set_offset(std::vector<RigJoint>& rig, const std::string& name, Eigen::Vector3d offset) {
  rig[index_of(rig, name)].offset = offset;
}

// The same names on a four-legged body: the trunk runs forward (+Z), the arms hang down like the legs.
std::vector<RigJoint> quadruped() {
  std::vector<RigJoint> r = standing_humanoid();
  set_offset(r, "Spine", {0, 2, 25});
  set_offset(r, "Spine1", {0, 2, 30});
  set_offset(r, "Neck", {0, 10, 20});
  set_offset(r, "Head", {0, 10, 15});
  set_offset(r, "LeftShoulder", {8, -3, 5});
  set_offset(r, "LeftArm", {5, -5, 0});
  set_offset(r, "LeftForeArm", {0, -38, 0});
  set_offset(r, "LeftHand", {0, -36, 0});
  set_offset(r, "RightShoulder", {-8, -3, 5});
  set_offset(r, "RightArm", {-5, -5, 0});
  set_offset(r, "RightForeArm", {0, -38, 0});
  set_offset(r, "RightHand", {0, -36, 0});
  return r;
}

// BVH text: root 6 channels, others 3 (or 6 with `positions`); `frames` rows of channel values, or one
// zero row when empty. With `positions`, every joint's position channels carry `posed` offsets.
std::string bvh_text(const std::vector<RigJoint>& rig, bool positions = false,
                     const std::vector<RigJoint>* posed = nullptr, int frame_count = 1) {
  std::ostringstream s;
  s.precision(17);
  s << "HIERARCHY\n";
  std::vector<std::vector<int>> children(rig.size());
  for (size_t i = 1; i < rig.size(); ++i) children[rig[i].parent].push_back(static_cast<int>(i));
  std::function<void(int, int)> write = [&](int j, int depth) {
    const std::string ind(depth, '\t');
    s << ind << (j == 0 ? "ROOT " : "JOINT ") << rig[j].name << "\n" << ind << "{\n";
    s << ind << "\tOFFSET " << rig[j].offset.x() << " " << rig[j].offset.y() << " " << rig[j].offset.z() << "\n";
    if (j == 0 || positions)
      s << ind << "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
    else
      s << ind << "\tCHANNELS 3 Zrotation Xrotation Yrotation\n";
    for (int c : children[j]) write(c, depth + 1);
    if (children[j].empty()) s << ind << "\tEnd Site\n" << ind << "\t{\n" << ind << "\t\tOFFSET 0 5 0\n" << ind << "\t}\n";
    s << ind << "}\n";
  };
  write(0, 0);
  s << "MOTION\nFrames: " << frame_count << "\nFrame Time: 0.0333333\n";
  for (int f = 0; f < frame_count; ++f) {
    for (size_t j = 0; j < rig.size(); ++j) {
      if (j == 0 || positions) {
        const Eigen::Vector3d p = posed ? (*posed)[j].offset : rig[j].offset;
        s << p.x() << " " << p.y() << " " << p.z() << " ";
      }
      s << "0 0 0" << (j + 1 == rig.size() ? "\n" : " ");
    }
  }
  return s.str();
}

MotionFile parse(const std::string& text, const std::string& name = "synthetic.bvh") { return parse_bvh(text, name); }

HumanoidTest run_test(const MotionFile& m) {
  return test_humanoid(m.skeleton, map_humanoid(m.skeleton), &m.motion);
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// ---- the test on synthetic rigs ----

TEST(HumanoidTest, StandingHumanoidPassesAtRest) {
  const MotionFile m = parse(bvh_text(standing_humanoid()));
  const HumanoidTest t = run_test(m);
  EXPECT_TRUE(t.humanoid) << t.reason;
  EXPECT_EQ(t.source, "rest pose");
  EXPECT_EQ(t.reason, "");
}

TEST(HumanoidTest, QuadrupedWithHumanNamesIsRefusedForItsLegs) {
  // Every paper joint maps by name (cmu-mb), yet the legs are nearly perpendicular to the trunk: pelvis
  // (0, 85, 0), head (0, 114, 90); the leg (0, -82, 0) is acos(29 / 94.56) = 72.1 degrees from down.
  const MotionFile m = parse(bvh_text(quadruped()));
  const HumanoidMapping map = map_humanoid(m.skeleton);
  EXPECT_EQ(map.profile, "cmu-mb");
  EXPECT_EQ(mapped_paper_joints(map), 18);
  const HumanoidTest t = test_humanoid(m.skeleton, map, &m.motion);
  EXPECT_FALSE(t.humanoid);
  EXPECT_EQ(t.reason,
            "at rest and in frame 0: the left leg (LeftUpLeg -> LeftFoot) points 72 degrees away from down (the "
            "direction from the head, Head, to the pelvis; at most 50)");
}

TEST(HumanoidTest, RestPoseAlongXIsJudgedOnFrameZero) {
  // Bandai Namco style: every OFFSET along X (no posture at rest), position channels carry the standing
  // offsets in the frames: the rest pose fails, frame 0 passes.
  std::vector<RigJoint> along_x = standing_humanoid();
  for (size_t j = 1; j < along_x.size(); ++j) along_x[j].offset = {along_x[j].offset.norm(), 0, 0};
  const std::vector<RigJoint> standing = standing_humanoid();
  const MotionFile m = parse(bvh_text(along_x, true, &standing, 3));
  const HumanoidMapping map = map_humanoid(m.skeleton);
  EXPECT_NE(humanoid_posture_failure(m.skeleton, map, m.skeleton.rest_positions()), "");
  const HumanoidTest t = test_humanoid(m.skeleton, map, &m.motion);
  EXPECT_TRUE(t.humanoid) << t.reason;
  EXPECT_EQ(t.source, "frame 0");
  // Without the motion only the rest pose is judged.
  EXPECT_FALSE(test_humanoid(m.skeleton, map, nullptr).humanoid);
}

TEST(HumanoidTest, NoWorldUpAxisIsAssumed) {
  // The standing rig with Z up and X towards the viewer (offsets rotated 90 degrees about X, then about Z).
  std::vector<RigJoint> r = standing_humanoid();
  const Eigen::Matrix3d rot =
      (Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  for (auto& j : r) j.offset = rot * j.offset;
  const HumanoidTest t = run_test(parse(bvh_text(r)));
  EXPECT_TRUE(t.humanoid) << t.reason;
  EXPECT_EQ(t.source, "rest pose");
}

TEST(HumanoidTest, EachCriterionNamesWhatFailed) {
  struct Case {
    const char* what;
    std::function<void(std::vector<RigJoint>&)> change;
    std::string reason;
  };
  const std::vector<Case> cases = {
      {"arms swapped",
       [](std::vector<RigJoint>& r) {
         set_offset(r, "LeftShoulder", {-3, 12, 0});
         set_offset(r, "LeftArm", {-14, 0, 0});
         set_offset(r, "RightShoulder", {3, 12, 0});
         set_offset(r, "RightArm", {14, 0, 0});
       },
       "the left arm (LeftArm) is not on the left of the trunk (the side of LeftUpLeg)"},
      {"arms below the pelvis",
       [](std::vector<RigJoint>& r) {
         set_offset(r, "LeftShoulder", {3, -40, 0});
         set_offset(r, "RightShoulder", {-3, -40, 0});
       },
       "the left arm (LeftArm) is below the pelvis"},
      // Arms 2 x 53 = 106 against legs 82: 1.29 times.
      {"long arms",
       [](std::vector<RigJoint>& r) {
         for (const char* n : {"LeftForeArm", "LeftHand"}) set_offset(r, n, 2 * r[index_of(r, n)].offset);
         for (const char* n : {"RightForeArm", "RightHand"}) set_offset(r, n, 2 * r[index_of(r, n)].offset);
       },
       "the left arm (from LeftArm) is 1.29 times as long as the left leg (at most 1.00)"},
      // Pelvis to head 5 + 10 + 20 + 15 + 10 = 60; legs 12 + 10 = 22: 0.37 (the standing rig's 82: 1.37).
      {"short legs",
       [](std::vector<RigJoint>& r) {
         for (const char* s : {"Left", "Right"}) {
           set_offset(r, std::string(s) + "Leg", {0, -12, 0});
           set_offset(r, std::string(s) + "Foot", {0, -10, 0});
         }
       },
       "the left leg (LeftUpLeg -> LeftFoot) is 0.37 times the pelvis-to-head length (from 0.5 to 3.0)"},
      // Right leg 42 + 80 = 122 against 82: 1.49 times.
      {"legs of different lengths",
       [](std::vector<RigJoint>& r) { set_offset(r, "RightFoot", {0, -80, 0}); },
       "the legs differ in length: LeftUpLeg -> LeftFoot is 82, RightUpLeg -> RightFoot 122 (at most 1.25 times)"},
      {"hip joints on top of each other",
       [](std::vector<RigJoint>& r) {
         set_offset(r, "LeftUpLeg", {0, -5, 0});
         set_offset(r, "RightUpLeg", {0, -5, 0.5});
       },
       "the hip joints LeftUpLeg and RightUpLeg are 0.8% of the pelvis-to-head length apart across the trunk (at "
       "least 5%)"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    std::vector<RigJoint> r = standing_humanoid();
    c.change(r);
    const MotionFile m = parse(bvh_text(r));
    const HumanoidMapping map = map_humanoid(m.skeleton);
    EXPECT_EQ(humanoid_posture_failure(m.skeleton, map, m.skeleton.rest_positions()), c.reason);
    EXPECT_FALSE(test_humanoid(m.skeleton, map, &m.motion).humanoid);
  }
}

TEST(HumanoidTest, MissingLimbsAreNamed) {
  std::vector<RigJoint> r = standing_humanoid();
  r.resize(9);  // Hips and the legs only
  const MotionFile m = parse(bvh_text(r));
  const HumanoidTest t = run_test(m);
  EXPECT_FALSE(t.humanoid);
  EXPECT_EQ(t.reason,
            "the rig has no LeftArm, RightArm, LeftForeArm, RightForeArm, Head (the mapping found 8 of the 18 paper "
            "joints, profile cmu-mb)");
}

TEST(HumanoidTest, RequireAndMapTested) {
  const MotionFile q = parse(bvh_text(quadruped()), "dog.bvh");
  try {
    map_tested_humanoid(q, nullptr);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "dog.bvh: not a humanoid (at rest and in frame 0: the left leg")) << e.what();
    EXPECT_TRUE(contains(e.what(), "give a rig profile (--profile generic, or a profile file) to map it anyway")) << e.what();
  }
  // An explicit profile skips the test.
  EXPECT_EQ(mapped_paper_joints(map_tested_humanoid(q, find_builtin_profile("cmu-mb"))), 18);
  std::string refusal;
  const HumanoidMapping none = map_humanoid_if_tested(q, nullptr, refusal);
  EXPECT_TRUE(contains(refusal, "dog.bvh: not a humanoid")) << refusal;
  EXPECT_EQ(mapped_paper_joints(none), 0);
  EXPECT_EQ(none.profile, "");
  EXPECT_EQ(none.canonical_of_joint.size(), q.skeleton.joint_count() * 1u);
  const MotionFile h = parse(bvh_text(standing_humanoid()));
  EXPECT_EQ(mapped_paper_joints(map_humanoid_if_tested(h, nullptr, refusal)), 18);
  EXPECT_EQ(refusal, "");
}

// ---- learning and checking refuse a non-humanoid ----

TEST(HumanoidTest, LearnSkipsAndCheckRefusesANonHumanoid) {
  const fs::path dir = fs::temp_directory_path() / ("vtmotion-humanoid-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "human.bvh") << bvh_text(standing_humanoid());
  std::ofstream(dir / "dog.bvh") << bvh_text(quadruped());
  LearnOptions lo;
  lo.threads = 1;
  const LearnResult r = learn_regions(collect_motion_inputs({dir.string()}), lo);
  EXPECT_EQ(r.files_ok, 1u);
  ASSERT_EQ(r.failures.size(), 1u);
  EXPECT_EQ(r.failures[0].input, (dir / "dog.bvh").string());
  EXPECT_TRUE(contains(r.failures[0].error, (dir / "dog.bvh").string() + ": not a humanoid")) << r.failures[0].error;
  const MotionFile dog = read_bvh(dir / "dog.bvh");
  try {
    check_motion(dog, r.model);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "not a humanoid")) << e.what();
  }
  CheckOptions with_profile;
  with_profile.profile = find_builtin_profile("cmu-mb");
  EXPECT_EQ(check_motion(dog, r.model, with_profile).joints.size(), r.model.joints.size());
  fs::remove_all(dir);
}

TEST(HumanoidTest, ValidateRandomPosturesOnARigWhoseRestIsNoPosture) {
  // The random postures reuse a tested skeleton; on a rig judged on frame 0 (rest pose along X) random
  // frames are no posture, so they must not be put through the test again.
  std::vector<RigJoint> along_x = standing_humanoid();
  for (size_t j = 1; j < along_x.size(); ++j) along_x[j].offset = {along_x[j].offset.norm(), 0, 0};
  const std::vector<RigJoint> standing = standing_humanoid();
  const fs::path dir = fs::temp_directory_path() / ("vtmotion-humanoid-validate-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "01_01.bvh") << bvh_text(along_x, true, &standing, 4);
  std::ofstream(dir / "02_01.bvh") << bvh_text(along_x, true, &standing, 4);
  const std::vector<MotionInput> all = collect_motion_inputs({dir.string()});
  ValidationOptions o;
  o.random_postures = 50;
  o.threads = 1;
  const ValidationReport rep = validate_regions(select_subjects(all, {"01"}), select_subjects(all, {"02"}), o);
  EXPECT_EQ(rep.train_files, 1u);
  EXPECT_EQ(rep.test_files, 1u);
  EXPECT_EQ(rep.random_postures, 50);
  EXPECT_GT(rep.random_joint_frames, 0u);
  fs::remove_all(dir);
}

// ---- the shared data: every humanoid passes, the crab and the elephant do not ----

fs::path shared_data() { return fs::path(VTMOTION_SHARED_DIR) / "data"; }

TEST(HumanoidTest, EveryHumanoidOfTheSharedDataPasses) {
  if (!fs::exists(shared_data())) GTEST_SKIP() << "shared data not found: " << shared_data();
  int files = 0, at_rest = 0;
  for (const auto& e : fs::recursive_directory_iterator(shared_data())) {
    const std::string ext = e.path().extension().string();
    if (ext != ".bvh" && ext != ".amc") continue;
    const std::string name = e.path().filename().string();
    if (name == "Elephant_idle1.bvh" || name == "Crabnew_Crab-dance-long.bvh") continue;
    SCOPED_TRACE(e.path().string());
    const MotionFile m = load_motion_input(collect_motion_inputs({e.path().string()}).at(0));
    const HumanoidTest t = run_test(m);
    EXPECT_TRUE(t.humanoid) << t.reason;
    ++files;
    at_rest += t.source == "rest pose" ? 1 : 0;
  }
  // 78 cmu-mb + 12 AMC + 18 CC_Base + 1 Daz + 19 Bandai Namco + 6 other rigs.
  EXPECT_EQ(files, 134);
  // CC_Base (18) and Bandai Namco (19) rest poses are no posture: they pass on frame 0.
  EXPECT_EQ(at_rest, 134 - 37);
}

TEST(HumanoidTest, CrabAndElephantAreRefused) {
  const fs::path crab = shared_data() / "other-rigs/Crabnew_Crab-dance-long.bvh";
  const fs::path elephant = shared_data() / "other-rigs/Elephant_idle1.bvh";
  if (!fs::exists(crab) || !fs::exists(elephant)) GTEST_SKIP() << "shared data not found: " << crab.parent_path();
  const HumanoidTest c = run_test(read_bvh(crab));
  EXPECT_FALSE(c.humanoid);
  EXPECT_EQ(c.reason,
            "the rig has no LeftUpLeg, RightUpLeg, LeftLeg, RightLeg, LeftFoot, RightFoot, LeftArm, RightArm, "
            "LeftForeArm, RightForeArm, Head (the mapping found 0 of the 18 paper joints)");
  const MotionFile e = read_bvh(elephant);
  const HumanoidMapping map = map_humanoid(e.skeleton);
  EXPECT_EQ(map.profile, "generic");
  EXPECT_EQ(mapped_paper_joints(map), 17);
  const HumanoidTest t = test_humanoid(e.skeleton, map, &e.motion);
  EXPECT_FALSE(t.humanoid);
  EXPECT_TRUE(contains(t.reason, "at rest and in frame 0: the left leg (Bip01_L_Thigh -> Bip01_L_Foot) points 72 degrees away from down"))
      << t.reason;
  EXPECT_TRUE(contains(t.reason, "nor in 8 other frames")) << t.reason;
}

// ---- the commands ----

struct CliRun {
  int status = -1;
  std::string out, err;
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

class HumanoidCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vtmotion-humanoid-cli-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "in");
    human_ = dir_ / "in" / "human.bvh";
    dog_ = dir_ / "in" / "dog.bvh";
    std::ofstream(human_) << bvh_text(standing_humanoid(), false, nullptr, 3);
    std::ofstream(dog_) << bvh_text(quadruped(), false, nullptr, 3);
  }
  void TearDown() override { fs::remove_all(dir_); }
  CliRun run(const std::string& args) const {
    const fs::path err = dir_ / "stderr.txt";
    const std::string cmd = quote(VTMOTION_CLI) + " " + args + " 2>" + quote(err.string());
    CliRun r;
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[65536];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    const int st = ::pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.err = read_text_file(err);
    return r;
  }
  fs::path dir_, human_, dog_;
};

TEST_F(HumanoidCli, CheckRefusesUnlessAProfileIsGiven) {
  const CliRun r = run("check " + quote(dog_.string()));
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.err, "error: " + dog_.string() + ": not a humanoid (at rest and in frame 0: the left leg (LeftUpLeg -> LeftFoot)"))
      << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(run("check " + quote(dog_.string()) + " --profile cmu-mb").status, 0);
  EXPECT_EQ(run("check " + quote(human_.string())).status, 0);
}

TEST_F(HumanoidCli, LearnSkipsTheFileNamingIt) {
  const fs::path model = dir_ / "model.json";
  const CliRun r = run("learn " + quote((dir_ / "in").string()) + " -o " + quote(model.string()) + " --json --threads 1");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "skipped " + dog_.string() + ": not a humanoid")) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["files_ok"], 1);
  EXPECT_EQ(j["files_failed"], 1);
  // With a profile both are learned.
  const CliRun forced = run("learn " + quote((dir_ / "in").string()) + " -o " + quote(model.string()) +
                         " --json --threads 1 --profile cmu-mb");
  ASSERT_EQ(forced.status, 0) << forced.err;
  EXPECT_EQ(nlohmann::json::parse(forced.out)["files_ok"], 2);
}

TEST_F(HumanoidCli, PlotOverlayRefusesUnlessAProfileIsGiven) {
  const CliRun r = run("plot -o " + quote((dir_ / "plots").string()) + " --overlay " + quote(dog_.string()));
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.err, "not a humanoid")) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "plots"));
  EXPECT_EQ(run("plot -o " + quote((dir_ / "plots").string()) + " --overlay " + quote(dog_.string()) + " --profile cmu-mb").status, 0);
  EXPECT_TRUE(fs::exists(dir_ / "plots" / "index.html"));
}

TEST_F(HumanoidCli, RefsAndAnglesNeedAHumanoidForCanonicalNamesOnly) {
  for (const char* cmd : {"refs", "angles"}) {
    SCOPED_TRACE(cmd);
    const CliRun canonical = run(std::string(cmd) + " " + quote(dog_.string()) + " --table canonical");
    EXPECT_EQ(canonical.status, 1);
    EXPECT_TRUE(contains(canonical.err, "error: " + dog_.string() + ": not a humanoid")) << canonical.err;
    EXPECT_EQ(canonical.out, "");
    // The general rule works on any skeleton: it runs, warns, and gives no canonical names.
    const CliRun rule = run(std::string(cmd) + " " + quote(dog_.string()) + (std::string(cmd) == "refs" ? " --json" : " --canonical"));
    EXPECT_EQ(rule.status, 0) << rule.err;
    EXPECT_TRUE(contains(rule.err, "warning: " + dog_.string() + ": not a humanoid")) << rule.err;
    EXPECT_TRUE(contains(rule.err, "(joints get no canonical names)")) << rule.err;
    if (std::string(cmd) == "refs") {
      for (const auto& row : nlohmann::json::parse(rule.out)) EXPECT_TRUE(row["canonical"].is_null()) << row.dump();
    }
    const CliRun forced = run(std::string(cmd) + " " + quote(dog_.string()) + " --table canonical --profile cmu-mb");
    EXPECT_EQ(forced.status, 0) << forced.err;
    EXPECT_EQ(forced.err, "");
    const CliRun human = run(std::string(cmd) + " " + quote(human_.string()) + " --table canonical");
    EXPECT_EQ(human.status, 0) << human.err;
    EXPECT_EQ(human.err, "");
  }
}

TEST_F(HumanoidCli, ValidateSkipsANonHumanoidSubject) {
  // Subject 01 is the quadruped, 02 the humanoid: nothing can be learned from 01.
  fs::copy_file(dog_, dir_ / "in" / "01_01.bvh");
  fs::copy_file(human_, dir_ / "in" / "02_01.bvh");
  const CliRun r = run("validate --data " + quote((dir_ / "in").string()) +
                    " --train-subjects 01 --test-subjects 02 --random 10 --threads 1");
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.err, "not a humanoid")) << r.err;
}

}  // namespace
}  // namespace vtmotion
