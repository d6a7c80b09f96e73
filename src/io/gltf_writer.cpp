// glTF 2.0 output through tinygltf (gltf_writer.hpp): nodes, a skin, one animation.
#include "vtmotion/gltf_writer.hpp"

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <sstream>

#include "vtmotion/error.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/text.hpp"

namespace vtmotion {
namespace {

// The frames written, in order.
std::vector<int> written_frames(const Motion& motion, const FrameRange& wanted, int& step) {
  std::vector<int> frames;
  step = 1;
  if (motion.frame_count == 0) return frames;
  const FrameRange r = resolve(wanted, motion.frame_count);
  step = r.step;
  for (int f = r.begin; f < r.end; f += r.step) frames.push_back(f);
  return frames;
}

// Appends float32 values to the buffer as one buffer view and one accessor; returns the accessor.
int add_accessor(tinygltf::Model& model, const std::vector<float>& values, int type, std::size_t count,
                 bool min_max = false) {
  auto& bytes = model.buffers[0].data;
  while (bytes.size() % 4 != 0) bytes.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = bytes.size();
  view.byteLength = values.size() * sizeof(float);
  const std::size_t at = bytes.size();
  bytes.resize(at + view.byteLength);
  if (!values.empty()) std::memcpy(bytes.data() + at, values.data(), view.byteLength);
  model.bufferViews.push_back(view);
  tinygltf::Accessor a;
  a.bufferView = static_cast<int>(model.bufferViews.size()) - 1;
  a.byteOffset = 0;
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.count = count;
  a.type = type;
  if (min_max && !values.empty()) {  // input accessors (key times) must give min and max
    const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
    a.minValues = {*lo};
    a.maxValues = {*hi};
  }
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size()) - 1;
}

std::string end_site_node_name(const std::string& joint, std::size_t k) {
  return joint + "_EndSite" + (k == 0 ? std::string() : std::to_string(k + 1));
}

// Nodes (joints, then End Sites), the scene of the roots and the skin with rest-pose inverse binds.
void add_skeleton(tinygltf::Model& model, const Skeleton& skeleton, bool end_sites) {
  const int n = skeleton.joint_count();
  const std::vector<Eigen::Vector3d> rest = skeleton.rest_positions();
  std::vector<Eigen::Vector3d> world;  // rest world position of each node
  tinygltf::Scene scene;
  scene.name = "scene";  // named: tinygltf writes a scene without members as null, not as an object
  for (int i = 0; i < n; ++i) {
    const Joint& j = skeleton.joint(i);
    tinygltf::Node node;
    node.name = utf8_from_bytes(j.name);  // glTF JSON is UTF-8
    node.translation = {j.offset.x(), j.offset.y(), j.offset.z()};
    for (int c : skeleton.children(i)) node.children.push_back(c);
    model.nodes.push_back(node);
    world.push_back(rest[i]);
    if (j.parent < 0) scene.nodes.push_back(i);
  }
  if (end_sites) {
    for (int i = 0; i < n; ++i) {
      const Joint& j = skeleton.joint(i);
      for (std::size_t k = 0; k < j.end_sites.size(); ++k) {
        tinygltf::Node node;
        node.name = end_site_node_name(utf8_from_bytes(j.name), k);
        const Eigen::Vector3d& o = j.end_sites[k];
        node.translation = {o.x(), o.y(), o.z()};
        model.nodes[i].children.push_back(static_cast<int>(model.nodes.size()));
        model.nodes.push_back(node);
        world.push_back(rest[i] + o);  // the rest pose has no rotation
      }
    }
  }
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  if (model.nodes.empty()) return;  // no joints: no skin (glTF accessors hold at least one element)

  tinygltf::Skin skin;
  skin.name = "skeleton";
  std::vector<float> inverse_binds;  // column-major 4x4: a translation by -rest world position
  for (std::size_t k = 0; k < model.nodes.size(); ++k) {
    skin.joints.push_back(static_cast<int>(k));
    const Eigen::Vector3d& p = world[k];
    const float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0,
                         static_cast<float>(-p.x()), static_cast<float>(-p.y()), static_cast<float>(-p.z()), 1};
    inverse_binds.insert(inverse_binds.end(), m, m + 16);
  }
  skin.inverseBindMatrices = add_accessor(model, inverse_binds, TINYGLTF_TYPE_MAT4, model.nodes.size());
  if (scene.nodes.size() == 1) skin.skeleton = scene.nodes[0];
  model.skins.push_back(skin);
}

// One sampler and channel of the animation.
void add_channel(tinygltf::Model& model, tinygltf::Animation& anim, int times, const std::vector<float>& values,
                 int type, std::size_t count, int node, const char* path) {
  tinygltf::AnimationSampler s;
  s.input = times;
  s.output = add_accessor(model, values, type, count);
  s.interpolation = "LINEAR";
  anim.samplers.push_back(s);
  tinygltf::AnimationChannel c;
  c.sampler = static_cast<int>(anim.samplers.size()) - 1;
  c.target_node = node;
  c.target_path = path;
  anim.channels.push_back(c);
}

