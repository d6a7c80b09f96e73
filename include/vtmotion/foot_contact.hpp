#pragma once
// Foot contacts (DOMAIN.md section 6), the one rule the retargeting solver, `score`, `view` and the
// summaries share: a foot joint (ankle or toe) is in contact when its height above the floor of its joint
// type is below 0.05 H and its speed (3-D, central differences) below 0.2 H per second, so 30, 60 and 120
// fps agree; the floor is the 5th percentile of that joint type's heights, both feet pooled (a foot held up
// for a whole clip is not its own floor); runs of contact frames split by gaps under 0.05 s are one run.
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace vtmotion {

struct FootContactOptions {
  double height = 0.05;          // in H above the floor of the joint type
  double speed = 0.2;            // in H per second
  double floor_percentile = 5;   // the floor of a joint type: this percentile of its heights, both feet pooled
};
inline constexpr double kRunMergeGapSeconds = 0.05;  // contact runs split by shorter gaps are one run

// Runs of true flags (first, last frame inclusive), merged across gaps shorter than max_gap_seconds.
std::vector<std::pair<int, int>> contact_runs(const std::vector<char>& flags, double frame_time,
                                              double max_gap_seconds = kRunMergeGapSeconds);

// One foot joint's contacts: per frame (the rule itself, gaps not filled), and as half-open runs
// [begin, end) with the short gaps merged.
struct FootContact {
  std::string joint;  // canonical name: LeftFoot, LeftToeBase, RightFoot, RightToeBase
  std::vector<char> in_contact;
  std::vector<std::pair<int, int>> runs;
  double share() const;  // of the frames given
};

// positions[k][f] world positions of foot joint k at frame f; type_of[k] its joint type for the floor
// (0 ankle, 1 toe); `up` unit. `skip` marks frames that are not motion (the cgspeed T-pose frame 0):
// never in contact, not used for the floor or for a neighbour's speed. floor_out[type] receives the floor
// height of each type. Throws Error when the body height or frame time is not positive.
std::vector<FootContact> detect_foot_contacts(const std::vector<std::string>& names,
                                              const std::vector<int>& type_of,
                                              const std::vector<std::vector<Eigen::Vector3d>>& positions,
                                              const Eigen::Vector3d& up, double body_height, double frame_time,
                                              const std::vector<char>& skip, const FootContactOptions& options = {},
                                              std::vector<double>* floor_out = nullptr);

// The cgspeed MotionBuilder conversions add a T-pose as frame 0: a frame whose joints are far (more than
// 0.1 H on average) from frame 1 while frames 1..3 move little. positions[f][j] world positions.
bool first_frame_is_added_pose(const std::vector<std::vector<Eigen::Vector3d>>& positions, double body_height);

}  // namespace vtmotion
