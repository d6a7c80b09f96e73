#pragma once
// Forward kinematics on a flat skeleton, templated on the scalar (double or ceres::Jet).
// W_j = W_parent(j) * T(t_j) * R_j; position channels replace OFFSET (per axis).
#include <Eigen/Core>
#include <cmath>
#include <span>
#include <vector>

#include "vtmotion/motion.hpp"
#include "vtmotion/rotation.hpp"
#include "vtmotion/skeleton.hpp"

namespace vtmotion {

// Per-frame results, reused across frames so hot loops allocate nothing.
template <typename T>
struct KinematicsWorkspace {
  std::vector<Eigen::Matrix<T, 3, 3>> world_from_joint_rotation;
  std::vector<Eigen::Matrix<T, 3, 1>> world_position;
  void resize(int joints) {
    world_from_joint_rotation.resize(joints);
    world_position.resize(joints);
  }
};

// Local rotation of joint i from its channel values (degrees), composed in listed order.
template <typename T>
Eigen::Matrix<T, 3, 3> local_rotation(const JointLayout& l, const T* channels) {
  using std::cos;
  using std::sin;
  Eigen::Matrix<T, 3, 3> r = Eigen::Matrix<T, 3, 3>::Identity();
  for (int k = 0; k < l.rotation_count; ++k) {
    const T a = deg_to_rad(channels[l.rotation_channel[k]]);
    right_multiply_axis(r, l.rotation_axis[k], T(cos(a)), T(sin(a)));
  }
  return r;
}

template <typename T>
Eigen::Matrix<T, 3, 1> local_translation(const Joint& j, const JointLayout& l, const T* channels) {
  Eigen::Matrix<T, 3, 1> t;
  for (int a = 0; a < 3; ++a) t[a] = l.position_channel[a] >= 0 ? channels[l.position_channel[a]] : T(j.offset[a]);
  return t;
}

// One frame: channels has skeleton.channel_count() values.
template <typename T>
void forward_kinematics(const Skeleton& skeleton, const T* channels, KinematicsWorkspace<T>& ws) {
  const int n = skeleton.joint_count();
  if (static_cast<int>(ws.world_position.size()) != n) ws.resize(n);
  for (int i = 0; i < n; ++i) {
    const Joint& j = skeleton.joint(i);
    const JointLayout& l = skeleton.layout(i);
    const Eigen::Matrix<T, 3, 1> t = local_translation(j, l, channels);
    const Eigen::Matrix<T, 3, 3> r = local_rotation(l, channels);
    if (j.parent < 0) {
      ws.world_position[i] = t;
      ws.world_from_joint_rotation[i] = r;
    } else {
      const auto& pr = ws.world_from_joint_rotation[j.parent];
      ws.world_position[i] = ws.world_position[j.parent] + pr * t;
      ws.world_from_joint_rotation[i] = pr * r;
    }
  }
}

// Fast double-only path: world positions only for one frame (rotations still in ws).
void forward_kinematics_fast(const Skeleton& skeleton, const double* channels, KinematicsWorkspace<double>& ws);

// World positions of every joint for frames [range), as frames x joints, using all threads given.
std::vector<Eigen::Vector3d> world_positions(const Skeleton& skeleton, const Motion& motion, FrameRange range = {},
                                             int threads = 1);
// World positions of end sites for one frame (after forward_kinematics), in joint order.
void end_site_positions(const Skeleton& skeleton, const KinematicsWorkspace<double>& ws,
                        std::vector<Eigen::Vector3d>& out);

}  // namespace vtmotion
