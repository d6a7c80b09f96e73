#pragma once
// Constrained generation: a sampled posture moved to meet goals ("left hand at this point", "both feet on
// the floor") while every joint stays inside its region, with Ceres and the regions' penalty
// (region_penalty.hpp): unknowns are the rotation channels of the joints the sampler turns and the root's
// position channels; terms are the goals (in H), the feasibility penalty per model joint (degrees outside,
// kept 1 degree inside) and a weak pull to the sampled posture. Goals that cannot be met are reported with
// their residual, never hidden.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "vtmotion/region_penalty.hpp"
#include "vtmotion/sampling.hpp"

namespace vtmotion {

struct PostureGoal {
  enum class Kind : unsigned char { position, feet_on_floor };
  Kind kind = Kind::position;
  std::string joint;                         // canonical name (position goals)
  Eigen::Vector3d at = Eigen::Vector3d::Zero();  // file units, world (position goals)
  double weight = 1.0;
};
// JSON: {"goals": [{"joint": "LeftHand", "at": [x, y, z]}, {"feet_on_floor": true}, ...]}, optional "weight" per
// goal. Throws ParseError (file:line:column) on bad files: unknown keys, a joint name that is not canonical,
// non-finite numbers.
std::vector<PostureGoal> parse_goals(const std::string& json_text, const std::string& file_name);

struct GoalResidual {
  std::string goal;       // "LeftHand at (x, y, z)", "LeftFoot on the floor"
  double residual = 0;    // distance left, file units
  double residual_h = 0;  // the same over the body height H
  bool met = false;       // residual_h <= tolerance_h
};
struct GoalSolveReport {
  std::vector<GoalResidual> goals;
  PostureVerdict verdict;   // of the solved posture
  int iterations = 0;
  std::string termination;  // Ceres' termination type
};

struct GoalSolveOptions {
  double tolerance_h = 0.005;  // a goal is met within this share of H
  double goal_weight = 1000.0; // residual per H
  double feasibility_weight = 10.0;  // per degree outside
  double prior_weight = 0.05;  // per degree of channel change
  int max_iterations = 100;
};

// Moves `channels` (the sampler's skeleton, in and out) towards the goals. `fields`: the sampler's model's
// distance fields. Throws Error for a goal joint the rig does not map.
GoalSolveReport solve_posture_goals(const PostureSampler& sampler, const RegionPenaltyModel& fields,
                                    const std::vector<PostureGoal>& goals, double* channels,
                                    const GoalSolveOptions& options = {});

}  // namespace vtmotion
