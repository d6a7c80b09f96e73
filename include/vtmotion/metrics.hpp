#pragma once
// Retargeting quality (DOMAIN.md section 6), measured from a source file and an output file only, never
// from a solver's state, so that any retarget (ours or another tool's) can be scored and another program
// can recompute the figures.
//
// Reading real files: the cgspeed T-pose frame 0 is detected and left out; the up axis of each file is the
// mean head-minus-ankles direction; lengths are in each file's own leg length L (rest thigh + shin, mean of
// both sides) and body height H (rest bone lengths summed ankle -> hips -> head); the output's frame k is
// compared with the source at time k * dt_out + offset (linear interpolation between source frames; the
// offset is given, or searched over +-0.25 s); the output's up axis is turned onto the source's, and its
// heading by the multiple of 90 degrees nearest the difference at the first compared frame (rigs face
// other ways by convention; exact alignment is an option): the angle applied and the residual heading
// error are reported, so a real turn of the whole motion shows.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "vtmotion/bvh.hpp"
#include "vtmotion/foot_contact.hpp"
#include "vtmotion/humanoid.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/skeleton.hpp"
#include "vtmotion/statistics.hpp"  // percentile

namespace vtmotion {

struct FeasibleRegions;  // check.hpp

inline constexpr double kNotMeasured = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------------
// Thresholds of DOMAIN 6.

// The contact rule's thresholds (foot_contact.hpp: one rule for the solver, score, view and summaries).
using ContactThresholds = FootContactOptions;

// ---------------------------------------------------------------------------------------------
// A motion file prepared for measuring.

// How the root's position channels combine with its OFFSET. Standard BVH: channels replace the OFFSET.
// iClone's CC_Base_Hip-rooted files mean OFFSET + channels (three.js reads them so). `automatic` adds
// when the root has a non-zero OFFSET along the up axis and adding brings the feet's lowest heights (5th
// percentile) nearer the origin's level than replacing does.
enum class RootOffsetReading { replace, add, automatic };

struct MeasureOptions {
  const RigProfile* profile = nullptr;  // force a rig profile; nullptr = the best built-in
  RootOffsetReading root_offset = RootOffsetReading::automatic;
  bool detect_tpose = true;  // leave out an added T-pose frame 0 (cgspeed files)
};

// Canonical joints a measured motion must have: Hips, Head, both UpLeg, Leg and Foot.
struct MeasuredMotion {
  std::string name;         // file name (for messages)
  MotionFile file;          // as read (root position channels adjusted when the root OFFSET was added)
  HumanoidMapping mapping;  // canonical names
  bool root_offset_added = false;
  bool tpose_dropped = false;  // frame 0 (and maybe 1) are added rest frames, left out
  std::string tpose_reason;    // the figures of the test, for people
  int first_frame = 0;         // first motion frame (0; 1 after a T-pose; 2 after cmu-mb/07_12's two rest frames)
  double frame_time = 0;       // seconds
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();  // unit
  std::string up_axis;         // "+Y", "-Z", ... or "(x, y, z)" when not along a coordinate axis
  double leg_length = 0;       // L, file units
  double height = 0;           // H, file units
  // World positions, frame_count x joint_count, every frame (the T-pose frame included).
  std::vector<Eigen::Vector3d> positions;
  // Per side (0 left, 1 right), per frame: the lowest height (along up) of the foot and everything below
  // it (toes, end sites).
  std::array<std::vector<double>, 2> sole_height;
  // Per side, per frame: the world position of the hand's first End Site (empty when it has none).
  std::array<std::vector<Eigen::Vector3d>, 2> hand_end;
  // Canonical joint indices (-1 when not mapped).
  int hips = -1, head = -1, neck = -1, spine1 = -1;
  std::array<int, 2> upleg{-1, -1}, leg{-1, -1}, ankle{-1, -1}, toe{-1, -1}, arm{-1, -1}, forearm{-1, -1},
      hand{-1, -1};

