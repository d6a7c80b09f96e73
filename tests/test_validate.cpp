// Validation of learned regions: subject split, held-out and random shares, symmetry, Markdown table.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "vtmotion/humanoid.hpp"
#include "vtmotion/validate.hpp"

using namespace vtmotion;

namespace {

std::filesystem::path cmu_dir() { return std::filesystem::path(VTMOTION_SHARED_DIR) / "data/cmu-mb"; }

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A small split: learn on subjects 02 and 49 (walk, run, jump, punch, swordplay, cartwheels, dance,
// balance: 27 files), hold out subjects 10 and 16 (walks, 9 files). Regions learned on walks of one
// subject do not cover another subject's walks (07 -> 08 leaves LeftArm 0.1% inside): variety matters.
const ValidationReport& small_report() {
  static const ValidationReport report = [] {
    const auto all = collect_motion_inputs({cmu_dir().string()});
    ValidationOptions o;
    o.random_postures = 2000;
    o.seed = 5;
    o.threads = 2;
    return validate_regions(select_subjects(all, {"02", "49"}), select_subjects(all, {"10", "16"}), o);
  }();
  return report;
}

}  // namespace

TEST(Validate, SubjectsFromFileNames) {
  EXPECT_EQ(cmu_subject("/a/b/02_01.bvh"), "02");
  EXPECT_EQ(cmu_subject("49_22.bvh"), "49");
  EXPECT_EQ(cmu_subject("walk.bvh"), "");
  const std::vector<MotionInput> in = {{"x/02_01.bvh", ""}, {"x/05_02.bvh", ""}, {"x/02_03.bvh", ""}, {"x/10_04.bvh", ""}};
  const auto s = select_subjects(in, {"02", "10"});
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].motion, "x/02_01.bvh");
  EXPECT_EQ(s[1].motion, "x/02_03.bvh");
  EXPECT_EQ(s[2].motion, "x/10_04.bvh");
  EXPECT_EQ(select_subjects(in, {}).size(), 4u);
  EXPECT_THROW(validate_regions({}, in), Error);
  EXPECT_THROW(validate_regions(in, {}), Error);
}

TEST(Validate, PearsonCorrelation) {
  EXPECT_NEAR(pearson_correlation({1, 2, 3, 4}, {2, 4, 6, 8}), 1.0, 1e-15);
  EXPECT_NEAR(pearson_correlation({1, 2, 3, 4}, {8, 6, 4, 2}), -1.0, 1e-15);
  // Hand-computed: a = (1, 0, 0), b = (1, 1, 0): means 1/3, 2/3; cov = 1/3... r = 0.5.
  EXPECT_NEAR(pearson_correlation({1, 0, 0}, {1, 1, 0}), 0.5, 1e-15);
  EXPECT_EQ(pearson_correlation({1, 1, 1}, {1, 2, 3}), 0.0);
  EXPECT_THROW(pearson_correlation({1, 2}, {1}), Error);
}

