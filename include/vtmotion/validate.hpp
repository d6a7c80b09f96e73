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

// Pearson correlation of two equally long count vectors; 0 when either is constant.
double pearson_correlation(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace vtmotion
