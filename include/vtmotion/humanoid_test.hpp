#pragma once
// The humanoid test: whether a mapped skeleton is a human body, so that commands which measure human
// postures (check, learn, plot --overlay, validate, refs, angles) refuse quadrupeds, crabs and other
// rigs that the structural mapping would otherwise read as a human (an elephant's front legs as arms).
//
// A posture (world positions of every joint) passes when all of these hold, in the body's own axes (no
// world up axis is assumed, so a Z-up rig inside a rotated root passes as well as a Y-up one):
//  1. the mapping has both legs (LeftUpLeg, LeftLeg, LeftFoot and the right ones), both arms (LeftArm,
//     LeftForeArm and the right ones) and the Head;
//  2. the trunk: "up" is the direction from the pelvis (the midpoint of the two UpLegs) to the Head,
//     "left" the direction RightUpLeg -> LeftUpLeg made perpendicular to up; the hip joints must be
//     apart (at least kHumanoidMinHipWidth of the trunk length across up);
//  3. the legs point down: each UpLeg -> Foot is within kHumanoidMaxLegAngleDeg of -up (so the head is
//     above the hips and the feet below them);
//  4. the arms are on either side of the trunk: LeftArm on the left of the pelvis (along "left") and
//     RightArm on the right, both above the pelvis along up;
//  5. plausible proportions, from bone lengths (which no posture changes): each leg (UpLeg -> Leg ->
//     Foot) between kHumanoidLegTrunkRatio[0] and [1] times the trunk length (pelvis to Head), each arm
//     (Arm -> ForeArm -> Hand, or to ForeArm's end when there is no Hand) at most
//     kHumanoidMaxArmLegRatio times the leg, and the left and right legs and arms within
//     kHumanoidMaxSideRatio of each other.
// The skeleton passes when its rest pose passes, or, when the rest pose is not a posture (Bandai Namco:
// every bone along its own X axis; other rigs at rest lying or folded), when frame 0 or one of
// kHumanoidExtraFrames frames spread over the motion passes (motion capture has standing frames).
// Measured on every humanoid file in the project's shared data (CMU MotionBuilder and ASF/AMC, CC_Base,
// Daz, Bandai Namco, Mixamo, Geno, Xia, MocapBank) and on the Truebones crab and elephant: see
// docs/notes/fixtures.md for the values and their margins.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "vtmotion/bvh.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/humanoid.hpp"
#include "vtmotion/motion.hpp"
#include "vtmotion/skeleton.hpp"

namespace vtmotion {

inline constexpr double kHumanoidMaxLegAngleDeg = 50.0;
inline constexpr double kHumanoidMinHipWidth = 0.05;
inline constexpr double kHumanoidLegTrunkRatio[2] = {0.5, 3.0};
inline constexpr double kHumanoidMaxArmLegRatio = 1.0;
inline constexpr double kHumanoidMaxSideRatio = 1.25;
inline constexpr int kHumanoidExtraFrames = 8;

// What the test found: passed (and where) or what failed.
struct HumanoidTest {
  bool humanoid = false;
  std::string source;  // the posture that passed: "rest pose" or "frame N"
  std::string reason;  // what failed (empty when humanoid; names the joints and the measured value)
};

// One posture. Returns "" when it passes, else what failed, naming the rig's joints.
std::string humanoid_posture_failure(const Skeleton& skeleton, const HumanoidMapping& mapping,
                                     const std::vector<Eigen::Vector3d>& positions);
// The rest pose, then (when it fails and `motion` is given) frame 0 and kHumanoidExtraFrames more.
HumanoidTest test_humanoid(const Skeleton& skeleton, const HumanoidMapping& mapping, const Motion* motion = nullptr);

// A rig the humanoid test refuses: the file and what failed, for a message naming the caller's options.
class NotHumanoidError : public Error {
 public:
  NotHumanoidError(std::string file, std::string reason, const std::string& message)
      : Error(message), file_(std::move(file)), reason_(std::move(reason)) {}
  const std::string& file() const { return file_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_, reason_;
};

// Throws NotHumanoidError "SOURCE: not a humanoid (REASON); ..." unless the motion passes test_humanoid.
void require_humanoid(const MotionFile& motion, const HumanoidMapping& mapping);
// The mapping every command that measures human postures uses: with an explicit profile, that profile's
// mapping, untested (the way to analyse a rig the test refuses); without one, the detected mapping, which
// must pass require_humanoid.
HumanoidMapping map_tested_humanoid(const MotionFile& motion, const RigProfile* profile);
// For what works on any skeleton (reference joints and angles by the general rule): as
// map_tested_humanoid, but a skeleton that fails the test gets a mapping with no canonical names
// (profile "") and `refusal` says why (require_humanoid's message); `refusal` is cleared otherwise.
HumanoidMapping map_humanoid_if_tested(const MotionFile& motion, const RigProfile* profile, std::string& refusal);

}  // namespace vtmotion