TEST(Validate, SmallSplitValuesInExpectedRanges) {
  if (!std::filesystem::exists(cmu_dir())) GTEST_SKIP() << "shared data not found: " << cmu_dir();
  const ValidationReport& r = small_report();
  EXPECT_EQ(r.train_subjects, (std::vector<std::string>{"02", "49"}));
  EXPECT_EQ(r.test_subjects, (std::vector<std::string>{"10", "16"}));
  EXPECT_EQ(r.train_files, 27u);
  EXPECT_EQ(r.train_frames, 12825u + 18286u);  // shared/data/cmu-mb/README.md
  EXPECT_EQ(r.test_files, 9u);
  EXPECT_EQ(r.test_frames, 550u + 3370u);
  ASSERT_EQ(r.joints.size(), paper_joint_order().size());
  for (size_t k = 0; k < r.joints.size(); ++k) EXPECT_EQ(r.joints[k].joint, paper_joint_order()[k]);
  int mirrored_better = 0, twins = 0;
  for (const auto& j : r.joints) {
    SCOPED_TRACE(j.joint);
    // Held-out walks stay mostly inside regions learned on varied motions of other subjects.
    EXPECT_GT(j.test_inside_share(), 0.9);
    EXPECT_LE(j.test_inside_share(), 1.0);
    EXPECT_EQ(j.test_frames + j.test_undefined, r.test_frames);
    EXPECT_LE(j.random_frames, 2000u);
    EXPECT_GT(j.random_frames, 1900u);
    // Random Euler postures fall inside far less often than real ones.
    EXPECT_LT(j.random_inside_share(), j.test_inside_share());
    EXPECT_GT(j.share_of_square, 0.0);
    EXPECT_LT(j.share_of_square, 0.6);
    EXPECT_GT(j.share_of_sphere, 0.0);
    EXPECT_LT(j.share_of_sphere, 0.6);
    if (!j.twin.empty()) {
      ++twins;
      EXPECT_EQ(j.joint.substr(0, 4), "Left");
      EXPECT_EQ(j.twin, "Right" + j.joint.substr(4));
      EXPECT_GE(j.correlation_mirrored, -1.0);
      EXPECT_LE(j.correlation_mirrored, 1.0);
      mirrored_better += j.correlation_mirrored > j.correlation_unmirrored;
    }
  }
  EXPECT_EQ(twins, 7);
  EXPECT_GE(mirrored_better, 5);  // left and right come out mirrored in omega (LeftArm's frame is nearly degenerate)
  const double overall = double(r.test_joint_inside) / double(r.test_joint_frames);
  EXPECT_GT(overall, 0.98);
  EXPECT_LE(double(r.test_body_inside) / double(r.test_body_frames), overall);
  // A random posture with all 18 joints inside is rare.
  EXPECT_LT(double(r.random_body_inside) / double(r.random_body_frames), 0.01);
  EXPECT_EQ(r.random_body_frames, 2000u);
}

TEST(Validate, MarkdownHasOneRowPerPaperJoint) {
  if (!std::filesystem::exists(cmu_dir())) GTEST_SKIP() << "shared data not found: " << cmu_dir();
  const std::string md = validation_markdown(small_report());
  std::istringstream in(md);
  std::string line;
  std::vector<std::string> table;
  while (std::getline(in, line))
    if (line.rfind("| ", 0) == 0) table.push_back(line);
  // Header, then one row per paper joint, then "all joints" and "whole body".
  ASSERT_EQ(table.size(), 1 + paper_joint_order().size() + 2);
  for (size_t k = 0; k < paper_joint_order().size(); ++k)
    EXPECT_EQ(table[1 + k].rfind("| " + paper_joint_order()[k] + " |", 0), 0u) << table[1 + k];
  EXPECT_NE(md.find("|---|---:|"), std::string::npos);
  EXPECT_NE(table.back().find("whole body"), std::string::npos);
  // The JSON carries the same numbers.
  const auto j = nlohmann::json::parse(validation_json(small_report()));
  EXPECT_EQ(j["joints"].size(), paper_joint_order().size());
  EXPECT_EQ(j["joints"][0]["joint"], "Head");
  EXPECT_EQ(j["test"]["frames"], 3920);
}

TEST(Validate, CommandWritesMarkdownAndJson) {
  if (!std::filesystem::exists(cmu_dir())) GTEST_SKIP() << "shared data not found: " << cmu_dir();
  const auto dir = std::filesystem::temp_directory_path() / ("vtmotion_validate_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto md = dir / "report.md";
  const std::string cmd = std::string(VTMOTION_CLI) + " validate --data " + cmu_dir().string() +
                          " --train-subjects 02,49 --test-subjects 10,16 --random 500 --seed 3 --threads 2 -o " + md.string() +
                          " --json > " + (dir / "out.json").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string text = read_all(md);
  EXPECT_NE(text.find("| Head |"), std::string::npos);
  EXPECT_NE(text.find("| RightToeBase |"), std::string::npos);
  const auto j = nlohmann::json::parse(read_all(dir / "out.json"));
  EXPECT_EQ(j["random"]["postures"], 500);
  EXPECT_EQ(j["train"]["files"], 27);
  // Overlapping subjects are refused.
  const std::string bad = std::string(VTMOTION_CLI) + " validate --data " + cmu_dir().string() +
                          " --train-subjects 07,08 --test-subjects 08 > /dev/null 2>&1";
  EXPECT_NE(std::system(bad.c_str()), 0);
  std::filesystem::remove_all(dir);
}
