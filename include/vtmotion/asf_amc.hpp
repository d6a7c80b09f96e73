#pragma once
// ASF/AMC (Acclaim, the CMU database's original format).
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "vtmotion/bvh.hpp"

namespace vtmotion {

enum class AsfDof : unsigned char { rx, ry, rz, tx, ty, tz, l };

struct AsfBone {
  std::string name;
  int id = 0;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // unit, world frame, rest pose
  double length = 0;                                    // in file units (before :units scaling)
  Eigen::Vector3d axis_deg = Eigen::Vector3d::Zero();   // as written
  EulerOrder axis_order = EulerOrder::XYZ;              // order letters of the axis line
  std::vector<AsfDof> dofs;
  std::vector<std::pair<double, double>> limits;  // one (lo, hi) per dof, degrees or file units
  int parent = -1;                                // index into bones, -1 = root
};

struct AsfSkeleton {
  std::string name;
  double mass_unit = 1.0;
  double length_unit = 1.0;   // ":units length": file lengths * (1/length_unit) = inches
  bool angles_in_degrees = true;
  std::vector<AsfDof> root_order;          // order TX TY TZ RX RY RZ
  EulerOrder root_axis = EulerOrder::XYZ;  // axis XYZ
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d root_orientation_deg = Eigen::Vector3d::Zero();
  std::vector<AsfBone> bones;  // depth-first from the root, parent index < own index
};

AsfSkeleton parse_asf(std::string_view text, const std::string& file_name);
AsfSkeleton read_asf(const std::filesystem::path& path);

// The AMC frames as a BVH-style skeleton and motion: one joint per ASF bone start (root "root"
// plus a joint per bone named as the bone), offsets in the ASF's own units (no scaling, as the CMU
// MotionBuilder BVHs keep them), rotation channels ZYX, the root with 6 channels.
MotionFile parse_amc(const AsfSkeleton& asf, std::string_view amc_text, const std::string& file_name,
                     double frame_time = 1.0 / 120.0);
MotionFile read_asf_amc(const std::filesystem::path& asf, const std::filesystem::path& amc,
                        double frame_time = 1.0 / 120.0);

}  // namespace vtmotion
