#pragma once
// Foot contacts detected on a source motion (DOMAIN.md sections 4 and 6): a foot joint (ankle or toe) is
// in contact when its height above the floor is below a share of the body height H and its speed below a
// share of H per second, so 30, 60 and 120 fps agree; with hysteresis, short gaps merged and short runs
// dropped. The floor is a low percentile of that joint type's heights, both feet pooled.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace vtmotion {

struct FootContactOptions {
  double enter_height = 0.05;   // H: a contact starts below this height above the floor ...
  double enter_speed = 0.2;     // H/s: ... and below this speed
  double exit_height = 0.06;    // H: and lasts while below these (hysteresis)
  double exit_speed = 0.3;      // H/s
  double merge_gap_s = 0.05;    // contact runs separated by less than this are merged
  double min_duration_s = 0.05; // shorter runs are dropped
  double floor_percentile = 5;  // of the pooled heights of a joint type
};

// One foot joint's contacts: per frame, and as half-open runs [begin, end).
struct FootContact {
  std::string joint;  // canonical name: LeftFoot, LeftToeBase, RightFoot, RightToeBase
  std::vector<char> in_contact;
  std::vector<std::pair<int, int>> runs;
  double share() const;  // of the frames considered
};

// heights[k][f], speeds from positions[k][f] (world, Y up after the caller's rotation): k indexes the
// foot joints, grouped by type (type_of[k], e.g. 0 ankle, 1 toe) for the floor. `skip` marks frames that
// are not motion (the cgspeed T-pose frame 0): never in contact, not used for the floor.
// floor_out[type] receives the floor height of each type.
std::vector<FootContact> detect_foot_contacts(const std::vector<std::string>& names,
                                              const std::vector<int>& type_of,
                                              const std::vector<std::vector<Eigen::Vector3d>>& positions,
                                              const Eigen::Vector3d& up, double body_height, double frame_time,
                                              const std::vector<char>& skip, const FootContactOptions& options,
                                              std::vector<double>* floor_out = nullptr);

// The cgspeed MotionBuilder conversions add a T-pose as frame 0: a frame whose joints are far (more than
// 0.1 H on average) from frame 1 while frames 1..3 move little. positions[f][j] world positions.
bool first_frame_is_added_pose(const std::vector<std::vector<Eigen::Vector3d>>& positions, double body_height);

}  // namespace vtmotion
