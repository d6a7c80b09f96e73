#include <charconv>
#include <cstdio>
#include <fstream>
#include <random>

#include "vtmotion/bvh.hpp"
#include "vtmotion/kinematics.hpp"

namespace vtmotion {

void append_number(std::string& out, double v) {
  if (v == 0.0) v = 0.0;  // no "-0"
  if (!std::isfinite(v)) throw Error("refusing to write a non-finite number");
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

namespace {

// How one input joint becomes an output joint.
struct OutJoint {
  std::string name;
  EulerOrder order = EulerOrder::ZYX;
  bool copy_rotation = false;     // the input has exactly these 3 rotation channels in this order
  bool write_position = false;    // 6 channels
  bool zero_offset = false;       // OFFSET 0 (the root, and joints whose position channels vary)
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

std::string sanitize(std::string name) {
  for (char& c : name)
    if (c == ':' || c == '.') c = '_';
  return name;
}

// Order for a joint: its own when it has 3 rotation channels, else its listed rotation axes
// completed by the missing ones in X, Y, Z order.
EulerOrder natural_order(const JointLayout& l) {
  int axes[3];
  int n = 0;
  bool used[3] = {false, false, false};
  for (int k = 0; k < l.rotation_count; ++k) {
    axes[n++] = l.rotation_axis[k];
    used[l.rotation_axis[k]] = true;
  }
  for (int a = 0; a < 3; ++a)
    if (!used[a]) axes[n++] = a;
  return *euler_order_from_axes(axes[0], axes[1], axes[2]);
}

void indent(std::string& s, int depth) { s.append(static_cast<size_t>(depth), '\t'); }

}  // namespace

std::string write_bvh(const Skeleton& skeleton, const Motion& motion, const BvhWriteOptions& options) {
  const int n = skeleton.joint_count();
  if (n == 0) throw Error("cannot write a skeleton without joints");
  if (motion.channel_count != skeleton.channel_count()) throw Error("motion does not match the skeleton's channels");
  if (!(motion.frame_time > 0) || !std::isfinite(motion.frame_time)) throw Error("frame time must be positive");
  const FrameRange range = motion.frame_count > 0 ? resolve(options.frames, motion.frame_count) : FrameRange{0, 0, 1};
  std::vector<int> frames;
  for (int f = range.begin; f < range.end; f += range.step) frames.push_back(f);

  std::vector<OutJoint> out(n);
  for (int i = 0; i < n; ++i) {
    const Joint& j = skeleton.joint(i);
    const JointLayout& l = skeleton.layout(i);
    OutJoint& o = out[i];
    o.name = options.sanitize_names ? sanitize(j.name) : j.name;
    o.order = options.order ? *options.order : natural_order(l);
    o.copy_rotation = l.rotation_count == 3 && *skeleton.rotation_order(i) == o.order;
    o.offset = j.offset;
    if (j.parent < 0) {
      o.write_position = o.zero_offset = true;
    } else if (l.has_position()) {
      // Keep position channels only where they vary over the written frames.
      // No frames written (a 0-frame motion has no row to read): keep the OFFSET.
      Eigen::Vector3d first = frames.empty() ? j.offset : local_translation(j, l, motion.frame(frames[0]).data());
      bool varies = false;
      for (int f : frames) {
        if (local_translation(j, l, motion.frame(f).data()) != first) {
          varies = true;
          break;
        }
      }
      o.write_position = varies || options.keep_position_channels;
      o.zero_offset = varies;
      if (!varies) o.offset = first;
    }
  }
  if (options.sanitize_names) {
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < i; ++k)
        if (out[i].name == out[k].name) throw Error("--sanitize-names makes '" + skeleton.joint(i).name + "' and '" + skeleton.joint(k).name + "' the same name");
  }

  std::string s;
  s.reserve(4096 + frames.size() * static_cast<size_t>(n) * 40);
  s += "HIERARCHY\n";
  // Depth-first output; children in order, using an explicit stack of (joint, depth, closing).
  std::vector<int> depth(n, 0);
  for (int i = 0; i < n; ++i) depth[i] = skeleton.parent(i) < 0 ? 0 : depth[skeleton.parent(i)] + 1;
  auto write_joint = [&](auto&& self, int i) -> void {
    const Joint& j = skeleton.joint(i);
    const OutJoint& o = out[i];
    const int d = depth[i];
    indent(s, d);
    s += j.parent < 0 ? "ROOT " : "JOINT ";
    s += o.name;
    s += '\n';
    indent(s, d);
    s += "{\n";
    indent(s, d + 1);
    s += "OFFSET ";
    const Eigen::Vector3d off = o.zero_offset ? Eigen::Vector3d::Zero() : o.offset;
    for (int a = 0; a < 3; ++a) {
      if (a) s += ' ';
      append_number(s, off[a]);
    }
    s += '\n';
    indent(s, d + 1);
    s += o.write_position ? "CHANNELS 6 Xposition Yposition Zposition" : "CHANNELS 3";
    for (int a : axes_of(o.order)) {
      s += ' ';
      s += to_string(static_cast<Channel>(3 + a));
    }
    s += '\n';
    for (int c : skeleton.children(i)) self(self, c);
    std::vector<Eigen::Vector3d> ends = j.end_sites;
    if (ends.empty() && skeleton.children(i).empty()) ends.push_back(Eigen::Vector3d::Zero());
    for (const auto& e : ends) {
      indent(s, d + 1);
      s += "End Site\n";
      indent(s, d + 1);
      s += "{\n";
      indent(s, d + 2);
      s += "OFFSET ";
      for (int a = 0; a < 3; ++a) {
        if (a) s += ' ';
        append_number(s, e[a]);
      }
      s += '\n';
      indent(s, d + 1);
      s += "}\n";
    }
    indent(s, d);
    s += "}\n";
  };
  for (int i = 0; i < n; ++i)
    if (skeleton.parent(i) < 0) write_joint(write_joint, i);

  s += "MOTION\nFrames: ";
  s += std::to_string(frames.size());
  s += "\nFrame Time: ";
  // Every STEP-th frame is kept, so each written frame lasts STEP original frames: the clip keeps its speed.
  append_number(s, motion.frame_time * range.step);
  s += '\n';

  std::vector<Eigen::Vector3d> previous(n);
  std::vector<bool> have_previous(n, false);
  for (int f : frames) {
    const double* row = motion.frame(f).data();
    bool first_value = true;
    auto put = [&](double v) {
      if (!first_value) s += ' ';
      first_value = false;
      append_number(s, v);
    };
    for (int i = 0; i < n; ++i) {
      // Output order is depth-first = input order (the input is depth-first too).
      const Joint& j = skeleton.joint(i);
      const JointLayout& l = skeleton.layout(i);
      const OutJoint& o = out[i];
      if (o.write_position) {
        const Eigen::Vector3d t = local_translation(j, l, row);
        put(t[0]);
        put(t[1]);
        put(t[2]);
      }
      if (o.copy_rotation) {
        for (int k = 0; k < 3; ++k) put(row[l.rotation_channel[k]]);
      } else if (l.rotation_count == 0) {
        put(0.0);
        put(0.0);
        put(0.0);
      } else {
        const Eigen::Matrix3d r = local_rotation(l, row);
        std::optional<Eigen::Vector3d> prev;
        if (have_previous[i]) prev = previous[i];
        const Eigen::Vector3d e = matrix_to_euler(o.order, r, prev ? prev : std::optional<Eigen::Vector3d>(Eigen::Vector3d::Zero()));
        previous[i] = e;
        have_previous[i] = true;
        put(e[0]);
        put(e[1]);
        put(e[2]);
      }
    }
    s += '\n';
  }
  return s;
}

}  // namespace vtmotion
