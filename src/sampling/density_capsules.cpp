// Drawing from a region's density, capsules, baseline boxes (sampling.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "vtmotion/asf_amc.hpp"
#include "vtmotion/body_scale.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/sampling.hpp"

namespace vtmotion {

// ---- RegionDensity

RegionDensity::RegionDensity(const FeasibleRegion& region, double power) {
  omega_bins_ = region.omega_bins();
  bin_deg_ = region.bin_deg();
  const auto& inside = region.inside();
  const auto& smoothed = region.smoothed();
  double total = 0;
  for (std::size_t c = 0; c < inside.size() && c < smoothed.size(); ++c) {
    if (!inside[c] || !(smoothed[c] > 0)) continue;
    const double w = power == 1.0 ? smoothed[c] : std::pow(smoothed[c], power);
    if (!(w > 0) || !std::isfinite(w)) continue;
    cells_.push_back(static_cast<int>(c));
    weight_.push_back(w);
    total += w;
    cumulative_.push_back(total);
  }
}

void RegionDensity::point_in_cell(SampleRandom& random, int cell, double& zeta_deg, double& omega_deg) const {
  const int z = cell / omega_bins_, w = cell % omega_bins_;
  const double z0 = z * bin_deg_ * (M_PI / 180.0), z1 = (z + 1) * bin_deg_ * (M_PI / 180.0);
  // Uniform on the sphere: cos(zeta) uniform between the row's edges.
  const double c0 = std::cos(z0), c1 = std::cos(z1);
  const double c = c0 + random.uniform() * (c1 - c0);
  double zeta = std::atan2(std::sqrt(std::max(0.0, 1.0 - c * c)), c) * (180.0 / M_PI);
  // Strictly inside the cell, so that rounding in the round trip through positions keeps the cell.
  const double eps = 1e-7 * bin_deg_;
  zeta = std::clamp(zeta, z * bin_deg_ + eps, (z + 1) * bin_deg_ - eps);
  const double omega = (w + eps / bin_deg_ + random.uniform() * (1.0 - 2.0 * eps / bin_deg_)) * bin_deg_;
  zeta_deg = zeta;
  omega_deg = omega;
}

void RegionDensity::draw(SampleRandom& random, double& zeta_deg, double& omega_deg) const {
  const double u = random.uniform() * cumulative_.back();
  auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), u);
  if (it == cumulative_.end()) --it;
  point_in_cell(random, cells_[static_cast<std::size_t>(it - cumulative_.begin())], zeta_deg, omega_deg);
}

void RegionDensity::draw_near(SampleRandom& random, double near_zeta, double near_omega, double sigma_deg,
                              double& zeta_deg, double& omega_deg) const {
  const double s2 = 2.0 * sigma_deg * sigma_deg;
  const double cut = 4.0 * sigma_deg;
  double total = 0;
  thread_local std::vector<double> cum;
  cum.resize(cells_.size());
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const int z = cells_[i] / omega_bins_, w = cells_[i] % omega_bins_;
    const double zc = (z + 0.5) * bin_deg_, wc = (w + 0.5) * bin_deg_;
    double p = 0;
    if (std::abs(zc - near_zeta) <= cut) {
      const double d = angular_distance_deg(zc, wc, near_zeta, near_omega);
      if (d <= cut) p = weight_[i] * std::exp(-d * d / s2);
    }
    total += p;
    cum[i] = total;
  }
  if (!(total > 0)) {
    draw(random, zeta_deg, omega_deg);
    return;
  }
  const double u = random.uniform() * total;
  auto it = std::upper_bound(cum.begin(), cum.end(), u);
  if (it == cum.end()) --it;
  point_in_cell(random, cells_[static_cast<std::size_t>(it - cum.begin())], zeta_deg, omega_deg);
}

// ---- Capsules

double segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                        const Eigen::Vector3d& q1) {
  // Closest points of two segments (Ericson, Real-Time Collision Detection, 5.1.9).
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  constexpr double tiny = 1e-300;
  if (a <= tiny && e <= tiny) return r.norm();
  if (a <= tiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= tiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-12 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

CapsuleBody::CapsuleBody(const Skeleton& sk, const HumanoidMapping& mapping, const CapsuleOptions& options)
    : overlap_(options.overlap) {
  const double h = body_measures(sk, mapping).body_height;
  auto add = [&](const std::string& name, const std::string& from, const std::string& to, double radius) {
    const auto a = mapping.joint_of(from), b = mapping.joint_of(to);
    if (!a || !b) return -1;
    capsules_.push_back({name, *a, *b, radius * h});
    return static_cast<int>(capsules_.size()) - 1;
  };
  const int trunk = add("trunk", "Hips", "Spine1", 0.075);
  const int chest = add("chest", "Spine1", "Neck", 0.075);
  const int head = add("head", "Neck", "Head", 0.05);
  struct Side {
    int upper = -1, fore = -1, hand = -1, thigh = -1, shin = -1, foot = -1;
  };
  Side side[2];
  for (int s = 0; s < 2; ++s) {
    const std::string p = s == 0 ? "Left" : "Right";
    side[s].upper = add(p + "Arm", p + "Arm", p + "ForeArm", 0.03);
    side[s].fore = add(p + "ForeArm", p + "ForeArm", p + "Hand", 0.025);
    // The hand: wrist to the first mapped finger joint below it, else its first child.
    {
      const auto wrist = mapping.joint_of(p + "Hand");
      int tip = -1;
      if (wrist)
        for (int j = *wrist + 1; j < sk.joint_count() && tip < 0; ++j) {
          Eigen::Vector3d rest = Eigen::Vector3d::Zero();
          int a = j;
          while (a >= 0 && a != *wrist) {
            rest += sk.joint(a).offset;
            a = sk.parent(a);
          }
          if (a != *wrist) break;  // past the wrist's subtree (depth-first order)
          if (rest.norm() > 0) tip = j;
        }
      if (wrist && tip >= 0) {
        capsules_.push_back({p + "Hand", *wrist, tip, 0.02 * h});
        side[s].hand = static_cast<int>(capsules_.size()) - 1;
      }
    }
    side[s].thigh = add(p + "UpLeg", p + "UpLeg", p + "Leg", 0.04);
    side[s].shin = add(p + "Leg", p + "Leg", p + "Foot", 0.03);
    side[s].foot = add(p + "Foot", p + "Foot", p + "ToeBase", 0.025);
  }
  auto pair = [&](int a, int b) {
    if (a >= 0 && b >= 0) pairs_.push_back({a, b});
  };
  for (int s = 0; s < 2; ++s) {
    for (int arm : {side[s].fore, side[s].hand}) {
      pair(arm, trunk);
      pair(arm, chest);
      pair(arm, head);
      for (int other : {side[1 - s].shin, side[1 - s].foot, side[s].shin, side[s].foot}) pair(arm, other);
    }
    pair(side[s].upper, head);
    for (int leg : {side[s].shin, side[s].foot}) {
      pair(leg, trunk);
      pair(leg, chest);
      pair(leg, head);
    }
  }
  for (int a : {side[0].upper, side[0].fore, side[0].hand})
    for (int b : {side[1].upper, side[1].fore, side[1].hand}) pair(a, b);
  for (int a : {side[0].thigh, side[0].shin, side[0].foot})
    for (int b : {side[1].thigh, side[1].shin, side[1].foot}) pair(a, b);
}

std::optional<std::string> CapsuleBody::intersection(const Eigen::Vector3d* x) const {
  for (const auto& p : pairs_) {
    const Capsule& a = capsules_[p.a];
    const Capsule& b = capsules_[p.b];
    const double d = segment_distance(x[a.from], x[a.to], x[b.from], x[b.to]);
    if (d < overlap_ * (a.radius + b.radius)) return a.name + "/" + b.name;
  }
  return std::nullopt;
}

// ---- Baselines

std::optional<SampleMethod> parse_sample_method(std::string_view t) {
  if (t == "uniform") return SampleMethod::uniform;
  if (t == "box") return SampleMethod::box;
  if (t == "vt") return SampleMethod::vt;
  return std::nullopt;
}

std::string_view to_string(SampleMethod m) {
  switch (m) {
    case SampleMethod::uniform: return "uniform";
    case SampleMethod::box: return "box";
    case SampleMethod::vt: return "vt";
  }
  return "?";
}

ChannelBox uniform_channel_box(const Skeleton& sk) {
  ChannelBox b;
  b.lo.assign(static_cast<std::size_t>(sk.channel_count()), -180.0);
  b.hi.assign(static_cast<std::size_t>(sk.channel_count()), 180.0);
  b.known.assign(static_cast<std::size_t>(sk.channel_count()), 0);
  b.source = "uniform [-180, 180)";
  return b;
}

ChannelBox channel_box_from_motions(const Skeleton& sk, const std::vector<const MotionFile*>& motions) {
  ChannelBox b = uniform_channel_box(sk);
  const auto n = static_cast<std::size_t>(sk.channel_count());
  std::vector<double> lo(n, std::numeric_limits<double>::infinity()), hi(n, -std::numeric_limits<double>::infinity());
  long long frames = 0;
  int files = 0;
  for (const MotionFile* m : motions) {
    bool used = false;
    for (int j = 0; j < sk.joint_count(); ++j) {
      const auto other = m->skeleton.find(sk.joint(j).name);
      if (!other) continue;
      const Joint& mine = sk.joint(j);
      const Joint& theirs = m->skeleton.joint(*other);
      for (std::size_t c = 0; c < mine.channels.size(); ++c) {
        if (!is_rotation(mine.channels[c])) continue;
        for (std::size_t d = 0; d < theirs.channels.size(); ++d) {
          if (theirs.channels[d] != mine.channels[c]) continue;
          const int col = theirs.first_channel + static_cast<int>(d);
          const auto idx = static_cast<std::size_t>(mine.first_channel) + c;
          for (int f = 0; f < m->motion.frame_count; ++f) {
            const double v = m->motion.frame(f)[static_cast<std::size_t>(col)];
            if (!std::isfinite(v)) continue;
            lo[idx] = std::min(lo[idx], v);
            hi[idx] = std::max(hi[idx], v);
          }
          used = true;
        }
      }
    }
    if (used) {
      ++files;
      frames += m->motion.frame_count;
    }
  }
  int found = 0;
  for (std::size_t c = 0; c < n; ++c)
    if (lo[c] <= hi[c]) {
      b.lo[c] = lo[c];
      b.hi[c] = hi[c];
      b.known[c] = 1;
      ++found;
    }
  if (found == 0) throw Error("box: no rotation channel of the skeleton is in the training motions (joints are matched by name)");
  b.source = "training data (" + std::to_string(files) + " files, " + std::to_string(frames) + " frames)";
  return b;
}

ChannelBox channel_box_from_asf(const Skeleton& sk, const AsfSkeleton& asf) {
  ChannelBox b = uniform_channel_box(sk);
  for (const auto& bone : asf.bones) {
    const auto j = sk.find(bone.name);
    if (!j || sk.layout(*j).rotation_count != 3) continue;
    ChannelBox::AsfJoint a;
    a.joint = *j;
    a.axis = asf_axis_rotation(bone.axis_deg, bone.axis_order);
    bool any = false;
    for (std::size_t d = 0; d < bone.dofs.size() && d < bone.limits.size(); ++d) {
      if (!is_rotation(bone.dofs[d])) continue;
      const int axis = static_cast<int>(bone.dofs[d]);  // rx 0, ry 1, rz 2
      a.lo[static_cast<std::size_t>(axis)] = std::isfinite(bone.limits[d].first) ? bone.limits[d].first : -180.0;
      a.hi[static_cast<std::size_t>(axis)] = std::isfinite(bone.limits[d].second) ? bone.limits[d].second : 180.0;
      any = true;
    }
    if (any) b.asf.push_back(a);
  }
  if (b.asf.empty()) throw Error("box: no joint of the skeleton is an ASF bone with rotation dofs (" + asf.source + ")");
  b.source = "ASF limits (" + asf.source + ", " + std::to_string(b.asf.size()) + " bones)";
  return b;
}

std::vector<std::string> keep_group_joints(const std::string& spec) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  auto push = [&](const std::string& j) {
    if (seen.insert(j).second) out.push_back(j);
  };
  auto leg = [&](const std::string& s) {
    for (const char* j : {"UpLeg", "Leg", "Foot", "ToeBase"}) push(s + j);
  };
  auto arm = [&](const std::string& s) {
    for (const char* j : {"Arm", "ForeArm", "Hand"}) push(s + j);
  };
  std::size_t start = 0;
  while (start <= spec.size()) {
    const std::size_t comma = spec.find(',', start);
    const std::string item = spec.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    start = comma == std::string::npos ? spec.size() + 1 : comma + 1;
    if (item.empty()) continue;
    if (item == "legs") {
      leg("Left");
      leg("Right");
    } else if (item == "arms") {
      arm("Left");
      arm("Right");
    } else if (item == "left-leg") {
      leg("Left");
    } else if (item == "right-leg") {
      leg("Right");
    } else if (item == "left-arm") {
      arm("Left");
    } else if (item == "right-arm") {
      arm("Right");
    } else if (item == "spine") {
      for (const char* j : {"Spine", "Spine1", "Neck", "Head"}) push(j);
    } else if (is_paper_joint(item)) {
      push(item);
    } else {
      throw Error("--keep: unknown group or joint '" + item +
                  "' (groups: legs, arms, spine, left-leg, right-leg, left-arm, right-arm, or one of the paper's joints)");
    }
  }
  return out;
}

void SampleCounts::add(const SampleCounts& o) {
  postures += o.postures;
  attempts += o.attempts;
  accepted_first += o.accepted_first;
  exhausted += o.exhausted;
  degenerate += o.degenerate;
  for (const auto& [k, v] : o.outside) outside[k] += v;
  for (const auto& [k, v] : o.self_intersection) self_intersection[k] += v;
}

}  // namespace vtmotion
