#pragma once
// Regions from motions: learning a RegionModel from many files (thread pool, shards); checking a
// motion against a model is in check.hpp. The angle pipeline: parse, map_humanoid, canonical references (the paper's
// Table I on any mapped rig), forward kinematics, frame_angles, histogram.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vtmotion/bvh.hpp"
#include "vtmotion/humanoid.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace vtmotion {

// One motion to learn from: a BVH file, or an AMC file with its ASF skeleton.
struct MotionInput {
  std::filesystem::path motion;    // .bvh or .amc
  std::filesystem::path skeleton;  // the .asf of an .amc ("" for BVH, or when none was found)
};

// Expands command-line inputs into motions, sorted by path and without duplicates:
//  - a file: .bvh (any other extension is read as BVH too), or .amc (paired as below); an .asf given
//    explicitly is the skeleton of explicit .amc files that have no subject .asf beside them;
//  - a directory: recursively every *.bvh and *.amc (case-insensitive);
//  - "@LIST": a text file with one path (file or directory) per line; blank lines and lines starting
//    with '#' are skipped; relative paths are relative to the list file's folder.
// An .amc pairs with the .asf in its folder named by the subject prefix before the first '_'
// (02_01.amc -> 02.asf), else with an .asf given explicitly, else with the folder's only .asf unless the
// subject is a number (CMU naming: 03_01.amc never pairs with 02.asf); when there is none the input
// keeps an empty skeleton and fails when learned. Throws Error for a path that does not exist or an unreadable list.
std::vector<MotionInput> collect_motion_inputs(const std::vector<std::string>& arguments);

// Inputs i (0-based, in the given order) with i % count == index - 1; index is 1-based ("--shard K/N").
// Throws Error unless 1 <= index <= count.
std::vector<MotionInput> shard_inputs(const std::vector<MotionInput>& inputs, int index, int count);
// Parses "K/N". Throws Error.
std::pair<int, int> parse_shard(const std::string& text);

// Reads one input (BVH or ASF+AMC). Throws ParseError / Error.
MotionFile load_motion_input(const MotionInput& input);

// The joints a model describes on a mapped skeleton: the paper's 18 joints with the references of
// Table I (canonical_reference_joints), and with `all_joints` every other analysed joint too
// (vector_torsion.hpp's analysed_joints), named by joint_labels (the canonical name where mapped, else
// the rig's own name; references named the same way).
struct ModelJoint {
  std::string name;
  std::array<std::string, 3> ref_names;
  ReferenceJoints refs;  // indices into the skeleton
};
std::vector<ModelJoint> model_joints(const Skeleton& skeleton, const HumanoidMapping& mapping, bool all_joints,
                                     ReferenceTable table = ReferenceTable::conditioned);
// The joints of a model on a mapped skeleton, each with the model's own references (a model says which
// reference table it was learned with through the references it stores), in model order: what check,
// score, the sampler, the solver's penalty and the viewer judge. A model joint is left out (appended to
// `missing` with the reason) when the skeleton lacks it or one of its references (names as joint_labels
// gives them), when two of them coincide, or when the joint has zero length or is a root.
struct MissingJoint {
  std::string joint;
  std::string reason;  // "no joint maps to Head", "its reference Neck is not on this rig", ...
};
std::vector<ModelJoint> model_joints_of(const Skeleton& skeleton, const HumanoidMapping& mapping, const RegionModel& model,
                                        std::vector<MissingJoint>* missing = nullptr);
// The table a model's references follow: the one whose rows equal the model's paper joints (nullopt when
// the model follows neither, e.g. a profile's overrides).
std::optional<ReferenceTable> model_reference_table(const RegionModel& model);

// Adds every frame of a motion to the model (joints added as needed), with the angles calibrated when
// the model's calibration says so (on a rig whose rest pose is not standing, uncalibrated). Returns the
// number of frames.
// Throws Error when the mapping yields no analysed joint (not a humanoid the profiles know) or when a
// joint's references differ from those already in the model; the model is then unchanged.
std::uint64_t add_motion_to_model(RegionModel& model, const MotionFile& motion, const HumanoidMapping& mapping,
                                  bool all_joints = false, ReferenceTable table = ReferenceTable::conditioned);

struct LearnFileReport {
  std::string input;    // the motion's path
  bool ok = false;
  std::string error;    // what() of the failure
  std::uint64_t frames = 0;
  std::string profile;  // the rig profile that mapped it
  std::size_t done = 0, total = 0;  // files finished so far / to do
};

struct LearnOptions {
  double bin_deg = 2.0;
  int threads = 0;                     // 0 = all cores (std::thread::hardware_concurrency)
  const RigProfile* profile = nullptr; // force a profile; nullptr = the best built-in per file
  bool all_joints = false;             // see analysed_joints (keep false for models shared across rigs)
  ReferenceTable table = ReferenceTable::conditioned;  // the frames the angles are measured in
  // Learn calibrated angles (rest_calibration.hpp; the model's calibration is set to
  // kRestCalibrationName). false: Table I's frames as they are, the paper's raw angles.
  bool rest_calibration = true;
  // Fit each joint's tolerance by leave-one-subject-out over the people of the inputs (motion_subject;
  // region_model.hpp's fit_region_tolerance) with `region` and `tolerance`. false: regions are the
  // cores alone (the paper's), the model is written as format version 1.
  bool fit_tolerance = true;
  FeasibleRegionOptions region;
  ToleranceFitOptions tolerance;
  // Called after every file, one call at a time (from the worker threads).
  std::function<void(const LearnFileReport&)> on_file;
};

struct LearnResult {
  RegionModel model;
  std::vector<std::string> subjects;              // the people learned from, sorted
  std::vector<RegionModel> subject_models;        // one per subject (same order), kept for reports
  std::vector<ToleranceFitResult> tolerances;     // per joint of model (empty without fit_tolerance)
  std::uint64_t files_ok = 0, files_failed = 0, frames = 0;
  std::vector<LearnFileReport> failures;  // in input order
};

// Learns from all inputs: a pool of worker threads takes files one at a time (one file in memory per
// thread), each worker adds to its own model, the workers' models are merged at the end. Files that
// fail are reported and skipped. The result does not depend on the thread count or scheduling: joints
// are ordered paper joints first (paper_joint_order), then canonical_joint_names order, then by name;
// provenance.inputs lists the files learned in input order. Date and tool version are set.
LearnResult learn_regions(const std::vector<MotionInput>& inputs, const LearnOptions& options = {});

// The person a motion belongs to, as CMU names its files: the file name's part before the first '_'
// ("02_01.bvh" and "02_01.amc" -> "02"), else the whole stem ("Xia_normal" -> "Xia", "walk" -> "walk").
std::string motion_subject(const std::filesystem::path& motion);

// Sorts a model's joints as learn_regions does (paper joints first).
void sort_model_joints(RegionModel& model);
// Current UTC time as ISO 8601 ("2026-01-02T03:04:05Z").
std::string utc_timestamp();

}  // namespace vtmotion
