// The motion viewer page (view_page.hpp): data prepared in C++, drawn by three.js in the browser.
//
// Embedded per motion (JSON in a <script type="application/json">, binary streams as base64):
// - the hierarchy (names, parents, offsets, rotation axes in listed order, position channels);
// - every channel that varies: integers q = round(value / step) (rotations unwrapped so consecutive
//   frames never jump by 360 degrees, step 0.0001 degree; positions with a decimal step near 1e-5 of
//   the body height), written as the zigzag LEB128 varint of q[f] - q[f-1]; constant channels as one
//   number;
// - per checked joint (the model's joints, measured as `check` measures them): the state per frame
//   (0 undefined, 1 inside, 2 near the border, 3 outside) run-length coded, and (zeta, omega, distance)
//   quantised to angle_step_deg and delta coded likewise (frames with an undefined state carry none);
// - contact runs per foot joint, the floor height, the up axis and a display scale.
// three.js: comments and indentation stripped (strip_javascript), deflated (deflate_raw), base64.
// Per model joint, the heat map: the histogram's log colour level per cell and the feasible cells,
// run-length coded.
#include "vtmotion/view_page.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/json_text.hpp"
#include "regions/angle_pass.hpp"
#include "report/view_page_script.hpp"
#include "vtmotion/body_scale.hpp"
#include "vtmotion/check.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/filmstrip.hpp"
#include "vtmotion/foot_contact.hpp"
#include "vtmotion/heatmap.hpp"
#include "vtmotion/humanoid_test.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/text.hpp"

