// The posture sampler (sampling.hpp).
#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

#include "regions/angle_pass.hpp"
#include "vtmotion/body_scale.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/humanoid_test.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/rotation.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/sampling.hpp"

namespace vtmotion {
namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

std::vector<Vec3> positions_of(const Skeleton& sk, const double* channels) {
  KinematicsWorkspace<double> ws;
  forward_kinematics(sk, channels, ws);
  return ws.world_position;
}

// Rest channels: zeros, roots' position channels at their offsets (so forward kinematics gives the rest pose).
std::vector<double> rest_channels(const Skeleton& sk) {
  std::vector<double> c(static_cast<std::size_t>(sk.channel_count()), 0.0);
  for (int i = 0; i < sk.joint_count(); ++i) {
    const JointLayout& l = sk.layout(i);
    for (int a = 0; a < 3; ++a)
      if (l.position_channel[a] >= 0) c[static_cast<std::size_t>(l.position_channel[a])] = sk.joint(i).offset[a];
  }
  return c;
}

}  // namespace

PostureSampler::PostureSampler(const MotionFile& file, const RegionModel* model, const SampleOptions& options)
    : options_(options), skeleton_(file.skeleton), model_(model) {
  const Skeleton& sk = skeleton_;
  mapping_ = options.profile ? map_humanoid(sk, options.profile) : map_tested_humanoid(file, nullptr);
  body_height_ = body_measures(sk, mapping_).body_height;
  capsules_ = CapsuleBody(sk, mapping_, options.capsules);
  if (options.method == SampleMethod::vt && !model) throw Error("method vt needs a region model");
  if (options.method == SampleMethod::box && !options.box) throw Error("method box needs channel ranges (training data)");
  if (options.box) box_ = *options.box;
  else box_ = uniform_channel_box(sk);

  // Reference posture: the rest pose when it is standing, else frame 0 (as the calibration takes it).
  reference_channels_ = rest_channels(sk);
  reference_ = positions_of(sk, reference_channels_.data());
  RestBodyFrame body = rest_body_frame(reference_, mapping_);
  if (!body.standing && file.motion.frame_count > 0) {
    std::vector<double> f0(file.motion.frame(0).begin(), file.motion.frame(0).end());
    const std::vector<Vec3> p0 = positions_of(sk, f0.data());
    const RestBodyFrame b0 = rest_body_frame(p0, mapping_);
    if (b0.standing) {
      reference_channels_ = f0;
      reference_ = p0;
      body = b0;
    }
  }
  if (!body.standing)
    throw Error("the skeleton has no standing reference posture (" + body.reason +
                "): give a file whose rest pose or frame 0 is standing");
  up_ = nearest_signed_axis(body.world_from_body.col(1));

  // Foot points and the floor.
  for (const char* side : {"LeftFoot", "RightFoot"}) {
    const auto ankle = mapping_.joint_of(side);
    if (!ankle) continue;
    for (int j = *ankle; j < sk.joint_count(); ++j) {
      int a = j;
      while (a >= 0 && a != *ankle) a = sk.parent(a);
      if (a != *ankle) break;
      foot_points_.push_back(j);
    }
  }
  {
    KinematicsWorkspace<double> ws;
    forward_kinematics(sk, reference_channels_.data(), ws);
    double lo = std::numeric_limits<double>::infinity();
    for (int j : foot_points_) {
      lo = std::min(lo, ws.world_position[j].dot(up_));
      for (const auto& e : sk.joint(j).end_sites) lo = std::min(lo, (ws.world_position[j] + ws.world_from_joint_rotation[j] * e).dot(up_));
    }
    floor_ = std::isfinite(lo) ? lo : 0.0;
  }

  // Model joints on this skeleton.
  std::vector<ReferenceJoints> refs;
  if (model) {
    regions_ = build_feasible_regions(*model, options.region);
    for (const ModelJoint& a : model_joints_of(sk, mapping_, *model)) {
      const FeasibleRegion* region = regions_.find(a.name);
      if (!region) continue;
      joints_.push_back(a);
      region_of_.push_back(static_cast<int>(region - regions_.regions.data()));
      refs.push_back(a.refs);
    }
    if (joints_.empty()) throw Error("no joint of the model is on this skeleton (profile " + mapping_.profile + ")");
    if (!model->calibration.empty()) {
      if (!is_rest_calibration(model->calibration)) throw Error("unknown model calibration '" + model->calibration + "'");
      calibration_ = posture_calibration(reference_, mapping_, refs, model->calibration);
    }
  }
  const std::size_t nj = joints_.size();
  if (calibration_.calibrated.size() != nj) {
    calibration_.canonical_from_rig.assign(nj, Mat3::Identity());
    calibration_.calibrated.assign(nj, 0);
    calibration_.shifted.assign(nj, 0);
    calibration_.zeta_shift_deg.assign(nj, 0.0);
  }
  length_.resize(nj);
  density_.resize(nj);
  drawn_.assign(nj, 0);
  kept_.assign(nj, 0);
  kept_zeta_.assign(nj, 0.0);
  kept_omega_.assign(nj, 0.0);
  for (std::size_t k = 0; k < nj; ++k) {
    length_[k] = (reference_[joints_[k].refs.joint] - reference_[joints_[k].refs.refs[0]]).norm();
    density_[k] = RegionDensity(regions_.regions[static_cast<std::size_t>(region_of_[k])], options.density_power);
  }

  // Placing order: from a seed of three joints (taken from the reference posture), every joint whose three
  // references are placed is placed from its drawn angles; the seed that places the most joints wins.
  placed_.assign(static_cast<std::size_t>(sk.joint_count()), 0);
  if (nj > 0) {
    std::size_t best_count = 0;
    std::vector<int> best_order, best_seed;
    bool best_is_pelvis = false;
    // A zero-length joint (CMU's LowerBack, Neck, shoulders) is where its parent is: placed with it.
    const auto zero = zero_length_joints(sk);
    anchor_.resize(static_cast<std::size_t>(sk.joint_count()));
    for (int j = 0; j < sk.joint_count(); ++j)
      anchor_[j] = zero[j] && sk.parent(j) >= 0 && !sk.layout(j).has_position() ? anchor_[sk.parent(j)] : j;
    // The pelvis (Hips, both hip joints and the rig's LowerBack where it has one, all rigid on the hips):
    // one body, placed as a whole from the reference posture, so no draw can change its width.
    std::vector<int> pelvis;
    for (const char* name : {"Hips", "LeftUpLeg", "RightUpLeg", "LowerBack"})
      if (const auto j = mapping_.joint_of(name)) pelvis.push_back(*j);
    std::vector<char> is_model_joint(static_cast<std::size_t>(sk.joint_count()), 0);
    for (const auto& a : joints_) is_model_joint[static_cast<std::size_t>(a.refs.joint)] = 1;
    std::vector<std::vector<int>> seeds;
    if (pelvis.size() >= 3) seeds.push_back(pelvis);
    for (std::size_t s = 0; s < nj; ++s) seeds.emplace_back(joints_[s].refs.refs.begin(), joints_[s].refs.refs.end());
    for (std::size_t s = 0; s < seeds.size(); ++s) {
      std::vector<char> in(static_cast<std::size_t>(sk.joint_count()), 0);
      const std::vector<int>& seed = seeds[s];
      for (int j : seed) in[anchor_[j]] = 1;
      // A reference that no model joint places is carried (see below), so it never blocks the order.
      auto is_in = [&](int j) { return in[anchor_[j]] != 0 || !is_model_joint[static_cast<std::size_t>(anchor_[j])]; };
      std::vector<int> order;
      for (bool progress = true; progress;) {
        progress = false;
        for (std::size_t k = 0; k < nj; ++k) {
          const auto& r = joints_[k].refs;
          if (is_in(r.joint) || !is_in(r.refs[0]) || !is_in(r.refs[1]) || !is_in(r.refs[2]) || density_[k].empty()) continue;
          in[r.joint] = 1;
          order.push_back(static_cast<int>(k));
          progress = true;
        }
      }
      const bool is_pelvis = s == 0 && pelvis.size() >= 3;
      if (order.size() > best_count || (order.size() == best_count && is_pelvis && !best_is_pelvis)) {
        best_count = order.size();
        best_order = order;
        best_seed = seed;
        best_is_pelvis = is_pelvis;
      }
    }
    order_ = best_order;
    seed_ = best_seed;
    // The chest is one body too: real captures keep the shoulder width exact (CMU's clavicles turn
    // together), so the right shoulder is carried rigidly with the left one (its place in the frame of
    // Spine, its own r1 and LeftArm as in the reference posture), not drawn on its own.
    {
      auto index_of = [&](const char* name) {
        for (std::size_t k = 0; k < nj; ++k)
          if (joints_[k].name == name) return static_cast<int>(k);
        return -1;
      };
      const int kl = index_of("LeftArm"), kr = index_of("RightArm");
      auto pos = [&](int k) { return std::find(order_.begin(), order_.end(), k); };
      if (kl >= 0 && kr >= 0 && pos(kl) != order_.end() && pos(kr) != order_.end() && !kept_[kr]) {
        const auto& rr = joints_[static_cast<std::size_t>(kr)].refs;
        const int c = joints_[static_cast<std::size_t>(kl)].refs.joint, a = rr.refs[1], b = rr.refs[0];
        const auto f = reference_frame(reference_[c], reference_[anchor_[a]], reference_[anchor_[b]], 1.0);
        if (f) {
          order_.erase(pos(kr));
          order_.insert(pos(kl) + 1, kr);
          rigid_right_arm_ = kr;
          rigid_frame_ = {c, a, b};
          rigid_local_ = f->transpose() * (reference_[rr.joint] - reference_[anchor_[b]]);
        }
      }
    }
    for (int j : seed_) placed_[j] = placed_[anchor_[j]] = 1;
    for (int k : order_) {
      drawn_[k] = 1;
      placed_[joints_[k].refs.joint] = 1;
    }
    for (int j = 0; j < sk.joint_count(); ++j)
      if (placed_[anchor_[j]]) placed_[j] = 1;
    // Every model joint must be placed (else its angles would be the reference posture's, unrelated to the
    // drawn ones). A reference that is not (a rig's own clavicle or lower-neck joint, rigid on the chest) is
    // carried: it sits where the channels fitted so far put it, and realize() places the drawn joints again
    // from there until the angles agree.
    for (std::size_t k = 0; k < nj; ++k)
      if (!placed_[joints_[k].refs.joint])
        throw Error("cannot place joint '" + sk.joint(joints_[k].refs.joint).name + "' from the model's references (joint " +
                    joints_[k].name + ")");
  }
  // Joints the fit turns: placed, mapped (a clavicle carries an arm) or zero-length (CMU's hip and shoulder
  // joints turn one bone each); the others (CC_Base's pelvis, waist and twist bones) keep the reference
  // posture's rotation, so what they carry moves rigidly. The seed's targets weigh most: the trunk stays as
  // placed and rigidly carried joints follow it.
  {
    const auto zero = zero_length_joints(sk);
    std::vector<char> rotating(static_cast<std::size_t>(sk.joint_count()), 0);
    std::vector<double> importance(static_cast<std::size_t>(sk.joint_count()), 1.0);
    for (int j = 0; j < sk.joint_count(); ++j)
      rotating[j] = placed_[j] || !mapping_.canonical_of_joint[static_cast<std::size_t>(j)].empty() || zero[j];
    for (int j : seed_) importance[j] = 100.0;
    plan_ = pose_fit_plan(sk, placed_, rotating, reference_channels_, importance);
  }

  // Kept joints: their angles measured on the given posture.
  if (!options.keep.empty()) {
    if (!options.keep_pose) throw Error("--keep needs a posture (--pose FILE:FRAME)");
    if (!model) throw Error("--keep needs a region model");
    const MotionFile& pose = *options.keep_pose;
    if (options.keep_frame < 0 || options.keep_frame >= pose.motion.frame_count)
      throw Error(pose.source + ": no frame " + std::to_string(options.keep_frame) + " (it has " +
                  std::to_string(pose.motion.frame_count) + ")");
    const HumanoidMapping pm = map_humanoid(pose.skeleton, options.profile);
    const std::vector<ModelJoint> pj = model_joints_of(pose.skeleton, pm, *model);
    std::vector<ReferenceJoints> prefs;
    for (const auto& a : pj) prefs.push_back(a.refs);
    const std::vector<Vec3> x = positions_of(pose.skeleton, pose.motion.frame(options.keep_frame).data());
    std::vector<double> z(pj.size()), w(pj.size());
    frame_angles(prefs, x.data(), z.data(), w.data());
    if (!model->calibration.empty()) {
      const RestCalibration pc = rest_calibration(pose.skeleton, pm, prefs, &pose.motion, model->calibration);
      for (std::size_t k = 0; k < pj.size(); ++k) pc.apply(k, z[k], w[k]);
    }
    for (const auto& name : options.keep) {
      const auto mine = std::find_if(joints_.begin(), joints_.end(), [&](const ModelJoint& a) { return a.name == name; });
      const auto theirs = std::find_if(pj.begin(), pj.end(), [&](const ModelJoint& a) { return a.name == name; });
      if (mine == joints_.end() || theirs == pj.end()) continue;
      const auto k = static_cast<std::size_t>(mine - joints_.begin());
      const auto q = static_cast<std::size_t>(theirs - pj.begin());
      if (!std::isfinite(z[q]) || !std::isfinite(w[q]))
        throw Error(pose.source + ": the angles of " + name + " are undefined in frame " + std::to_string(options.keep_frame));
      kept_[k] = 1;
      kept_zeta_[k] = z[q];
      kept_omega_[k] = w[q];
    }
  }
}

