// Checking motions against region models.
#include "vtmotion/check.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "regions/angle_pass.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/humanoid_test.hpp"
#include "vtmotion/learn.hpp"

namespace vtmotion {

const FeasibleRegion* FeasibleRegions::find(const std::string& joint) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i] == joint) return &regions[i];
  return nullptr;
}

FeasibleRegions build_feasible_regions(const RegionModel& model, const FeasibleRegionOptions& options) {
  FeasibleRegions r;
  for (const auto& h : model.joints) {
    r.joints.push_back(h.joint);
    r.regions.emplace_back(h, model, options);
  }
  return r;
}

CheckResult check_motion(const MotionFile& motion, const RegionModel& model, const FeasibleRegions& regions,
                         const CheckOptions& options) {
  const Skeleton& sk = motion.skeleton;
  if (motion.motion.channel_count != sk.channel_count())
    throw Error("motion has " + std::to_string(motion.motion.channel_count) + " channels, skeleton " +
                std::to_string(sk.channel_count()));
  const HumanoidMapping mapping =
      options.humanoid_test ? map_tested_humanoid(motion, options.profile) : map_humanoid(sk, options.profile);
  CheckResult result;
  result.profile = mapping.profile;
  result.frames = motion.motion.frame_count;
  std::vector<ModelJoint> matched;
  std::vector<const FeasibleRegion*> region_of;
  std::vector<MissingJoint> missing;
  std::vector<ModelJoint> available = model_joints_of(sk, mapping, model, &missing);
  for (const auto& h : model.joints) result.paper_joints_in_model += is_paper_joint(h.joint);
  for (ModelJoint& a : available) {
    const FeasibleRegion* region = regions.find(a.name);
    if (!region) {
      missing.push_back({a.name, "the model has no region for it"});
      continue;
    }
    result.paper_joints_checked += is_paper_joint(a.name);
    JointCheck jc;
    jc.joint = a.name;
    jc.rig_joint = sk.joint(a.refs.joint).name;
    jc.frames = result.frames;
    result.joints.push_back(std::move(jc));
    matched.push_back(std::move(a));
    region_of.push_back(region);
  }
  for (const auto& m : missing) {
    result.not_checked.push_back(m.joint);
    result.not_checked_reasons.push_back(m.reason);
  }
  if (matched.empty())
    throw Error("no joint of the model can be checked on this skeleton (profile " +
                (mapping.profile.empty() ? std::string("none") : mapping.profile) + ")");
  const std::optional<RestCalibration> calibration = detail::model_calibration_for(model, motion, mapping, matched);
  if (!calibration) {
    result.calibration = "none (the model holds uncalibrated angles)";
  } else if (!calibration->standing) {
    result.calibration = "none: " + calibration->reason;
  } else {
    result.calibration = calibration->source + ", " + std::to_string(calibration->calibrated_count()) + " of " +
                         std::to_string(matched.size()) + " joints" +
                         (calibration->reason.empty() ? std::string() : " (the rest pose is not standing: " + calibration->reason + ")");
  }
  detail::AngleRunner run(sk, matched);
  if (calibration) run.calibration = &*calibration;
  std::vector<std::vector<WorstFrame>> outside(matched.size());
  for (int f = 0; f < motion.motion.frame_count; ++f) {
    run.frame(sk, motion.motion.frame(f).data());
    bool any = false;
    for (std::size_t k = 0; k < matched.size(); ++k) {
      const double z = run.zeta[k], w = run.omega[k];
      JointCheck& jc = result.joints[k];
      const double d = region_of[k]->distance_outside_deg(z, w);
      if (options.keep_trajectories) jc.trajectory.push_back({z, w});
      if (std::isnan(w) && !std::isnan(z)) ++jc.zeta_only_frames;
      if (std::isnan(d)) {
        ++jc.undefined_frames;
      } else if (d > 0.0 || !region_of[k]->contains(z, w)) {
        ++jc.outside_frames;
        any = true;
        jc.max_distance_deg = std::max(jc.max_distance_deg, d);
        outside[k].push_back({f, z, w, d});
      }
    }
    if (any) ++result.frames_outside;
  }
  for (std::size_t k = 0; k < matched.size(); ++k) {
    JointCheck& jc = result.joints[k];
    jc.outside_share = jc.frames > 0 ? static_cast<double>(jc.outside_frames) / jc.frames : 0.0;
    auto& o = outside[k];
    const std::size_t keep = std::min<std::size_t>(o.size(), static_cast<std::size_t>(std::max(0, options.worst)));
    std::partial_sort(o.begin(), o.begin() + static_cast<std::ptrdiff_t>(keep), o.end(), [](const WorstFrame& a, const WorstFrame& b) {
      return a.distance_deg != b.distance_deg ? a.distance_deg > b.distance_deg : a.frame < b.frame;
    });
    jc.worst.assign(o.begin(), o.begin() + static_cast<std::ptrdiff_t>(keep));
  }
  result.whole_body_outside_share = result.frames > 0 ? static_cast<double>(result.frames_outside) / result.frames : 0.0;
  return result;
}

CheckResult check_motion(const MotionFile& motion, const RegionModel& model, const CheckOptions& options) {
  return check_motion(motion, model, build_feasible_regions(model, options.region), options);
}

}  // namespace vtmotion
