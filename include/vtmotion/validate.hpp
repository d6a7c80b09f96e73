#pragma once
// Validation of learned feasible regions (issue 3, point 11): learn on some subjects, measure on others.
//
// - Held-out share: joint-frames of the test motions whose (zeta, omega) is inside the joint's region
//   (frames whose angles are undefined, NaN, are left out of the denominator), per joint and overall,
//   and the share of test frames with every joint inside (whole body).
// - Random share: postures with every rotation channel of every non-root joint uniform in [-180, 180)
//   (root position and rotation fixed at 0; they do not change any angle), on the skeleton of the first
//   test motion, seeded; per joint and for the whole body.
// - Feasible share of the (zeta, omega) square (plot area) and of the sphere (solid angle) per joint.
// - Left/right symmetry: for each Left* joint with a Right* twin, the Pearson correlation over cells of
//   its raw training histogram with the twin's mirrored in omega (column w -> omega_bins - 1 - w, i.e.
//   omega -> 360 - omega) and with the twin's unmirrored.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vtmotion/check.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/region_model.hpp"

namespace vtmotion {

// The CMU subject of a file name: the part before the first '_' ("02_01.bvh" -> "02"); "" when none.
std::string cmu_subject(const std::filesystem::path& file);
// Inputs whose subject is in `subjects` (all of them when `subjects` is empty), in input order.
std::vector<MotionInput> select_subjects(const std::vector<MotionInput>& inputs, const std::vector<std::string>& subjects);

struct ValidationOptions {
  int random_postures = 10000;
  std::uint64_t seed = 1;
  double bin_deg = 2.0;
  FeasibleRegionOptions region;
  int threads = 0;  // learning threads, 0 = all cores
  ReferenceTable table = ReferenceTable::conditioned;  // the frames learned and checked
};

struct JointValidation {
  std::string joint;
  std::uint64_t test_frames = 0;      // joint-frames with defined angles
  std::uint64_t test_inside = 0;
  std::uint64_t test_undefined = 0;   // NaN angles (degenerate), not counted
  std::uint64_t random_frames = 0;
  std::uint64_t random_inside = 0;
  double share_of_square = 0, share_of_sphere = 0;
  std::string twin;                   // right twin of a left joint, else ""
  double correlation_mirrored = 0, correlation_unmirrored = 0;  // raw counts, only when twin is set
  double smoothed_correlation_mirrored = 0, smoothed_correlation_unmirrored = 0;  // smoothed histograms
  double test_inside_share() const { return test_frames ? double(test_inside) / double(test_frames) : 0.0; }
  double random_inside_share() const { return random_frames ? double(random_inside) / double(random_frames) : 0.0; }
};

struct ValidationReport {
  std::vector<std::string> train_subjects, test_subjects;
  std::uint64_t train_files = 0, train_frames = 0, test_files = 0, test_frames = 0;
  std::uint64_t train_files_failed = 0, test_files_failed = 0;
  int random_postures = 0;
  std::uint64_t seed = 0;
  std::string random_skeleton;  // file whose skeleton the random postures use
  double bin_deg = 0, mass = 0, smoothing_deg = 0;
  std::vector<JointValidation> joints;  // model order: the paper's joints first
  // Overall shares: joint-frames inside / joint-frames (held-out, random); whole body: frames with every
  // checked joint inside / frames.
  std::uint64_t test_joint_frames = 0, test_joint_inside = 0, random_joint_frames = 0, random_joint_inside = 0;
  std::uint64_t test_body_frames = 0, test_body_inside = 0, random_body_frames = 0, random_body_inside = 0;
};

// Learns on `train`, measures on `test` (both non-empty; throws Error otherwise or when nothing could be
// learned or checked).
ValidationReport validate_regions(const std::vector<MotionInput>& train, const std::vector<MotionInput>& test,
                                  const ValidationOptions& options = {});

// The per-joint table in Markdown (one row per model joint, paper joints first, then the overall row),
// with a short header naming the split, counts and settings.
std::string validation_markdown(const ValidationReport& report);
// The same as plain text for a terminal.
std::string validation_text(const ValidationReport& report);
// The same as JSON (shares as fractions).
std::string validation_json(const ValidationReport& report);

// ---------------------------------------------------------------------------------------------
// Leave-one-subject-out cross-validation: for each person of the data, learn on everybody else (with
// the tolerance fitted on everybody else) and check that person, walks and all motions.

// The CMU walking trials of the shared data (file stems; from the data folders' READMEs): 02_01,
// 02_02, 05_01, 06_01, 07_01..07_12, 08_01..08_11, 10_04, the eight 16_*, 26_01, 27_01, 29_01, 32_01,
// 32_02, 49_01, and ASF/AMC 03_01, 03_02 (walk on uneven terrain).
const std::vector<std::string>& cmu_walk_trials();

struct CrossValidationOptions {
  double bin_deg = 2.0;
  FeasibleRegionOptions region;      // region.tolerance false: the cores alone (no tolerance fitted)
  ToleranceFitOptions tolerance;
  int threads = 0;
  std::vector<std::string> walks = cmu_walk_trials();  // file stems counted as walks
  int random_postures = 10000;       // on the all-subject model (0 = none)
  std::uint64_t seed = 1;
  std::vector<MotionInput> extra;    // other motions checked against the all-subject model (e.g. Xia)
  int sine_stride = 4;               // every n-th frame for the frame-sine statistics
  ReferenceTable table = ReferenceTable::conditioned;  // the frames learned and checked
};

struct InsideTally {
  std::uint64_t files = 0, frames = 0, frames_inside = 0, joint_frames = 0, joint_inside = 0;
  double frame_share() const { return frames ? double(frames_inside) / double(frames) : 0.0; }
  double joint_share() const { return joint_frames ? double(joint_inside) / double(joint_frames) : 0.0; }
};

struct MotionCheckSummary {
  std::string file;
  bool walk = false;
  InsideTally tally;
  std::string worst_joint;  // the joint most often outside ("" when none is)
  double worst_joint_outside_share = 0, worst_joint_max_distance_deg = 0;
};

struct SubjectFold {
  std::string subject;
  std::uint64_t train_files = 0, train_frames = 0;
  InsideTally walks, all;
  std::vector<InsideTally> joint_walks, joint_all;  // per CrossValidationReport::joints (files/frames unused)
  std::vector<MotionCheckSummary> motions;
};

struct JointSpread {
  std::string joint;
  double median_frame_sine = 0, p05_frame_sine = 0;  // sine of the angle between r2 - r3 and r1 - r2
  std::vector<std::string> subjects;
  std::vector<double> mean_zeta_deg, mean_omega_deg, omega_resultant;  // per subject (circular mean of omega)
  double zeta_spread_deg = 0, omega_spread_deg = 0;  // std of the subjects' mean zeta; circular std of their mean omega
  RegionTolerance tolerance;                          // fitted on all subjects
  int tolerance_subjects = 0, tolerance_subjects_reached = 0;
  double core_share_of_sphere = 0, share_of_sphere = 0;
  double random_inside_core = 0, random_inside = 0;  // share of random postures inside the core / widened region
};

struct CrossValidationReport {
  CrossValidationOptions options;
  std::vector<std::string> joints;        // model order
  std::vector<SubjectFold> folds;         // one per subject, sorted
  std::vector<JointSpread> spread;        // per joint, from the all-subject model
  std::uint64_t all_files = 0, all_frames = 0;
  std::string random_skeleton;
  double random_some_outside_core = 0, random_some_outside = 0;  // share of random postures with a joint outside
  std::vector<MotionCheckSummary> extra;  // checked against the all-subject model
  std::vector<std::string> failures;      // files that could not be read or checked
};

// Throws Error when fewer than two subjects could be learned.
CrossValidationReport cross_validate_subjects(const std::vector<MotionInput>& inputs, const CrossValidationOptions& options = {});
std::string cross_validation_markdown(const CrossValidationReport& report);
std::string cross_validation_json(const CrossValidationReport& report);

// Uniform random Euler postures on a skeleton: every rotation channel of every non-root joint uniform in
// [-180, 180), the root at rest, position channels at their offsets (what validate_regions uses).
MotionFile random_euler_postures(const Skeleton& skeleton, int count, std::uint64_t seed);

// Pearson correlation of two equally long count vectors; 0 when either is constant.
double pearson_correlation(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace vtmotion