void PostureSampler::measure(const Vec3* x, double* zeta, double* omega) const {
  thread_local std::vector<ReferenceJoints> refs;
  refs.clear();
  for (const auto& j : joints_) refs.push_back(j.refs);
  frame_angles(refs, x, zeta, omega);
  for (std::size_t k = 0; k < joints_.size(); ++k) calibration_.apply(k, zeta[k], omega[k]);
}

PostureVerdict PostureSampler::judge_positions(const Vec3* x) const {
  PostureVerdict v;
  if (!joints_.empty()) {
    thread_local std::vector<double> z, w;
    z.resize(joints_.size());
    w.resize(joints_.size());
    measure(x, z.data(), w.data());
    for (std::size_t k = 0; k < joints_.size(); ++k) {
      const FeasibleRegion& region = regions_.regions[static_cast<std::size_t>(region_of_[k])];
      const double d = region.distance_outside_deg(z[k], w[k]);
      // The one rule for undefined torsion (kUndefinedFrameDeg): such a posture is redrawn.
      if (std::isnan(d) || std::isnan(w[k])) v.degenerate = true;
      else if (d > 0.0 || !region.contains(z[k], w[k])) v.outside.push_back(joints_[k].name);
    }
  }
  v.intersection = capsules_.intersection(x);
  return v;
}

