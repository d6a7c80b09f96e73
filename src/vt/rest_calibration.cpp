#include "vtmotion/rest_calibration.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "vtmotion/kinematics.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace vtmotion {

namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

bool is_trunk_landmark(std::string_view name) {
  static constexpr std::string_view kTrunk[] = {"Hips",      "Spine",      "Spine1",  "Neck",      "Head",        "LeftUpLeg",
                                                "RightUpLeg", "LeftArm",   "RightArm", "LowerBack", "LowerNeck",   "LeftShoulder",
                                                "RightShoulder"};
  return std::find(std::begin(kTrunk), std::end(kTrunk), name) != std::end(kTrunk);
}

// The canonical rig: rest positions of CMU subject 02 in the MotionBuilder BVH
// (shared/data/cmu-mb/02_01.bvh, file units, Y up), the landmarks the calibrated frames use.
struct CanonicalRig {
  std::vector<Eigen::Vector3d> rest;
  HumanoidMapping mapping;
  RestBodyFrame body;
  CanonicalRig() {
    const struct {
      const char* name;
      double x, y, z;
    } kRest[] = {
        {"Hips", 0.0, 0.0, 0.0},
        {"LowerBack", 0.0, 0.0, 0.0},  // zero length on the CMU rigs: at Hips
        {"LowerNeck", 0.02982, 4.11886, -0.20033},  // the file's Neck and the shoulders: at Spine1
        {"LeftShoulder", 0.02982, 4.11886, -0.20033},
        {"RightShoulder", 0.02982, 4.11886, -0.20033},
        {"Spine", 0.01961, 2.05450, -0.14112},
        {"Spine1", 0.02982, 4.11886, -0.20033},
        {"Neck", 0.03695, 5.68597, -0.05065},  // the file's Neck1 (its Neck has zero length)
        {"Head", 0.07124, 7.24638, -0.15071},
        {"LeftArm", 3.57187, 5.02322, -0.37397},
        {"RightArm", -3.46820, 4.87880, -0.52649},
        {"LeftUpLeg", 1.65674, -1.80282, 0.62477},
        {"RightUpLeg", -1.61070, -1.80282, 0.62476},
        {"LeftLeg", 4.25394, -8.93858, 0.62477},
        {"RightLeg", -4.20572, -8.93259, 0.62476},
    };
    for (const auto& j : kRest) {
      rest.emplace_back(j.x, j.y, j.z);
      mapping.canonical_of_joint.emplace_back(j.name);
    }
    mapping.profile = "cmu-mb";
    body = rest_body_frame(rest, mapping);
  }
  std::optional<Eigen::Vector3d> position(std::string_view canonical) const {
    const auto j = mapping.joint_of(canonical);
    if (!j) return std::nullopt;
    return rest[static_cast<std::size_t>(*j)];
  }
};

const CanonicalRig& canonical_rig() {
  static const CanonicalRig rig;
  return rig;
}

}  // namespace

RestBodyFrame rest_body_frame(const std::vector<Eigen::Vector3d>& rest, const HumanoidMapping& mapping) {
  RestBodyFrame b;
  auto at = [&](std::string_view name) -> std::optional<Eigen::Vector3d> {
    const auto j = mapping.joint_of(name);
    if (!j || static_cast<std::size_t>(*j) >= rest.size()) return std::nullopt;
    return rest[static_cast<std::size_t>(*j)];
  };
  const auto lu = at("LeftUpLeg"), ru = at("RightUpLeg");
  auto top = at("Head");
  if (!top) top = at("Neck");
  if (!top) top = at("Spine1");
  if (!lu || !ru || !top) {
    b.reason = "LeftUpLeg, RightUpLeg and Head, Neck or Spine1 are not all mapped";
    return b;
  }
  const Eigen::Vector3d lateral = *lu - *ru;
  Eigen::Vector3d up = *top - 0.5 * (*lu + *ru);
  if (!(lateral.norm() > 0.0) || !(up.norm() > 0.0)) {
    b.reason = "the hip joints or the head coincide at rest";
    return b;
  }
  up.normalize();
  if (std::abs(lateral.normalized().dot(up)) > 0.5) {
    b.reason = "at rest the hip joints are not side by side below the head";
    return b;
  }
  for (const char* side : {"Left", "Right"}) {
    const auto hip = at(std::string(side) + "UpLeg"), knee = at(std::string(side) + "Leg");
    if (!knee) continue;
    const Eigen::Vector3d thigh = *knee - *hip;
    if (!(thigh.norm() > 0.0) || thigh.normalized().dot(up) > -std::sqrt(0.5)) {
      b.reason = std::string("at rest the ") + (side[0] == 'L' ? "left" : "right") + " thigh does not point down";
      return b;
    }
  }
  const Eigen::Vector3d left = (lateral - lateral.dot(up) * up).normalized();
  b.world_from_body.col(0) = left;
  b.world_from_body.col(1) = up;
  b.world_from_body.col(2) = left.cross(up);
  b.standing = true;
  return b;
}

