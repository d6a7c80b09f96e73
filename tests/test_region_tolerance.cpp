// Tolerances of feasible regions: widening, the leave-one-subject-out fit, the model format (version 2,
// version 1 still read), the heat map's band and leave-one-subject-out validation on the real data.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "vtmotion/check.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/heatmap.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/region_penalty.hpp"
#include "vtmotion/validate.hpp"

using namespace vtmotion;
namespace fs = std::filesystem;

namespace {
const fs::path kShared = VTMOTION_SHARED_DIR;

std::size_t cell(const RegionModel& m, int z, int w) { return static_cast<std::size_t>(z) * m.omega_bins() + w; }
}  // namespace

TEST(RegionTolerance, WidenRegionCountsRowsAndWrapsOmega) {
  const RegionModel grid(2.0);  // 90 x 180
  std::vector<std::uint8_t> mask(90 * 180, 0);
  mask[cell(grid, 10, 0)] = 1;
  const auto wide = widen_region(mask, 90, 180, 1, 2);
  int n = 0;
  for (auto c : wide) n += c;
  EXPECT_EQ(n, 3 * 5);  // rows 9..11, columns 178, 179, 0, 1, 2
  for (int z : {9, 10, 11})
    for (int w : {178, 179, 0, 1, 2}) EXPECT_EQ(wide[cell(grid, z, w)], 1) << z << " " << w;
  EXPECT_EQ(wide[cell(grid, 12, 0)], 0);
  EXPECT_EQ(wide[cell(grid, 10, 3)], 0);
  EXPECT_EQ(wide[cell(grid, 10, 177)], 0);
  // Rows do not wrap over the pole.
  std::vector<std::uint8_t> pole(90 * 180, 0);
  pole[cell(grid, 0, 50)] = 1;
  const auto wp = widen_region(pole, 90, 180, 2, 0);
  n = 0;
  for (auto c : wp) n += c;
  EXPECT_EQ(n, 3);
  EXPECT_EQ(widen_region(mask, 90, 180, 0, 0), mask);
}

TEST(RegionTolerance, FitFindsTheWideningThatHoldsEachHeldOutPerson) {
  // Five people, each always at zeta cell 45 but at omega cells 10, 14, 18, 22, 26: each person's
  // cell is 4 columns (8 degrees) from the nearest other person's, so leave-one-out needs 8 degrees of
  // omega and no zeta tolerance.
  const RegionModel grid(2.0);
  std::vector<std::vector<std::uint64_t>> people;
  for (int s = 0; s < 5; ++s) {
    std::vector<std::uint64_t> c(90 * 180, 0);
    c[cell(grid, 45, 10 + 4 * s)] = 1000;
    people.push_back(c);
  }
  FeasibleRegionOptions region;
  region.smoothing_deg = 0;  // the core is then exactly the occupied cells
  region.mass = 1.0;
  const ToleranceFitResult r = fit_region_tolerance(people, grid, region);
  EXPECT_EQ(r.subjects, 5);
  EXPECT_EQ(r.subjects_reached, 5);
  EXPECT_DOUBLE_EQ(r.tolerance.zeta_deg, 0.0);
  EXPECT_DOUBLE_EQ(r.tolerance.omega_deg, 8.0);
  // The widened pooled core: cells 6..30 of row 45 (25 cells), 25 / 5 times the core's area.
  EXPECT_NEAR(r.share_of_sphere / r.core_share_of_sphere, 25.0 / 5.0, 1e-12);
  EXPECT_NEAR(r.core_share_of_sphere, 5 * cell_area_sr(2.0, 45) / (4 * M_PI), 1e-15);

  // Moving one person far away: 4 of 5 still suffice with subject_share 0.8, so the tolerance stays.
  people[4].assign(90 * 180, 0);
  people[4][cell(grid, 45, 120)] = 1000;
  ToleranceFitOptions four_of_five;
  four_of_five.subject_share = 0.8;
  EXPECT_DOUBLE_EQ(fit_region_tolerance(people, grid, region, four_of_five).tolerance.omega_deg, 8.0);
  ToleranceFitOptions all;
  all.subject_share = 1.0;
  // Then the far person (94 columns from cell 26, 88 the other way round from cell 32... nearest: 26 -> 94,
  // 10 -> 70 columns) needs 70 columns = 140 degrees.
  EXPECT_DOUBLE_EQ(fit_region_tolerance(people, grid, region, all).tolerance.omega_deg, 140.0);
  // Too few people: no tolerance.
  people.resize(2);
  EXPECT_TRUE(fit_region_tolerance(people, grid, region).tolerance.empty());
}

