#pragma once
// Rest-pose calibration of reference frames, so that (zeta, omega) measured on one rig compare with a
// model learned on another.
//
// Table I's frames are built from skeletal landmarks (Hips, Spine, the hip joints...) that rigs place
// differently: the same posture gives CC_Base or Daz angles up to 50 degrees away from CMU's for the
// joints whose frames lie in the trunk. The fix is one constant rotation per joint and rig, read off
// the rest pose: with B the body frame at rest (left, up, forward from the hip joints and the head) and
// F the joint's reference frame at rest, A = body_from_frame = B^T F; the calibrated direction is
// A_canonical^T A_rig u, u the bone direction in the rig's frame. On the canonical rig (CMU, subject 02,
// MotionBuilder BVH) it is the identity; at rest every rig's bone then has the direction it has in its
// own body frame, expressed in the canonical joint frame.
//
// Only frames that the rest pose fixes are calibrated: references r1 and r2 among the trunk landmarks
// (Hips, Spine, Spine1, Neck, Head, LeftUpLeg, RightUpLeg, LeftArm, RightArm), r3 also LeftLeg or
// RightLeg (the leg only orients the frame's half-plane, and rest poses differ there by abduction, which
// keeps it), and the frame at least kMinRestFrameDeg from collinear both on the rig and on the canonical
// rig. Arm-chain frames (LeftHand's: LeftForeArm, LeftArm, Spine1) and leg-chain frames (LeftFoot's,
// LeftToeBase's) are left as they are because T- and A-pose rest poses differ there by posture, not by
// rig. The near-collinear spine frames of Neck, Head, LeftArm, RightArm, LeftUpLeg and RightUpLeg (2 to 6
// degrees from collinear at rest on CMU) have no rest frame to rotate: their e_x is set by small spine
// bends. There only zeta, which the rest pose does fix, is shifted by the rest difference (canonical
// rest zeta minus the rig's); omega is left. It matters: LeftUpLeg's zeta is a rig constant (the hip
// joint seen from the spine axis: 135 degrees on CMU, 103 on CC_Base, 68 on Daz, 108 on Mixamo).
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vtmotion/humanoid.hpp"
#include "vtmotion/motion.hpp"
#include "vtmotion/skeleton.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace vtmotion {

// The value of RegionModel::calibration for models learned with this calibration.
inline constexpr std::string_view kRestCalibrationName = "rest-pose-1";
// The same, and the rest bones of the hip joints (LeftUpLeg, RightUpLeg: Hips to the hip joint) turned
// onto the canonical rig's after their frames are: the pelvis is one rigid body in every rig, so its shape
// (where a rig puts its Hips joint between the hip joints) is the rig's geometry, never a posture, and a
// retarget keeps it. Every other bone is posture, which a retarget copies as a direction; aligning those
// too was measured to break the verdict of direction-exact copies (docs/notes/reference-table.md).
// The default of models learned in the conditioned table.
inline constexpr std::string_view kRestBoneCalibrationName = "rest-pose-2";
// Whether `name` is one of the two (models of raw angles have "").
bool is_rest_calibration(std::string_view name);
inline constexpr double kMinRestFrameDeg = 10.0;

// world_from_body at rest: columns left (RightUpLeg -> LeftUpLeg made perpendicular to up), up (mid
// hip joints -> Head, else Neck, else Spine1) and left x up. Not standing (reason set) when those joints
// are not mapped, when left and up are within 60 degrees of each other, or when a thigh (UpLeg -> Leg)
// points less than 45 degrees below horizontal: a rest pose with every bone along one axis (Bandai Namco)
// is not a posture.
struct RestBodyFrame {
  bool standing = false;
  std::string reason;
  Eigen::Matrix3d world_from_body = Eigen::Matrix3d::Identity();
};
RestBodyFrame rest_body_frame(const std::vector<Eigen::Vector3d>& rest_positions, const HumanoidMapping& mapping);

// The reference frame of (r3, r2, r1) as world_from_frame (columns e_x, e_y, e_z of
// bone_direction_in_reference_frame); nullopt when the angle between r2 - r3 and r1 - r2 is below
// min_angle_deg.
std::optional<Eigen::Matrix3d> reference_frame(const Eigen::Vector3d& x_r3, const Eigen::Vector3d& x_r2,
                                               const Eigen::Vector3d& x_r1, double min_angle_deg);

// Whether the rule above calibrates a joint with these canonical references (trunk landmarks).
bool has_trunk_references(const std::array<std::string, 3>& canonical_refs);

// Per entry of `refs` (indices into `skeleton`), the rotation canonical_frame_from_rig_frame, or the
// identity where the joint is not calibrated.
struct RestCalibration {
  bool standing = false;  // a standing posture was found (else nothing is calibrated)
  std::string source;     // which: "rest pose" or "frame 0"
  std::string reason;     // why the rest pose (and frame 0) are not standing
  std::vector<Eigen::Matrix3d> canonical_from_rig;
  std::vector<char> calibrated;        // rotated by canonical_from_rig
  std::vector<char> shifted;           // else zeta_shift_deg is added to zeta
  std::vector<double> zeta_shift_deg;
  int calibrated_count() const;        // rotated or shifted
  // Rotates (or shifts) one joint's angles (degrees) in place: NaN stays NaN; an undefined omega at a
  // pole is 0; a shifted zeta is clamped to [0, 180].
  void apply(std::size_t k, double& zeta_deg, double& omega_deg) const;
};
// From a standing posture given as the world positions of every joint.
// `method`: kRestCalibrationName or kRestBoneCalibrationName.
RestCalibration posture_calibration(const std::vector<Eigen::Vector3d>& positions, const HumanoidMapping& mapping,
                                    const std::vector<ReferenceJoints>& refs,
                                    std::string_view method = kRestCalibrationName);
// From the rest pose when it is standing, else (rigs whose rest pose is not a posture: CC_Base, Bandai
// Namco) from frame 0 of `motion` when that is standing, which holds for motion capture that starts
// upright but only approximately: the trunk's tilt in that frame becomes part of the calibration.
RestCalibration rest_calibration(const Skeleton& skeleton, const HumanoidMapping& mapping,
                                 const std::vector<ReferenceJoints>& refs, const Motion* motion = nullptr,
                                 std::string_view method = kRestCalibrationName);

// Applies a calibration to every row of `angles` (whose refs must be the ones it was made for).
void apply_rest_calibration(const RestCalibration& calibration, MotionAngles& angles);

}  // namespace vtmotion
