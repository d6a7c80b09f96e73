// Retargeting metrics on the real files of ../shared/data (skipped without them): a file against itself,
// 60 against 120 fps, the cgspeed T-pose frames, and iClone's CC_Base retargets of 16 CMU trials against
// the figures measured for issue 11.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "vtmotion/bvh.hpp"
#include "vtmotion/metrics.hpp"
#include "vtmotion/region_model.hpp"

using namespace vtmotion;
namespace fs = std::filesystem;

namespace {

const fs::path kData = fs::path(VTMOTION_SHARED_DIR) / "data";

#define REQUIRE_SHARED(path)                                                                            \
  do {                                                                                                  \
    if (!fs::exists(path)) GTEST_SKIP() << "needs " << (path) << " (the shared data folder is absent)"; \
  } while (0)

MotionFile every_second_frame(const MotionFile& m) {
  MotionFile r = m;
  r.motion.frame_count = (m.motion.frame_count + 1) / 2;
  r.motion.frame_time = 2 * m.motion.frame_time;
  r.motion.values.clear();
  for (int f = 0; f < m.motion.frame_count; f += 2) {
    const auto row = m.motion.frame(f);
    r.motion.values.insert(r.motion.values.end(), row.begin(), row.end());
  }
  return r;
}

// The 16 iClone CC_Base files with a cmu-mb twin (002_01 is 02_01).
std::vector<ScorePair> iclone_pairs() {
  std::vector<ScorePair> pairs;
  for (const auto& e : fs::directory_iterator(kData / "cmu-ccbase")) {
    if (e.path().extension() != ".bvh") continue;
    const std::string stem = e.path().stem().string();
    const fs::path src = kData / "cmu-mb" / (stem.substr(1) + ".bvh");
    if (fs::exists(src)) pairs.push_back({{src.string()}, {e.path().string()}, stem});
  }
  std::sort(pairs.begin(), pairs.end(), [](const ScorePair& a, const ScorePair& b) { return a.label < b.label; });
  return pairs;
}

int run_cli(const std::string& args, std::string* out) {
  const fs::path file = fs::temp_directory_path() / ("vtmotion_score_" + std::to_string(std::random_device{}()));
  const int rc = std::system((std::string(VTMOTION_CLI) + " " + args + " > " + file.string() + " 2>&1").c_str());
  if (out) {
    std::ifstream in(file);
    out->assign(std::istreambuf_iterator<char>(in), {});
  }
  fs::remove(file);
  return WEXITSTATUS(rc);
}

}  // namespace

