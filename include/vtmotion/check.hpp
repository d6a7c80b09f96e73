#pragma once
// Checking a motion against a model: per joint the frames outside its feasible region, measured the way
// the model was learned (the same angle pass as learning: canonical references, rest calibration).
#include <array>
#include <string>
#include <vector>

#include "vtmotion/bvh.hpp"
#include "vtmotion/humanoid.hpp"
#include "vtmotion/region_model.hpp"

namespace vtmotion {

// The regions of every joint of a model, built once.
struct FeasibleRegions {
  std::vector<std::string> joints;
  std::vector<FeasibleRegion> regions;
  const FeasibleRegion* find(const std::string& joint) const;
};
FeasibleRegions build_feasible_regions(const RegionModel& model, const FeasibleRegionOptions& options = {});

struct CheckOptions {
  int worst = 5;                        // worst frames kept per joint
  FeasibleRegionOptions region;
  const RigProfile* profile = nullptr;  // force a profile; nullptr = the best built-in
  // Without a profile, refuse a skeleton that fails the humanoid test (humanoid_test.hpp); false for
  // motions made on a skeleton already tested (validate's random postures).
  bool humanoid_test = true;
  // Keep every frame's (zeta, omega) per joint (JointCheck::trajectory), for plots over the heat maps.
  bool keep_trajectories = false;
};

struct WorstFrame {
  int frame = 0;
  double zeta_deg = 0, omega_deg = 0;
  double distance_deg = 0;  // distance_outside_deg
};

struct JointCheck {
  std::string joint;      // model (canonical) name
  std::string rig_joint;  // the motion's own joint name
  int frames = 0;         // frames checked (all frames of the motion)
  int outside_frames = 0;
  int undefined_frames = 0;  // zeta undefined (a zero-length bone): counted neither inside nor outside
  int zeta_only_frames = 0;  // omega undefined (vector_torsion.hpp's kUndefinedFrameDeg): judged on zeta alone
  double outside_share = 0;  // outside_frames / frames
  double max_distance_deg = 0;
  std::vector<WorstFrame> worst;  // largest distances first, at most CheckOptions::worst
  std::vector<std::array<double, 2>> trajectory;  // (zeta, omega) per frame, with keep_trajectories
};

struct CheckResult {
  std::string profile;  // the rig profile that mapped the motion
  int frames = 0;
  std::vector<JointCheck> joints;     // model order
  int frames_outside = 0;             // frames with at least one checked joint outside
  double whole_body_outside_share = 0;
  std::vector<std::string> not_checked;  // model joints the motion lacks (or with other references)
  std::vector<std::string> not_checked_reasons;  // one per not_checked entry
  // Of the paper's 18 joints in the model, how many were checked; when fewer than all, the whole-body
  // share covers only those and is partial (a plain figure would claim more than was measured).
  int paper_joints_in_model = 0, paper_joints_checked = 0;
  bool partial() const { return paper_joints_checked < paper_joints_in_model; }
  std::string calibration;  // how the angles were calibrated, for people ("rest pose, 10 of 18 joints")
};

// Throws Error when no joint of the model can be checked on this skeleton, or (no profile given) when
// it fails the humanoid test.
CheckResult check_motion(const MotionFile& motion, const RegionModel& model, const FeasibleRegions& regions,
                         const CheckOptions& options = {});
CheckResult check_motion(const MotionFile& motion, const RegionModel& model, const CheckOptions& options = {});

}  // namespace vtmotion
