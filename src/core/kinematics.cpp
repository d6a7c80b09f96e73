#include "vtmotion/kinematics.hpp"

#include <thread>

namespace vtmotion {

void forward_kinematics_fast(const Skeleton& skeleton, const double* channels, KinematicsWorkspace<double>& ws) {
  const int n = skeleton.joint_count();
  if (static_cast<int>(ws.world_position.size()) != n) ws.resize(n);
  for (int i = 0; i < n; ++i) {
    const Joint& j = skeleton.joint(i);
    const JointLayout& l = skeleton.layout(i);
    Eigen::Vector3d t = j.offset;
    if (l.has_position())
      for (int a = 0; a < 3; ++a)
        if (l.position_channel[a] >= 0) t[a] = channels[l.position_channel[a]];
    Eigen::Matrix3d& w = ws.world_from_joint_rotation[i];
    if (j.parent < 0) {
      w.setIdentity();
      ws.world_position[i] = t;
    } else {
      const Eigen::Matrix3d& pw = ws.world_from_joint_rotation[j.parent];
      ws.world_position[i].noalias() = ws.world_position[j.parent] + pw * t;
      w = pw;
    }
    // Compose the rotation channels straight onto the world rotation: W = W_parent * R1 * R2 * R3.
    for (int k = 0; k < l.rotation_count; ++k) {
      const double v = channels[l.rotation_channel[k]];
      if (v == 0.0) continue;
      double s, c;
      sincos(v * (M_PI / 180.0), &s, &c);
      right_multiply_axis(w, l.rotation_axis[k], c, s);
    }
  }
}

std::vector<Eigen::Vector3d> world_positions(const Skeleton& skeleton, const Motion& motion, FrameRange range, int threads) {
  const FrameRange r = resolve(range, motion.frame_count);
  const int n = skeleton.joint_count();
  const int frames = (r.end - r.begin + r.step - 1) / r.step;
  std::vector<Eigen::Vector3d> out(static_cast<size_t>(frames) * n);
  auto work = [&](int from, int to) {
    KinematicsWorkspace<double> ws;
    ws.resize(n);
    for (int k = from; k < to; ++k) {
      forward_kinematics_fast(skeleton, motion.frame(r.begin + k * r.step).data(), ws);
      std::copy(ws.world_position.begin(), ws.world_position.end(), out.begin() + static_cast<size_t>(k) * n);
    }
  };
  threads = std::max(1, std::min(threads, frames / 256 + 1));
  if (threads == 1) {
    work(0, frames);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(work, frames * t / threads, frames * (t + 1) / threads);
    for (auto& th : pool) th.join();
  }
  return out;
}

void end_site_positions(const Skeleton& skeleton, const KinematicsWorkspace<double>& ws, std::vector<Eigen::Vector3d>& out) {
  out.clear();
  for (int i = 0; i < skeleton.joint_count(); ++i)
    for (const auto& e : skeleton.joint(i).end_sites)
      out.push_back(ws.world_position[i] + ws.world_from_joint_rotation[i] * e);
}

}  // namespace vtmotion
