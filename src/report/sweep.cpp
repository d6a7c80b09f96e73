// The paper's Section V for any joint (sweep.hpp): a joint's (zeta, omega) moved along a line, the
// postures written as BVH and measured back from the written file the way `check` measures it.
#include "vtmotion/sweep.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <span>

#include "vtmotion/filmstrip.hpp"
#include "vtmotion/heatmap.hpp"
#include "vtmotion/humanoid_test.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/rest_calibration.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace vtmotion {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = 180.0 / M_PI;
constexpr int kMaxPlacementPasses = 8;

// A small "{}" formatter for messages (the library does not link fmt): "{}" writes strings and integers
// as they are and doubles as %g; "{:g}", "{:.Nf}" and "{:.Ng}" take printf's meaning. "-0" prints as "0".
struct FormatArg {
  enum class Kind { text, integer, real } kind;
  std::string text;
  long long integer = 0;
  double real = 0;
  FormatArg(const std::string& s) : kind(Kind::text), text(s) {}
  FormatArg(const char* s) : kind(Kind::text), text(s) {}
  FormatArg(std::string_view s) : kind(Kind::text), text(s) {}
  FormatArg(int v) : kind(Kind::integer), integer(v) {}
  FormatArg(std::size_t v) : kind(Kind::integer), integer(static_cast<long long>(v)) {}
  FormatArg(double v) : kind(Kind::real), real(v) {}
  std::string render(std::string_view spec) const {
    if (kind == Kind::text) return text;
    if (kind == Kind::integer) return std::to_string(integer);
    std::string f = "%" + std::string(spec.empty() ? "g" : spec);
    char buf[64];
    std::snprintf(buf, sizeof buf, f.c_str(), real);
    std::string out = buf;
    if (out.size() > 1 && out[0] == '-' && out.find_first_not_of("-0.") == std::string::npos) out.erase(0, 1);
    return out;
  }
};
std::string format_with(std::string_view pattern, const std::vector<FormatArg>& args) {
  std::string out;
  std::size_t next = 0;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '{') {
      out += pattern[i];
      continue;
    }
    const std::size_t close = pattern.find('}', i);
    std::string_view spec = pattern.substr(i + 1, close - i - 1);
    if (!spec.empty() && spec.front() == ':') spec.remove_prefix(1);
    if (next < args.size()) out += args[next++].render(spec);
    i = close;
  }
  return out;
}
template <typename... Args>
std::string text_format(std::string_view pattern, const Args&... args) {
  return format_with(pattern, {FormatArg(args)...});
}

