// Preparing a motion file for measuring (DOMAIN.md section 6): mapping, world positions, the added T-pose
// frame 0, the up axis, the root OFFSET reading, the units L and H.
#include <algorithm>
#include <cmath>

#include "metrics/internal.hpp"
#include "vtmotion/asf_amc.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/metrics.hpp"

namespace vtmotion {

using metrics_detail::cat;
using metrics_detail::fixed;

namespace {

// Sum of |offset| from `joint` up to (not including) `ancestor`; nullopt when it is not an ancestor.
std::optional<double> chain_length(const Skeleton& sk, int joint, int ancestor) {
  double s = 0;
  for (int j = joint; j >= 0; j = sk.parent(j)) {
    if (j == ancestor) return s;
    s += sk.joint(j).offset.norm();
  }
  return std::nullopt;
}

std::string axis_label(const Eigen::Vector3d& up) {
  for (int a = 0; a < 3; ++a)
    for (int sign : {1, -1})
      if (up[a] * sign > 1.0 - 1e-12) return cat(sign > 0 ? '+' : '-', "XYZ"[a]);
  return cat("(", fixed(up.x(), 3), ", ", fixed(up.y(), 3), ", ", fixed(up.z(), 3), ")");
}

// The largest displacement of the given joints between frames a and b, file units.
double world_step(const MeasuredMotion& m, const std::vector<int>& joints, int a, int b) {
  double d = 0;
  for (int j : joints) d = std::max(d, (m.position(b, j) - m.position(a, j)).norm());
  return d;
}

// Angle of a direction above the horizontal plane, degrees.
double elevation_deg(const Eigen::Vector3d& d, const Eigen::Vector3d& up) {
  return std::atan2(d.dot(up), (d - d.dot(up) * up).norm()) * 180.0 / M_PI;
}

}  // namespace

MeasuredMotion measure_motion(MotionFile file, const MeasureOptions& options) {
  // MeasureOptions::root_offset decides the root reading here: a file the BVH reader already read as
  // OFFSET + channels (its `auto`) goes back to the channels as written first.
  if (file.root_offset == RootOffset::add) {
    for (int i = 0; i < file.skeleton.joint_count(); ++i) {
      if (file.skeleton.joint(i).parent >= 0) continue;
      const JointLayout& l = file.skeleton.layout(i);
      for (int a = 0; a < 3; ++a)
        if (l.position_channel[a] >= 0)
          for (int f = 0; f < file.motion.frame_count; ++f) file.motion.frame(f)[l.position_channel[a]] -= file.skeleton.joint(i).offset[a];
    }
    file.root_offset = RootOffset::replace;
  }
  MeasuredMotion m;
  m.name = file.source.empty() ? std::string("motion") : file.source;
  m.file = std::move(file);
  const Skeleton& sk = m.file.skeleton;
  const Motion& mo = m.file.motion;
  if (mo.channel_count != sk.channel_count())
    throw Error(cat(m.name, ": the motion has ", mo.channel_count, " channels per frame, the skeleton ", sk.channel_count()));
  if (!(mo.frame_time > 0) || !std::isfinite(mo.frame_time))
    throw Error(cat(m.name, ": the frame time must be a positive number, got ", mo.frame_time));
  m.frame_time = mo.frame_time;
  m.mapping = map_humanoid(sk, options.profile);
  const HumanoidMapping& map = m.mapping;
  auto idx = [&](const char* c) { return map.joint_of(c).value_or(-1); };
  m.hips = idx("Hips");
  m.head = idx("Head");
  m.neck = idx("Neck");
  m.spine1 = idx("Spine1");
  const char* side_name[2] = {"Left", "Right"};
  for (int s = 0; s < 2; ++s) {
    const std::string p = side_name[s];
    m.upleg[s] = map.joint_of(p + "UpLeg").value_or(-1);
    m.leg[s] = map.joint_of(p + "Leg").value_or(-1);
    m.ankle[s] = map.joint_of(p + "Foot").value_or(-1);
    m.toe[s] = map.joint_of(p + "ToeBase").value_or(-1);
    m.arm[s] = map.joint_of(p + "Arm").value_or(-1);
    m.forearm[s] = map.joint_of(p + "ForeArm").value_or(-1);
    m.hand[s] = map.joint_of(p + "Hand").value_or(-1);
  }
  {
    std::vector<std::string> missing;
    const std::pair<const char*, int> required[] = {{"Hips", m.hips},           {"Head", m.head},
                                                    {"LeftUpLeg", m.upleg[0]},  {"LeftLeg", m.leg[0]},
                                                    {"LeftFoot", m.ankle[0]},   {"RightUpLeg", m.upleg[1]},
                                                    {"RightLeg", m.leg[1]},     {"RightFoot", m.ankle[1]}};
    for (const auto& [n, j] : required)
      if (j < 0) missing.emplace_back(n);
    if (!missing.empty()) {
      std::string list;
      for (const auto& n : missing) list += (list.empty() ? "" : ", ") + n;
      throw Error(cat(m.name, ": not a humanoid the rig profiles map (profile ", map.profile.empty() ? "none" : map.profile,
                      "): no joint for ", list, "; see vtmotion refs ", m.name, " --table canonical, or give a profile"));
    }
  }
  if (mo.frame_count < 4)
    throw Error(cat(m.name, ": ", mo.frame_count, " frames; measuring needs at least 4"));

  // Units.
  const std::vector<Eigen::Vector3d> rest = sk.rest_positions();
  double leg = 0, lower = 0;
  for (int s = 0; s < 2; ++s) {
    leg += (rest[m.leg[s]] - rest[m.upleg[s]]).norm() + (rest[m.ankle[s]] - rest[m.leg[s]]).norm();
    const auto c = chain_length(sk, m.ankle[s], m.hips);
    lower += c ? *c : (rest[m.ankle[s]] - rest[m.hips]).norm();
  }
  m.leg_length = leg / 2;
  const auto upper = chain_length(sk, m.head, m.hips);
  m.height = lower / 2 + (upper ? *upper : (rest[m.head] - rest[m.hips]).norm());
  if (!(m.leg_length > 0) || !(m.height > 0))
    throw Error(cat(m.name, ": the rest pose gives a leg length of ", m.leg_length, " and a body height of ", m.height,
                    ": bones of zero length"));

  // World positions, with the lowest point under each foot.
  const int n = sk.joint_count(), frames = mo.frame_count;
  m.positions.resize(static_cast<std::size_t>(frames) * n);
  std::array<std::vector<int>, 2> foot_points;  // joints of each foot's subtree (the foot included)
  for (int s = 0; s < 2; ++s) {
    for (int j = 0; j < n; ++j) {
      bool below = false;
      for (int k = j; k >= 0; k = sk.parent(k))
        if (k == m.ankle[s]) below = true;
      if (below) {
        foot_points[s].push_back(j);
      }
    }
  }
  KinematicsWorkspace<double> ws;
  ws.resize(n);
  // Foot points per frame (joints and end sites), kept to find the lowest along up once up is known.
  std::array<std::vector<Eigen::Vector3d>, 2> foot_all;
  std::array<std::size_t, 2> per_frame{0, 0};
  for (int s = 0; s < 2; ++s) {
    per_frame[s] = foot_points[s].size();
    for (int j : foot_points[s]) per_frame[s] += sk.joint(j).end_sites.size();
    foot_all[s].reserve(per_frame[s] * frames);
  }
  for (int f = 0; f < frames; ++f) {
    forward_kinematics(sk, mo.frame(f).data(), ws);
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector3d& p = ws.world_position[j];
      if (!p.allFinite())
        throw Error(cat(m.name, ": frame ", f, ", joint ", sk.joint(j).name,
                        ": the position is not finite (NaN or infinite channel values)"));
      m.positions[static_cast<std::size_t>(f) * n + j] = p;
    }
    for (int s = 0; s < 2; ++s)
      if (m.hand[s] >= 0 && !sk.joint(m.hand[s]).end_sites.empty())
        m.hand_end[s].push_back(ws.world_position[m.hand[s]] +
                                ws.world_from_joint_rotation[m.hand[s]] * sk.joint(m.hand[s]).end_sites[0]);
    for (int s = 0; s < 2; ++s)
      for (int j : foot_points[s]) {
        foot_all[s].push_back(ws.world_position[j]);
        for (const auto& e : sk.joint(j).end_sites) foot_all[s].push_back(ws.world_position[j] + ws.world_from_joint_rotation[j] * e);
      }
  }