PostureVerdict PostureSampler::judge(const double* channels) const {
  thread_local KinematicsWorkspace<double> ws;
  forward_kinematics(skeleton_, channels, ws);
  return judge_positions(ws.world_position.data());
}

bool PostureSampler::place_drawn(const double* zeta_deg, const double* omega_deg, std::vector<Vec3>& x) const {
  for (int k : order_) {
    const auto& r = joints_[static_cast<std::size_t>(k)].refs;
    for (int j : r.refs) x[j] = x[anchor_[j]];  // a zero-length reference is where its parent is
    const double zeta = zeta_deg[k], omega = omega_deg[k];
    // From the model's (calibrated) angles to the rig's frame.
    Vec3 u;
    if (calibration_.calibrated[k]) {
      u = calibration_.canonical_from_rig[k].transpose() * direction_from_vector_torsion(zeta, omega);
    } else if (calibration_.shifted[k]) {
      u = direction_from_vector_torsion(std::clamp(zeta - calibration_.zeta_shift_deg[k], 0.0, 180.0), omega);
    } else {
      u = direction_from_vector_torsion(zeta, omega);
    }
    const auto frame = reference_frame(x[r.refs[2]], x[r.refs[1]], x[r.refs[0]], 1e-6);
    if (!frame) return false;
    x[r.joint] = x[r.refs[0]] + length_[k] * (*frame * u);
    if (k == rigid_right_arm_) {  // carried with the chest instead (see the constructor)
      const auto& [c, a, b] = rigid_frame_;
      const auto chest = reference_frame(x[c], x[a], x[b], 1e-6);
      if (!chest) return false;
      x[r.joint] = x[b] + *chest * rigid_local_;
    }
  }
  for (std::size_t j = 0; j < x.size(); ++j)
    if (anchor_[j] != static_cast<int>(j)) x[j] = x[static_cast<std::size_t>(anchor_[j])];
  return true;
}

