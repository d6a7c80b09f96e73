// Measured naturalness of sampled postures (sampling_eval.hpp).
#include "vtmotion/sampling_eval.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

#include "vtmotion/body_scale.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/kinematics.hpp"

namespace vtmotion {

PostureFeatures::PostureFeatures(const Skeleton& sk, const HumanoidMapping& mapping, const Eigen::Vector3d& up)
    : skeleton_(&sk), up_(up.normalized()) {
  const auto h = mapping.joint_of("Hips"), l = mapping.joint_of("LeftUpLeg"), r = mapping.joint_of("RightUpLeg");
  if (!h || !l || !r || !mapping.joint_of("Head")) throw Error("posture features need Hips, LeftUpLeg, RightUpLeg and Head mapped");
  hips_ = *h;
  left_ = *l;
  right_ = *r;
  height_ = body_measures(sk, mapping).body_height;
  for (const char* name : {"Hips", "Spine", "Spine1", "Neck", "Head", "LeftArm", "LeftForeArm", "LeftHand", "RightArm",
                           "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "RightUpLeg",
                           "RightLeg", "RightFoot", "RightToeBase"})
    if (const auto j = mapping.joint_of(name)) {
      joints_.push_back(*j);
      names_.emplace_back(name);
    }
}

void PostureFeatures::features(const Eigen::Vector3d* x, double* out) const {
  Eigen::Vector3d hip_line = x[left_] - x[right_];
  hip_line -= hip_line.dot(up_) * up_;
  // A fixed horizontal axis: the principal axis perpendicular to up, nearest the world X axis.
  Eigen::Vector3d ref = Eigen::Vector3d::UnitX();
  if (std::abs(up_.dot(ref)) > 0.9) ref = Eigen::Vector3d::UnitZ();
  ref -= ref.dot(up_) * up_;
  ref.normalize();
  Eigen::Matrix3d turn = Eigen::Matrix3d::Identity();
  if (hip_line.norm() > 0) {
    const double a = std::atan2(up_.dot(hip_line.cross(ref)), hip_line.dot(ref));
    turn = Eigen::AngleAxisd(a, up_).toRotationMatrix();
  }
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const Eigen::Vector3d f = turn * (x[joints_[i]] - x[hips_]) / height_;
    out[3 * i] = f[0];
    out[3 * i + 1] = f[1];
    out[3 * i + 2] = f[2];
  }
}

void PostureFeatures::motion_features(const Motion& m, int first, int step, std::vector<double>& out) const {
  KinematicsWorkspace<double> ws;
  const std::size_t w = 3 * joints_.size();
  for (int f = std::max(0, first); f < m.frame_count; f += std::max(1, step)) {
    forward_kinematics(*skeleton_, m.frame(f).data(), ws);
    const std::size_t at = out.size();
    out.resize(at + w);
    features(ws.world_position.data(), out.data() + at);
  }
}

double posture_distance(const double* a, const double* b, int joints) {
  double s = 0;
  for (int j = 0; j < joints; ++j) {
    const double dx = a[3 * j] - b[3 * j], dy = a[3 * j + 1] - b[3 * j + 1], dz = a[3 * j + 2] - b[3 * j + 2];
    s += std::sqrt(dx * dx + dy * dy + dz * dz);
  }
  return s / joints;
}

std::vector<double> nearest_distances(const std::vector<double>& q, const std::vector<double>& r, int joints, int threads) {
  const std::size_t w = 3 * static_cast<std::size_t>(joints);
  const std::size_t nq = q.size() / w, nr = r.size() / w;
  std::vector<double> out(nq, std::numeric_limits<double>::infinity());
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i = next++; i < nq; i = next++) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < nr; ++k) best = std::min(best, posture_distance(q.data() + i * w, r.data() + k * w, joints));
      out[i] = best;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::max(1, threads); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  return out;
}

double mean_pairwise_distance(const std::vector<double>& rows, int joints, int max_rows) {
  const std::size_t w = 3 * static_cast<std::size_t>(joints);
  const std::size_t n = rows.size() / w;
  std::vector<std::size_t> pick;
  const std::size_t m = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(2, max_rows)));
  for (std::size_t i = 0; i < m; ++i) pick.push_back(i * n / m);
  double s = 0;
  long long c = 0;
  for (std::size_t i = 0; i < pick.size(); ++i)
    for (std::size_t k = i + 1; k < pick.size(); ++k) {
      s += posture_distance(rows.data() + pick[i] * w, rows.data() + pick[k] * w, joints);
      ++c;
    }
  return c ? s / static_cast<double>(c) : 0.0;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace vtmotion