TEST(MetricsReal, AWalkScoredAgainstItself) {
  const fs::path walk = kData / "cmu-mb" / "02_01.bvh";
  REQUIRE_SHARED(walk);
  const MeasuredMotion m = read_measured_motion({walk.string()});
  EXPECT_TRUE(m.tpose_dropped) << m.tpose_reason;
  EXPECT_EQ(m.up_axis, "+Y");
  const RegionModel model = read_default_model();
  ScoreOptions opt;
  opt.model = &model;
  const ScoreResult r = score_motion(m, m, opt);
  EXPECT_TRUE(r.time_offset_searched);
  EXPECT_EQ(r.time_offset, 0.0);
  EXPECT_NEAR(r.heading_deg, 0.0, 1e-12);
  EXPECT_EQ(r.compared_frames, 343);
  for (const auto& p : r.pose) {
    EXPECT_GT(p.samples, 0) << p.group;
    EXPECT_NEAR(p.mean_deg, 0.0, 1e-5) << p.group;
  }
  EXPECT_EQ(r.output_plant.runs, r.source_plant.runs);
  EXPECT_DOUBLE_EQ(r.output_plant.drift_mean, r.source_plant.drift_mean);
  EXPECT_DOUBLE_EQ(r.output_plant.sliding_mean, r.source_plant.sliding_mean);
  EXPECT_NEAR(r.jerk_ratio, 1.0, 1e-12);
  EXPECT_NEAR(r.floor_offset, 0.0, 1e-12);
  EXPECT_NEAR(r.hands_error_max, 0.0, 1e-12);
  EXPECT_EQ(r.bone_length_error, 0.0);
  ASSERT_EQ(r.outside.size(), 1u);
  EXPECT_EQ(r.outside[0].newly_outside_share, 0.0);
  EXPECT_EQ(r.outside[0].output_share, r.outside[0].source_share);
  // DOMAIN 6: alternating contacts of 57% and 41% of frames.
  std::printf("02_01 contacts: left %.1f%%, right %.1f%% of frames; source drift %.4f L, sliding %.4f H/s\n",
              100 * r.contact_share[0], 100 * r.contact_share[1], r.source_plant.drift_mean, r.source_plant.sliding_mean);
  EXPECT_NEAR(r.contact_share[0], 0.57, 0.01);
  EXPECT_NEAR(r.contact_share[1], 0.41, 0.01);
  const Contacts c = detect_contacts(m);
  int both = 0, neither = 0;
  for (int f = m.first_frame; f < m.frame_count(); ++f) {
    both += c.foot[0][f] && c.foot[1][f];
    neither += !c.foot[0][f] && !c.foot[1][f];
  }
  // Alternating: double support is short and each foot has several separate contacts.
  EXPECT_LT(both, 0.2 * m.motion_frames());
  for (int side = 0; side < 2; ++side) EXPECT_GE(contact_runs(c.foot[side], m.frame_time).size(), 2u);
}

TEST(MetricsReal, SixtyFramesPerSecondGiveTheSameContacts) {
  const fs::path walk = kData / "cmu-mb" / "02_01.bvh";
  REQUIRE_SHARED(walk);
  const MotionFile full = read_bvh(walk);
  const MeasuredMotion m120 = measure_motion(full);
  const MeasuredMotion m60 = measure_motion(every_second_frame(full));
  EXPECT_TRUE(m60.tpose_dropped);
  const Contacts c120 = detect_contacts(m120), c60 = detect_contacts(m60);
  for (int side = 0; side < 2; ++side) EXPECT_NEAR(c60.foot_share[side], c120.foot_share[side], 0.015) << side;
  // The 60 fps file scored against the 120 fps source: frames line up at offset 0, poses identical.
  const ScoreResult r = score_motion(m120, m60, {});
  EXPECT_EQ(r.time_offset, 0.0);
  for (const auto& p : r.pose) EXPECT_NEAR(p.mean_deg, 0.0, 1e-5) << p.group;
  EXPECT_NEAR(r.output_plant.sliding_mean, r.source_plant.sliding_mean, 0.1 * r.source_plant.sliding_mean);
}

TEST(MetricsReal, AddedRestFramesOfTheRealFiles) {
  REQUIRE_SHARED(kData / "cmu-mb");
  // Every cgspeed file starts with the T-pose; 07_12 has an all-zero rest frame after it.
  int files = 0;
  for (const auto& e : fs::directory_iterator(kData / "cmu-mb")) {
    if (e.path().extension() != ".bvh") continue;
    const MeasuredMotion m = read_measured_motion({e.path().string()});
    EXPECT_EQ(m.first_frame, e.path().stem() == "07_12" ? 2 : 1) << e.path() << ": " << m.tpose_reason;
    ++files;
  }
  EXPECT_EQ(files, 78);
  // iClone kept it in its three "Imported" files only.
  for (const auto& e : fs::directory_iterator(kData / "cmu-ccbase")) {
    if (e.path().extension() != ".bvh") continue;
    const std::string stem = e.path().stem().string();
    const MeasuredMotion m = read_measured_motion({e.path().string()});
    const bool imported = stem == "007_03" || stem == "007_04" || stem == "007_12";
    EXPECT_EQ(m.first_frame, imported ? 1 : 0) << stem << ": " << m.tpose_reason;
    // CC_Base_Hip-rooted files mean OFFSET + channels; the RL_BoneRoot ones have the hip offset inside.
    const bool bone_root = m.file.skeleton.joint(0).name == "RL_BoneRoot";
    EXPECT_EQ(m.root_offset_added, !bone_root) << stem;
    EXPECT_EQ(m.up_axis, "+Y") << stem;
  }
  // Bandai Namco files start with motion.
  for (const auto& e : fs::directory_iterator(kData / "bandai-namco")) {
    if (e.path().extension() != ".bvh") continue;
    const MeasuredMotion m = read_measured_motion({e.path().string()});
    EXPECT_EQ(m.first_frame, 0) << e.path() << ": " << m.tpose_reason;
  }
}

