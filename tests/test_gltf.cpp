// glTF 2.0 output (gltf_writer.hpp): hand-computed nodes, keys, quaternions and inverse binds, read
// back with tinygltf's loader. The live agreement with three.js and Blender is in test_clients.cpp.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>

#include "vtmotion/bvh.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/gltf_writer.hpp"

using namespace vtmotion;

namespace {

// Root "Hips" (Xposition Yposition Zposition Zrotation Xrotation Yrotation), child "Spine" at (0, 10, 0)
// with one Zrotation channel and an End Site at (0, 5, 0).
const char* kBvh = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 1 Zrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 4
Frame Time: 0.04
1 2 3 0 0 0 0
1 2 3 90 0 0 170
4 5 6 0 0 0 190
4 5 6 0 0 0 0
)";

tinygltf::Model read_back(const std::string& bytes, bool binary) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                                       static_cast<unsigned>(bytes.size()))
                         : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), static_cast<unsigned>(bytes.size()), "");
  EXPECT_TRUE(ok) << err;
  return model;
}

// The floats of an accessor.
std::vector<float> floats(const tinygltf::Model& m, int accessor) {
  const tinygltf::Accessor& a = m.accessors.at(accessor);
  const tinygltf::BufferView& v = m.bufferViews.at(a.bufferView);
  const int per = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
  std::vector<float> out(a.count * per);
  std::memcpy(out.data(), m.buffers.at(v.buffer).data.data() + v.byteOffset + a.byteOffset, out.size() * sizeof(float));
  return out;
}

// The output floats of the channel animating `node`'s `path`.
std::vector<float> channel(const tinygltf::Model& m, int node, const std::string& path) {
  for (const auto& c : m.animations.at(0).channels)
    if (c.target_node == node && c.target_path == path) return floats(m, m.animations[0].samplers.at(c.sampler).output);
  return {};
}

}  // namespace

TEST(Gltf, NodesSkinAndKeysOfAHandMadeRig) {
  const MotionFile f = parse_bvh(kBvh, "rig.bvh");
  const tinygltf::Model m = read_back(write_gltf(f.skeleton, f.motion), true);
  EXPECT_EQ(m.asset.version, "2.0");
  ASSERT_EQ(m.nodes.size(), 3u);
  EXPECT_EQ(m.nodes[0].name, "Hips");
  EXPECT_EQ(m.nodes[1].name, "Spine");
  EXPECT_EQ(m.nodes[2].name, "Spine_EndSite");
  EXPECT_EQ(m.nodes[0].children, std::vector<int>({1}));
  EXPECT_EQ(m.nodes[1].children, std::vector<int>({2}));
  EXPECT_EQ(m.nodes[1].translation, std::vector<double>({0, 10, 0}));
  EXPECT_EQ(m.nodes[2].translation, std::vector<double>({0, 5, 0}));
  ASSERT_EQ(m.scenes.size(), 1u);
  EXPECT_EQ(m.scenes[0].nodes, std::vector<int>({0}));

  // Skin: every node, inverse binds = translations by minus the rest world positions (0, 10, 0), (0, 15, 0).
  ASSERT_EQ(m.skins.size(), 1u);
  EXPECT_EQ(m.skins[0].joints, std::vector<int>({0, 1, 2}));
  EXPECT_EQ(m.skins[0].skeleton, 0);
  const std::vector<float> ibm = floats(m, m.skins[0].inverseBindMatrices);
  ASSERT_EQ(ibm.size(), 48u);
  EXPECT_FLOAT_EQ(ibm[16 + 13], -10.0f);
  EXPECT_FLOAT_EQ(ibm[32 + 13], -15.0f);
  EXPECT_FLOAT_EQ(ibm[32 + 15], 1.0f);

  // Keys at 0, 0.04, 0.08, 0.12 s; root translation = the position channels.
  ASSERT_EQ(m.animations.size(), 1u);
  const std::vector<float> times = floats(m, m.animations[0].samplers.at(0).input);
  ASSERT_EQ(times.size(), 4u);
  EXPECT_FLOAT_EQ(times[3], 0.12f);
  EXPECT_EQ(m.accessors[m.animations[0].samplers[0].input].maxValues, std::vector<double>({static_cast<double>(0.12f)}));
  const std::vector<float> t = channel(m, 0, "translation");
  ASSERT_EQ(t.size(), 12u);
  EXPECT_FLOAT_EQ(t[3], 1.0f);
  EXPECT_FLOAT_EQ(t[8], 6.0f);
  // Root frame 1: Zrotation 90 -> (x, y, z, w) = (0, 0, sin 45, cos 45).
  const std::vector<float> q = channel(m, 0, "rotation");
  ASSERT_EQ(q.size(), 16u);
  EXPECT_NEAR(q[4 + 2], std::sqrt(0.5), 1e-7);
  EXPECT_NEAR(q[4 + 3], std::sqrt(0.5), 1e-7);
  EXPECT_NEAR(q[4 + 0], 0, 1e-7);
  // Spine about Z: 0, 170, 190, 0 degrees. 190 is written as the quaternion of -170 negated, i.e.
  // (0, 0, sin 95, cos 95) with w < 0, so that it stays on the side of 170's (w = cos 85 > 0 ... dot > 0);
  // the last frame (0 degrees) then comes back as (0, 0, 0, -1).
  const std::vector<float> s = channel(m, 1, "rotation");
  ASSERT_EQ(s.size(), 16u);
  EXPECT_NEAR(s[4 + 2], std::sin(85 * M_PI / 180), 1e-7);
  EXPECT_NEAR(s[8 + 2], std::sin(95 * M_PI / 180), 1e-7);
  EXPECT_NEAR(s[8 + 3], std::cos(95 * M_PI / 180), 1e-7);
  for (int k = 1; k < 4; ++k) {
    double dot = 0;
    for (int c = 0; c < 4; ++c) dot += double(s[4 * k + c]) * s[4 * (k - 1) + c];
    EXPECT_GT(dot, 0) << "frame " << k << " flips hemisphere";
  }
  EXPECT_NEAR(s[12 + 3], -1, 1e-7);
  EXPECT_TRUE(channel(m, 1, "translation").empty()) << "Spine has no position channels";
}

