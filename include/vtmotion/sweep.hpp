#pragma once
// The paper's Section V for any analysed joint of any supported rig: one joint's (zeta, omega) moved
// along a straight line across its heat map, every other joint's local rotation kept; the postures as
// BVH, a filmstrip of them (the paper's Fig. 4), the joint's heat map with the points numbered (Fig. 5),
// each point labelled inside or outside its feasible region by `check`'s own decision on the written file.
//
// What moves. (zeta, omega) of joint v fix the direction of x(v) - x(r1) in the frame of its references
// (vector_torsion.hpp), so the joint that turns is v's parent p: its world rotation is turned by the
// smallest rotation (about x(p)) that takes x(v) onto the ray from x(r1) in the new direction; p's
// local rotation is rewritten as Euler angles in p's channel order (the triple nearest the original),
// and every other channel of the frame is kept. v's descendants follow rigidly. On the CMU rig,
// RightForeArm (the elbow) moves by turning RightArm (the shoulder): the whole arm swings, bent as it was.
// A joint whose references would move with p (e.g. Spine on a rig whose Spine hangs off the root) cannot
// be swept this way and is refused.
//
// The numbers. Requested and measured (zeta, omega) are in the model's convention, the one `check` and
// `plot` use on the same file: with a calibrated model (the shipped one, rest_calibration.hpp) Table I's
// frames are rotated onto the CMU rig's by a constant per-rig rotation (the identity on CMU subject 02);
// with a model of raw angles they are the paper's raw angles. The postures are placed with the calibration
// `check` uses on the written file, which is the input's: the rest pose's, or on rigs whose rest pose is
// not a standing posture that of frame 0, which the written files then start with (first_step_frame).
// The placement is repeated (placement_passes) should the written file's calibration still differ.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "vtmotion/bvh.hpp"
#include "vtmotion/check.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/humanoid.hpp"
#include "vtmotion/region_model.hpp"

namespace vtmotion {

// A request that cannot be met because of what was asked (unknown joint, frame out of range, a value out
// of range): the CLI reports it as bad usage.
class SweepRequestError : public Error {
 public:
  using Error::Error;
};

struct SweepRequest {
  std::string joint;  // a canonical name (humanoid.hpp) or the file's own joint name
  int frame = 0;      // the posture: this frame of the file
  // (zeta, omega) in degrees, zeta in [0, 180], omega in [0, 360]; nullopt = the posture's own angles.
  std::optional<std::array<double, 2>> from, to;
  int steps = 6;  // postures along the line, from and to included (2..kMaxSweepSteps)
  const RigProfile* profile = nullptr;  // force a profile; nullptr = the best built-in
  bool humanoid_test = true;            // as CheckOptions::humanoid_test
  FeasibleRegionOptions region;         // as check's --mass / --smoothing
};
inline constexpr int kMaxSweepSteps = 200;

enum class SweepLabel { inside, outside, undefined, no_region };
const char* to_string(SweepLabel label);

struct SweepStep {
  double requested_zeta = 0, requested_omega = 0;  // on the line
  double measured_zeta = 0, measured_omega = 0;    // recomputed from the written BVH (NaN: undefined)
  double raw_zeta = 0, raw_omega = 0;              // the same, Table I's frame without calibration
  SweepLabel label = SweepLabel::no_region;        // check's decision on the written file
  double distance_outside_deg = 0;                 // as check reports it (0 inside)
  // FeasibleRegion::signed_distance_deg: negative inside (how far from the nearest outside cell), the
  // distance outside otherwise; NaN without a region.
  double signed_distance_deg = 0;
  bool in_core = false;  // inside the region's core, not only in its tolerance band
  double error_deg = 0;  // great-circle angle between requested and measured directions (NaN: undefined)
  std::vector<std::string> other_joints_outside;   // other model joints outside in this posture
  std::array<double, 3> turned_euler_deg{};        // the turned joint's new channel values (listed order)
};

struct SweepResult {
  std::string joint;                 // model name (canonical where mapped)
  std::string rig_joint;             // the file's name of it
  std::string turned_joint;          // the file's joint whose rotation turns (v's parent)
  std::array<std::string, 3> refs;   // model names of r1, r2, r3
  std::string profile;               // rig profile used
  std::string convention;            // how the numbers are measured, for people
  std::string calibration;           // check's calibration text on the written file
  int placement_passes = 0;          // placements until the written file's calibration agreed
  bool calibration_agrees = true;    // false: the last pass still changed the calibration
  int frame = 0;                     // the posture's frame in the input
  double pose_zeta = 0, pose_omega = 0;  // the joint in the input posture (check's convention on the input)
  SweepLabel pose_label = SweepLabel::no_region;
  bool has_region = false;           // the model has a region for this joint
  std::vector<SweepStep> steps;
  // Joints whose (zeta, omega) change with the turn (their quadruple holds a joint that moves), model
  // names; every other analysed joint keeps its angles.
  std::vector<std::string> moved_joints;
  // Where step 1 is in the written files: 0, or 1 on rigs whose rest pose is not a standing posture
  // (CC_Base, Bandai Namco), where check calibrates a file from its frame 0 and the humanoid test looks
  // at it: there every written BVH starts with the input's frame 0, so check measures the written file
  // as it measures the input.
  int first_step_frame = 0;
  MotionFile written;                // the postures as written (re-read from `bvh`): one frame per step
  std::string bvh;                   // write_bvh text of all steps (after frame 0 of the input, see above)
  std::vector<std::string> step_bvh; // one BVH per step (one frame, or the input's frame 0 and the step)
  std::string pose_bvh;              // the input posture alone, as written by write_bvh (likewise)
  std::string heatmap_svg;           // the joint's heat map with the line and the numbered points
  std::string filmstrip_svg;         // the postures, front and side, the moved limb in red
};

// The skeleton joint a name means: the file's own name first, then a canonical name through `mapping`
// (case-insensitive). nullopt when neither.
std::optional<int> find_sweep_joint(const Skeleton& skeleton, const HumanoidMapping& mapping, const std::string& name);

// Runs the sweep. Throws SweepRequestError for an unknown joint, a joint that is not analysed, a frame
// out of range or values out of range; Error when the joint cannot be swept on this rig (its references
// move with it, its parent has no three rotation channels) or a step cannot be reached (a degenerate
// reference frame, a calibrated zeta beyond the rig's range).
SweepResult sweep_joint(const MotionFile& pose, const RegionModel& model, const SweepRequest& request);

}  // namespace vtmotion