bool same_text_ignoring_case(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

// Whether `joint` lies strictly below `ancestor` in the hierarchy.
bool is_strict_descendant(const Skeleton& sk, int joint, int ancestor) {
  for (int k = sk.parent(joint); k >= 0; k = sk.parent(k))
    if (k == ancestor) return true;
  return false;
}

// The model joint (name, references) of skeleton joint j, or nullopt when it is not analysed.
// The model's own references first (the table it was learned with), else the default table's.
std::optional<ModelJoint> model_joint_of(const Skeleton& sk, const HumanoidMapping& mapping, const RegionModel& model, int j) {
  for (auto& m : model_joints_of(sk, mapping, model))
    if (m.refs.joint == j) return m;
  for (auto& m : model_joints(sk, mapping, true))
    if (m.refs.joint == j) return m;
  return std::nullopt;
}

// The calibration `check` applies to this joint on this file (model convention), as one entry.
std::optional<RestCalibration> calibration_for(const RegionModel& model, const MotionFile& file,
                                               const HumanoidMapping& mapping, const ReferenceJoints& refs) {
  if (model.calibration.empty()) return std::nullopt;
  if (!is_rest_calibration(model.calibration)) throw Error("unknown model calibration '" + model.calibration + "'");
  return rest_calibration(file.skeleton, mapping, {refs}, &file.motion, model.calibration);
}

bool same_calibration(const std::optional<RestCalibration>& a, const std::optional<RestCalibration>& b) {
  if (a.has_value() != b.has_value()) return false;
  if (!a) return true;
  if (a->calibrated[0] != b->calibrated[0] || a->shifted[0] != b->shifted[0]) return false;
  if (a->calibrated[0]) return (a->canonical_from_rig[0] - b->canonical_from_rig[0]).cwiseAbs().maxCoeff() <= 1e-13;
  if (a->shifted[0]) return std::abs(a->zeta_shift_deg[0] - b->zeta_shift_deg[0]) <= 1e-11;
  return true;
}

// Model-convention (zeta, omega) -> the rig's raw Table I angles, the inverse of RestCalibration::apply.
// Returns false when the calibrated value has no raw counterpart (a shifted zeta beyond [0, 180]).
bool raw_from_model(const std::optional<RestCalibration>& c, double zeta, double omega, double& raw_zeta,
                    double& raw_omega) {
  raw_zeta = zeta;
  raw_omega = omega;
  if (!c) return true;
  if (c->calibrated[0]) {
    vector_torsion_from_direction(c->canonical_from_rig[0].transpose() * direction_from_vector_torsion(zeta, omega),
                                  raw_zeta, raw_omega);
    return true;
  }
  if (c->shifted[0]) {
    raw_zeta = zeta - c->zeta_shift_deg[0];
    return raw_zeta >= 0.0 && raw_zeta <= 180.0;
  }
  return true;
}

// check's decision for one value (check.cpp): NaN distance = undefined; outside when the distance is
// positive or the cell is not inside.
SweepLabel label_of(const FeasibleRegion* region, double zeta, double omega, double* distance = nullptr) {
  if (!region) return SweepLabel::no_region;
  const double d = region->distance_outside_deg(zeta, omega);
  if (distance) *distance = d;
  if (std::isnan(d)) return SweepLabel::undefined;
  return d > 0.0 || !region->contains(zeta, omega) ? SweepLabel::outside : SweepLabel::inside;
}

std::string number_text(double v) { return std::isfinite(v) ? text_format("{:.1f}", v) : std::string("undefined"); }

struct Measured {
  std::vector<double> zeta, omega, raw_zeta, raw_omega;
  std::optional<RestCalibration> calibration;
  ReferenceJoints refs;
};

// The joint's angles in every frame of a file, measured as check measures them (map, refs, calibration).
Measured measure(const MotionFile& file, const HumanoidMapping& mapping, const RegionModel& model, const std::string& joint_name) {
  Measured m;
  const std::optional<int> j = file.skeleton.find(joint_name);
  if (!j) throw Error("the written file has no joint '" + joint_name + "'");
  const std::optional<ModelJoint> mj = model_joint_of(file.skeleton, mapping, model, *j);
  if (!mj) throw Error("the written file's joint '" + joint_name + "' is not analysed");
  m.refs = mj->refs;
  m.calibration = calibration_for(model, file, mapping, m.refs);
  const MotionAngles a = motion_angles(file.skeleton, file.motion, {m.refs});
  for (int f = 0; f < a.frames; ++f) {
    double z = a.zeta(f, 0), w = a.omega(f, 0);
    m.raw_zeta.push_back(z);
    m.raw_omega.push_back(w);
    if (m.calibration) m.calibration->apply(0, z, w);
    m.zeta.push_back(z);
    m.omega.push_back(w);
  }
  return m;
}

}  // namespace

const char* to_string(SweepLabel label) {
  switch (label) {
    case SweepLabel::inside: return "inside";
    case SweepLabel::outside: return "outside";
    case SweepLabel::undefined: return "undefined";
    case SweepLabel::no_region: return "no region";
  }
  return "?";
}

std::optional<int> find_sweep_joint(const Skeleton& skeleton, const HumanoidMapping& mapping, const std::string& name) {
  // Canonical names first, as check and plot name joints (on CMU files "Neck" is the paper's Neck, the
  // file's Neck1; the file's own Neck has zero length).
  if (const auto j = mapping.joint_of(name)) return j;
  if (const auto j = skeleton.find(name)) return j;
  for (std::size_t i = 0; i < mapping.canonical_of_joint.size(); ++i)
    if (!mapping.canonical_of_joint[i].empty() && same_text_ignoring_case(mapping.canonical_of_joint[i], name))
      return static_cast<int>(i);
  for (int i = 0; i < skeleton.joint_count(); ++i)
    if (same_text_ignoring_case(skeleton.joint(i).name, name)) return i;
  return std::nullopt;
}