TEST(Gltf, FrameStepKeepsTheClipsSpeed) {
  const MotionFile f = parse_bvh(kBvh, "rig.bvh");
  GltfWriteOptions o;
  o.frames = {1, 4, 2};  // frames 1 and 3
  const tinygltf::Model m = read_back(write_gltf(f.skeleton, f.motion, o), true);
  const std::vector<float> times = floats(m, m.animations.at(0).samplers.at(0).input);
  ASSERT_EQ(times.size(), 2u);
  EXPECT_FLOAT_EQ(times[1], 0.08f);
  const std::vector<float> t = channel(m, 0, "translation");
  ASSERT_EQ(t.size(), 6u);
  EXPECT_FLOAT_EQ(t[0], 1.0f);  // frame 1
  EXPECT_FLOAT_EQ(t[3], 4.0f);  // frame 3
}

TEST(Gltf, TextFormEmbedsTheBufferAndNamesAreUtf8) {
  MotionFile f = parse_bvh(kBvh, "rig.bvh");
  std::vector<Joint> joints = f.skeleton.joints();
  joints[1].name = "Esp\xEDna";  // Windows-1252 'í'
  const Skeleton sk(joints);
  const std::string text = write_gltf(sk, f.motion, {.frames = {}, .binary = false});
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.front(), '{');
  EXPECT_NE(text.find("data:application/octet-stream;base64,"), std::string::npos);
  const tinygltf::Model m = read_back(text, false);
  ASSERT_EQ(m.nodes.size(), 3u);
  EXPECT_EQ(m.nodes[1].name, "Esp\xC3\xADna");
}

TEST(Gltf, NonFiniteValueIsAnErrorNamingFrameAndJoint) {
  MotionFile f = parse_bvh(kBvh, "rig.bvh");
  f.motion.frame(2)[6] = std::nan("");
  try {
    write_gltf(f.skeleton, f.motion);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 2, joint 'Spine'"), std::string::npos) << e.what();
  }
  Motion wrong = f.motion;
  wrong.values.pop_back();
  EXPECT_THROW(write_gltf(f.skeleton, wrong), Error);
}

TEST(Gltf, SkeletonWithoutFramesHasNoAnimation) {
  MotionFile f = parse_bvh(kBvh, "rig.bvh");
  f.motion.frame_count = 0;
  f.motion.values.clear();
  const tinygltf::Model m = read_back(write_gltf(f.skeleton, f.motion), true);
  EXPECT_EQ(m.nodes.size(), 3u);
  EXPECT_TRUE(m.animations.empty());
}

TEST(Gltf, OutputFormatFollowsTheExtension) {
  EXPECT_EQ(motion_format_for("a/b.glb"), MotionFormat::glb);
  EXPECT_EQ(motion_format_for("B.GLB"), MotionFormat::glb);
  EXPECT_EQ(motion_format_for("x.gltf"), MotionFormat::gltf);
  EXPECT_EQ(motion_format_for("x.bvh"), MotionFormat::bvh);
  EXPECT_EQ(motion_format_for("-"), MotionFormat::bvh);
  EXPECT_EQ(motion_format_for("glb"), MotionFormat::bvh);
  const MotionFile f = parse_bvh(kBvh, "rig.bvh");
  EXPECT_EQ(write_motion_for("o.glb", f.skeleton, f.motion).substr(0, 4), "glTF");
  EXPECT_EQ(write_motion_for("o.gltf", f.skeleton, f.motion).substr(0, 1), "{");
  EXPECT_EQ(write_motion_for("o.bvh", f.skeleton, f.motion).substr(0, 9), "HIERARCHY");
}

TEST(Gltf, EmptySkeletonIsAnEmptyScene) {
  const tinygltf::Model m = read_back(write_gltf(Skeleton(), Motion{}), true);
  EXPECT_TRUE(m.nodes.empty());
  EXPECT_TRUE(m.skins.empty());
  EXPECT_TRUE(m.animations.empty());
  EXPECT_TRUE(m.buffers.empty()) << "a glTF buffer holds at least one byte";
  ASSERT_EQ(m.scenes.size(), 1u);
  EXPECT_TRUE(m.scenes[0].nodes.empty());
}
