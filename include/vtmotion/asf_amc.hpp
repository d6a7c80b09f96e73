#pragma once
// ASF/AMC (Acclaim, the CMU database's original format).
//
// Conventions (DOMAIN.md sections 1 and 7):
// - For bone b, C_b is the rotation of its `axis` line with the angles applied in the order written
//   ("axis ax ay az XYZ": C_b = Rz(az) * Ry(ay) * Rx(ax)); the frame's dof values give
//   M_b = Rz(rz) * Ry(ry) * Rx(rx) whatever the order of the `dof` line (missing dofs are 0); the local
//   rotation is L_b = C_b * M_b * C_b^-1 and the world rotation G_b = G_parent * L_b. The bone runs from
//   its start (its parent's end; the root's position for bones on the root) to
//   start + G_b * (length_b * direction_b).
// - The root: position TX TY TZ from the AMC, rotation C_root * M_root * C_root^-1 with C_root from the
//   `:root` `orientation` angles applied in its `axis` order.
#include <Eigen/Core>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "vtmotion/bvh.hpp"

namespace vtmotion {

enum class AsfDof : unsigned char { rx, ry, rz, tx, ty, tz, l };
std::string_view to_string(AsfDof dof);  // "rx", ..., "l"
inline bool is_rotation(AsfDof d) { return d <= AsfDof::rz; }

struct AsfBone {
  std::string name;
  int id = 0;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // unit, world frame, rest pose (as written)
  double length = 0;                                    // in file units (before :units scaling)
  Eigen::Vector3d axis_deg = Eigen::Vector3d::Zero();   // angles about X, Y, Z; degrees (converted if :units angle rad)
  EulerOrder axis_order = EulerOrder::XYZ;              // order letters of the axis line, as written
  std::vector<AsfDof> dofs;
  // One (lo, hi) per dof: degrees for rotations (converted if :units angle rad), file units otherwise.
  // A bound written "inf"/"-inf" is +/-infinity; a bone with dofs and no limits line gets (-inf, inf).
  std::vector<std::pair<double, double>> limits;
  int parent = -1;  // index into bones, -1 = root
  SourceLocation where;  // the bone's `begin` line in the ASF
};

struct AsfSkeleton {
  std::string name;
  double mass_unit = 1.0;
  double length_unit = 1.0;   // ":units length": file lengths * (1/length_unit) = inches
  bool angles_in_degrees = true;
  std::vector<AsfDof> root_order;          // order TX TY TZ RX RY RZ
  EulerOrder root_axis = EulerOrder::XYZ;  // axis XYZ
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d root_orientation_deg = Eigen::Vector3d::Zero();  // degrees (converted if :units angle rad)
  std::vector<AsfBone> bones;  // depth-first from the root, parent index < own index
  std::vector<Warning> warnings;
  std::string source;  // file name
};

struct AsfReadOptions {
  int max_depth = 256;      // bones in a chain from the root (the BVH reader's default limit)
  int max_bones = 100000;
};

// Throws ParseError (file:line:column) on bad content: unknown section or keyword, a bone without
// name/direction/length, duplicate bone names, limits count != dof count, non-finite numbers, a
// :hierarchy naming an unknown bone, cycles, bones not reachable from the root.
AsfSkeleton parse_asf(std::string_view text, const std::string& file_name, const AsfReadOptions& options = {});
AsfSkeleton read_asf(const std::filesystem::path& path, const AsfReadOptions& options = {});

// The rotation of an `axis` line: angles (degrees, about X, Y, Z) applied in the order written.
Eigen::Matrix3d asf_axis_rotation(const Eigen::Vector3d& angles_deg, EulerOrder written_order);

// The AMC frames as a BVH-style skeleton and motion: joint "root" (channels Xposition Yposition
// Zposition Zrotation Yrotation Xrotation), then one joint per ASF bone in depth-first order, named as
// the bone, at the bone's start, with channels Zrotation Yrotation Xrotation holding L_b as ZYX Euler
// angles (continuous from frame to frame). Offsets are the parent bone's length * direction in the
// ASF's own units (no scaling, as the CMU MotionBuilder BVHs keep them); leaf bones get an End Site at
// length * direction. All channels zero is the ASF rest pose.
// - Bones with tx/ty/tz dofs get Xposition Yposition Zposition channels first, holding
//   offset + C_b * (tx, ty, tz) (position channels replace OFFSET, as in BVH).
// - The `l` dof (bone stretch) is not supported: ParseError at the bone in the ASF.
// - Frame numbers may start anywhere but must be consecutive. A bone missing from a frame gets zeros
//   (one warning for the file), except in the last frame: a last frame without a bone that an earlier
//   frame has is a cut file and a ParseError at the end of the file, like a truncated BVH. `:RADIANS`/`:DEGREES` in the AMC header override the ASF's angle unit.
MotionFile parse_amc(const AsfSkeleton& asf, std::string_view amc_text, const std::string& file_name,
                     double frame_time = 1.0 / 120.0);
MotionFile read_asf_amc(const std::filesystem::path& asf, const std::filesystem::path& amc,
                        double frame_time = 1.0 / 120.0);

}  // namespace vtmotion