TEST(RegionTolerance, FeasibleRegionIsTheWidenedCore) {
  RegionModel m(2.0);
  JointHistogram& h = m.get_or_add("LeftLeg", {"LeftUpLeg", "Hips", "Spine"}, true);
  h.counts[cell(m, 30, 90)] = 50;
  FeasibleRegionOptions o;
  o.smoothing_deg = 0;
  o.mass = 1.0;
  const FeasibleRegion core(h, m, o);
  EXPECT_EQ(core.inside_cell_count(), 1);
  h.tolerance = {4.0, 6.0};
  const FeasibleRegion wide(h, m, o);
  EXPECT_EQ(wide.inside_cell_count(), 5 * 7);
  EXPECT_EQ(wide.core_inside(), core.inside());
  EXPECT_TRUE(wide.contains(30 * 2 + 1 + 4, 90 * 2 + 1 + 6));
  EXPECT_FALSE(wide.contains(30 * 2 + 1 + 6.5, 90 * 2 + 1));
  EXPECT_EQ(wide.distance_outside_deg(61, 181), 0.0);
  o.tolerance = false;
  EXPECT_EQ(FeasibleRegion(h, m, o).inside_cell_count(), 1);
  // The penalty's field is built from the widened mask.
  o.tolerance = true;
  const RegionDistanceField field(FeasibleRegion(h, m, o));
  EXPECT_TRUE(field.mask_contains(61 + 4, 181 + 6));
  EXPECT_LT(field.signed_distance_deg(direction_from_vector_torsion(61, 181)), 0.0);
}

TEST(RegionTolerance, FormatVersionTwoRoundTripsAndVersionOneIsStillRead) {
  RegionModel m(2.0);
  m.calibration = "rest-pose-1";
  JointHistogram& h = m.get_or_add("Head", {"Neck", "Spine1", "Spine"}, true);
  h.counts[cell(m, 80, 3)] = 7;
  const std::string v1 = region_model_to_json(m);
  EXPECT_NE(v1.find("\"version\": 1"), std::string::npos);  // no tolerance: still written as version 1
  EXPECT_TRUE(region_model_from_json(v1, "v1.json").find("Head")->tolerance.empty());
  h.tolerance = {2.0, 30.0};
  m.tolerance_fit.method = kToleranceMethod;
  m.tolerance_fit.share = 0.998;
  m.tolerance_fit.subject_share = 0.8;
  m.tolerance_fit.mass = 0.995;
  m.tolerance_fit.smoothing_deg = 2;
  m.tolerance_fit.subjects = {"02", "05", "07"};
  const std::string v2 = region_model_to_json(m);
  EXPECT_NE(v2.find("\"version\": 2"), std::string::npos);
  const RegionModel back = region_model_from_json(v2, "v2.json");
  EXPECT_EQ(back.find("Head")->tolerance, (RegionTolerance{2.0, 30.0}));
  EXPECT_EQ(back.tolerance_fit.subjects, m.tolerance_fit.subjects);
  EXPECT_EQ(back.tolerance_fit.method, kToleranceMethod);
  EXPECT_DOUBLE_EQ(back.tolerance_fit.share, 0.998);
  EXPECT_EQ(region_model_to_json(back), v2);
  // A newer version is refused with a message saying so; tolerances in a version-1 file are refused.
  std::string v3 = v2;
  v3.replace(v3.find("\"version\": 2"), 12, "\"version\": 4");
  try {
    region_model_from_json(v3, "v4.json");
    FAIL() << "version 4 accepted";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("format version 4 is not supported"), std::string::npos) << e.what();
  }
  std::string bad = v2;
  bad.replace(bad.find("\"version\": 2"), 12, "\"version\": 1");
  EXPECT_THROW(region_model_from_json(bad, "bad.json"), ParseError);
  std::string neg = v2;
  neg.replace(neg.find("\"omega_deg\": 30"), 15, "\"omega_deg\": -3");
  EXPECT_THROW(region_model_from_json(neg, "neg.json"), ParseError);
  // Merging keeps the larger tolerance per angle.
  RegionModel other(2.0);
  other.calibration = "rest-pose-1";
  other.get_or_add("Head", {"Neck", "Spine1", "Spine"}, true).tolerance = {6.0, 10.0};
  m.merge(other);
  EXPECT_EQ(m.find("Head")->tolerance, (RegionTolerance{6.0, 30.0}));
}

