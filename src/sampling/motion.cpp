// Random motions through the feasible regions (sample_motion.hpp).
#include "vtmotion/sample_motion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "regions/angle_pass.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/foot_contact.hpp"
#include "vtmotion/humanoid_test.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/body_scale.hpp"

namespace vtmotion {
namespace {

using Vec3 = Eigen::Vector3d;

double angle_deg(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)) * (180.0 / M_PI); }

Vec3 slerp(const Vec3& a, const Vec3& b, double s) {
  const double t = std::atan2(a.cross(b).norm(), a.dot(b));
  if (t < 1e-12) return a;
  const double st = std::sin(t);
  return (std::sin((1 - s) * t) / st) * a + (std::sin(s * t) / st) * b;
}

double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace

JointSpeeds learn_joint_speeds(const std::vector<MotionInput>& inputs, const RegionModel& model) {
  std::map<std::string, std::vector<double>> samples;
  JointSpeeds out;
  for (const auto& in : inputs) {
    MotionFile m;
    try {
      m = load_motion_input(in);
    } catch (const std::exception&) {
      continue;
    }
    const Skeleton& sk = m.skeleton;
    const HumanoidMapping mapping = map_humanoid(sk);
    std::vector<ModelJoint> matched;
    for (const auto& a : model_joints_of(sk, mapping, model)) matched.push_back(a);
    if (matched.empty() || m.motion.frame_count < 2) continue;
    std::optional<RestCalibration> cal;
    try {
      cal = detail::model_calibration_for(model, m, mapping, matched);
    } catch (const std::exception&) {
      continue;
    }
    detail::AngleRunner run(sk, matched);
    if (cal) run.calibration = &*cal;
    // The cgspeed T-pose frame 0 is not motion.
    int first = 0;
    {
      std::vector<std::vector<Vec3>> p;
      KinematicsWorkspace<double> ws;
      for (int f = 0; f < std::min(4, m.motion.frame_count); ++f) {
        forward_kinematics(sk, m.motion.frame(f).data(), ws);
        p.push_back(ws.world_position);
      }
      double h = 0;
      try {
        h = body_measures(sk, mapping).body_height;
      } catch (const std::exception&) {
        h = sk.rest_height();
      }
      if (first_frame_is_added_pose(p, h)) first = 1;
    }
    std::vector<Vec3> previous(matched.size());
    std::vector<char> have(matched.size(), 0);
    for (int f = first; f < m.motion.frame_count; ++f) {
      run.frame(sk, m.motion.frame(f).data());
      for (std::size_t k = 0; k < matched.size(); ++k) {
        const double z = run.zeta[k], w = run.omega[k];
        if (!std::isfinite(z) || !std::isfinite(w)) {
          have[k] = 0;
          continue;
        }
        const Vec3 u = direction_from_vector_torsion(z, w);
        if (have[k]) samples[matched[k].name].push_back(angle_deg(previous[k], u) / m.motion.frame_time);
        previous[k] = u;
        have[k] = 1;
      }
    }
    ++out.files;
    out.frames += static_cast<std::uint64_t>(m.motion.frame_count - first);
    out.inputs.push_back(in.motion.string());
  }
  if (out.files == 0) throw Error("joint speeds: no motion could be read (or none has a joint of the model)");
  for (auto& [name, v] : samples) {
    JointSpeed s;
    s.samples = v.size();
    s.p50 = percentile(v, 0.5);
    s.p90 = percentile(v, 0.9);
    s.p99 = percentile(v, 0.99);
    s.p999 = percentile(v, 0.999);
    out.joints[name] = s;
  }
  return out;
}

std::string joint_speeds_to_json(const JointSpeeds& s) {
  nlohmann::ordered_json j;
  j["format"] = "vtmotion-speeds";
  j["version"] = 1;
  j["units"] = "degrees per second of the bone direction in its reference frame (calibrated)";
  j["frames"] = s.frames;
  j["files"] = s.files;
  j["inputs"] = s.inputs;
  auto& js = j["joints"] = nlohmann::ordered_json::object();
  for (const auto& [name, v] : s.joints)
    js[name] = {{"p50", v.p50}, {"p90", v.p90}, {"p99", v.p99}, {"p999", v.p999}, {"samples", v.samples}};
  return j.dump(1);
}