SweepResult sweep_joint(const MotionFile& pose, const RegionModel& model, const SweepRequest& req) {
  // ---- The request.
  if (req.steps < 2 || req.steps > kMaxSweepSteps)
    throw SweepRequestError(text_format("steps must be between 2 and {}, not {}", kMaxSweepSteps, req.steps));
  for (const auto* end : {&req.from, &req.to}) {
    if (!*end) continue;
    const auto& v = **end;
    const char* which = end == &req.from ? "from" : "to";
    if (!std::isfinite(v[0]) || v[0] < 0.0 || v[0] > 180.0)
      throw SweepRequestError(text_format("{}: zeta must be between 0 and 180 degrees, not {}", which, v[0]));
    if (!std::isfinite(v[1]) || v[1] < 0.0 || v[1] > 360.0)
      throw SweepRequestError(text_format("{}: omega must be between 0 and 360 degrees, not {}", which, v[1]));
  }
  const Skeleton& sk = pose.skeleton;
  if (pose.motion.frame_count < 1) throw Error(pose.source + ": the file has no frames");
  if (pose.motion.channel_count != sk.channel_count())
    throw Error(pose.source + ": motion and skeleton disagree on the channel count");
  if (req.frame < 0 || req.frame >= pose.motion.frame_count)
    throw SweepRequestError(text_format("frame {} is out of range: {} has {} frames (0 to {})", req.frame, pose.source,
                                        pose.motion.frame_count, pose.motion.frame_count - 1));

  // ---- The joint, its references and the joint that turns.
  const HumanoidMapping mapping = req.humanoid_test ? map_tested_humanoid(pose, req.profile) : map_humanoid(sk, req.profile);
  const std::optional<int> v = find_sweep_joint(sk, mapping, req.joint);
  if (!v) {
    std::string names;
    for (const auto& m : model_joints(sk, mapping, false)) names += (names.empty() ? "" : ", ") + m.name;
    throw SweepRequestError("no joint '" + req.joint + "' in " + pose.source + " (by its own or a canonical name; " +
                            "analysed joints include: " + names + ")");
  }
  const std::optional<ModelJoint> mj = model_joint_of(sk, mapping, model, *v);
  if (!mj)
    throw SweepRequestError("'" + sk.joint(*v).name + "' is not an analysed joint (a root, a zero-length joint, or one " +
                            "without three reference joints): it has no vector and torsion angles");
  const ReferenceJoints& refs = mj->refs;
  const int p = sk.parent(*v);
  const std::optional<EulerOrder> order = sk.rotation_order(p);
  if (!order)
    throw Error(text_format("cannot sweep {}: its parent {} has {} rotation channels, and turning it needs three", mj->name,
                            sk.joint(p).name, sk.layout(p).rotation_count));
  for (int r : refs.refs)
    if (is_strict_descendant(sk, r, p))
      throw Error(text_format("cannot sweep {} on this rig: its reference {} turns with {} (the joint whose rotation "
                              "moves {}), so other joints could not be kept",
                              mj->name, sk.joint(r).name, sk.joint(p).name, mj->name));

  SweepResult out;
  out.joint = mj->name;
  out.rig_joint = sk.joint(*v).name;
  out.turned_joint = sk.joint(p).name;
  out.refs = mj->ref_names;
  out.profile = mapping.profile;
  out.frame = req.frame;
  const JointHistogram* h = model.find(mj->name);
  out.has_region = h && h->refs == mj->ref_names && h->total() > 0;
  std::optional<FeasibleRegion> region;
  if (out.has_region) region.emplace(*h, model, req.region);
  const FeasibleRegion* region_ptr = region ? &*region : nullptr;

  for (const auto& m : model_joints_of(sk, mapping, model)) {
    if (m.refs.joint == *v) continue;
    bool moves = false;
    for (int j : {m.refs.joint, m.refs.refs[0], m.refs.refs[1], m.refs.refs[2]}) moves = moves || is_strict_descendant(sk, j, p);
    if (moves) out.moved_joints.push_back(m.name);
  }

  // ---- The posture as it is (check's convention on the input file).
  std::optional<RestCalibration> calibration;
  {
    const Measured in = measure(pose, mapping, model, sk.joint(*v).name);
    out.pose_zeta = in.zeta[static_cast<std::size_t>(req.frame)];
    out.pose_omega = in.omega[static_cast<std::size_t>(req.frame)];
    out.pose_label = label_of(region_ptr, out.pose_zeta, out.pose_omega);
    // First guess of the calibration the written file gets: the input's, except that a rig calibrated
    // from frame 0 is calibrated from the swept posture's frame instead (the written file's frame 0).
    calibration = in.calibration;
  }
  // A rest pose that is not a standing posture (CC_Base, Bandai Namco) makes check calibrate a file from
  // its frame 0, and the humanoid test look at frame 0: every written BVH then starts with the input's
  // frame 0, so that check measures it as it measures the input.
  out.first_step_frame = rest_body_frame(sk.rest_positions(), mapping).standing &&
                                 (!req.humanoid_test || test_humanoid(sk, mapping).humanoid)
                             ? 0
                             : 1;
  const int off = out.first_step_frame;
  const auto frame0_span = pose.motion.frame(0);
  const std::vector<double> frame0(frame0_span.begin(), frame0_span.end());
  const std::array<double, 2> from = req.from ? *req.from : std::array<double, 2>{out.pose_zeta, out.pose_omega};
  const std::array<double, 2> to = req.to ? *req.to : std::array<double, 2>{out.pose_zeta, out.pose_omega};
  for (const auto& e : {from, to})
    if (!std::isfinite(e[0]) || !std::isfinite(e[1]))
      throw Error(text_format("{}'s angles are undefined in frame {} ({} {}): give both ends", mj->name, req.frame,
                              number_text(e[0]), number_text(e[1])));

  // ---- Forward kinematics of the posture.
  const auto base_span = pose.motion.frame(req.frame);
  const std::vector<double> base(base_span.begin(), base_span.end());
  KinematicsWorkspace<double> ws;
  forward_kinematics(sk, base.data(), ws);
  const Eigen::Vector3d x1 = ws.world_position[refs.refs[0]], x2 = ws.world_position[refs.refs[1]],
                        x3 = ws.world_position[refs.refs[2]];
  const Eigen::Vector3d xp = ws.world_position[p], xv = ws.world_position[*v];
  const Eigen::Matrix3d world_from_parent_of_p =
      sk.parent(p) >= 0 ? ws.world_from_joint_rotation[sk.parent(p)] : Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d world_from_p = ws.world_from_joint_rotation[p];
  const JointLayout& lp = sk.layout(p);
  const Eigen::Vector3d original_euler(base[lp.rotation_channel[0]], base[lp.rotation_channel[1]], base[lp.rotation_channel[2]]);
  const double bone = (xv - xp).norm();
  if (!(bone > 0.0)) throw Error(text_format("cannot sweep {}: it sits on {} in frame {}", mj->name, sk.joint(p).name, req.frame));

  std::vector<std::array<double, 2>> requested(static_cast<std::size_t>(req.steps));
  for (int s = 0; s < req.steps; ++s) {
    const double t = static_cast<double>(s) / (req.steps - 1);
    requested[s] = {from[0] + t * (to[0] - from[0]), from[1] + t * (to[1] - from[1])};
  }

  // ---- Placement, repeated until the written file's calibration is the one placed with.
  Motion motion;
  motion.frame_count = req.steps + off;
  motion.channel_count = pose.motion.channel_count;
  motion.frame_time = pose.motion.frame_time;
  std::vector<std::array<double, 3>> eulers(static_cast<std::size_t>(req.steps));
  HumanoidMapping written_mapping;
  Measured measured;
  for (int pass = 1;; ++pass) {
    motion.values.clear();
    if (off) motion.values = frame0;
    for (int s = 0; s < req.steps; ++s) {
      double rz = 0, rw = 0;
      if (!raw_from_model(calibration, requested[s][0], requested[s][1], rz, rw))
        throw Error(text_format("step {} ({:g}, {:g}) cannot be reached: on this rig {}'s zeta is shifted by {:.3f} degrees "
                                "against the model's, so its zeta can only lie in [{:.3f}, {:.3f}]",
                                s + 1, requested[s][0], requested[s][1], mj->name, calibration->zeta_shift_deg[0],
                                std::max(0.0, calibration->zeta_shift_deg[0]), std::min(180.0, 180.0 + calibration->zeta_shift_deg[0])));
      const Eigen::Vector3d d = place_from_vector_torsion(x3, x2, x1, rz, rw, 1.0) - x1;
      if (!d.allFinite())
        throw Error(text_format("step {} cannot be reached: {}'s references {}, {}, {} are (nearly) in a line in frame {}, "
                                "so omega has no origin there",
                                s + 1, mj->name, sk.joint(refs.refs[2]).name, sk.joint(refs.refs[1]).name,
                                sk.joint(refs.refs[0]).name, req.frame));
      // x(v) turns about x(p) on a sphere of radius |x(v) - x(p)|; aim it at the point where the ray from
      // x(r1) along d meets that sphere (x(p) = x(r1) when the joints between r1 and v have zero length).
      const Eigen::Vector3d e = x1 - xp;
      const double ed = e.dot(d), disc = ed * ed - e.squaredNorm() + bone * bone;
      const double ray = disc >= 0.0 ? -ed + std::sqrt(disc) : kNaN;
      if (!(ray > 0.0))
        throw Error(text_format("step {} cannot be reached: {} turns about {}, which is {:.4g} from {}, and no turn of it puts "
                                "{} in that direction",
                                s + 1, mj->name, sk.joint(p).name, e.norm(), sk.joint(refs.refs[0]).name, mj->name));
      const Eigen::Vector3d goal = x1 + ray * d - xp;
      const Eigen::Matrix3d turn = Eigen::Quaterniond::FromTwoVectors(xv - xp, goal).normalized().toRotationMatrix();
      const Eigen::Matrix3d local = world_from_parent_of_p.transpose() * turn * world_from_p;
      const Eigen::Vector3d euler = matrix_to_euler(*order, local, original_euler);
      std::vector<double> row = base;
      for (int k = 0; k < 3; ++k) row[lp.rotation_channel[k]] = euler[k];
      eulers[s] = {euler[0], euler[1], euler[2]};
      motion.values.insert(motion.values.end(), row.begin(), row.end());
    }
    out.bvh = write_bvh(sk, motion);
    out.written = parse_bvh(out.bvh, std::filesystem::path(pose.source).stem().string() + "-sweep.bvh");
    written_mapping =
        req.humanoid_test ? map_tested_humanoid(out.written, req.profile) : map_humanoid(out.written.skeleton, req.profile);
    measured = measure(out.written, written_mapping, model, out.rig_joint);
    out.placement_passes = pass;
    if (same_calibration(measured.calibration, calibration)) {
      out.calibration_agrees = true;
      break;
    }
    calibration = measured.calibration;
    if (pass == kMaxPlacementPasses) {
      out.calibration_agrees = false;
      break;
    }
  }

  // ---- check's decision on the written file.
  FeasibleRegions regions = build_feasible_regions(model, req.region);
  CheckOptions co;
  co.worst = req.steps + off;
  co.region = req.region;
  co.profile = req.profile;
  co.humanoid_test = req.humanoid_test;
  const CheckResult checked = check_motion(out.written, model, regions, co);
  out.calibration = checked.calibration;
  const JointCheck* own = nullptr;
  for (const auto& jc : checked.joints)
    if (jc.joint == out.joint) own = &jc;
  for (int s = 0; s < req.steps; ++s) {
    SweepStep st;
    st.requested_zeta = requested[s][0];
    st.requested_omega = requested[s][1];
    st.measured_zeta = measured.zeta[s + off];
    st.measured_omega = measured.omega[s + off];
    st.raw_zeta = measured.raw_zeta[s + off];
    st.raw_omega = measured.raw_omega[s + off];
    st.turned_euler_deg = eulers[s];
    // At a pole omega is undefined (NaN) but the direction is not: compare the zetas there.
    const bool pole = std::isnan(st.measured_omega) && (st.measured_zeta < 1e-6 || st.measured_zeta > 180.0 - 1e-6);
    st.error_deg = angular_distance_deg(st.requested_zeta, st.requested_omega, st.measured_zeta,
                                        pole ? st.requested_omega : st.measured_omega);
    st.signed_distance_deg = kNaN;
    if (own && out.has_region) {
      st.signed_distance_deg = region->signed_distance_deg(st.measured_zeta, st.measured_omega);
      const int zb = model.zeta_bin(st.measured_zeta), wb = model.omega_bin(st.measured_omega);
      st.in_core = zb >= 0 && wb >= 0 && region->core_inside()[static_cast<std::size_t>(zb) * model.omega_bins() + wb] != 0;
      st.label = SweepLabel::inside;
      if (std::isnan(region->distance_outside_deg(st.measured_zeta, st.measured_omega))) st.label = SweepLabel::undefined;
      for (const auto& w : own->worst)
        if (w.frame == s + off) {
          st.label = SweepLabel::outside;
          st.distance_outside_deg = w.distance_deg;
        }
    }
    for (const auto& jc : checked.joints) {
      if (jc.joint == out.joint) continue;
      for (const auto& w : jc.worst)
        if (w.frame == s + off) st.other_joints_outside.push_back(jc.joint);
    }
    out.steps.push_back(std::move(st));
  }
  out.convention = !calibration
                       ? std::string("raw: Table I's frames as they are (the model holds the paper's uncalibrated angles)")
                   : calibration->calibrated[0]
                       ? text_format("calibrated ({}): {}'s frame turned onto the CMU rig's by {:.2f} degrees, as check "
                                     "and plot measure this rig",
                                     model.calibration, mj->name,
                                     Eigen::AngleAxisd(calibration->canonical_from_rig[0]).angle() * kDeg)
                   : calibration->shifted[0]
                       ? text_format("calibrated ({}): {}'s zeta shifted by {:.2f} degrees onto the CMU rig's, omega raw, as "
                                     "check and plot measure this rig",
                                     model.calibration, mj->name, calibration->zeta_shift_deg[0])
                       : text_format("model calibrated ({}), but {}'s frame is not calibrated on this rig: raw angles, as "
                                     "check and plot measure it",
                                     model.calibration, mj->name);

  // ---- One file per posture, and the input posture alone (each after the input's frame 0 where the
  // rig needs it).
  auto posture_file = [&](std::span<const double> row, bool with_frame0) {
    Motion m;
    m.channel_count = motion.channel_count;
    m.frame_time = motion.frame_time;
    if (with_frame0) m.values = frame0;
    m.values.insert(m.values.end(), row.begin(), row.end());
    m.frame_count = with_frame0 ? 2 : 1;
    return write_bvh(sk, m);
  };
  for (int s = 0; s < req.steps; ++s) out.step_bvh.push_back(posture_file(motion.frame(s + off), off != 0));
  out.pose_bvh = posture_file(pose.motion.frame(req.frame), off != 0 && req.frame != 0);

  // ---- The heat map (Fig. 5) with the numbered points.
  HeatmapInput hi;
  hi.joint = out.joint;
  hi.refs = out.refs;
  hi.buildable = refs.buildable;
  hi.bin_deg = model.bin_deg();
  hi.zeta_bins = model.zeta_bins();
  hi.omega_bins = model.omega_bins();
  if (out.has_region) {
    hi.counts = h->counts;
    hi.inside = region->inside();
    if (!region->tolerance().empty()) {
      hi.core_inside = region->core_inside();
      hi.tolerance_label =
          text_format("tolerance {:g} deg zeta, {:g} deg omega", region->tolerance().zeta_deg, region->tolerance().omega_deg);
    }
    hi.share_of_square = region->share_of_square();
    hi.share_of_sphere = region->share_of_sphere();
    hi.mass = req.region.mass;
  } else {
    hi.counts.assign(static_cast<std::size_t>(model.zeta_bins()) * model.omega_bins(), 0);
  }
  for (int s = 0; s < req.steps; ++s) {
    const SweepStep& st = out.steps[s];
    HeatmapMarker m;
    m.zeta_deg = std::isfinite(st.measured_zeta) ? st.measured_zeta : st.requested_zeta;
    // The measured omega on the requested one's side of 0/360 (requested 360 measures 0).
    double w = st.requested_omega;
    if (std::isfinite(st.measured_omega)) {
      w = st.measured_omega;
      if (w - st.requested_omega > 180.0) w -= 360.0;
      if (st.requested_omega - w > 180.0) w += 360.0;
    }
    m.omega_deg = w;
    m.label = std::to_string(s + 1);
    m.filled = st.label == SweepLabel::inside;
    hi.markers.push_back(std::move(m));
  }
  hi.markers_label = text_format("steps 1-{}, measured on the written BVH", req.steps);
  out.heatmap_svg = draw_heatmap(hi).svg;

  // ---- The filmstrip (Fig. 4): the postures, the limb that turns in red.
  FilmstripOptions fo;
  for (int s = 0; s < req.steps; ++s) {
    fo.frames.push_back(s + off);
    const SweepStep& st = out.steps[s];
    const bool outside = st.label == SweepLabel::outside;
    fo.column_labels.push_back({text_format("{}{}: {}", outside ? "!" : "", s + 1, to_string(st.label)),
                                text_format("\u03b6 {} \u03c9 {}", number_text(st.measured_zeta), number_text(st.measured_omega))});
  }
  fo.highlight_joint = out.written.skeleton.find(out.turned_joint);
  fo.title = text_format("{} swept from ({:.1f}, {:.1f}) to ({:.1f}, {:.1f}) in {} steps: {} frame {}, {} turns", out.joint, from[0],
                         from[1], to[0], to[1], req.steps, std::filesystem::path(pose.source).filename().string(), req.frame,
                         out.turned_joint);
  out.filmstrip_svg = draw_filmstrip(out.written.skeleton, out.written.motion, fo).svg;
  return out;
}

}  // namespace vtmotion