  // Up axis: the mean head-minus-ankles direction, snapped to a coordinate axis within 20 degrees.
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (int f = 0; f < frames; ++f) {
    const Eigen::Vector3d d = m.position(f, m.head) - 0.5 * (m.position(f, m.ankle[0]) + m.position(f, m.ankle[1]));
    if (d.norm() > 0) up += d.normalized();
  }
  if (!(up.norm() > 0)) throw Error(cat(m.name, ": the head and the ankles coincide in every frame: no up axis"));
  up.normalize();
  int best = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(up[a]) > std::abs(up[best])) best = a;
  if (std::abs(up[best]) >= std::cos(20.0 * M_PI / 180.0)) {
    const double sign = up[best] > 0 ? 1.0 : -1.0;
    up.setZero();
    up[best] = sign;
  }
  m.up = up;
  m.up_axis = axis_label(up);

  for (int s = 0; s < 2; ++s) {
    m.sole_height[s].resize(frames);
    for (int f = 0; f < frames; ++f) {
      double lo = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < per_frame[s]; ++k) lo = std::min(lo, foot_all[s][f * per_frame[s] + k].dot(up));
      m.sole_height[s][f] = lo;
    }
  }

  // The root OFFSET: iClone's CC_Base_Hip files mean OFFSET + channels.
  const int root = 0;
  const JointLayout& rl = sk.layout(root);
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  for (int a = 0; a < 3; ++a)
    if (rl.position_channel[a] >= 0) shift[a] = sk.joint(root).offset[a];
  bool add = options.root_offset == RootOffsetReading::add;
  if (options.root_offset == RootOffsetReading::automatic && std::abs(shift.dot(up)) > 0.1 * m.height) {
    std::vector<double> all(m.sole_height[0]);
    all.insert(all.end(), m.sole_height[1].begin(), m.sole_height[1].end());
    const double low = percentile(all, 5.0);
    add = std::abs(low + shift.dot(up)) < std::abs(low) - 0.1 * m.height;
  }
  if (add && shift.norm() > 0) {
    m.root_offset_added = true;
    for (auto& p : m.positions) p += shift;
    for (int s = 0; s < 2; ++s)
      for (auto& p : m.hand_end[s]) p += shift;
    for (int s = 0; s < 2; ++s)
      for (double& h : m.sole_height[s]) h += shift.dot(up);
    Motion& mv = m.file.motion;
    for (int f = 0; f < frames; ++f)
      for (int a = 0; a < 3; ++a)
        if (rl.position_channel[a] >= 0) mv.frame(f)[rl.position_channel[a]] += shift[a];
  }

  // Added frames before the motion: cgspeed's T-pose frame 0 (and, in cmu-mb/07_12, an all-zero rest frame
  // after it; iClone keeps them in three files). A leading frame is left out when it has the shape of a
  // rest pose (upper arms within 40 degrees of horizontal, thighs within 40 degrees of vertical: subject
  // 49's T-pose has them at 33 and 26) and the step to the next frame (largest joint displacement) is
  // above 0.1 H and above 5 times the median step of the frames after it. At most kMaxAddedFrames.
  constexpr int kMaxAddedFrames = 2;
  if (options.detect_tpose) {
    std::vector<int> joints{m.hips};
    for (int j = 0; j < n; ++j)
      if (!map.canonical_of_joint[j].empty() && is_paper_joint(map.canonical_of_joint[j])) joints.push_back(j);
    std::vector<double> step(frames - 1);
    for (int f = 0; f + 1 < frames; ++f) step[f] = world_step(m, joints, f, f + 1);
    const bool arms = m.arm[0] >= 0 && m.arm[1] >= 0 && m.forearm[0] >= 0 && m.forearm[1] >= 0;
    for (int f = 0; f < kMaxAddedFrames && frames - f >= 8; ++f) {
      const double typical = percentile(std::vector<double>(step.begin() + f + 1, step.end()), 50.0);
      double worst_arm = 0, worst_thigh = 0;
      for (int s = 0; s < 2 && arms; ++s) {
        worst_arm = std::max(worst_arm, std::abs(elevation_deg(m.position(f, m.forearm[s]) - m.position(f, m.arm[s]), up)));
        worst_thigh = std::max(worst_thigh, 90.0 + elevation_deg(m.position(f, m.leg[s]) - m.position(f, m.upleg[s]), up));
      }
      const bool shape = arms && worst_arm < 40.0 && worst_thigh < 40.0;
      const bool jump = step[f] > 0.1 * m.height && step[f] > 5.0 * typical;
      m.tpose_reason += cat(f ? "; " : "", "frame ", f, ": upper arms up to ", fixed(worst_arm, 0),
                            " deg from horizontal, thighs up to ", fixed(worst_thigh, 0), " deg from vertical, step to frame ",
                            f + 1, " ", fixed(step[f] / m.height, 3), " H, median later step ", fixed(typical / m.height, 4), " H");
      if (!arms) m.tpose_reason += " (no arms mapped)";
      if (!(shape && jump)) break;
      m.first_frame = f + 1;
    }
  }
  m.tpose_dropped = m.first_frame > 0;
  return m;
}

MeasuredMotion read_measured_motion(const std::vector<std::string>& inputs, const MeasureOptions& options) {
  if (inputs.size() == 1) return measure_motion(read_bvh(inputs[0]), options);
  if (inputs.size() == 2) {
    auto ext = [](const std::string& s) {
      std::string e = std::filesystem::path(s).extension().string();
      for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      return e;
    };
    if (ext(inputs[0]) == ".asf" && ext(inputs[1]) == ".amc") return measure_motion(read_asf_amc(inputs[0], inputs[1]), options);
    if (ext(inputs[1]) == ".asf" && ext(inputs[0]) == ".amc") return measure_motion(read_asf_amc(inputs[1], inputs[0]), options);
  }
  std::string all;
  for (const auto& s : inputs) all += (all.empty() ? "" : " ") + s;
  throw Error("a motion is FILE.bvh or SKELETON.asf MOTION.amc, got: " + all);
}

}  // namespace vtmotion
