// The shipped models: readable, small, the paper's joints with the conditioned table's references (the
// default) and with Table I's (paper-model.json), and exactly what the commands in constraints/README.md
// rebuild from the shared CMU data.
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
const fs::path kPaperModel = fs::path(VTMOTION_SOURCE_DIR) / "constraints" / "paper-model.json";
const fs::path kShared = VTMOTION_SHARED_DIR;
}  // namespace

void expect_table(const RegionModel& m, ReferenceTable table) {
  const auto& rows = reference_table_rows(table);
  ASSERT_EQ(m.joints.size(), rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(m.joints[k].joint, rows[k].joint);
    EXPECT_EQ(m.joints[k].refs, rows[k].refs) << rows[k].joint;
    EXPECT_LE(m.joints[k].total(), m.provenance.frames) << rows[k].joint;
  }
  EXPECT_EQ(model_reference_table(m), table);
  EXPECT_EQ(m.reference_table, to_string(table));
}

TEST(ShippedModel, ReadableSmallAndConditioned) {
  ASSERT_TRUE(fs::exists(kShippedModel)) << kShippedModel;
  EXPECT_LT(fs::file_size(kShippedModel), 1u << 20);
  const RegionModel m = read_region_model(kShippedModel);
  EXPECT_EQ(m.bin_deg(), 2.0);
  EXPECT_EQ(m.calibration, kRestBoneCalibrationName);  // check and plot --overlay then calibrate too
  expect_table(m, ReferenceTable::conditioned);
  // The one rule for undefined torsion leaves no frame of the training data out, except the hands' (a
  // forearm along its clavicle): the frames are well conditioned.
  // (measured: all but 233 Head frames and 6 or fewer of the Neck, RightArm and hands, of 70,142).
  for (const auto& h : m.joints) EXPECT_GT(h.total(), m.provenance.frames * 995 / 1000) << h.joint;
  EXPECT_GT(m.provenance.frames, 50000u);
  EXPECT_EQ(m.provenance.files_failed, 0u);
  EXPECT_EQ(default_model_path(fs::path(VTMOTION_SOURCE_DIR) / "build" / "vtmotion").value_or(""), kShippedModel)
      << "(unless VTMOTION_MODEL is set)";
}

TEST(ShippedModel, PaperModelFollowsTableI) {
  ASSERT_TRUE(fs::exists(kPaperModel)) << kPaperModel;
  EXPECT_LT(fs::file_size(kPaperModel), 1u << 20);
  const RegionModel m = read_region_model(kPaperModel);
  EXPECT_EQ(m.calibration, kRestCalibrationName);
  expect_table(m, ReferenceTable::paper);
  // Table I's nearly collinear Hips-Spine-Spine1 frame: the rule leaves out several percent of the
  // Arms', UpLegs' and Neck's frames (below kUndefinedFrameDeg).
  for (const char* j : {"LeftArm", "LeftUpLeg", "Neck"}) {
    const JointHistogram* h = m.find(j);
    ASSERT_NE(h, nullptr);
    EXPECT_LT(h->total(), m.provenance.frames * 99 / 100) << j;
    EXPECT_GT(h->total(), m.provenance.frames * 90 / 100) << j;
  }
  EXPECT_EQ(default_model_path(fs::path(VTMOTION_SOURCE_DIR) / "build" / "vtmotion", ReferenceTable::paper).value_or(""),
            kPaperModel);
}

void expect_rebuilds(const fs::path& shipped_path, ReferenceTable table) {
  ASSERT_TRUE(fs::exists(shipped_path));
  const RegionModel shipped = read_region_model(shipped_path);
  // The commands of constraints/README.md: vtmotion learn <shared>/data/cmu-mb <shared>/data/cmu-asfamc [--table paper]
  const auto inputs = collect_motion_inputs({(kShared / "data" / "cmu-mb").string(), (kShared / "data" / "cmu-asfamc").string()});
  LearnOptions o;
  o.table = table;
  const LearnResult rebuilt = learn_regions(inputs, o);
  EXPECT_EQ(rebuilt.model.provenance.frames, shipped.provenance.frames);
  EXPECT_EQ(rebuilt.model.provenance.files, shipped.provenance.files);
  EXPECT_EQ(rebuilt.model.provenance.files_failed, shipped.provenance.files_failed);
  EXPECT_EQ(rebuilt.model.profile, shipped.profile);
  EXPECT_EQ(rebuilt.model.calibration, shipped.calibration);
  EXPECT_EQ(rebuilt.model.reference_table, shipped.reference_table);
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

TEST(ShippedModel, RebuildsFromSharedData) {
  if (!fs::exists(kShared / "data" / "cmu-mb")) GTEST_SKIP() << "shared data not found at " << kShared;
  expect_rebuilds(kShippedModel, ReferenceTable::conditioned);
  expect_rebuilds(kPaperModel, ReferenceTable::paper);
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