void PostureSampler::draw_angles(SampleRandom& random, double* zeta_deg, double* omega_deg) const {
  for (int k : order_) {
    if (kept_[k]) {
      zeta_deg[k] = kept_zeta_[k];
      omega_deg[k] = kept_omega_[k];
    } else {
      density_[k].draw(random, zeta_deg[k], omega_deg[k]);
    }
  }
}

void PostureSampler::draw_angles_near(SampleRandom& random, const double* nz, const double* nw, double sigma,
                                      double* zeta_deg, double* omega_deg) const {
  for (int k : order_) {
    if (kept_[k]) {
      zeta_deg[k] = kept_zeta_[k];
      omega_deg[k] = kept_omega_[k];
    } else {
      density_[k].draw_near(random, nz[k], nw[k], sigma, zeta_deg[k], omega_deg[k]);
    }
  }
}

bool PostureSampler::support_point(const double* channels, int& id, Vec3& at) const {
  if (foot_points_.empty()) return false;
  thread_local KinematicsWorkspace<double> ws;
  forward_kinematics(skeleton_, channels, ws);
  double lo = std::numeric_limits<double>::infinity();
  int code = 0;
  for (int j : foot_points_) {
    auto consider = [&](const Vec3& p, int c) {
      if (p.dot(up_) < lo) {
        lo = p.dot(up_);
        id = c;
        at = p;
      }
    };
    consider(ws.world_position[j], code++);
    for (const auto& e : skeleton_.joint(j).end_sites) consider(ws.world_position[j] + ws.world_from_joint_rotation[j] * e, code++);
  }
  return std::isfinite(lo);
}