JointSpeeds joint_speeds_from_json(const std::string& text, const std::string& file_name) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw ParseError({file_name, 1, static_cast<int>(e.byte)}, "not JSON: " + std::string(e.what()));
  }
  auto bad = [&](const std::string& what) { return ParseError({file_name, 1, 1}, what); };
  if (!j.is_object() || j.value("format", "") != "vtmotion-speeds") throw bad("not a vtmotion-speeds file");
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<int>() != 1)
    throw bad("unsupported vtmotion-speeds version (this program reads 1)");
  if (!j.contains("joints") || !j["joints"].is_object()) throw bad("no \"joints\" object");
  JointSpeeds s;
  for (const auto& [name, v] : j["joints"].items()) {
    JointSpeed p;
    for (auto [key, field] : {std::pair{"p50", &p.p50}, {"p90", &p.p90}, {"p99", &p.p99}, {"p999", &p.p999}}) {
      if (!v.contains(key) || !v[key].is_number()) throw bad("joint \"" + name + "\": no number \"" + key + "\"");
      *field = v[key].get<double>();
      if (!std::isfinite(*field) || *field < 0) throw bad("joint \"" + name + "\": \"" + key + "\" must be finite and >= 0");
    }
    if (v.contains("samples") && v["samples"].is_number_unsigned()) p.samples = v["samples"].get<std::uint64_t>();
    s.joints[name] = p;
  }
  if (j.contains("frames") && j["frames"].is_number_unsigned()) s.frames = j["frames"].get<std::uint64_t>();
  if (j.contains("files") && j["files"].is_number_unsigned()) s.files = j["files"].get<std::uint64_t>();
  return s;
}

JointSpeeds read_joint_speeds(const std::filesystem::path& path) {
  return joint_speeds_from_json(read_text_file(path), path.string());
}

JointSpeeds read_default_joint_speeds() {
  const auto model = default_model_path();
  if (model) {
    const auto p = model->parent_path() / "default-speeds.json";
    if (std::filesystem::exists(p)) return read_joint_speeds(p);
  }
  throw Error("no default-speeds.json beside the default model (give --speeds FILE or --speed-data MOTIONS)");
}

double max_speed_ratio(const PostureSampler& s, const JointSpeeds& speeds, const Motion& m, std::string* joint) {
  const std::size_t nj = s.joints().size();
  std::vector<double> z(nj), w(nj), limit(nj, 0.0);
  for (std::size_t k = 0; k < nj; ++k)
    if (auto it = speeds.joints.find(s.joints()[k].name); it != speeds.joints.end()) limit[k] = it->second.p999;
  std::vector<Vec3> prev(nj);
  KinematicsWorkspace<double> ws;
  double worst = 0;
  for (int f = 0; f < m.frame_count; ++f) {
    forward_kinematics(s.skeleton(), m.frame(f).data(), ws);
    s.measure(ws.world_position.data(), z.data(), w.data());
    for (std::size_t k = 0; k < nj; ++k) {
      const Vec3 u = direction_from_vector_torsion(z[k], std::isfinite(w[k]) ? w[k] : 0.0);
      if (f > 0 && limit[k] > 0) {
        const double r = angle_deg(prev[k], u) / m.frame_time / limit[k];
        if (r > worst) {
          worst = r;
          if (joint) *joint = s.joints()[k].name;
        }
      }
      prev[k] = u;
    }
  }
  return worst;
}