  int frame_count() const { return file.motion.frame_count; }
  int motion_frames() const { return frame_count() - first_frame; }
  int joint_count() const { return file.skeleton.joint_count(); }
  const Eigen::Vector3d& position(int frame, int joint) const {
    return positions[static_cast<std::size_t>(frame) * joint_count() + joint];
  }
  double height_of(const Eigen::Vector3d& p) const { return p.dot(up); }
  Eigen::Vector3d horizontal(const Eigen::Vector3d& p) const { return p - p.dot(up) * up; }
};

// Maps, checks and measures a motion: throws Error naming the file when it is not a humanoid the
// profiles map (listing the missing canonical joints), when a world position is not finite (naming the
// frame and joint), or when it has fewer than 4 motion frames.
MeasuredMotion measure_motion(MotionFile file, const MeasureOptions& options = {});
// Reads a BVH file, or "SKELETON.asf MOTION.amc" given as two paths, then measure_motion.
MeasuredMotion read_measured_motion(const std::vector<std::string>& inputs, const MeasureOptions& options = {});


// ---------------------------------------------------------------------------------------------
// Contacts (on the source).

struct FootJointContacts {
  std::string joint;     // canonical: LeftFoot, LeftToeBase, RightFoot, RightToeBase
  int joint_index = -1;  // in the skeleton
  int side = 0;          // 0 left, 1 right
  bool toe = false;
  double floor = 0;      // the floor of this joint type (height along up, file units)
  std::vector<char> contact;  // per frame (all frames; the T-pose frame is never in contact)
  double share = 0;      // of the motion frames
};

struct Contacts {
  double height_threshold = 0, speed_threshold = 0;  // file units, file units per second
  double ankle_floor = kNotMeasured, toe_floor = kNotMeasured, sole_floor = kNotMeasured;  // file units, heights along up
  std::vector<FootJointContacts> joints;              // ankles, then toes where the rig has them
  std::array<std::vector<char>, 2> foot;              // per side: ankle or toe in contact
  std::array<double, 2> foot_share{0, 0};             // share of the motion frames
};
// The contact rule of DOMAIN 6 (detect_foot_contacts) on the motion's ankles and toes, the frames before
// first_frame left out.
Contacts detect_contacts(const MeasuredMotion& motion, const ContactThresholds& thresholds = {});

// Runs of contact flags: contact_runs (foot_contact.hpp).

// Plant drift and sliding of one motion over given contact flags (frames of that motion).
struct PlantFigures {
  int runs = 0;
  double drift_mean = kNotMeasured, drift_max = kNotMeasured;      // in L of the motion
  int contact_steps = 0;  // steps between consecutive contact frames of a joint
  // Horizontal speed during contacts, H per second: each step between consecutive frames both in
  // contact, divided by the frame time.
  double sliding_mean = kNotMeasured, sliding_p95 = kNotMeasured;
};
// flags[j] belongs to joints[j] (skeleton indices), one flag per frame of `motion`.
PlantFigures plant_figures(const MeasuredMotion& motion, const std::vector<int>& joints,
                           const std::vector<std::vector<char>>& flags);

// ---------------------------------------------------------------------------------------------
// Scoring an output against its source.

// How the output's heading is turned onto the source's at the first compared frame (DOMAIN 6).
enum class HeadingAlignment {
  quarter_turns,  // by the multiple of 90 degrees nearest the difference (default): a real turn shows
  exact,          // by the difference itself: a turn of the whole motion is hidden
};

// Above this mean pose angle (degrees, over the thigh, shin, upper arm and forearm bones) two files are
// warned to be different motions: real retargets of the benchmark stay below 12.2 degrees (the worst,
// short arms with absolute hands on the cartwheel), two walks of two people give 21.9.
inline constexpr double kSameMotionPoseBoundDeg = 18.0;

struct ScoreOptions {
  MeasureOptions source, output;
  HeadingAlignment heading = HeadingAlignment::quarter_turns;
  std::optional<double> time_offset;  // seconds; nullopt: searched
  double offset_search_seconds = 0.25;
  const Skeleton* target = nullptr;   // bone-length reference (its offsets by joint name); nullptr: the output's own
  const RegionModel* model = nullptr;   // outside share; nullptr: not measured
  const RegionModel* model2 = nullptr;  // a second judge (a model learned from other data)
  std::string model_name, model2_name;  // for reports
  // The models' regions when already built (score_pairs builds them once); nullptr: built per call.
  const FeasibleRegions* regions = nullptr;
  const FeasibleRegions* regions2 = nullptr;
  ContactThresholds contacts;
};

struct MotionSummary {
  std::string file, profile;
  int frames = 0, motion_frames = 0;
  double frame_time = 0;
  bool tpose_dropped = false, root_offset_added = false;
  int first_frame = 0;      // frames before it are added rest frames (the cgspeed T-pose)
  std::string tpose_check;  // the T-pose test's figures
  std::string up_axis;
  double leg_length = 0, height = 0;
};

struct BoneGroupFidelity {
  std::string group;  // thigh, shin, foot, upper arm, forearm, hand, spine, neck-head
  int samples = 0;    // bone-frames
  double mean_deg = kNotMeasured, p95_deg = kNotMeasured;
};

struct OutsideFigures {
  std::string model;
  int joints = 0;                  // joints checked on both
  long long joint_frames = 0;      // compared joint-frames with defined angles on both
  double output_share = kNotMeasured, source_share = kNotMeasured, newly_outside_share = kNotMeasured;
  std::vector<std::string> joint_names;
  std::vector<double> joint_output_share, joint_source_share, joint_newly_outside_share;
};

struct ScoreResult {
  MotionSummary source, output;
  double time_offset = 0;          // seconds: output frame k is the source at k * dt_out + time_offset
  bool time_offset_searched = false;
  double heading_deg = 0;          // rotation about the source's up applied to the output
  // Residual heading error: mean over the compared frames of the angle between the source's heading and the
  // aligned output's (degrees; NaN when no frame defines both headings).
  double heading_error_deg = kNotMeasured;
  int first_output_frame = 0, compared_frames = 0;
  // Contacts on the source.
  std::array<double, 2> contact_share{0, 0};  // left, right foot: share of source motion frames
  double source_floor = kNotMeasured;                 // the source's sole floor (file units)
  // Plant drift and sliding: of the output (output L, H) over the source's contacts at its times, and of
  // the source itself (source L, H) over its own frames.
  PlantFigures output_plant, source_plant;
  // Penetration: per compared frame, the depth of the output's lowest foot point (joints and end sites
  // of both feet) below the source's sole floor (5th percentile of those points) scaled by the leg-length
  // ratio; mean and max over frames, in H of the output.
  double penetration_mean = kNotMeasured, penetration_max = kNotMeasured;
  double output_floor = kNotMeasured;  // the scaled source sole floor (output units, along up)
  // Floor offset: the output's toe level (5th percentile of both toe joints' heights over the compared
  // frames; the ankles on rigs without toes) minus the source's toe floor scaled, in H of the output.
  double floor_offset = kNotMeasured;
  double floor_offset_sole = kNotMeasured;  // the same with the lowest foot points (end sites included)
  double hands_error_mean = kNotMeasured, hands_error_max = kNotMeasured;  // in H of the output
  double head_error_mean = kNotMeasured, head_error_max = kNotMeasured;
  double bone_length_error = kNotMeasured;  // in H of the output
  std::string bone_length_worst_joint;
  std::vector<BoneGroupFidelity> pose;
  std::vector<OutsideFigures> outside;  // one per model given
  double jerk_output = kNotMeasured, jerk_source = kNotMeasured, jerk_ratio = kNotMeasured;  // H per second cubed
  std::vector<std::string> notes;  // what people should know (no contacts on a foot, ...)
  // Figures that may mislead: the best time offset at the edge of its search window, a pose error above
  // kSameMotionPoseBoundDeg (not the same motion), an input that fails the humanoid test.
  std::vector<std::string> warnings;
};

ScoreResult score_motion(const MeasuredMotion& source, const MeasuredMotion& output, const ScoreOptions& options = {});
// Reads both files (BVH, or "SKELETON.asf MOTION.amc") and scores.
ScoreResult score_files(const std::vector<std::string>& source, const std::vector<std::string>& output,
                        const ScoreOptions& options = {});

// Many pairs (for the benchmark): threads 0 = all cores. A pair that fails has ok false and its error.
struct ScorePair {
  std::vector<std::string> source, output;  // as score_files takes them
  std::string label;                         // free text carried into the row
};
struct ScoreRow {
  ScorePair pair;
  bool ok = false;
  std::string error;
  ScoreResult result;
};
std::vector<ScoreRow> score_pairs(const std::vector<ScorePair>& pairs, const ScoreOptions& options = {}, int threads = 0);

// Every figure of a result as (column, value) in a fixed order (CSV columns; NaN where not measured).
std::vector<std::pair<std::string, double>> score_columns(const ScoreResult& result);
// The result as JSON text (NaN as null).
std::string score_json(const ScoreResult& result, int indent = 2);

}  // namespace vtmotion
