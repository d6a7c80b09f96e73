#pragma once
// Vector angle zeta and torsion angle omega (DOMAIN.md section 3), templated on the scalar.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "vtmotion/humanoid.hpp"
#include "vtmotion/motion.hpp"
#include "vtmotion/skeleton.hpp"

namespace vtmotion {

// zeta = angle at r1 between a = x(r2) - x(r1) and b = x(v) - x(r1), in [0, 180] degrees.
// omega = IUPAC dihedral of (r3, r2, r1, v), in [0, 360) degrees.
template <typename T>
void vector_torsion_deg(const Eigen::Matrix<T, 3, 1>& x_r3, const Eigen::Matrix<T, 3, 1>& x_r2,
                        const Eigen::Matrix<T, 3, 1>& x_r1, const Eigen::Matrix<T, 3, 1>& x_v, T& zeta_deg,
                        T& omega_deg) {
  using std::atan2;
  const Eigen::Matrix<T, 3, 1> a = x_r2 - x_r1;
  const Eigen::Matrix<T, 3, 1> b = x_v - x_r1;
  zeta_deg = atan2(a.cross(b).norm(), a.dot(b)) * T(180.0 / M_PI);
  const Eigen::Matrix<T, 3, 1> b1 = x_r2 - x_r3;
  const Eigen::Matrix<T, 3, 1> b2 = x_r1 - x_r2;
  const Eigen::Matrix<T, 3, 1> b3 = b;
  const Eigen::Matrix<T, 3, 1> n1 = b1.cross(b2);
  const Eigen::Matrix<T, 3, 1> n2 = b2.cross(b3);
  T w = atan2(b2.norm() * b1.dot(n2), n1.dot(n2)) * T(180.0 / M_PI);
  if (w < T(0)) w += T(360.0);
  omega_deg = w;
}

// The inverse: the position of v from its references, angles (degrees) and bone length |x(v) - x(r1)|.
Eigen::Vector3d place_from_vector_torsion(const Eigen::Vector3d& x_r3, const Eigen::Vector3d& x_r2,
                                          const Eigen::Vector3d& x_r1, double zeta_deg, double omega_deg,
                                          double length);

// The bone direction of a (zeta, omega) pair (degrees) as a unit vector in the joint's reference frame
//   e_z = (x(r1) - x(r2)) / |.|, e_x = part of x(r3) - x(r2) perpendicular to e_z, e_y = e_z x e_x:
//   u = (sin(180 - zeta) cos(omega), sin(180 - zeta) sin(omega), cos(180 - zeta)),
// so zeta = 180 is the straight chain (u = e_z) and zeta = 0 folds back (u = -e_z).
Eigen::Vector3d direction_from_vector_torsion(double zeta_deg, double omega_deg);
// The inverse: zeta = atan2(|u_xy|, -u_z), omega = atan2(u_y, u_x) in [0, 360); omega is 0 at the poles
// (where it is undefined). u need not be unit; u != 0.
void vector_torsion_from_direction(const Eigen::Vector3d& u, double& zeta_deg, double& omega_deg);

// The three reference joints of an analysed joint (indices into the skeleton).
struct ReferenceJoints {
  int joint = -1;
  std::array<int, 3> refs{-1, -1, -1};  // r1 (nearest), r2, r3
  bool buildable = false;               // all three are ancestors of joint
};

// Reference joints of every analysed joint (non-zero-length, not a root, three references found),
// in skeleton order. Zero-length joints are skipped as ancestors; where fewer than three ancestors
// exist the walk continues at the root into another branch (rule documented in the .cpp); profile
// overrides (through `mapping`) replace the rule for the joints they name.
std::vector<ReferenceJoints> reference_joints(const Skeleton& skeleton, const HumanoidMapping* mapping = nullptr);

// Angles of every analysed joint for one frame of world positions (one per skeleton joint).
// zeta_deg[k], omega_deg[k] belong to refs[k]. Degenerate configurations give NaN for omega
// (and for zeta when a bone has zero length).
void frame_angles(const std::vector<ReferenceJoints>& refs, const Eigen::Vector3d* world_positions,
                  double* zeta_deg, double* omega_deg);


// ---- Additions (helper `vt`) ----

// Below this sine of an angle a configuration counts as degenerate: omega is NaN when the
// references r3, r2, r1 are collinear (|b1 x b2| <= kDegenerateSine |b1||b2|) or the bone lies on
// the axis r2 -> r1 (zeta within about 1e-9 rad of 0 or 180); zeta and omega are NaN when the bone
// or the segment r1 - r2 has zero length.
inline constexpr double kDegenerateSine = 1e-9;

// vector_torsion_deg with the degenerate cases above reported as NaN (never a division by zero).
void vector_torsion_checked(const Eigen::Vector3d& x_r3, const Eigen::Vector3d& x_r2, const Eigen::Vector3d& x_r1,
                            const Eigen::Vector3d& x_v, double& zeta_deg, double& omega_deg);

// The paper's Table I in canonical names, in paper_joint_order(): joint -> (r1, r2, r3).
struct CanonicalReferences {
  std::string joint;
  std::array<std::string, 3> refs;
};
const std::vector<CanonicalReferences>& paper_reference_table();

// The paper's Table I mapped onto a rig through its canonical names, so a model learned on CMU
// applies to another rig: one entry per paper joint that is mapped, non-zero-length and whose three
// references are mapped (paper order). Profile overrides (mapping.rig->reference_overrides) replace
// Table I rows. E.g. CC_Base's Spine (CC_Base_Spine01) gets Hips, RightUpLeg, RightLeg
// (CC_Base_Hip, CC_Base_R_Thigh, CC_Base_R_Calf) although the rig has more spine joints.
std::vector<ReferenceJoints> canonical_reference_joints(const Skeleton& skeleton, const HumanoidMapping& mapping);

// What reports and models analyse: canonical_reference_joints() for the paper joints (paper order)
// followed by reference_joints() (the rule) for every other analysed joint, in skeleton order.
std::vector<ReferenceJoints> analysed_joints(const Skeleton& skeleton, const HumanoidMapping& mapping);

// Reorders a reference table: mapped paper joints first in paper order, then the rest in skeleton order.
void sort_paper_first(std::vector<ReferenceJoints>& refs, const HumanoidMapping& mapping);

// Angles of every entry of `refs` for the frames of `range` (resolved against the motion).
struct MotionAngles {
  std::vector<ReferenceJoints> refs;
  int first_frame = 0;  // frame index of row 0
  int step = 1;
  int frames = 0;
  std::vector<double> zeta_deg;   // frames x refs.size(), row-major; NaN where degenerate
  std::vector<double> omega_deg;  // same layout, in [0, 360) or NaN
  double zeta(int row, int k) const { return zeta_deg[static_cast<std::size_t>(row) * refs.size() + k]; }
  double omega(int row, int k) const { return omega_deg[static_cast<std::size_t>(row) * refs.size() + k]; }
};
MotionAngles motion_angles(const Skeleton& skeleton, const Motion& motion, std::vector<ReferenceJoints> refs,
                           FrameRange range = {}, int threads = 1);

}  // namespace vtmotion
