#pragma once
// Vector angle zeta and torsion angle omega (DOMAIN.md section 3), templated on the scalar.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "vtmotion/humanoid.hpp"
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

}  // namespace vtmotion