namespace vtmotion {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw Error("cannot read " + p.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void put_varint(std::string& out, long long v) {
  unsigned long long u = v >= 0 ? static_cast<unsigned long long>(v) << 1 : ((static_cast<unsigned long long>(-(v + 1))) << 1) | 1u;
  while (u >= 0x80) {
    out += static_cast<char>((u & 0x7f) | 0x80);
    u >>= 7;
  }
  out += static_cast<char>(u);
}

// Run-length code of a byte sequence: (value, run length as varint) pairs.
std::string run_length(const std::vector<std::uint8_t>& v) {
  std::string out;
  std::size_t i = 0;
  while (i < v.size()) {
    std::size_t j = i;
    while (j < v.size() && v[j] == v[i]) ++j;
    out += static_cast<char>(v[i]);
    put_varint(out, static_cast<long long>(j - i));
    i = j;
  }
  return out;
}

// A decimal step near 1e-5 of the height (1e-4 for a CMU body of about 30 units, 1e-3 for 170 cm).
double position_step(double height) {
  if (!(height > 0) || !std::isfinite(height)) return 1e-4;
  return std::pow(10.0, std::floor(std::log10(height * 1e-5)));
}

constexpr double kRotationStep = 1e-3;  // degrees

// Metres per file unit, guessed from the body height H (ankle to head along the bones, about 0.85 of a
// person's stature): the unit that makes H nearest 1.5 m among metres, centimetres, millimetres, inches and
// the CMU ASF unit (1/0.45 inch). Only for the display (one floor grid for rigs in different units).
double display_scale(double height) {
  if (!(height > 0) || !std::isfinite(height)) return 1.0;
  double best = 1.0, best_err = std::numeric_limits<double>::infinity();
  for (double unit : {1.0, 0.01, 0.001, 0.0254, 0.0254 / 0.45}) {
    const double err = std::abs(std::log(height * unit / 1.5));
    if (err < best_err) {
      best_err = err;
      best = unit;
    }
  }
  return best;
}

std::string json_for_script(const json& j) {
  const std::string s = dump_utf8(j);
  std::string out;
  out.reserve(s.size() + 64);
  for (char c : s) {
    if (c == '<') out += "\\u003c";
    else out += c;
  }
  return out;
}

std::string html_escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::size_t replace_all(std::string& s, std::string_view from, std::string_view to) {
  std::size_t n = 0;
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) {
    s.replace(p, from.size(), to);
    ++n;
  }
  return n;
}

double body_height_of(const Skeleton& sk, const HumanoidMapping& mapping) {
  try {
    const double h = body_measures(sk, mapping).body_height;
    if (h > 0 && std::isfinite(h)) return h;
  } catch (const Error&) {
  }
  return sk.rest_height();
}

struct Encoded {
  json channels = json::array();
  std::string stream;
};

Encoded encode_channels(const Skeleton& sk, const Motion& m, double height) {
  Encoded e;
  const double pstep = position_step(height);
  std::vector<bool> is_rot(static_cast<std::size_t>(m.channel_count), false);
  for (int j = 0; j < sk.joint_count(); ++j) {
    const Joint& jt = sk.joint(j);
    for (std::size_t k = 0; k < jt.channels.size(); ++k)
      if (is_rotation(jt.channels[k])) is_rot[static_cast<std::size_t>(jt.first_channel) + k] = true;
  }
  for (int c = 0; c < m.channel_count; ++c) {
    const double first = m.values[static_cast<std::size_t>(c)];
    bool constant = true;
    for (int f = 1; f < m.frame_count && constant; ++f)
      constant = m.values[static_cast<std::size_t>(f) * m.channel_count + c] == first;
    if (constant) {
      if (!std::isfinite(first)) throw Error("channel " + std::to_string(c) + " of frame 0 is not a number");
      e.channels.push_back({{"c", first}});
      continue;
    }
    const double step = is_rot[static_cast<std::size_t>(c)] ? kRotationStep : pstep;
    long long prev = 0;
    double prev_v = 0;
    const std::size_t at = e.stream.size();
    for (int f = 0; f < m.frame_count; ++f) {
      double v = m.values[static_cast<std::size_t>(f) * m.channel_count + c];
      if (!std::isfinite(v)) throw Error("channel " + std::to_string(c) + " of frame " + std::to_string(f) + " is not a number");
      if (is_rot[static_cast<std::size_t>(c)] && f > 0) v += 360.0 * std::round((prev_v - v) / 360.0);  // unwrap
      prev_v = v;
      // Integers the page adds up exactly in doubles (2^50 steps: 1e12 degrees, or 1e10 heights).
      if (!(std::abs(v / step) < 0x1p50))
        throw Error("channel " + std::to_string(c) + " of frame " + std::to_string(f) + " is too large to embed (" +
                    std::to_string(v) + ")");
      const long long q = std::llround(v / step);
      put_varint(e.stream, q - prev);
      prev = q;
    }
    e.channels.push_back({{"s", step}, {"o", at}});
  }
  return e;
}

// The states and angles of one motion's joints against the model, measured as check_motion measures.
json model_data(const MotionFile& mf, const RegionModel& model, const FeasibleRegions& regions,
                const ViewPageOptions& opt, const RigProfile* profile, int& checked) {
  const Skeleton& sk = mf.skeleton;
  const HumanoidMapping mapping = map_tested_humanoid(mf, profile);
  std::vector<ModelJoint> matched;
  std::vector<const FeasibleRegion*> region_of;
  for (const ModelJoint& a : model_joints_of(sk, mapping, model)) {
    const FeasibleRegion* region = regions.find(a.name);
    if (!region) continue;
    matched.push_back(a);
    region_of.push_back(region);
  }
  if (matched.empty()) throw Error("no joint of the model can be checked on this skeleton");
  const std::optional<RestCalibration> calibration = detail::model_calibration_for(model, mf, mapping, matched);
  detail::AngleRunner run(sk, matched);
  if (calibration) run.calibration = &*calibration;
  const int nf = mf.motion.frame_count;
  const std::size_t nj = matched.size();
  std::vector<std::vector<std::uint8_t>> state(nj, std::vector<std::uint8_t>(static_cast<std::size_t>(nf), 0));
  std::vector<std::string> angles(nj);
  std::vector<std::array<long long, 3>> prev(nj, {0, 0, 0});
  const double step = opt.angle_step_deg > 0 ? opt.angle_step_deg : 0.1;
  const long long turn = std::llround(360.0 / step);
  for (int f = 0; f < nf; ++f) {
    run.frame(sk, mf.motion.frame(f).data());
    for (std::size_t k = 0; k < nj; ++k) {
      const double z = run.zeta[k], w = run.omega[k];
      const double d = region_of[k]->distance_outside_deg(z, w);
      std::uint8_t s = 0;
      if (std::isnan(d)) {
        s = 0;
      } else if (d > 0.0 || !region_of[k]->contains(z, w)) {
        s = 3;
      } else {
        const double sd = region_of[k]->signed_distance_deg(z, w);
        s = (std::isfinite(sd) && -sd < opt.near_border_deg) ? 2 : 1;
      }
      state[k][static_cast<std::size_t>(f)] = s;
      if (s == 0) continue;
      const double ww = std::isnan(w) ? 0.0 : w;
      const std::array<long long, 3> q = {std::llround(z / step), std::llround(ww / step) % turn,
                                          s == 3 ? std::llround(std::min(d, 1000.0) / step) : prev[k][2]};
      long long dw = q[1] - prev[k][1];
      dw = ((dw % turn) + turn + turn / 2) % turn - turn / 2;  // the shorter way round
      put_varint(angles[k], q[0] - prev[k][0]);
      put_varint(angles[k], dw);
      if (s == 3) put_varint(angles[k], q[2] - prev[k][2]);  // the distance only where it is not 0
      prev[k] = q;
    }
  }
  json joints = json::array();
  for (std::size_t k = 0; k < nj; ++k)
    joints.push_back({{"name", matched[k].name},
                      {"joint", matched[k].refs.joint},
                      {"refs", matched[k].ref_names},
                      {"state", base64_encode(run_length(state[k]))},
                      {"angles", base64_encode(angles[k])}});
  checked = static_cast<int>(nj);
  json out = {{"joints", joints}, {"step", step}};
  out["calibration"] = !calibration ? std::string("none") : calibration->standing ? calibration->source : "none: " + calibration->reason;
  return out;
}

json heatmaps_of(const RegionModel& model, const FeasibleRegions& regions) {
  json out = json::array();
  constexpr int kLevels = 48;
  for (const auto& h : model.joints) {
    const FeasibleRegion* r = regions.find(h.joint);
    if (!r) continue;
    std::uint64_t mx = 0;
    for (auto c : h.counts) mx = std::max(mx, c);
    std::vector<std::uint8_t> levels(h.counts.size());
    for (std::size_t i = 0; i < h.counts.size(); ++i) {
      const int lv = heat_level(h.counts[i], mx, kLevels);
      levels[i] = static_cast<std::uint8_t>(lv < 0 ? 255 : lv);
    }
    out.push_back({{"name", h.joint},
                   {"refs", h.refs},
                   {"zb", model.zeta_bins()},
                   {"ob", model.omega_bins()},
                   {"bin", model.bin_deg()},
                   {"levels", base64_encode(run_length(levels))},
                   {"inside", base64_encode(run_length(r->inside()))},
                   {"share_of_sphere", r->share_of_sphere()}});
  }
  return out;
}

json palette() {
  json p = json::array();
  constexpr int kLevels = 48;
  for (int lv = 0; lv < kLevels; ++lv) {
    const auto c = heat_colour((lv + 0.5) / kLevels);
    p.push_back({c[0], c[1], c[2]});
  }
  return p;
}

// Floor height (along up) under a motion: the 5th percentile over frames of the lowest joint or End Site.
double floor_height(const Skeleton& sk, const Motion& m, int up) {
  KinematicsWorkspace<double> ws;
  std::vector<double> lows;
  const int step = std::max(1, m.frame_count / 2000);
  for (int f = 0; f < m.frame_count; f += step) {
    forward_kinematics(sk, m.frame(f).data(), ws);
    double lo = std::numeric_limits<double>::infinity();
    for (int j = 0; j < sk.joint_count(); ++j) {
      if (!sk.in_body(j)) continue;  // a far root is not the floor
      lo = std::min(lo, ws.world_position[j][up]);
      for (const auto& e : sk.joint(j).end_sites) lo = std::min(lo, (ws.world_position[j] + ws.world_from_joint_rotation[j] * e)[up]);
    }
    lows.push_back(lo);
  }
  if (lows.empty()) return 0;
  std::sort(lows.begin(), lows.end());
  return lows[static_cast<std::size_t>(0.05 * (lows.size() - 1))];
}

// The up axis: up_axis_of with the posed figure's mean extent (rigs whose rest pose lies flat, such as Bandai
// Namco's, or whose root turns a Z-up rig upright, such as CC_Base's, are upright when posed).
int posed_up_axis(const Skeleton& sk, const Motion& m) {
  if (m.frame_count <= 0) return up_axis_of(sk);
  KinematicsWorkspace<double> ws;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  const int step = std::max(1, m.frame_count / 100);
  for (int f = 0; f < m.frame_count; f += step, ++n) {
    forward_kinematics(sk, m.frame(f).data(), ws);
    Eigen::Vector3d lo = ws.world_position[sk.body_root()], hi = lo;
    for (int j = 0; j < sk.joint_count(); ++j) {
      if (!sk.in_body(j)) continue;  // the body's extent, never a far root's
      lo = lo.cwiseMin(ws.world_position[j]);
      hi = hi.cwiseMax(ws.world_position[j]);
    }
    sum += hi - lo;
  }
  const Eigen::Vector3d extent = sum / std::max(1, n);
  return up_axis_of(sk, &extent);
}

}  // namespace