Vec3 PostureSampler::foot_point(const double* channels, int id) const {
  thread_local KinematicsWorkspace<double> ws;
  forward_kinematics(skeleton_, channels, ws);
  int code = 0;
  for (int j : foot_points_) {
    if (code++ == id) return ws.world_position[j];
    for (const auto& e : skeleton_.joint(j).end_sites)
      if (code++ == id) return ws.world_position[j] + ws.world_from_joint_rotation[j] * e;
  }
  return Vec3::Zero();
}

void PostureSampler::turn_heading(double angle_rad, std::vector<Vec3>& x) const {
  const Mat3 turn = Eigen::AngleAxisd(angle_rad, up_).toRotationMatrix();
  const auto hips = mapping_.joint_of("Hips");
  const Vec3 centre = x[hips ? *hips : 0];
  for (std::size_t j = 0; j < x.size(); ++j)
    if (placed_[j]) x[j] = centre + turn * (x[j] - centre);
}

bool PostureSampler::draw_placed(SampleRandom& random, std::vector<double>& z, std::vector<double>& w,
                                 std::vector<Vec3>& x) const {
  z.assign(joints_.size(), 0.0);
  w.assign(joints_.size(), 0.0);
  draw_angles(random, z.data(), w.data());
  x = reference_;
  if (!place_drawn(z.data(), w.data(), x)) return false;
  if (options_.random_heading) turn_heading(random.uniform(0.0, 2.0 * M_PI), x);
  return true;
}

bool PostureSampler::draw_positions(SampleRandom& random, std::vector<Vec3>& x) const {
  thread_local std::vector<double> z, w;
  return draw_placed(random, z, w, x);
}