Motion sample_motion(const PostureSampler& s, const JointSpeeds& speeds, const MotionSampleOptions& o, std::uint64_t seed,
                     MotionSampleReport& report, const std::function<void(int, int)>& progress) {
  const std::size_t nj = s.joints().size();
  const Skeleton& sk = s.skeleton();
  const auto nc = static_cast<std::size_t>(sk.channel_count());
  Motion m;
  m.frame_count = std::max(1, o.frames);
  m.channel_count = sk.channel_count();
  m.frame_time = 1.0 / o.fps;
  m.values.assign(static_cast<std::size_t>(m.frame_count) * nc, 0.0);
  // Segment speed per joint (degrees per second).
  std::vector<double> speed(nj, 90.0);
  for (std::size_t k = 0; k < nj; ++k)
    if (auto it = speeds.joints.find(s.joints()[k].name); it != speeds.joints.end()) {
      const double share = o.speed_share >= 0.99 ? it->second.p99 : it->second.p90;
      speed[k] = std::max(1.0, std::min(share, it->second.p999 / o.speed_margin));
    }
  SampleRandom random(seed, 0);
  std::vector<double> channels(nc), previous(nc);
  s.sample(random, channels.data(), report.counts);
  KinematicsWorkspace<double> ws;
  std::vector<double> z0(nj), w0(nj), z1(nj), w1(nj), z(nj), w(nj);
  auto measure_channels = [&](const double* c, double* zz, double* ww) {
    forward_kinematics(sk, c, ws);
    s.measure(ws.world_position.data(), zz, ww);
  };
  measure_channels(channels.data(), z0.data(), w0.data());
  // Feet: the supporting point (lowest foot joint or End Site) keeps its place on the floor.
  Vec3 offset = Vec3::Zero(), support_at = Vec3::Zero();
  int support = -1;
  const JointLayout& root = sk.layout(0);
  auto shift_root = [&](double* c, const Vec3& d) {
    for (int a = 0; a < 3; ++a)
      if (root.position_channel[a] >= 0) c[root.position_channel[a]] += d[a];
  };
  auto anchor = [&](double* c) {
    shift_root(c, offset);
    if (!o.anchor_feet) return;
    int id = -1;
    Vec3 at;
    if (!s.support_point(c, id, at)) return;
    if (id == support) {
      Vec3 d = support_at - at;
      d -= d.dot(s.up()) * s.up();
      offset += d;
      shift_root(c, d);
      at += d;
    }
    support = id;
    support_at = at;
  };
  anchor(channels.data());
  int f = 0;
  std::copy(channels.begin(), channels.end(), m.frame(f).begin());
  ++f;
  std::vector<Vec3> x;
  std::vector<std::vector<double>> segment;
  while (f < m.frame_count) {
    bool found = false;
    for (int attempt = 0; attempt < o.key_attempts && !found; ++attempt) {
      // The next key: each drawn joint near its current direction.
      for (std::size_t k = 0; k < nj; ++k) {
        z1[k] = z0[k];
        w1[k] = w0[k];
      }
      s.draw_angles_near(random, z0.data(), w0.data(), o.key_sigma_deg, z1.data(), w1.data());
      double duration = 0.3;
      for (std::size_t k = 0; k < nj; ++k) {
        if (!s.drawn()[k]) continue;
        const double a = angle_deg(direction_from_vector_torsion(z0[k], w0[k]), direction_from_vector_torsion(z1[k], w1[k]));
        duration = std::max(duration, a / speed[k]);
      }
      const int n = std::max(1, static_cast<int>(std::ceil(duration * o.fps)));
      segment.clear();
      std::copy(channels.begin(), channels.end(), previous.begin());
      bool ok = true;
      for (int i = 1; i <= n && ok; ++i) {
        const double t = static_cast<double>(i) / n, e = t * t * (3 - 2 * t);
        for (std::size_t k = 0; k < nj; ++k) {
          if (!s.drawn()[k]) continue;
          const Vec3 u = slerp(direction_from_vector_torsion(z0[k], w0[k]), direction_from_vector_torsion(z1[k], w1[k]), e);
          vector_torsion_from_direction(u, z[k], w[k]);
        }
        x = s.reference_positions();
        std::vector<double> c(nc);
        if (!s.place_drawn(z.data(), w.data(), x) || !s.realize(z.data(), w.data(), x, previous.data(), c.data())) {
          ok = false;
          break;
        }
        if (!s.judge(c.data()).ok()) {
          ok = false;
          break;
        }
        segment.push_back(c);
        previous = c;
      }
      if (!ok) {
        ++report.keys_redrawn;
        continue;
      }
      found = true;
      ++report.keys;
      for (auto& c : segment) {
        if (f >= m.frame_count) break;
        anchor(c.data());
        std::copy(c.begin(), c.end(), m.frame(f).begin());
        ++f;
      }
      channels = segment.back();
      measure_channels(channels.data(), z0.data(), w0.data());
    }
    if (!found) {
      ++report.holds;
      for (int i = 0; i < static_cast<int>(o.fps / 2) && f < m.frame_count; ++i, ++f)
        std::copy(m.frame(f - 1).begin(), m.frame(f - 1).end(), m.frame(f).begin());
    }
    if (progress) progress(f, m.frame_count);
  }
  // A sampler that never reached a key made a motion that stands still: that is a failure, not a motion.
  if (m.frame_count > 1 && report.keys == 0)
    throw Error("the sampler could not move this skeleton (" + s.mapping().profile + " mapping): none of the " +
                std::to_string(report.keys_redrawn) + " key postures drawn could be reached (each path left a region "
                "or the body intersected itself), so every frame would be the first posture");
  for (int g = 0; g < m.frame_count; ++g) report.frames_failing += !s.judge(m.frame(g).data()).ok();
  report.max_speed_ratio = max_speed_ratio(s, speeds, m, &report.max_speed_joint);
  return m;
}

}  // namespace vtmotion