std::string base64_encode(std::string_view bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::optional<fs::path> find_three_package(const fs::path& dir) {
  if (dir.empty()) return std::nullopt;
  for (const fs::path& d : {dir, dir / "node_modules" / "three"}) {
    std::error_code ec;
    if (fs::is_regular_file(d / "build" / "three.module.js", ec) && fs::is_regular_file(d / "build" / "three.core.js", ec) &&
        fs::is_regular_file(d / "LICENSE", ec))
      return d;
  }
  return std::nullopt;
}

std::vector<ViewContacts> detect_view_contacts(const MotionFile& mf, const RigProfile* profile) {
  const Skeleton& sk = mf.skeleton;
  const HumanoidMapping mapping = map_humanoid(sk, profile);
  const double H = body_measures(sk, mapping).body_height;
  const int up_axis = posed_up_axis(sk, mf.motion);
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  up[up_axis] = 1.0;
  std::vector<std::string> names;
  std::vector<int> types, joints;
  for (const char* c : {"LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase"}) {
    const auto j = mapping.joint_of(c);
    if (!j) continue;
    names.emplace_back(c);
    joints.push_back(*j);
    types.push_back(std::string(c).find("Toe") != std::string::npos ? 1 : 0);
  }
  if (joints.empty()) throw Error("no foot joints mapped: no contacts");
  const int nf = mf.motion.frame_count;
  std::vector<std::vector<Eigen::Vector3d>> all(static_cast<std::size_t>(nf));
  KinematicsWorkspace<double> ws;
  for (int f = 0; f < nf; ++f) {
    forward_kinematics(sk, mf.motion.frame(f).data(), ws);
    all[f] = ws.world_position;
  }
  std::vector<std::vector<Eigen::Vector3d>> pos(joints.size(), std::vector<Eigen::Vector3d>(static_cast<std::size_t>(nf)));
  for (std::size_t k = 0; k < joints.size(); ++k)
    for (int f = 0; f < nf; ++f) pos[k][f] = all[f][joints[k]];
  std::vector<char> skip(static_cast<std::size_t>(nf), 0);
  if (nf > 0 && first_frame_is_added_pose(all, H)) skip[0] = 1;
  const auto contacts = detect_foot_contacts(names, types, pos, up, H, mf.motion.frame_time, skip, FootContactOptions{});
  std::vector<ViewContacts> out;
  for (const auto& c : contacts) out.push_back({c.joint, c.runs});
  return out;
}

ViewPage build_view_page(const std::vector<ViewMotion>& motions, const ViewPageOptions& opt) {
  if (motions.empty()) throw Error("no motion to view");
  const auto three = find_three_package(opt.three_dir);
  if (!three)
    throw Error("three.js not found in '" + opt.three_dir.string() +
                "' (a folder holding build/three.module.js, build/three.core.js and LICENSE, or an npm prefix with "
                "node_modules/three; tools/install_clients.sh installs it)");
  ViewPage page;
  // three.js: the core, the module (its import of the core becomes a placeholder the page replaces with
  // a blob URL) and OrbitControls when the package has it.
  std::string core = strip_javascript(read_file(*three / "build" / "three.core.js"));
  std::string module = strip_javascript(read_file(*three / "build" / "three.module.js"));
  if (replace_all(module, "'./three.core.js'", "'__VTMOTION_THREE_CORE__'") +
          replace_all(module, "\"./three.core.js\"", "'__VTMOTION_THREE_CORE__'") ==
      0)
    throw Error("three.module.js in '" + three->string() + "' does not import ./three.core.js: an unsupported three.js version");
  std::string orbit;
  const fs::path orbit_path = *three / "examples" / "jsm" / "controls" / "OrbitControls.js";
  if (fs::is_regular_file(orbit_path)) {
    orbit = strip_javascript(read_file(orbit_path));
    replace_all(orbit, "from 'three'", "from '__VTMOTION_THREE__'");
    replace_all(orbit, "from \"three\"", "from '__VTMOTION_THREE__'");
  }
  std::string version = "?";
  try {
    version = json::parse(read_file(*three / "package.json")).value("version", "?");
  } catch (const std::exception&) {
  }
  const std::string licence = read_file(*three / "LICENSE");
  // Embedded deflated and in base64 (the browser inflates them with DecompressionStream).
  core = base64_encode(deflate_raw(core));
  module = base64_encode(deflate_raw(module));
  if (!orbit.empty()) orbit = base64_encode(deflate_raw(orbit));
  page.three_bytes = core.size() + module.size() + orbit.size();

  std::optional<FeasibleRegions> regions;
  if (opt.model) regions = build_feasible_regions(*opt.model, opt.region);

  json data;
  data["title"] = opt.title;
  data["three_version"] = version;
  json jm = json::array();
  for (const ViewMotion& vm : motions) {
    const MotionFile& mf = vm.motion;
    const Skeleton& sk = mf.skeleton;
    const Motion& m = mf.motion;
    if (m.frame_count <= 0) throw Error("'" + vm.name + "' has no frames");
    if (m.channel_count != sk.channel_count())
      throw Error("'" + vm.name + "': motion has " + std::to_string(m.channel_count) + " channels, skeleton " +
                  std::to_string(sk.channel_count()));
    ViewPageMotionInfo info;
    info.name = vm.name;
    info.frames = m.frame_count;
    info.joints = sk.joint_count();
    HumanoidMapping mapping;
    try {
      mapping = map_humanoid(sk, vm.profile);
    } catch (const Error&) {
    }
    info.height = body_height_of(sk, mapping);
    info.display_scale = display_scale(info.height);
    info.up_axis = posed_up_axis(sk, m);
    json o;
    o["name"] = vm.name;
    o["source"] = mf.source;
    o["frames"] = m.frame_count;
    o["frame_time"] = m.frame_time;
    o["up"] = info.up_axis;
    o["scale"] = info.display_scale;
    o["height"] = info.height;
    o["floor"] = floor_height(sk, m, info.up_axis);
    json joints = json::array();
    for (int j = 0; j < sk.joint_count(); ++j) {
      const Joint& jt = sk.joint(j);
      const JointLayout& l = sk.layout(j);
      json rot = json::array(), rch = json::array();
      for (int k = 0; k < l.rotation_count; ++k) {
        rot.push_back(l.rotation_axis[k]);
        rch.push_back(l.rotation_channel[k]);
      }
      json ends = json::array();
      for (const auto& e : jt.end_sites) ends.push_back({e.x(), e.y(), e.z()});
      joints.push_back({{"name", jt.name},
                        {"parent", jt.parent},
                        {"offset", {jt.offset.x(), jt.offset.y(), jt.offset.z()}},
                        {"rot", rot},
                        {"rch", rch},
                        {"pch", {l.position_channel[0], l.position_channel[1], l.position_channel[2]}},
                        {"ends", ends},
                        {"canonical", j < static_cast<int>(mapping.canonical_of_joint.size()) ? mapping.canonical_of_joint[j] : ""}});
    }
    o["joints"] = joints;
    Encoded enc = encode_channels(sk, m, info.height);
    o["channels"] = enc.channels;
    o["stream"] = base64_encode(enc.stream);
    if (opt.model) {
      try {
        o["model"] = model_data(mf, *opt.model, *regions, opt, vm.profile, info.checked_joints);
      } catch (const Error& e) {
        info.not_coloured = e.what();
        o["not_coloured"] = info.not_coloured;
      }
    }
    std::optional<std::vector<ViewContacts>> contacts = vm.contacts;
    if (!contacts && opt.detect_contacts) {
      try {
        contacts = detect_view_contacts(mf, vm.profile);
      } catch (const Error&) {
      }
    }
    json jc = json::array();
    if (contacts)
      for (const auto& c : *contacts) {
        int joint = -1;
        if (auto j = sk.find(c.joint)) joint = *j;
        else if (auto k = mapping.joint_of(c.joint)) joint = *k;
        if (joint < 0) continue;
        json runs = json::array();
        for (const auto& [b, e] : c.runs) {
          const int bb = std::clamp(b, 0, m.frame_count), ee = std::clamp(e, 0, m.frame_count);
          if (ee > bb) runs.push_back({bb, ee});
        }
        info.contact_runs += static_cast<int>(runs.size());
        jc.push_back({{"joint", joint}, {"name", c.joint}, {"runs", runs}});
      }
    o["contacts"] = jc;
    jm.push_back(std::move(o));
    page.motions.push_back(info);
  }
  data["motions"] = jm;
  if (opt.model) {
    data["heatmaps"] = heatmaps_of(*opt.model, *regions);
    data["palette"] = palette();
    data["near_border_deg"] = opt.near_border_deg;
  }
  const std::string data_text = json_for_script(data);
  page.motion_bytes = data_text.size();

  std::string& h = page.html;
  h.reserve(page.three_bytes + data_text.size() + licence.size() + 65536);
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>";
  h += html_escape(utf8_from_bytes(opt.title));
  h += "</title>\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<style>\n";
  h += view_page_style();
  h += "</style>\n</head>\n<body>\n";
  h += view_page_body();
  h += "<details id=\"about\"><summary>about</summary><p>Made by vtmotion view with three.js " + html_escape(version) +
       " (the npm package <code>three</code>, embedded; its licence follows).</p><pre id=\"three-licence\">" +
       html_escape(licence) + "</pre></details>\n";
  h += "<script type=\"application/json\" id=\"view-data\">" + data_text + "</script>\n";
  h += "<script type=\"text/plain\" id=\"three-core\">\n" + core + "</script>\n";
  h += "<script type=\"text/plain\" id=\"three-module\">\n" + module + "</script>\n";
  if (!orbit.empty()) h += "<script type=\"text/plain\" id=\"three-orbit\">\n" + orbit + "</script>\n";
  h += "<script type=\"module\">\n";
  h += view_page_script();
  h += "</script>\n</body>\n</html>\n";
  return page;
}

}  // namespace vtmotion