std::optional<Eigen::Matrix3d> reference_frame(const Eigen::Vector3d& x_r3, const Eigen::Vector3d& x_r2,
                                               const Eigen::Vector3d& x_r1, double min_angle_deg) {
  const Eigen::Vector3d b1 = x_r2 - x_r3, b2 = x_r1 - x_r2;
  const double n1 = b1.cross(b2).norm(), l1 = b1.norm(), l2 = b2.norm();
  if (!(l1 > 0.0) || !(l2 > 0.0)) return std::nullopt;
  const double angle = std::atan2(n1, std::abs(b1.dot(b2))) * kDegPerRad;  // 0 when collinear either way
  if (!(angle >= min_angle_deg) || !(n1 > 0.0)) return std::nullopt;
  const Eigen::Vector3d e_z = b2 / l2;
  const Eigen::Vector3d e_x = (-b1 + b1.dot(e_z) * e_z).normalized();
  Eigen::Matrix3d f;
  f.col(0) = e_x;
  f.col(1) = e_z.cross(e_x);
  f.col(2) = e_z;
  return f;
}

bool is_rest_calibration(std::string_view name) { return name == kRestCalibrationName || name == kRestBoneCalibrationName; }

bool has_trunk_references(const std::array<std::string, 3>& refs) {
  return is_trunk_landmark(refs[0]) && is_trunk_landmark(refs[1]) &&
         (is_trunk_landmark(refs[2]) || refs[2] == "LeftLeg" || refs[2] == "RightLeg");
}

int RestCalibration::calibrated_count() const {
  int n = 0;
  for (std::size_t k = 0; k < calibrated.size(); ++k) n += calibrated[k] || shifted[k];
  return n;
}

void RestCalibration::apply(std::size_t k, double& zeta_deg, double& omega_deg) const {
  if (k >= calibrated.size() || std::isnan(zeta_deg)) return;
  if (!calibrated[k]) {
    if (shifted[k]) zeta_deg = std::clamp(zeta_deg + zeta_shift_deg[k], 0.0, 180.0);
    return;
  }
  double w = omega_deg;
  if (std::isnan(w)) {
    // Undefined omega: at a pole the direction is still known; elsewhere the frame is degenerate.
    if (!(zeta_deg < 1e-6 || zeta_deg > 180.0 - 1e-6)) return;
    w = 0.0;
  }
  vector_torsion_from_direction(canonical_from_rig[k] * direction_from_vector_torsion(zeta_deg, w), zeta_deg, omega_deg);
}