TEST(RegionTolerance, HeatmapDrawsTheBand) {
  HeatmapInput in;
  in.joint = "LeftLeg";
  in.counts.assign(90 * 180, 0);
  in.counts[30 * 180 + 90] = 9;
  in.core_inside.assign(90 * 180, 0);
  in.core_inside[30 * 180 + 90] = 1;
  in.inside = widen_region(in.core_inside, 90, 180, 1, 1);
  in.tolerance_label = "tolerance 2 deg zeta, 2 deg omega";
  const Heatmap hm = draw_heatmap(in);
  EXPECT_TRUE(hm.tolerance_band);
  EXPECT_NE(hm.svg.find("class=\"tolerance-band\""), std::string::npos);
  EXPECT_NE(hm.svg.find("class=\"tolerance-outline\""), std::string::npos);
  EXPECT_NE(hm.svg.find("tolerance 2 deg zeta"), std::string::npos);
  EXPECT_EQ(hm.outline_segments, 4);  // the core's single cell
  in.core_inside = in.inside;
  EXPECT_FALSE(draw_heatmap(in).tolerance_band);
}

TEST(RegionTolerance, MotionSubjectIsTheFileNamePrefix) {
  EXPECT_EQ(motion_subject("a/b/02_01.bvh"), "02");
  EXPECT_EQ(motion_subject("03_02.amc"), "03");
  EXPECT_EQ(motion_subject("Xia_normal.bvh"), "Xia");
  EXPECT_EQ(motion_subject("walk.bvh"), "walk");
}

TEST(RegionTolerance, LeaveOneSubjectOutOnWalks) {
  if (!fs::exists(kShared / "data" / "cmu-mb")) GTEST_SKIP() << "shared data not found at " << kShared;
  // Three walking subjects, a few trials each (fast): with the tolerance every held-out joint-frame
  // share is at least the cores' (the widened region contains the core), and the folds are per subject.
  std::vector<std::string> files;
  for (const char* f : {"07_01", "07_02", "08_01", "08_02", "16_15", "16_16"})
    files.push_back((kShared / "data" / "cmu-mb" / (std::string(f) + ".bvh")).string());
  const auto inputs = collect_motion_inputs(files);
  CrossValidationOptions o;
  o.random_postures = 500;
  o.tolerance.min_subjects = 2;
  o.threads = 2;
  const CrossValidationReport with = cross_validate_subjects(inputs, o);
  o.region.tolerance = false;
  const CrossValidationReport without = cross_validate_subjects(inputs, o);
  ASSERT_EQ(with.folds.size(), 3u);
  ASSERT_EQ(without.folds.size(), 3u);
  for (std::size_t s = 0; s < 3; ++s) {
    EXPECT_EQ(with.folds[s].walks.files, 2u) << with.folds[s].subject;
    EXPECT_EQ(with.folds[s].walks.frames, without.folds[s].walks.frames);
    EXPECT_GE(with.folds[s].walks.joint_inside, without.folds[s].walks.joint_inside) << with.folds[s].subject;
    EXPECT_GT(with.folds[s].walks.joint_frames, 0u);
  }
  EXPECT_EQ(with.folds[0].subject, "07");
  ASSERT_EQ(with.spread.size(), 18u);
  for (const auto& j : with.spread) {
    EXPECT_GE(j.share_of_sphere, j.core_share_of_sphere - 1e-15) << j.joint;
    EXPECT_GT(j.median_frame_sine, 0.0) << j.joint;
    EXPECT_EQ(j.subjects.size(), 3u);
  }
  const auto json = nlohmann::json::parse(cross_validation_json(with));
  EXPECT_EQ(json["subjects"].size(), 3u);
  EXPECT_EQ(json["subjects"][0]["walks"]["files"], 2);
  EXPECT_NE(cross_validation_markdown(with).find("| 07 | 2 |"), std::string::npos);
}
