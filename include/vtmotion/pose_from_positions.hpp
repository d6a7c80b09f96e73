#pragma once
// Euler channels from world joint positions: each rotating joint turned, from the root outward, so that
// the joints it carries land in the directions asked for. Exact (to rounding) where every placed joint's
// parent chain has a rotating joint of its own between it and the previous placed joint (the CMU rigs: the
// zero-length LHipJoint, LowerBack, Neck and shoulder joints rotate each bone on its own); a best fit
// (least squares on directions, Kabsch) where one rotation carries several placed joints rigidly (CC_Base's
// pelvis carries both thighs). The turn about a bone, which positions do not fix, is the smallest turn
// from the joint's rest orientation under its parent (swing without twist).
#include <Eigen/Core>
#include <vector>

#include "vtmotion/skeleton.hpp"

namespace vtmotion {

// Per skeleton joint: the placed joints it turns towards (the nearest placed joints below it) with their
// rest vectors from it in its own frame (offsets summed along the path, joints in between at rest).
struct PoseFitTarget {
  int joint = -1;                  // placed skeleton joint
  Eigen::Vector3d rest = Eigen::Vector3d::Zero();
  double weight = 1.0;             // in the best fit (see pose_fit_plan)
};
struct PoseFitPlan {
  std::vector<std::vector<PoseFitTarget>> targets;  // per skeleton joint (empty: keeps its rest rotation)
  std::vector<char> placed;
  // Placed joints with position channels and no placed ancestor (a root, or hips under a root-motion node):
  // their position channels put them at their positions; no joint above them turns towards them.
  std::vector<char> translated;
  std::vector<char> rotating;  // per joint: fitted (else the base rotation)
  std::vector<double> base;    // channel values of the joints that are not fitted
};
// `placed`: per skeleton joint, whether the positions given to channels_from_positions hold it.
// `rotating` (empty: every joint): joints whose rotation is fitted; the others keep the local rotation of
// `base` (channel values; empty: zeros, the rest rotation), and the rest vectors through them include it.
// `importance` (empty: 1): per placed joint, a factor on the weight of the targets it gives. A target reached
// through a rotating joint in between, which turns towards it again, weighs the share of the vector that joint
// does not carry (at least 0.01): 0.01 through CMU's zero-length hip joints, 0.88 through CC_Base's long
// lower neck.
PoseFitPlan pose_fit_plan(const Skeleton& skeleton, const std::vector<char>& placed,
                          const std::vector<char>& rotating = {}, const std::vector<double>& base = {},
                          const std::vector<double>& importance = {});

// Channel values (degrees; position channels in file units) whose forward kinematics puts the placed joints
// in the directions of `positions` (one per skeleton joint; only placed entries are read): translated joints
// (PoseFitPlan) at their positions, rotations as above; joints not fitted, with fewer than three rotation
// channels or without targets keep the plan's base channels (zeros, the rest rotation, without a base). Euler triples nearest `previous` (same layout) when
// given, else nearest zero. Non-root position channels get the joint's offset.
void channels_from_positions(const Skeleton& skeleton, const PoseFitPlan& plan, const Eigen::Vector3d* positions,
                             const double* previous, double* channels);

// World rotation R (orthonormal, det +1) minimising sum_i w_i |R a_i - b_i|^2 over unit directions (a_i, b_i
// are normalised inside; pairs with a zero vector are skipped). One pair: the smallest rotation taking a to
// b. None: identity.
Eigen::Matrix3d best_rotation(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to,
                              const std::vector<double>& weights = {});

}  // namespace vtmotion
