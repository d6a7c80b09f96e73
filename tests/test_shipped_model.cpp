// The shipped default model: readable, small, the paper's joints with Table I references, and exactly
// what the command in constraints/README.md rebuilds from the shared CMU data.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "vtmotion/learn.hpp"
#include "vtmotion/rest_calibration.hpp"
#include "vtmotion/vector_torsion.hpp"

using namespace vtmotion;
namespace fs = std::filesystem;

namespace {
const fs::path kShippedModel = fs::path(VTMOTION_SOURCE_DIR) / "constraints" / "default-model.json";
const fs::path kShared = VTMOTION_SHARED_DIR;
}  // namespace

TEST(ShippedModel, ReadableSmallAndTableI) {
  ASSERT_TRUE(fs::exists(kShippedModel)) << kShippedModel;
  EXPECT_LT(fs::file_size(kShippedModel), 1u << 20);
  const RegionModel m = read_region_model(kShippedModel);
  EXPECT_EQ(m.bin_deg(), 2.0);
  EXPECT_EQ(m.calibration, kRestCalibrationName);  // check and plot --overlay then calibrate too
  const auto& table = paper_reference_table();
  ASSERT_EQ(m.joints.size(), table.size());
  for (std::size_t k = 0; k < table.size(); ++k) {
    EXPECT_EQ(m.joints[k].joint, table[k].joint);
    EXPECT_EQ(m.joints[k].refs, table[k].refs) << table[k].joint;
    // Undefined angles (omega with collinear references away from the poles) are not counted: only
    // the toes have any (a straight knee makes LeftUpLeg, LeftLeg, LeftFoot collinear).
    EXPECT_LE(m.joints[k].total(), m.provenance.frames) << table[k].joint;
    EXPECT_GT(m.joints[k].total(), m.provenance.frames * 99 / 100) << table[k].joint;
    if (table[k].joint.find("ToeBase") == std::string::npos) {
      EXPECT_EQ(m.joints[k].total(), m.provenance.frames) << table[k].joint;
    }
  }
  EXPECT_GT(m.provenance.frames, 50000u);
  EXPECT_EQ(m.provenance.files_failed, 0u);
  EXPECT_EQ(default_model_path(fs::path(VTMOTION_SOURCE_DIR) / "build" / "vtmotion").value_or(""), kShippedModel)
      << "(unless VTMOTION_MODEL is set)";
}

TEST(ShippedModel, RebuildsFromSharedData) {
  if (!fs::exists(kShared / "data" / "cmu-mb")) GTEST_SKIP() << "shared data not found at " << kShared;
  ASSERT_TRUE(fs::exists(kShippedModel));
  const RegionModel shipped = read_region_model(kShippedModel);
  // The command of constraints/README.md: vtmotion learn <shared>/data/cmu-mb <shared>/data/cmu-asfamc
  const auto inputs = collect_motion_inputs({(kShared / "data" / "cmu-mb").string(), (kShared / "data" / "cmu-asfamc").string()});
  const LearnResult rebuilt = learn_regions(inputs, {});
  EXPECT_EQ(rebuilt.model.provenance.frames, shipped.provenance.frames);
  EXPECT_EQ(rebuilt.model.provenance.files, shipped.provenance.files);
  EXPECT_EQ(rebuilt.model.provenance.files_failed, shipped.provenance.files_failed);
  EXPECT_EQ(rebuilt.model.profile, shipped.profile);
  EXPECT_EQ(rebuilt.model.calibration, shipped.calibration);
  ASSERT_EQ(rebuilt.model.joints.size(), shipped.joints.size());
  for (std::size_t k = 0; k < shipped.joints.size(); ++k) {
    EXPECT_EQ(rebuilt.model.joints[k].joint, shipped.joints[k].joint);
    EXPECT_EQ(rebuilt.model.joints[k].refs, shipped.joints[k].refs);
    EXPECT_TRUE(rebuilt.model.joints[k].counts == shipped.joints[k].counts) << shipped.joints[k].joint;
    EXPECT_EQ(rebuilt.model.joints[k].tolerance, shipped.joints[k].tolerance) << shipped.joints[k].joint;
  }
  EXPECT_EQ(rebuilt.model.tolerance_fit.subjects, shipped.tolerance_fit.subjects);
  EXPECT_EQ(rebuilt.model.tolerance_fit.method, shipped.tolerance_fit.method);
}

TEST(ShippedModel, HasTolerancesFittedOnEveryPerson) {
  const RegionModel m = read_region_model(kShippedModel);
  EXPECT_EQ(m.tolerance_fit.method, kToleranceMethod);
  // The 14 CMU subjects of cmu-mb and cmu-asfamc (02 and 49 are in both).
  EXPECT_EQ(m.tolerance_fit.subjects, (std::vector<std::string>{"01", "02", "03", "05", "06", "07", "08", "10", "16", "26",
                                                                "27", "29", "32", "49"}));
  for (const auto& h : m.joints) {
    EXPECT_GE(h.tolerance.zeta_deg, 0.0) << h.joint;
    EXPECT_LE(h.tolerance.zeta_deg, 20.0) << h.joint;
    EXPECT_LE(h.tolerance.omega_deg, 180.0) << h.joint;
    EXPECT_EQ(std::fmod(h.tolerance.omega_deg, m.bin_deg()), 0.0) << h.joint;
  }
}
