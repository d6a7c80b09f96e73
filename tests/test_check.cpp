// Checking motions against region models: training motions inside, random postures outside, other
// rigs through canonical names, the CLI's JSON and exit codes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "test_data.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/check.hpp"
#include "vtmotion/learn.hpp"

using namespace vtmotion;
namespace fs = std::filesystem;

namespace {

const fs::path kSource = VTMOTION_SOURCE_DIR;
const fs::path kShared = VTMOTION_SHARED_DIR;
const fs::path kShippedModel = kSource / "constraints" / "default-model.json";

const RegionModel& shipped() {
  static const RegionModel m = read_region_model(kShippedModel);
  return m;
}
const FeasibleRegions& shipped_regions() {
  static const FeasibleRegions r = build_feasible_regions(shipped());
  return r;
}

// The same skeleton with every rotation channel uniformly random in [-180, 180) (positions kept).
MotionFile random_euler(const MotionFile& m, int frames, unsigned seed) {
  MotionFile r = m;
  r.motion.frame_count = frames;
  r.motion.values.assign(static_cast<std::size_t>(frames) * m.motion.channel_count, 0.0);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-180.0, 180.0);
  for (int f = 0; f < frames; ++f) {
    const auto src = m.motion.frame(f % m.motion.frame_count);
    auto dst = r.motion.frame(f);
    for (int i = 0; i < m.skeleton.joint_count(); ++i) {
      const Joint& j = m.skeleton.joint(i);
      for (std::size_t c = 0; c < j.channels.size(); ++c) {
        const int k = j.first_channel + static_cast<int>(c);
        dst[k] = is_rotation(j.channels[c]) ? angle(rng) : src[k];
      }
    }
  }
  return r;
}

// Mean share of frames outside over the checked joints (only the buildable ones if asked).
double mean_outside(const CheckResult& r, bool buildable_only = false) {
  double s = 0;
  int n = 0;
  for (const auto& j : r.joints) {
    if (buildable_only && !shipped().find(j.joint)->buildable) continue;
    s += j.outside_share;
    ++n;
  }
  return s / n;
}

struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    path = fs::temp_directory_path() / ("vtmotion_check_" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

int run_cli(const std::string& args, std::string* out = nullptr, const std::string& env = "") {
  const std::string file = (fs::temp_directory_path() / ("vtmotion_check_out_" + std::to_string(std::random_device{}()))).string();
  const int rc = std::system((env + " " + VTMOTION_CLI + " " + args + " > " + file + " 2>/dev/null").c_str());
  if (out) *out = read_text_file(file);
  fs::remove(file);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST(Check, TrainingMotionIsInside) {
  ASSERT_TRUE(fs::exists(kShippedModel)) << "the shipped model is missing: " << kShippedModel;
  const MotionFile m = read_bvh(kSource / "examples" / "02_01.bvh");  // also cmu-mb/02_01.bvh, learned
  const CheckResult r = check_motion(m, shipped(), shipped_regions());
  EXPECT_EQ(r.profile, "cmu-mb");
  EXPECT_EQ(r.frames, 344);
  ASSERT_EQ(r.joints.size(), 18u);
  EXPECT_TRUE(r.not_checked.empty());
  for (const auto& j : r.joints) {
    EXPECT_LT(j.outside_share, 0.01) << j.joint;
    EXPECT_EQ(j.undefined_frames, 0) << j.joint;
    EXPECT_EQ(j.frames, 344);
  }
  EXPECT_LT(r.whole_body_outside_share, 0.05);
}

TEST(Check, RandomEulerAnglesAreMostlyOutside) {
  ASSERT_TRUE(fs::exists(kShippedModel));
  const MotionFile m = read_bvh(kSource / "examples" / "02_01.bvh");
  const CheckResult r = check_motion(random_euler(m, 400, 7), shipped(), shipped_regions());
  EXPECT_GT(r.whole_body_outside_share, 0.99);
  EXPECT_GT(mean_outside(r), 0.5);
  for (const auto& j : r.joints) {
    ASSERT_FALSE(j.worst.empty()) << j.joint;
    EXPECT_EQ(j.worst.size(), 5u);
    EXPECT_EQ(j.worst[0].distance_deg, j.max_distance_deg);
    for (std::size_t k = 1; k < j.worst.size(); ++k) EXPECT_GE(j.worst[k - 1].distance_deg, j.worst[k].distance_deg);
    for (const auto& w : j.worst) {
      EXPECT_GT(w.distance_deg, 0.0);
      EXPECT_LE(w.distance_deg, 180.0);
      EXPECT_GE(w.frame, 0);
      EXPECT_LT(w.frame, 400);
      EXPECT_FALSE(shipped_regions().find(j.joint)->contains(w.zeta_deg, w.omega_deg));
    }
  }
}

TEST(Check, OtherRigsThroughCanonicalNames) {
  ASSERT_TRUE(fs::exists(kShippedModel));
  struct Case {
    const char* file;
    const char* profile;
  };
  // The shared rigs when ../shared is present; always the project's synthetic rigs (the 02_01 walk
  // under Mixamo, CC_Base, Daz and Bandai Namco conventions, tests/data/synthetic).
  const Case cases[] = {{"bandai-namco/dataset-1_walk_normal_001.bvh", "bandai-namco"},
                        {"cmu-ccbase/002_01.bvh", "cc-base"},
                        {"other-rigs/Malcolm_Gangnam-Style.bvh", "mixamo"},
                        {"cmu-daz/02_03.bvh", "cmu-daz"},
                        {"synthetic/mixamo_02_01.bvh", "mixamo"},
                        {"synthetic/ccbase_02_01.bvh", "cc-base"},
                        {"synthetic/daz_02_01.bvh", "cmu-daz"},
                        {"synthetic/bandai_02_01.bvh", "generic"}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    const std::string rel = c.file;
    const fs::path path = rel.rfind("synthetic/", 0) == 0 ? testing_data::synthetic_file(rel.substr(10)) : kShared / "data" / rel;
    if (!fs::exists(kShared / "data") && rel.rfind("synthetic/", 0) != 0) continue;
    const MotionFile m = read_bvh(path);
    const CheckResult natural = check_motion(m, shipped(), shipped_regions());
    EXPECT_EQ(natural.profile, c.profile);
    EXPECT_GE(natural.joints.size(), 16u);
    // Random frames on a skeleton that passed the humanoid test are no posture (Bandai's and CC_Base's
    // rest poses are none either): checked without the test, as validate's random postures are.
    CheckOptions untested;
    untested.humanoid_test = false;
    const CheckResult random = check_motion(random_euler(m, 300, 3), shipped(), shipped_regions(), untested);
    // Natural motion of another rig lies mostly inside the CMU regions of the buildable joints (head,
    // neck, limbs: references up their own chain). The verify-only joints (Spine, Spine1, UpLeg, Leg:
    // references across the pelvis) carry the rig's pelvis geometry and are shifted by up to ~50
    // degrees (measured, docs/notes/regions.md), so they are not asserted. Random postures are outside.
    // The conditioned table's regions hold more of the sphere for some joints (a forearm's 51%), so a
    // random posture's joints are outside 42-47% of the time each; the whole body always.
    EXPECT_LT(mean_outside(natural, true), 0.25) << mean_outside(natural, true);
    EXPECT_GT(mean_outside(random, true), 0.4) << mean_outside(random, true);
    EXPECT_GT(mean_outside(random), 0.4);
    EXPECT_GE(random.whole_body_outside_share, 0.99);
    EXPECT_GT(random.whole_body_outside_share, 0.99);
  }
}

TEST(Check, SelfLearnedModelWithFullMassHasNothingOutside) {
  const MotionFile m = read_bvh(kSource / "examples" / "05_03.bvh");
  RegionModel model;
  add_motion_to_model(model, m, map_humanoid(m.skeleton));
  CheckOptions opt;
  opt.region = {1.0, 0.0};  // every cell with a count
  const CheckResult r = check_motion(m, model, opt);
  EXPECT_EQ(r.frames_outside, 0);
  for (const auto& j : r.joints) EXPECT_EQ(j.outside_frames, 0) << j.joint;
  // Another motion is partly outside so small a model.
  const CheckResult other = check_motion(read_bvh(kSource / "examples" / "02_04.bvh"), model, opt);
  EXPECT_GT(other.frames_outside, 0);
}

TEST(CheckCli, JsonExitCodesAndDefaultModel) {
  TempDir t;
  const std::string ex = (kSource / "examples" / "02_01.bvh").string();
  const std::string model = (t.path / "m.json").string();
  std::string out;
  ASSERT_EQ(run_cli("learn " + ex + " -o " + model), 0);
  // Nothing outside with the full mass of the motion's own model: exit 0 even with --fail-outside.
  ASSERT_EQ(run_cli("check " + ex + " --model " + model + " --mass 1 --smoothing 0 --fail-outside --json", &out), 0);
  nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j["whole_body_outside_share"], 0.0);
  // 02_01's CMU rig is the canonical rig: its 12 calibrated frames are rotated by (nearly) the identity.
  EXPECT_EQ(j["calibration"], "rest pose, 12 of 18 joints");
  ASSERT_EQ(j["joints"].size(), 18u);
  EXPECT_EQ(j["joints"][0]["joint"], "Head");
  EXPECT_EQ(j["joints"][0]["frames"], 344);
  EXPECT_EQ(j["joints"][0]["outside_share"], 0.0);
  EXPECT_TRUE(j["joints"][0]["worst"].empty());
  // Random postures: exit 3 with --fail-outside, 0 without.
  const MotionFile m = read_bvh(ex);
  const MotionFile r = random_euler(m, 50, 5);
  const std::string rnd = (t.path / "random.bvh").string();
  write_text_file_atomic(rnd, write_bvh(r.skeleton, r.motion));
  EXPECT_EQ(run_cli("check " + rnd + " --model " + model + " --fail-outside"), 3);
  ASSERT_EQ(run_cli("check " + rnd + " --model " + model + " --json --worst 2", &out), 0);
  j = nlohmann::json::parse(out);
  EXPECT_GT(j["whole_body_outside_share"].get<double>(), 0.9);
  for (const auto& jt : j["joints"]) {
    ASSERT_LE(jt["worst"].size(), 2u);
    for (const auto& w : jt["worst"]) {
      EXPECT_TRUE(w.contains("frame") && w.contains("zeta") && w.contains("omega") && w.contains("distance_deg"));
      EXPECT_GT(w["distance_deg"].get<double>(), 0.0);
    }
  }
  // Without --model: $VTMOTION_MODEL, else the shipped model.
  ASSERT_EQ(run_cli("check " + ex + " --json", &out, "VTMOTION_MODEL=" + model), 0);
  EXPECT_EQ(nlohmann::json::parse(out)["model"], model);
  if (fs::exists(kShippedModel)) {
    ASSERT_EQ(run_cli("check " + ex + " --json", &out, "env -u VTMOTION_MODEL"), 0);
    EXPECT_EQ(fs::weakly_canonical(nlohmann::json::parse(out)["model"].get<std::string>()), fs::weakly_canonical(kShippedModel));
  }
  // Bad model: exit 1 (bad input file; 2 is bad usage), missing motion: non-zero.
  std::ofstream(t.path / "bad.json") << "{\"format\": \"vtmotion-regions\",\n \"version\": 1, \"bin_deg\": 2, \"joints\": [}";
  EXPECT_EQ(run_cli("check " + ex + " --model " + (t.path / "bad.json").string()), 1);
  EXPECT_EQ(run_cli("check " + ex + " --model " + model + " --worst -1"), 2);
  EXPECT_NE(run_cli("check " + (t.path / "missing.bvh").string() + " --model " + model), 0);
}
