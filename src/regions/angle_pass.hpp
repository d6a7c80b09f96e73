#pragma once
// The angle pass learning and checking share (internal to the library): per motion, forward kinematics
// over the joints the angles need, the angles of every model joint per frame, calibrated the way the
// model was learned.
#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <vector>

#include "vtmotion/error.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/rest_calibration.hpp"

namespace vtmotion::detail {

// Per-motion state reused across frames: no allocation per frame. Forward kinematics runs only over
// the joints the angles need (the analysed joints, their references and their ancestors), and composes
// rotations only for joints with a needed child: on the CMU rig 23 of 31 joints, on Mixamo 25 of 67.
// Same arithmetic as forward_kinematics_fast (checked by the tests against it).
struct AngleRunner {
  std::vector<ReferenceJoints> refs;
  std::vector<double> zeta, omega;
  std::vector<int> needed;          // ascending joint indices (parents before children)
  std::vector<char> needs_rotation;  // per joint
  std::vector<Eigen::Matrix3d> world_from_joint;
  std::vector<Eigen::Vector3d> position;
  AngleRunner(const Skeleton& sk, const std::vector<ModelJoint>& joints) {
    const int n = sk.joint_count();
    std::vector<char> need(n, 0);
    for (const auto& a : joints) {
      refs.push_back(a.refs);
      for (int j : {a.refs.joint, a.refs.refs[0], a.refs.refs[1], a.refs.refs[2]})
        for (int k = j; k >= 0 && !need[k]; k = sk.parent(k)) need[k] = 1;
    }
    needs_rotation.assign(n, 0);
    for (int i = 0; i < n; ++i) {
      if (!need[i]) continue;
      needed.push_back(i);
      if (sk.parent(i) >= 0) needs_rotation[sk.parent(i)] = 1;
    }
    zeta.resize(refs.size());
    omega.resize(refs.size());
    world_from_joint.assign(n, Eigen::Matrix3d::Identity());
    position.assign(n, Eigen::Vector3d::Zero());
  }
  void frame(const Skeleton& sk, const double* channels) {
    for (int i : needed) {
      const Joint& j = sk.joint(i);
      const JointLayout& l = sk.layout(i);
      Eigen::Vector3d t = j.offset;
      if (l.has_position())
        for (int a = 0; a < 3; ++a)
          if (l.position_channel[a] >= 0) t[a] = channels[l.position_channel[a]];
      if (j.parent < 0) {
        position[i] = t;
      } else {
        position[i].noalias() = position[j.parent] + world_from_joint[j.parent] * t;
      }
      if (!needs_rotation[i]) continue;
      Eigen::Matrix3d& w = world_from_joint[i];
      if (j.parent < 0) w.setIdentity();
      else w = world_from_joint[j.parent];
      for (int k = 0; k < l.rotation_count; ++k) {
        const double v = channels[l.rotation_channel[k]];
        if (v == 0.0) continue;
        double sn, cs;
        sincos(v * (M_PI / 180.0), &sn, &cs);
        right_multiply_axis(w, l.rotation_axis[k], cs, sn);
      }
    }
    frame_angles(refs, position.data(), zeta.data(), omega.data());
    if (calibration)
      for (std::size_t k = 0; k < refs.size(); ++k) calibration->apply(k, zeta[k], omega[k]);
  }
  // Set (for models learned with rest_calibration) by the caller; entries follow `refs`.
  const RestCalibration* calibration = nullptr;
};

// The calibration a model's angles need on this skeleton, or nullopt for a model of raw angles.
inline std::optional<RestCalibration> model_calibration_for(const RegionModel& model, const MotionFile& motion,
                                               const HumanoidMapping& mapping, const std::vector<ModelJoint>& joints) {
  if (model.calibration.empty()) return std::nullopt;
  if (!is_rest_calibration(model.calibration)) throw Error("unknown model calibration '" + model.calibration + "'");
  std::vector<ReferenceJoints> refs;
  for (const auto& a : joints) refs.push_back(a.refs);
  return rest_calibration(motion.skeleton, mapping, refs, &motion.motion, model.calibration);
}

}  // namespace vtmotion::detail