bool PostureSampler::realize(const double* zeta_deg, const double* omega_deg, std::vector<Vec3>& x, const double* previous,
                             double* channels) const {
  // Positions -> channels; where the rig carries placed joints rigidly (CC_Base's pelvis, Bandai Namco's
  // chest and shoulders) the channels reach them only approximately, so the drawn angles are placed again
  // from the references the channels did reach, and fitted again, until the angles agree (at most 4 rounds).
  thread_local KinematicsWorkspace<double> ws;
  thread_local std::vector<double> z, w;
  z.resize(joints_.size());
  w.resize(joints_.size());
  for (int round = 0;; ++round) {
    channels_from_positions(skeleton_, plan_, x.data(), previous, channels);
    if (round == options_.fit_rounds) break;
    forward_kinematics(skeleton_, channels, ws);
    measure(ws.world_position.data(), z.data(), w.data());
    double worst = 0;
    for (int k : order_) {
      if (k == rigid_right_arm_) continue;  // carried, not drawn: its angles follow the chest
      const double d = angular_distance_deg(zeta_deg[k], omega_deg[k], z[k], w[k]);
      worst = std::isnan(d) ? std::numeric_limits<double>::infinity() : std::max(worst, d);
    }
    if (worst < 1e-7) break;
    x = ws.world_position;  // placed, carried and rigid joints where the channels put them
    if (!place_drawn(zeta_deg, omega_deg, x)) return false;
  }
  if (options_.feet_on_floor) put_on_floor(channels);
  return true;
}

void PostureSampler::put_on_floor(double* channels) const {
  if (foot_points_.empty()) return;
  thread_local KinematicsWorkspace<double> ws;
  forward_kinematics(skeleton_, channels, ws);
  double lo = std::numeric_limits<double>::infinity();
  for (int j : foot_points_) {
    lo = std::min(lo, ws.world_position[j].dot(up_));
    for (const auto& e : skeleton_.joint(j).end_sites) lo = std::min(lo, (ws.world_position[j] + ws.world_from_joint_rotation[j] * e).dot(up_));
  }
  if (!std::isfinite(lo)) return;
  const Vec3 shift = (floor_ - lo) * up_;
  const JointLayout& l = skeleton_.layout(0);
  // The root's position channels move the body (in world axes: the root has no parent).
  for (int a = 0; a < 3; ++a)
    if (l.position_channel[a] >= 0) channels[l.position_channel[a]] += shift[a];
}

void PostureSampler::channels_from(const std::vector<Vec3>& x, const double* previous, double* channels) const {
  channels_from_positions(skeleton_, plan_, x.data(), previous, channels);
  if (options_.feet_on_floor) put_on_floor(channels);
}

bool PostureSampler::draw_vt_channels(SampleRandom& random, double* channels) const {
  thread_local std::vector<Vec3> x;
  thread_local std::vector<double> z, w;
  if (!draw_placed(random, z, w, x)) return false;
  return realize(z.data(), w.data(), x, nullptr, channels);
}

