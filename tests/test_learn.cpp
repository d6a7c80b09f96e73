// Learning region models: input collection, shards, thread independence, merge == all-in-one, the
// histogram against an independent computation of the angles.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>

#include "vtmotion/bvh.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/humanoid.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/vector_torsion.hpp"

using namespace vtmotion;
namespace fs = std::filesystem;

namespace {

const fs::path kExamples = fs::path(VTMOTION_SOURCE_DIR) / "examples";

struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("vtmotion_learn_" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  void write(const std::string& rel, const std::string& text) const {
    fs::create_directories((path / rel).parent_path());
    std::ofstream(path / rel, std::ios::binary) << text;
  }
};

std::vector<std::string> names(const std::vector<MotionInput>& in, const fs::path& base) {
  std::vector<std::string> out;
  for (const auto& i : in) {
    std::string s = fs::relative(i.motion, base).generic_string();
    if (!i.skeleton.empty()) s += "+" + fs::relative(i.skeleton, base).generic_string();
    out.push_back(s);
  }
  return out;
}

// The four example motions (examples/bodies/ holds one-frame target bodies, not motions).
std::vector<MotionInput> example_inputs() {
  return collect_motion_inputs({(kExamples / "02_01.bvh").string(), (kExamples / "02_03.bvh").string(),
                                (kExamples / "02_04.bvh").string(), (kExamples / "05_03.bvh").string()});
}

int run_cli(const std::string& args) {
  const int rc = std::system((std::string(VTMOTION_CLI) + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

void expect_same_counts(const RegionModel& a, const RegionModel& b) {
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (std::size_t k = 0; k < a.joints.size(); ++k) {
    EXPECT_EQ(a.joints[k].joint, b.joints[k].joint);
    EXPECT_EQ(a.joints[k].refs, b.joints[k].refs);
    EXPECT_EQ(a.joints[k].buildable, b.joints[k].buildable);
    EXPECT_TRUE(a.joints[k].counts == b.joints[k].counts) << a.joints[k].joint;
  }
  EXPECT_EQ(a.provenance.frames, b.provenance.frames);
  EXPECT_EQ(a.provenance.files, b.provenance.files);
  EXPECT_EQ(a.profile, b.profile);
}

}  // namespace

TEST(LearnInputs, FoldersListsAndAmcPairing) {
  TempDir t;
  t.write("a.bvh", "x");
  t.write("sub/b.BVH", "x");
  t.write("sub/deeper/c.bvh", "x");
  t.write("sub/notes.txt", "x");
  t.write("amc/02.asf", "x");
  t.write("amc/02_01.amc", "x");
  t.write("amc/02_02.amc", "x");
  t.write("amc/03_01.amc", "x");          // subject 03 has no .asf: must not pair with 02.asf
  t.write("other/skeleton.asf", "x");
  t.write("other/walk.amc", "x");         // not CMU naming: the folder's only .asf
  const auto in = collect_motion_inputs({t.path.string()});
  EXPECT_EQ(names(in, t.path), (std::vector<std::string>{"a.bvh", "amc/02_01.amc+amc/02.asf", "amc/02_02.amc+amc/02.asf",
                                                         "amc/03_01.amc", "other/walk.amc+other/skeleton.asf",
                                                         "sub/b.BVH", "sub/deeper/c.bvh"}));
  // A list: comments, blank lines, paths relative to the list's folder, duplicates removed.
  t.write("lists/l.txt", "# training set\n\n../a.bvh\n  ../sub  \n../a.bvh\n");
  const auto listed = collect_motion_inputs({"@" + (t.path / "lists/l.txt").string(), (t.path / "a.bvh").string()});
  EXPECT_EQ(names(listed, t.path), (std::vector<std::string>{"a.bvh", "sub/b.BVH", "sub/deeper/c.bvh"}));
  // An explicit .asf is the skeleton of explicit .amc files, in either order.
  const auto pair = collect_motion_inputs({(t.path / "amc/03_01.amc").string(), (t.path / "amc/02.asf").string()});
  EXPECT_EQ(names(pair, t.path), (std::vector<std::string>{"amc/03_01.amc+amc/02.asf"}));
  EXPECT_THROW(collect_motion_inputs({(t.path / "missing.bvh").string()}), Error);
  EXPECT_THROW(collect_motion_inputs({"@" + (t.path / "missing.txt").string()}), Error);
}

TEST(LearnInputs, Shards) {
  std::vector<MotionInput> in(7);
  for (int i = 0; i < 7; ++i) in[i].motion = "f" + std::to_string(i);
  const auto s2 = shard_inputs(in, 2, 3);
  ASSERT_EQ(s2.size(), 2u);
  EXPECT_EQ(s2[0].motion, "f1");
  EXPECT_EQ(s2[1].motion, "f4");
  EXPECT_EQ(shard_inputs(in, 1, 3).size(), 3u);
  EXPECT_EQ(shard_inputs(in, 1, 1).size(), 7u);
  EXPECT_THROW(shard_inputs(in, 0, 3), Error);
  EXPECT_THROW(shard_inputs(in, 4, 3), Error);
  EXPECT_EQ(parse_shard("3/8"), (std::pair<int, int>{3, 8}));
  EXPECT_THROW(parse_shard("0/8"), Error);
  EXPECT_THROW(parse_shard("9/8"), Error);
  EXPECT_THROW(parse_shard("3"), Error);
  EXPECT_THROW(parse_shard("a/b"), Error);
  EXPECT_THROW(parse_shard("-1/2"), Error);
}

TEST(Learn, HistogramMatchesIndependentAngles) {
  // Head of the CMU MotionBuilder rig: the conditioned table gives (Neck, LowerNeck|Spine1, RightUpLeg),
  // the paper's Neck being the file's Neck1 and LowerNeck its zero-length Neck. Angles here come from our
  // own formulas on world positions, binned by hand; frames within 2 degrees of collinear are left out.
  const MotionFile m = read_bvh(kExamples / "02_01.bvh");
  const HumanoidMapping mapping = map_humanoid(m.skeleton);
  RegionModel model(2.0);
  const std::uint64_t frames = add_motion_to_model(model, m, mapping);
  EXPECT_EQ(frames, 344u);
  const JointHistogram* head = model.find("Head");
  ASSERT_NE(head, nullptr);
  EXPECT_EQ(head->refs, (std::array<std::string, 3>{"Neck", "LowerNeck|Spine1", "RightUpLeg"}));
  const JointHistogram* spine = model.find("Spine");
  ASSERT_NE(spine, nullptr);
  EXPECT_EQ(spine->refs, (std::array<std::string, 3>{"LowerBack|Hips", "RightUpLeg", "LeftUpLeg"}));
  EXPECT_FALSE(spine->buildable);
  EXPECT_TRUE(model.find("LeftForeArm")->buildable);
  const auto& sk = m.skeleton;
  const int v = *sk.find("Head"), r1 = *sk.find("Neck1"), r2 = *sk.find("Neck"), r3 = *sk.find("RightUpLeg");
  const auto pos = world_positions(sk, m.motion);
  std::vector<std::uint64_t> expect(90 * 180, 0);
  std::uint64_t left_out = 0;
  const int n = sk.joint_count();
  for (int f = 0; f < m.motion.frame_count; ++f) {
    const Eigen::Vector3d x1 = pos[f * n + r1], x2 = pos[f * n + r2], x3 = pos[f * n + r3], xv = pos[f * n + v];
    const Eigen::Vector3d a = x2 - x1, b = xv - x1;
    const double zeta = std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / M_PI;
    // Torsion from the two plane normals, sign from the orientation of the middle bond.
    const Eigen::Vector3d n1 = (x2 - x3).cross(x1 - x2), n2 = (x1 - x2).cross(xv - x1);
    double omega = std::atan2(n1.cross(n2).dot((x1 - x2).normalized()), n1.dot(n2)) * 180 / M_PI;
    if (omega < 0) omega += 360;
    const int zb = std::min(89, static_cast<int>(zeta / 2)), wb = static_cast<int>(omega / 2) % 180;
    const Eigen::Vector3d b1 = x2 - x3, b2 = x1 - x2;
    if (std::asin(b1.cross(b2).norm() / (b1.norm() * b2.norm())) * 180 / M_PI < 2.0) {
      ++left_out;
      continue;
    }
    ++expect[zb * 180 + wb];
  }
  int differing = 0;
  for (std::size_t i = 0; i < expect.size(); ++i) differing += expect[i] != head->counts[i];
  // Binning may differ only for angles within rounding of a cell border.
  EXPECT_LE(differing, 2);
  EXPECT_EQ(head->total(), 344u - left_out);
  // Paper joints first, in the paper's order.
  ASSERT_GE(model.joints.size(), 18u);
  sort_model_joints(model);
  for (std::size_t k = 0; k < 18; ++k) EXPECT_EQ(model.joints[k].joint, paper_joint_order()[k]);
}

TEST(Learn, PartialKinematicsEqualsFullKinematics) {
  // learn runs forward kinematics over the needed joints only; the counts must equal those from full
  // kinematics (vector_torsion.hpp's motion_angles over world_positions) on every rig.
  std::vector<fs::path> files = {kExamples / "02_01.bvh"};
  const fs::path shared = fs::path(VTMOTION_SHARED_DIR) / "data";
  for (const char* f : {"other-rigs/Malcolm_Gangnam-Style.bvh", "other-rigs/samba_dancing.bvh", "cmu-ccbase/002_01.bvh",
                        "bandai-namco/dataset-1_walk_normal_001.bvh"})
    if (fs::exists(shared / f)) files.push_back(shared / f);
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    const MotionFile m = read_bvh(file);
    const HumanoidMapping mapping = map_humanoid(m.skeleton);
    for (bool all : {false, true}) {
      RegionModel learned, full;
      add_motion_to_model(learned, m, mapping, all);
      const auto joints = model_joints(m.skeleton, mapping, all);
      std::vector<ReferenceJoints> refs;
      for (const auto& j : joints) refs.push_back(j.refs);
      const MotionAngles angles = motion_angles(m.skeleton, m.motion, refs);
      for (std::size_t k = 0; k < joints.size(); ++k) {
        JointHistogram& h = full.get_or_add(joints[k].name, joints[k].ref_names, joints[k].refs.buildable);
        for (int f = 0; f < angles.frames; ++f) full.add(h, angles.zeta(f, static_cast<int>(k)), angles.omega(f, static_cast<int>(k)));
      }
      ASSERT_EQ(learned.joints.size(), full.joints.size());
      if (all) {
        EXPECT_GT(learned.joints.size(), 18u);
      } else {
        EXPECT_GE(learned.joints.size(), 16u);
      }
      for (std::size_t k = 0; k < full.joints.size(); ++k) {
        EXPECT_EQ(learned.joints[k].joint, full.joints[k].joint);
        EXPECT_TRUE(learned.joints[k].counts == full.joints[k].counts) << full.joints[k].joint;
      }
    }
  }
}

TEST(Learn, IndependentOfThreadsAndEqualToMergedShards) {
  const auto inputs = example_inputs();
  ASSERT_EQ(inputs.size(), 4u);
  LearnOptions one;
  one.threads = 1;
  const LearnResult all = learn_regions(inputs, one);
  EXPECT_EQ(all.files_ok, 4u);
  EXPECT_EQ(all.files_failed, 0u);
  EXPECT_EQ(all.frames, 344u + 174u + 484u + 435u);
  EXPECT_EQ(all.model.profile, "cmu-mb");
  EXPECT_EQ(all.model.joints.size(), 18u);
  EXPECT_EQ(all.model.provenance.tool_version, VTMOTION_VERSION);
  // Every frame counts except where the one undefined-torsion rule (kUndefinedFrameDeg) leaves a joint's
  // frame out: one Head frame of these four files.
  for (const auto& h : all.model.joints) {
    EXPECT_LE(h.total(), all.frames) << h.joint;
    EXPECT_GE(h.total() + 2, all.frames) << h.joint;
  }
  LearnOptions three;
  three.threads = 3;
  expect_same_counts(learn_regions(inputs, three).model, all.model);
  RegionModel merged(2.0);
  for (int k = 1; k <= 3; ++k) merged.merge(learn_regions(shard_inputs(inputs, k, 3), one).model);
  sort_model_joints(merged);
  expect_same_counts(merged, all.model);
  // A model written and read back merges the same way.
  const RegionModel reread = region_model_from_json(region_model_to_json(merged), "m.json");
  expect_same_counts(reread, all.model);
}

TEST(Learn, FailingFilesAreReportedAndSkipped) {
  TempDir t;
  t.write("bad.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 nan\n");
  t.write("copy.bvh", read_text_file(kExamples / "02_03.bvh"));
  auto inputs = collect_motion_inputs({t.path.string(), (kExamples / "02_01.bvh").string()});
  inputs.push_back({t.path / "x_01.amc", {}});  // no skeleton
  std::vector<std::string> reported;
  LearnOptions opt;
  opt.threads = 2;
  std::size_t last_done = 0;
  opt.on_file = [&](const LearnFileReport& r) {
    reported.push_back(r.input);
    EXPECT_EQ(r.total, 4u);
    EXPECT_EQ(r.done, last_done + 1);
    last_done = r.done;
  };
  const LearnResult r = learn_regions(inputs, opt);
  EXPECT_EQ(reported.size(), 4u);
  EXPECT_EQ(r.files_ok, 2u);
  EXPECT_EQ(r.files_failed, 2u);
  EXPECT_EQ(r.frames, 344u + 174u);
  ASSERT_EQ(r.failures.size(), 2u);
  EXPECT_NE(r.failures[0].error.find("bad.bvh"), std::string::npos) << r.failures[0].error;
  EXPECT_NE(r.failures[1].error.find("no skeleton"), std::string::npos) << r.failures[1].error;
  EXPECT_EQ(r.model.provenance.files_failed, 2u);
  EXPECT_EQ(r.model.provenance.inputs.size(), 2u);
}

TEST(Learn, NonHumanoidFails) {
  // A three-joint chain maps to no humanoid profile: nothing can be analysed.
  const MotionFile m = parse_bvh(
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      " JOINT b\n {\n  OFFSET 0 1 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0 0 0 0 0 0\n",
      "chain.bvh");
  RegionModel model;
  EXPECT_THROW(add_motion_to_model(model, m, map_humanoid(m.skeleton)), Error);
}

TEST(LearnCli, ShardsMergedEqualAllInOne) {
  TempDir t;
  const std::string ex = kExamples.string();
  const std::string all = (t.path / "all.json").string();
  ASSERT_EQ(run_cli("learn " + ex + " -o " + all + " --threads 2"), 0);
  std::string shards;
  for (int k = 1; k <= 2; ++k) {
    const std::string s = (t.path / ("s" + std::to_string(k) + ".json")).string();
    ASSERT_EQ(run_cli("learn " + ex + " -o " + s + " --shard " + std::to_string(k) + "/2 --threads 1"), 0);
    shards += " " + s;
  }
  const std::string merged = (t.path / "merged.json").string();
  ASSERT_EQ(run_cli("merge" + shards + " -o " + merged), 0);
  expect_same_counts(read_region_model(merged), read_region_model(all));
  EXPECT_NE(run_cli("learn " + (t.path / "nothing").string() + " -o " + (t.path / "x.json").string()), 0);
  EXPECT_NE(run_cli("learn " + ex + " -o " + (t.path / "x.json").string() + " --shard 3/2"), 0);
  EXPECT_NE(run_cli("learn " + ex + " -o " + (t.path / "x.json").string() + " --bin 7"), 0);
  EXPECT_FALSE(fs::exists(t.path / "x.json"));
  t.write("bad.json", "{\"format\": \"vtmotion-regions\", \"version\": 1, \"bin_deg\": 4, \"joints\": []}");
  EXPECT_NE(run_cli("merge " + all + " " + (t.path / "bad.json").string() + " -o " + (t.path / "y.json").string()), 0);
  // Calibrated (the default) and --raw models measure angles differently: they do not merge.
  EXPECT_EQ(read_region_model(all).calibration, "rest-pose-2");
  const std::string raw = (t.path / "raw.json").string();
  ASSERT_EQ(run_cli("learn " + ex + " -o " + raw + " --raw --threads 1"), 0);
  EXPECT_EQ(read_region_model(raw).calibration, "");
  EXPECT_NE(run_cli("merge " + all + " " + raw + " -o " + (t.path / "z.json").string()), 0);
  EXPECT_FALSE(fs::exists(t.path / "z.json"));
}

TEST(DefaultModel, LookupOrder) {
  TempDir t;
  t.write("constraints/default-model.json", "{}");
  fs::create_directories(t.path / "bin");
  const char* old = std::getenv("VTMOTION_MODEL");
  const std::string saved = old ? old : "";
  unsetenv("VTMOTION_MODEL");
  auto p = default_model_path(t.path / "bin" / "vtmotion");
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(fs::weakly_canonical(*p), fs::weakly_canonical(t.path / "constraints" / "default-model.json"));
  setenv("VTMOTION_MODEL", "/some/where.json", 1);
  EXPECT_EQ(default_model_path(t.path / "bin" / "vtmotion"), fs::path("/some/where.json"));
  if (old) setenv("VTMOTION_MODEL", saved.c_str(), 1);
  else unsetenv("VTMOTION_MODEL");
}
