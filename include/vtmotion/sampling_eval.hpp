#pragma once
// How natural sampled postures are (the measured naturalness), per method, on one rig: the share of
// postures with every joint inside the regions (of the sampler's model and of a model learned from other
// people), the distance from each posture to its nearest real posture of held-out people against the same
// for real postures of the training people, diversity, and the self-intersection rate.
//
// Posture features: the world positions of the canonical joints (Hips, Spine, Spine1, Neck, Head, arms,
// forearms, hands, thighs, shins, feet, toes: those the rig maps), minus the hips (root-aligned), turned about
// the up axis so the ground projection of the hip line (RightUpLeg -> LeftUpLeg) points along a fixed
// horizontal axis (heading-aligned), over the body height H. The distance of two postures is the mean over
// joints of the Euclidean distance of their features (an MPJPE in H).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "vtmotion/bvh.hpp"
#include "vtmotion/sampling.hpp"

namespace vtmotion {

// Posture features of a rig (see above).
class PostureFeatures {
 public:
  // Throws Error when the hips, both thighs or the head are not mapped.
  PostureFeatures(const Skeleton& skeleton, const HumanoidMapping& mapping, const Eigen::Vector3d& up);
  int joint_count() const { return static_cast<int>(joints_.size()); }
  // joint_count() * 3 values (x, y, z per joint) from world positions (one per skeleton joint).
  void features(const Eigen::Vector3d* positions, double* out) const;
  // Features of every `step`-th frame of a motion (frames [first, frame_count)), appended to out.
  void motion_features(const Motion& motion, int first, int step, std::vector<double>& out) const;
  const std::vector<std::string>& names() const { return names_; }

 private:
  const Skeleton* skeleton_ = nullptr;
  std::vector<int> joints_;
  std::vector<std::string> names_;
  int hips_ = -1, left_ = -1, right_ = -1;
  Eigen::Vector3d up_;
  double height_ = 1;
};

// Mean per-joint distance of two feature rows of `joints` joints.
double posture_distance(const double* a, const double* b, int joints);
// For each row of `queries`, the distance to its nearest row of `reference` (brute force, threads).
std::vector<double> nearest_distances(const std::vector<double>& queries, const std::vector<double>& reference, int joints,
                                      int threads = 1);
// Mean distance over all pairs of rows (at most max_rows rows, evenly spaced, are used).
double mean_pairwise_distance(const std::vector<double>& rows, int joints, int max_rows = 1000);
double median(std::vector<double> v);

struct SampleEvaluation {
  std::string name;              // "vt", "box", "uniform", "real (training people)"
  int postures = 0;
  double inside_share = 0;          // every joint inside the sampler's model's regions
  double inside_share_heldout = 0;  // ... inside the held-out model's regions
  double self_intersection = 0;     // share with a capsule pair intersecting
  double median_nearest = 0;        // median nearest-real distance (H)
  double diversity = 0;             // mean pairwise distance (H)
};

}  // namespace vtmotion