void PostureSampler::draw_channels_baseline(SampleRandom& random, double* channels) const {
  const Skeleton& sk = skeleton_;
  std::copy(reference_channels_.begin(), reference_channels_.end(), channels);
  const auto hips = mapping_.joint_of("Hips");
  for (int i = 0; i < sk.joint_count(); ++i) {
    if (i == 0 || (hips && i == *hips)) continue;  // the body stays upright as in the reference posture
    const JointLayout& l = sk.layout(i);
    for (int k = 0; k < l.rotation_count; ++k) {
      const auto c = static_cast<std::size_t>(l.rotation_channel[k]);
      channels[c] = options_.method == SampleMethod::box && box_.known[c] ? random.uniform(box_.lo[c], box_.hi[c])
                                                                           : random.uniform(-180.0, 180.0);
    }
  }
  // ASF limits: the dofs drawn in the bone's axis frame, written as the joint's local rotation.
  for (const auto& a : box_.asf) {
    if (options_.method != SampleMethod::box || a.joint == 0 || (hips && a.joint == *hips)) continue;
    const JointLayout& l = sk.layout(a.joint);
    const auto order = euler_order_from_axes(l.rotation_axis[0], l.rotation_axis[1], l.rotation_axis[2]);
    if (!order) continue;
    std::array<double, 3> v{};
    for (int d = 0; d < 3; ++d) v[static_cast<std::size_t>(d)] = random.uniform(a.lo[static_cast<std::size_t>(d)], a.hi[static_cast<std::size_t>(d)]);
    const Mat3 m = axis_rotation(2, v[2] * (M_PI / 180.0)) * axis_rotation(1, v[1] * (M_PI / 180.0)) *
                   axis_rotation(0, v[0] * (M_PI / 180.0));
    const Vec3 e = matrix_to_euler(*order, a.axis * m * a.axis.transpose(), Vec3::Zero());
    for (int k = 0; k < 3; ++k) channels[l.rotation_channel[k]] = e[k];
  }
  if (options_.random_heading && sk.layout(0).rotation_count == 3) {
    // Turn the root about up.
    const JointLayout& l = sk.layout(0);
    const auto order = euler_order_from_axes(l.rotation_axis[0], l.rotation_axis[1], l.rotation_axis[2]);
    if (order) {
      Vec3 e;
      for (int k = 0; k < 3; ++k) e[k] = channels[l.rotation_channel[k]];
      const Mat3 r = Eigen::AngleAxisd(random.uniform(0.0, 2.0 * M_PI), up_).toRotationMatrix() * euler_to_matrix(*order, e);
      const Vec3 out = matrix_to_euler(*order, r, e);
      for (int k = 0; k < 3; ++k) channels[l.rotation_channel[k]] = out[k];
    }
  }
  if (options_.feet_on_floor) put_on_floor(channels);
}

void PostureSampler::sample(SampleRandom& random, double* channels, SampleCounts& counts) const {
  ++counts.postures;
  const int attempts = std::max(1, options_.max_attempts);
  for (int a = 0; a < attempts; ++a) {
    ++counts.attempts;
    bool ok = true;
    if (options_.method == SampleMethod::vt) {
      ok = draw_vt_channels(random, channels);
    } else {
      draw_channels_baseline(random, channels);
    }
    if (!ok) {
      ++counts.degenerate;
      continue;
    }
    PostureVerdict v = judge(channels);
    if (!options_.reject_outside) {
      v.outside.clear();
      v.degenerate = false;
    }
    if (!options_.reject_self_intersection) v.intersection.reset();
    if (v.ok()) {
      if (a == 0) ++counts.accepted_first;
      return;
    }
    for (const auto& j : v.outside) ++counts.outside[j];
    if (v.intersection) ++counts.self_intersection[*v.intersection];
    if (v.degenerate) ++counts.degenerate;
  }
  ++counts.exhausted;
}

Motion PostureSampler::sample_postures(int count, SampleCounts& counts, int threads,
                                       const std::function<void(int, int)>& progress) const {
  Motion m;
  m.frame_count = std::max(0, count);
  m.channel_count = skeleton_.channel_count();
  m.frame_time = 1.0;  // one posture per second: easy to step through in a viewer
  m.values.assign(static_cast<std::size_t>(m.frame_count) * static_cast<std::size_t>(m.channel_count), 0.0);
  const int nt = std::max(1, std::min(threads, m.frame_count));
  std::atomic<int> next{0}, done{0};
  std::vector<SampleCounts> per(static_cast<std::size_t>(nt));
  auto work = [&](int t) {
    for (int i = next++; i < m.frame_count; i = next++) {
      SampleRandom random(options_.seed, static_cast<std::uint64_t>(i));
      sample(random, m.frame(i).data(), per[static_cast<std::size_t>(t)]);
      ++done;
    }
  };
  if (nt == 1) {
    for (int i = 0; i < m.frame_count; ++i) {
      SampleRandom random(options_.seed, static_cast<std::uint64_t>(i));
      sample(random, m.frame(i).data(), per[0]);
      if (progress && (i % 64 == 63 || i + 1 == m.frame_count)) progress(i + 1, m.frame_count);
    }
  } else {
    std::vector<std::thread> pool;
    for (int t = 1; t < nt; ++t) pool.emplace_back(work, t);
    work(0);
    for (auto& th : pool) th.join();
    if (progress) progress(m.frame_count, m.frame_count);
  }
  for (const auto& c : per) counts.add(c);
  return m;
}

}  // namespace vtmotion