[[noreturn]] void not_finite(const Skeleton& skeleton, int frame, int joint) {
  throw Error("glTF output: frame " + std::to_string(frame) + ", joint '" + skeleton.joint(joint).name +
              "': a channel value is not finite");
}

// The animation: local rotations as quaternions and local translations where there are position channels.
void add_animation(tinygltf::Model& model, const Skeleton& skeleton, const Motion& motion,
                   const std::vector<int>& frames, int step, const std::string& name) {
  if (frames.empty()) return;
  std::vector<float> times;
  for (std::size_t k = 0; k < frames.size(); ++k)
    times.push_back(static_cast<float>(static_cast<double>(k) * motion.frame_time * step));
  const int time_accessor = add_accessor(model, times, TINYGLTF_TYPE_SCALAR, times.size(), true);
  tinygltf::Animation anim;
  anim.name = utf8_from_bytes(name);
  for (int i = 0; i < skeleton.joint_count(); ++i) {
    const Joint& j = skeleton.joint(i);
    const JointLayout& l = skeleton.layout(i);
    if (l.rotation_count > 0) {
      std::vector<float> q;
      Eigen::Quaterniond previous = Eigen::Quaterniond::Identity();
      for (int f : frames) {
        Eigen::Quaterniond r(local_rotation(l, motion.frame(f).data()));
        r.normalize();
        if (!r.coeffs().allFinite()) not_finite(skeleton, f, i);
        if (previous.dot(r) < 0) r.coeffs() = -r.coeffs();  // continuous hemisphere
        previous = r;
        q.insert(q.end(), {static_cast<float>(r.x()), static_cast<float>(r.y()), static_cast<float>(r.z()),
                           static_cast<float>(r.w())});
      }
      add_channel(model, anim, time_accessor, q, TINYGLTF_TYPE_VEC4, frames.size(), i, "rotation");
    }
    if (l.has_position()) {
      std::vector<float> t;
      for (int f : frames) {
        const Eigen::Vector3d p = local_translation(j, l, motion.frame(f).data());
        if (!p.allFinite()) not_finite(skeleton, f, i);
        t.insert(t.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())});
      }
      add_channel(model, anim, time_accessor, t, TINYGLTF_TYPE_VEC3, frames.size(), i, "translation");
    }
  }
  if (!anim.channels.empty()) model.animations.push_back(anim);
}

bool ends_with_nocase(std::string_view s, std::string_view suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}

}  // namespace

std::string write_gltf(const Skeleton& skeleton, const Motion& motion, const GltfWriteOptions& options) {
  if (motion.frame_count > 0 && motion.channel_count != skeleton.channel_count())
    throw Error("glTF output: the motion has " + std::to_string(motion.channel_count) + " channels, the skeleton " +
                std::to_string(skeleton.channel_count()));
  if (motion.values.size() != static_cast<std::size_t>(motion.frame_count) * motion.channel_count)
    throw Error("glTF output: the motion holds " + std::to_string(motion.values.size()) + " values, not frames x channels");
  if (!(motion.frame_time > 0) || !std::isfinite(motion.frame_time)) throw Error("frame time must be positive");
  int step = 1;
  const std::vector<int> frames = written_frames(motion, options.frames, step);

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = std::string("vtmotion ") + VTMOTION_VERSION;
  model.buffers.emplace_back();
  add_skeleton(model, skeleton, options.end_sites);
  add_animation(model, skeleton, motion, frames, step, options.animation_name);
  while (model.buffers[0].data.size() % 4 != 0) model.buffers[0].data.push_back(0);
  if (model.buffers[0].data.empty()) model.buffers.clear();  // a glTF buffer holds at least one byte

  tinygltf::TinyGLTF writer;
  std::ostringstream out;
  if (!writer.WriteGltfSceneToStream(&model, out, false, options.binary))
    throw Error("glTF output: tinygltf could not write the asset");
  return std::move(out).str();
}

MotionFormat motion_format_for(std::string_view path) {
  if (ends_with_nocase(path, ".glb")) return MotionFormat::glb;
  if (ends_with_nocase(path, ".gltf")) return MotionFormat::gltf;
  return MotionFormat::bvh;
}

std::string write_motion_for(std::string_view path, const Skeleton& skeleton, const Motion& motion,
                             const BvhWriteOptions& options) {
  const MotionFormat format = motion_format_for(path);
  if (format == MotionFormat::bvh) return write_bvh(skeleton, motion, options);
  GltfWriteOptions g;
  g.frames = options.frames;
  g.binary = format == MotionFormat::glb;
  return write_gltf(skeleton, motion, g);
}

}  // namespace vtmotion