RestCalibration posture_calibration(const std::vector<Eigen::Vector3d>& rest, const HumanoidMapping& mapping,
                                    const std::vector<ReferenceJoints>& refs, std::string_view method) {
  const bool align_trunk_bones = method == kRestBoneCalibrationName;
  RestCalibration c;
  c.canonical_from_rig.assign(refs.size(), Eigen::Matrix3d::Identity());
  c.calibrated.assign(refs.size(), 0);
  c.zeta_shift_deg.assign(refs.size(), 0.0);
  c.shifted.assign(refs.size(), 0);
  const RestBodyFrame body = rest_body_frame(rest, mapping);
  c.standing = body.standing;
  c.reason = body.reason;
  if (!body.standing) return c;
  const CanonicalRig& canon = canonical_rig();
  auto canonical_name = [&](int j) -> std::string {
    return j >= 0 && static_cast<std::size_t>(j) < mapping.canonical_of_joint.size() ? mapping.canonical_of_joint[j] : std::string();
  };
  for (std::size_t k = 0; k < refs.size(); ++k) {
    const ReferenceJoints& r = refs[k];
    // Any table: what decides is where the references are (trunk landmarks the canonical rig has).
    const std::string joint = canonical_name(r.joint);
    if (joint.empty()) continue;
    std::array<std::string, 3> names;
    for (int i = 0; i < 3; ++i) names[i] = canonical_name(r.refs[i]);
    if (!has_trunk_references(names)) continue;
    const auto f_rig = reference_frame(rest[r.refs[2]], rest[r.refs[1]], rest[r.refs[0]], kMinRestFrameDeg);
    const auto p3 = canon.position(names[2]), p2 = canon.position(names[1]), p1 = canon.position(names[0]);
    const auto pv = canon.position(joint);
    if (!p3 || !p2 || !p1) continue;
    const auto f_canon = reference_frame(*p3, *p2, *p1, kMinRestFrameDeg);
    if (!f_rig || !f_canon) {
      // No rest frame: shift zeta alone (the angle at r1 between r2 and v needs no frame; omega is NaN here).
      if (!pv) continue;
      double canon_zeta, rig_zeta, omega;
      vector_torsion_checked(*p3, *p2, *p1, *pv, canon_zeta, omega);
      vector_torsion_checked(rest[r.refs[2]], rest[r.refs[1]], rest[r.refs[0]], rest[r.joint], rig_zeta, omega);
      const double shift = canon_zeta - rig_zeta;
      if (std::isfinite(shift)) {
        c.zeta_shift_deg[k] = shift;
        c.shifted[k] = 1;
      }
      continue;
    }
    const Eigen::Matrix3d body_from_rig_frame = body.world_from_body.transpose() * *f_rig;
    const Eigen::Matrix3d body_from_canon_frame = canon.body.world_from_body.transpose() * *f_canon;
    c.canonical_from_rig[k] = body_from_canon_frame.transpose() * body_from_rig_frame;
    c.calibrated[k] = 1;
    if (align_trunk_bones && (joint == "LeftUpLeg" || joint == "RightUpLeg") && pv) {
      const Eigen::Vector3d rig_bone = rest[r.joint] - rest[r.refs[0]], canon_bone = *pv - *p1;
      if (rig_bone.norm() > 0.0 && canon_bone.norm() > 0.0) {
        const Eigen::Vector3d from = c.canonical_from_rig[k] * (f_rig->transpose() * rig_bone.normalized());
        const Eigen::Vector3d to = f_canon->transpose() * canon_bone.normalized();
        c.canonical_from_rig[k] = Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix() * c.canonical_from_rig[k];
      }
    }
  }
  return c;
}

RestCalibration rest_calibration(const Skeleton& skeleton, const HumanoidMapping& mapping,
                                 const std::vector<ReferenceJoints>& refs, const Motion* motion, std::string_view method) {
  RestCalibration c = posture_calibration(skeleton.rest_positions(), mapping, refs, method);
  c.source = "rest pose";
  if (c.standing || !motion || motion->frame_count < 1 || motion->channel_count != skeleton.channel_count()) return c;
  RestCalibration first =
      posture_calibration(world_positions(skeleton, *motion, FrameRange{0, 1, 1}), mapping, refs, method);
  if (!first.standing) {
    c.reason += "; nor does frame 0";
    return c;
  }
  first.source = "frame 0";
  first.reason = c.reason;
  return first;
}

void apply_rest_calibration(const RestCalibration& calibration, MotionAngles& angles) {
  const std::size_t n = angles.refs.size();
  for (int f = 0; f < angles.frames; ++f)
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = static_cast<std::size_t>(f) * n + k;
      calibration.apply(k, angles.zeta_deg[i], angles.omega_deg[i]);
    }
}

}  // namespace vtmotion
