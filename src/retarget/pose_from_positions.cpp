// Euler channels from world joint positions (pose_from_positions.hpp).
#include "vtmotion/pose_from_positions.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "vtmotion/rotation.hpp"

namespace vtmotion {

namespace {
Eigen::Matrix3d local_of(const Skeleton& sk, int j, const std::vector<double>& channels) {
  const JointLayout& l = sk.layout(j);
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  if (channels.empty()) return r;
  for (int k = 0; k < l.rotation_count; ++k) {
    const double a = channels[static_cast<std::size_t>(l.rotation_channel[k])] * (M_PI / 180.0);
    right_multiply_axis(r, l.rotation_axis[k], std::cos(a), std::sin(a));
  }
  return r;
}
}  // namespace

PoseFitPlan pose_fit_plan(const Skeleton& sk, const std::vector<char>& placed, const std::vector<char>& rotating,
                          const std::vector<double>& base, const std::vector<double>& importance) {
  const int n = sk.joint_count();
  PoseFitPlan plan;
  plan.targets.assign(static_cast<std::size_t>(n), {});
  plan.placed = placed;
  plan.placed.resize(static_cast<std::size_t>(n), 0);
  plan.rotating = rotating.empty() ? std::vector<char>(static_cast<std::size_t>(n), 1) : rotating;
  plan.rotating.resize(static_cast<std::size_t>(n), 1);
  plan.base = base;
  if (!plan.base.empty()) plan.base.resize(static_cast<std::size_t>(sk.channel_count()), 0.0);
  // The top placed joints (no placed ancestor) are moved by their position channels where they have them
  // (a root, or the hips under a root-motion node): they turn no joint above them.
  plan.translated.assign(static_cast<std::size_t>(n), 0);
  std::vector<char> below_placed(static_cast<std::size_t>(n), 0);
  for (int j = 0; j < n; ++j) {
    const int p = sk.parent(j);
    below_placed[j] = p >= 0 && (plan.placed[p] || below_placed[p]);
    if (plan.placed[j] && !below_placed[j] && sk.layout(j).has_position()) plan.translated[j] = 1;
  }
  // For each placed joint d, walk up: every joint j on the way (up to and including the first placed
  // ancestor) turns towards d, with the rest vector from j to d in j's frame (offsets below j summed; the
  // joints in between at rest, so their offsets add in j's frame).
  for (int d = 0; d < n; ++d) {
    if (!plan.placed[d] || sk.parent(d) < 0 || plan.translated[d]) continue;
    const double factor = static_cast<std::size_t>(d) < importance.size() ? importance[d] : 1.0;
    Eigen::Vector3d rest = sk.joint(d).offset;
    double fixable = 0;  // length of the part of the vector a rotating joint in between turns again
    for (int j = sk.parent(d); j >= 0; j = sk.parent(j)) {
      if (plan.rotating[j] && rest.norm() > 0) {
        const double rigid = std::clamp(1.0 - fixable / rest.norm(), 0.01, 1.0);
        plan.targets[j].push_back({d, rest, factor * rigid});
      }
      if (plan.placed[j]) break;
      // Up through j: in its parent's frame the vector is j's offset plus j's local rotation of it.
      if (plan.rotating[j]) {
        fixable = rest.norm();
        rest += sk.joint(j).offset;
      } else {
        rest = sk.joint(j).offset + local_of(sk, j, plan.base) * rest;
      }
    }
  }
  return plan;
}

Eigen::Matrix3d best_rotation(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to,
                              const std::vector<double>& weights) {
  std::vector<Eigen::Vector3d> a, b;
  std::vector<double> w;
  for (std::size_t i = 0; i < from.size() && i < to.size(); ++i) {
    const double na = from[i].norm(), nb = to[i].norm();
    if (!(na > 0) || !(nb > 0) || !std::isfinite(na) || !std::isfinite(nb)) continue;
    a.push_back(from[i] / na);
    b.push_back(to[i] / nb);
    w.push_back(i < weights.size() ? weights[i] : 1.0);
  }
  if (a.empty()) return Eigen::Matrix3d::Identity();
  if (a.size() == 1) return Eigen::Quaterniond::FromTwoVectors(a[0], b[0]).toRotationMatrix();
  // Kabsch: H = sum w a b^T = U S V^T, R = V diag(1, 1, det(V U^T)) U^T.
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) h += w[i] * a[i] * b[i].transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d u = svd.matrixU(), v = svd.matrixV();
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (v * u.transpose()).determinant() < 0 ? -1.0 : 1.0;
  return v * d * u.transpose();
}

void channels_from_positions(const Skeleton& sk, const PoseFitPlan& plan, const Eigen::Vector3d* positions,
                             const double* previous, double* channels) {
  const int n = sk.joint_count();
  std::vector<Eigen::Matrix3d> world(static_cast<std::size_t>(n));
  std::vector<Eigen::Vector3d> at(static_cast<std::size_t>(n));
  std::vector<Eigen::Vector3d> from, to;
  std::vector<double> weights;
  for (int c = 0; c < sk.channel_count(); ++c) channels[c] = plan.base.empty() ? 0.0 : plan.base[static_cast<std::size_t>(c)];
  for (int i = 0; i < n; ++i) {
    const Joint& j = sk.joint(i);
    const JointLayout& l = sk.layout(i);
    const Eigen::Matrix3d parent_world = j.parent >= 0 ? world[j.parent] : Eigen::Matrix3d::Identity();
    // Position: a translated joint where asked (its position channels; a parent's frame maps them), others
    // at their offsets.
    Eigen::Vector3d t = j.offset;
    if (plan.translated[i]) {
      const Eigen::Vector3d want =
          j.parent >= 0 ? Eigen::Vector3d(parent_world.transpose() * (positions[i] - at[j.parent])) : positions[i];
      for (int a = 0; a < 3; ++a)
        if (l.position_channel[a] >= 0) t[a] = want[a];
    }
    for (int a = 0; a < 3; ++a)
      if (l.position_channel[a] >= 0) channels[l.position_channel[a]] = t[a];
    at[i] = j.parent >= 0 ? Eigen::Vector3d(at[j.parent] + parent_world * t) : t;
    // Rotation: turn towards the placed joints below.
    Eigen::Matrix3d local = local_of(sk, i, plan.base);  // joints not fitted keep the base rotation
    if (plan.rotating[i] && l.rotation_count == 3 && !plan.targets[i].empty()) {
      from.clear();
      to.clear();
      weights.clear();
      for (const auto& target : plan.targets[i]) {
        from.push_back(parent_world * target.rest);
        to.push_back(positions[target.joint] - at[i]);
        weights.push_back(target.weight);
      }
      const Eigen::Matrix3d r = best_rotation(from, to, weights);
      local = parent_world.transpose() * r * parent_world;
      const auto order = euler_order_from_axes(l.rotation_axis[0], l.rotation_axis[1], l.rotation_axis[2]);
      if (order) {
        Eigen::Vector3d prev = Eigen::Vector3d::Zero();
        if (previous)
          for (int k = 0; k < 3; ++k) prev[k] = previous[l.rotation_channel[k]];
        const Eigen::Vector3d e = matrix_to_euler(*order, local, prev);
        for (int k = 0; k < 3; ++k) channels[l.rotation_channel[k]] = e[k];
        local = euler_to_matrix(*order, e);  // what the file will hold
      } else {
        local = local_of(sk, i, plan.base);
      }
    }
    world[i] = parent_world * local;
  }
}

}  // namespace vtmotion
