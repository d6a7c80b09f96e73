#pragma once
// Vector angle zeta and torsion angle omega (DOMAIN.md section 3), templated on the scalar.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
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

// The one rule for undefined torsion (every user of a reference frame goes through frame_defined()):
// a frame whose b1 = x(r2) - x(r3) and b2 = x(r1) - x(r2) are within kUndefinedFrameDeg of collinear
// has no defined azimuth, so omega is not judged there. What that means for each user:
//  - angles, learn: omega is NaN (learn leaves the frame out of that joint's histogram);
//  - check, score's outside share, the viewer: the joint is judged on zeta alone (inside when some
//    cell of its zeta row is, else its distance to the nearest such row), and counted as undefined;
//  - the solver's penalty: full weight at or above kUndefinedFrameDeg, fading smoothly to 0 at half of it;
//  - the sampler: a posture whose frame is undefined is redrawn.
// 2 degrees: a 1-degree error in a reference direction then moves omega by at most about 30 degrees.
inline constexpr double kUndefinedFrameDeg = 2.0;
// Whether the frame of (r3, r2, r1) is defined by the rule above.
bool frame_defined(const Eigen::Vector3d& x_r3, const Eigen::Vector3d& x_r2, const Eigen::Vector3d& x_r1);
// The frame angle (degrees, in [0, 90]) between b1 and b2 taken as lines; NaN for a zero-length segment.
double frame_angle_deg(const Eigen::Vector3d& x_r3, const Eigen::Vector3d& x_r2, const Eigen::Vector3d& x_r1);

// vector_torsion_deg with the degenerate cases above reported as NaN (never a division by zero).
void vector_torsion_checked(const Eigen::Vector3d& x_r3, const Eigen::Vector3d& x_r2, const Eigen::Vector3d& x_r1,
                            const Eigen::Vector3d& x_v, double& zeta_deg, double& omega_deg);

// The reference tables, in canonical names, rows in paper_joint_order(): joint -> (r1, r2, r3).
//  - paper: the paper's Table I as printed.
//  - conditioned (the default): Table I with r3 replaced wherever Table I's frame (r3, r2, r1) is nearly
//    collinear or leaves the segment that carries the bone; r1 and r2 are Table I's for every joint, so
//    zeta is the paper's everywhere and only the azimuth reference of omega differs. The azimuth
//    reference is on the pelvis: RightUpLeg for Head, Neck, RightArm and Spine1; LeftUpLeg for Spine and
//    LeftArm; the other hip joint for the UpLegs, Legs, Feet and Toes. The forearms and hands keep
//    Table I's r3. The rows are in reference_joints.cpp; docs/notes/reference-table.md gives the measured
//    reasons (frame sines, subject spread, rig invariance).
// A reference may name alternatives, "LowerBack|Hips": the first the rig maps (a rig's own joint where
// it has one, the paper's landmark where it has not; both at one point on the CMU rigs).
enum class ReferenceTable : unsigned char { conditioned, paper };
// The first alternative of `name` that `find` knows (find returns -1 for an unknown name), else -1.
int resolve_alternatives(std::string_view name, const std::function<int(std::string_view)>& find);
std::optional<int> resolve_reference(const HumanoidMapping& mapping, std::string_view name);
std::optional<ReferenceTable> parse_reference_table(std::string_view text);
std::string_view to_string(ReferenceTable table);
struct CanonicalReferences {
  std::string joint;
  std::array<std::string, 3> refs;
};
const std::vector<CanonicalReferences>& reference_table_rows(ReferenceTable table);
// The paper's Table I (reference_table_rows(ReferenceTable::paper)).
const std::vector<CanonicalReferences>& paper_reference_table();

// A reference table mapped onto a rig through its canonical names, so a model learned on CMU
// applies to another rig: one entry per paper joint that is mapped, non-zero-length and whose three
// references are mapped (paper order). Profile overrides (mapping.rig->reference_overrides) replace
// rows. E.g. CC_Base's Spine (CC_Base_Spine01) gets Hips, RightUpLeg, LeftUpLeg
// (CC_Base_Hip, CC_Base_R_Thigh, CC_Base_L_Thigh) although the rig has more spine joints.
std::vector<ReferenceJoints> canonical_reference_joints(const Skeleton& skeleton, const HumanoidMapping& mapping,
                                                        ReferenceTable table = ReferenceTable::conditioned);

// What reports and models analyse: canonical_reference_joints() for the paper joints (paper order)
// followed by reference_joints() (the rule) for every other analysed joint, in skeleton order.
std::vector<ReferenceJoints> analysed_joints(const Skeleton& skeleton, const HumanoidMapping& mapping,
                                             ReferenceTable table = ReferenceTable::conditioned);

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
