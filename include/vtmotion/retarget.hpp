#pragma once
// Retargeting a motion onto another body or rig (DOMAIN.md section 4): bones matched as world directions
// between joints of the same canonical name, so rest pose and local axes do not matter; a Ceres problem
// per frame (retarget_costs.hpp) keeps planted feet on one point on the floor, the root on the scaled
// trajectory, every joint inside its feasible region (method vt), and the motion smooth; the result is
// Euler angles in the target's channel orders.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vtmotion/bvh.hpp"
#include "vtmotion/foot_contact.hpp"
#include "vtmotion/humanoid.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/region_penalty.hpp"

namespace vtmotion {

enum class RetargetMethod : unsigned char {
  copy,  // world rotations copied through the mapping, corrected for the rest pose; root scaled
  ik,    // the solver without the feasibility term
  vt,    // everything (default)
};
std::optional<RetargetMethod> parse_retarget_method(std::string_view text);
std::string_view to_string(RetargetMethod m);

// Weights of the terms (each residual's unit in retarget_costs.hpp). Defaults chosen so that a planted
// foot 0.001 H off costs about as much as a bone 1 degree off its source direction.
struct RetargetWeights {
  double pose = 1.0;            // per mapped bone, direction difference (~radians)
  double contact = 3000.0;      // planted foot joint at its plant point, in H
  double floor = 3000.0;        // foot joints and toe ends not below the floor, in H
  double root = 30.0;           // hips on the scaled source trajectory, in H
  double end_effector = 0.0;    // hands and head at scaled goals, in H (3000 with --hands absolute)
  double feasibility = 100.0;   // region penalty per joint, radians outside
  double velocity = 2.0;        // change of a joint's correction from the previous frame, radians
  double acceleration = 1.0;    // second difference of the correction, radians
  double root_velocity = 100.0; // root step against the goal trajectory's step, in H
  double prior = 0.01;          // pull of each correction to zero (the direction-exact solution)
};
// "contact=1000,feasibility=5": sets the named weights (names as the fields). Throws Error.
void parse_weights(const std::string& spec, RetargetWeights& weights);

struct RetargetOptions {
  RetargetMethod method = RetargetMethod::vt;
  RetargetWeights weights;
  FootContactOptions contact_detection;
  bool contacts = true;          // plant feet where the source plants them
  bool hands_absolute = false;   // hands at the source's hand positions (scaled like the root)
  // The hips' goal height above the floor is the source's own, not scaled by the leg-length ratio (a goal
  // that pulls against the body's proportions: a longer-legged body must bend its knees).
  bool root_height_from_source = false;
  // Around a contact the foot's goal blends from the plant back to its own path, and its weight fades, over
  // this time (C2, zero velocity at the plant).
  double contact_ramp_s = 0.15;
  FrameRange frames{};           // source frames to retarget (the output has one frame per source frame)
  const RigProfile* source_profile = nullptr;
  const RigProfile* target_profile = nullptr;
  // Needed for vt (the penalty) and for the outside shares of the summary; `fields` may be given
  // prebuilt (RegionPenaltyModel of the same model) to save the start-up.
  const RegionModel* model = nullptr;
  const RegionPenaltyModel* fields = nullptr;
  FeasibleRegionOptions region_options{};
  // vt keeps joints this far inside their regions' borders (degrees), so `check` finds them inside.
  double feasibility_margin_deg = 1.0;
  int max_iterations = 15;
  std::function<void(int done, int total)> progress;  // called from the solving thread
};

struct FootContactSummary {
  std::string joint;        // canonical name
  std::string target_joint; // the target's joint
  int frames = 0;           // contact frames
  double share = 0;         // of the motion frames
  int runs = 0;
  std::vector<std::pair<int, int>> intervals;  // the source's contact runs, [begin, end) in output frames
};

struct RetargetSummary {
  std::string method;
  std::string source_profile, target_profile;
  std::vector<std::pair<std::string, std::string>> mapped;  // (target joint, source joint) pairs
  std::vector<std::string> target_unmapped;                 // target joints that keep their rest rotation
  // Target joints without a source counterpart between mapped ones (Bandai Namco's HipJoint_L), turned so
  // that the mapped joints below them land where the source puts them.
  std::vector<std::string> target_bridges;
  double leg_ratio = 1;                                     // target L / source L
  double source_height = 0, target_height = 0;              // H, file units
  bool added_pose_frame = false;                            // the source's frame 0 is an added T-pose
  std::string target_reference, source_reference;           // "rest pose" or "frame 0"
  std::map<std::string, double> term_cost;                  // per term, summed over frames (0.5 sum r^2)
  std::vector<FootContactSummary> contacts;
  int frames = 0;
  int solver_iterations = 0;                                // summed over frames
  std::map<std::string, int> terminations;                  // Ceres termination type -> frames
  int unconverged_frames = 0;  // frames whose solve stopped at max_iterations without converging
  int max_iterations = 0;      // the cap they hit
  double seconds_solve = 0, seconds_total = 0;
  int feasibility_terms = 0;
};

struct RetargetResult {
  Skeleton skeleton;  // the target's
  Motion motion;      // in the target's channel layout, frame time of the source
  RetargetSummary summary;
};

// `target` gives the hierarchy and offsets (its motion only supplies a standing frame 0 when its rest
// pose is not a posture). Throws Error listing what could not be matched for an unmappable or
// non-humanoid source or target, a target root without position channels, NaN in the source.
RetargetResult retarget(const MotionFile& source, const MotionFile& target, const RetargetOptions& options = {});

// How a result is written so that it drops into the target rig: every joint keeps the target's channel
// list (position channels included, varying or not).
inline BvhWriteOptions retarget_write_options() {
  BvhWriteOptions o;
  o.keep_position_channels = true;
  return o;
}

}  // namespace vtmotion