TEST(MetricsReal, OneIcloneRetarget) {
  const fs::path src = kData / "cmu-mb" / "02_01.bvh", out = kData / "cmu-ccbase" / "002_01.bvh";
  REQUIRE_SHARED(out);
  const ScoreResult r = score_files({src.string()}, {out.string()}, {});
  // Its frame k is cmu-mb frame 2k + 2 (the source's frame time is written as .0083333).
  EXPECT_NEAR(r.time_offset, 2 * r.source.frame_time, 1e-12);
  EXPECT_TRUE(r.source.tpose_dropped);
  EXPECT_FALSE(r.output.tpose_dropped);
  EXPECT_EQ(r.compared_frames, 171);
  EXPECT_LT(std::abs(r.heading_deg), 5.0);
  EXPECT_NEAR(r.output.height / r.source.height, 170.5 / 24.62, 0.01);
  EXPECT_LT(r.pose[0].mean_deg, 2.0);  // thigh
  EXPECT_LT(r.pose[3].mean_deg, 1.0);  // upper arm
  EXPECT_GT(r.floor_offset, 0.0);      // iClone hovers
}

TEST(MetricsReal, SixteenIcloneRetargetsPooled) {
  REQUIRE_SHARED(kData / "cmu-ccbase");
  const std::vector<ScorePair> pairs = iclone_pairs();
  ASSERT_EQ(pairs.size(), 16u);
  // Issue 11's figures were measured with the heading aligned exactly at the first compared frame.
  ScoreOptions exact;
  exact.heading = HeadingAlignment::exact;
  const std::vector<ScoreRow> rows = score_pairs(pairs, exact, 2);
  std::vector<double> sum(score_columns(rows[0].result).size(), 0.0);
  std::vector<std::string> names;
  for (const auto& row : rows) {
    ASSERT_TRUE(row.ok) << row.pair.label << ": " << row.error;
    const auto cols = score_columns(row.result);
    names.clear();
    for (std::size_t i = 0; i < cols.size(); ++i) {
      names.push_back(cols[i].first);
      if (std::isfinite(cols[i].second)) sum[i] += cols[i].second;
    }
  }
  auto pooled = [&](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    EXPECT_NE(it, names.end()) << name;
    return it == names.end() ? kNotMeasured : sum[it - names.begin()] / rows.size();
  };
  // Issue 11's figures for this commercial retarget, measured with DOMAIN 6's metrics.
  const std::pair<const char*, double> expected[] = {
      {"pose_thigh_mean_deg", 1.5},     {"pose_shin_mean_deg", 1.5},    {"pose_foot_mean_deg", 11.9},
      {"pose_upper_arm_mean_deg", 0.6}, {"pose_forearm_mean_deg", 0.3}, {"pose_spine_mean_deg", 5.4},
      {"pose_neck_head_mean_deg", 28.6}, {"jerk_ratio", 1.07},          {"sliding_mean_H_per_s", 0.063},
      {"floor_offset_H", 0.029}};
  for (const auto& [name, value] : expected) {
    const double v = pooled(name);
    std::printf("%-26s %.4f (issue 11: %.3f)\n", name, v, value);
    EXPECT_NEAR(v, value, 0.05 * value + 0.05) << name;  // rounding of the figures: within 5% or 0.05
  }
  // Plant drift: measured here 0.0255 L (output) and 0.0254 L (the sources themselves); issue 11 states
  // 0.028 and 0.027 (docs/notes/metrics.md).
  std::printf("drift %.4f L, source drift %.4f L, source sliding %.4f H/s\n", pooled("drift_mean_L"),
              pooled("source_drift_mean_L"), pooled("source_sliding_mean_H_per_s"));
  EXPECT_NEAR(pooled("drift_mean_L"), 0.0255, 0.0005);
  EXPECT_NEAR(pooled("source_drift_mean_L"), 0.0254, 0.0005);
  // Two source frames (1/60 s), except 0 for the three with a T-pose.
  EXPECT_NEAR(pooled("time_offset_s"), 13.0 / 16 * 2 * 0.0083333, 1e-9);
  EXPECT_LT(pooled("heading_error_deg"), 0.2);  // exact alignment leaves nothing but the pelvis' sway
  // By default (quarter turns, DOMAIN 6) the turns iClone gave whole motions show: 002_04 turned by
  // 60.4 degrees is aligned by 90 and keeps 29.6; the pooled residual is 6.57 degrees.
  const std::vector<ScoreRow> quarter = score_pairs(pairs, {}, 2);
  double residual = 0;
  for (std::size_t i = 0; i < quarter.size(); ++i) {
    const ScoreRow& row = quarter[i];
    ASSERT_TRUE(row.ok) << row.error;
    // The offset is found whichever way the output faces: the same as with exact alignment.
    EXPECT_EQ(row.result.time_offset, rows[i].result.time_offset) << row.pair.label;
    residual += row.result.heading_error_deg / quarter.size();
    EXPECT_NEAR(std::remainder(row.result.heading_deg, 90.0), 0.0, 1e-9) << row.pair.label;
    if (row.pair.label.find("002_04") != std::string::npos) {
      EXPECT_NEAR(row.result.heading_deg, 90.0, 1e-9);
      EXPECT_NEAR(row.result.heading_error_deg, 29.6, 0.05);
    }
  }
  std::printf("pooled residual heading error %.3f deg\n", residual);
  EXPECT_NEAR(residual, 6.57, 0.05);
}

TEST(MetricsReal, ScoreCommand) {
  const fs::path walk = kData / "cmu-mb" / "02_01.bvh", out = kData / "cmu-ccbase" / "002_01.bvh";
  REQUIRE_SHARED(out);
  std::string text;
  ASSERT_EQ(run_cli("score " + walk.string() + " " + out.string() + " --json", &text), 0) << text;
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_NEAR(j["time_offset_s"].get<double>(), 2 * 0.0083333, 1e-12);
  ASSERT_EQ(j["pose_fidelity"].size(), 8u);  // DOMAIN 6's groups, hand included
  EXPECT_EQ(j["pose_fidelity"][5]["group"], "hand");
  EXPECT_GT(j["pose_fidelity"][5]["samples"].get<int>(), 0);
  EXPECT_EQ(j["outside"][0]["model"], "shipped");
  ASSERT_EQ(run_cli("score " + walk.string() + " " + out.string() + " --time-offset 0.0166666666666667 --no-model", &text), 0);
  EXPECT_NE(text.find("source at k * 0.016667 s + 0.0166667 s (given)"), std::string::npos) << text;
  EXPECT_NE(text.find("pose fidelity, thigh, mean"), std::string::npos) << text;
  // Bad input: not a humanoid (exit 1, named); bad usage (exit 2).
  const fs::path crab = kData / "other-rigs" / "Crabnew_Crab-dance-long.bvh";
  if (fs::exists(crab)) {
    EXPECT_EQ(run_cli("score " + walk.string() + " " + crab.string(), &text), 1);
    EXPECT_NE(text.find("not a humanoid"), std::string::npos) << text;
  }
  EXPECT_EQ(run_cli("score " + walk.string() + " " + out.string() + " --time-offset soon", &text), 2) << text;
  EXPECT_EQ(run_cli("score " + walk.string(), &text), 2) << text;
}
