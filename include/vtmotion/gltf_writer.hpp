#pragma once
// glTF 2.0 output (through tinygltf, Debian's libtinygltf-dev): the skeleton as a node tree with a
// skin, and the motion as one animation that engines and DCC tools (Blender, three.js, Godot, Unity,
// Unreal) load.
//
// What is written (docs/notes/gltf.md):
// - one node per joint, in the skeleton's order (node i is joint i), named as the joint; its
//   translation is the joint's OFFSET and its rotation the identity (the rest pose, all channels 0);
//   End Sites become leaf nodes "<joint>_EndSite" ("_EndSite2", ... for further ones) after the joints;
// - a skin listing every node, with inverse bind matrices of the rest pose and no mesh;
// - one animation: per joint with rotation channels, its local rotation as a unit quaternion per frame
//   (the hemisphere kept continuous, so LINEAR interpolation takes the short way); per joint with
//   position channels, its local translation per frame (the channel values, OFFSET on axes without a
//   channel); key times k * frame_time * step from 0;
// - the file's own axes and units (no Y-up or metre conversion), so a client's world positions are
//   ours in the same units. glTF keeps keys in float32.
#include <string>
#include <string_view>

#include "vtmotion/bvh.hpp"
#include "vtmotion/motion.hpp"
#include "vtmotion/skeleton.hpp"

namespace vtmotion {

struct GltfWriteOptions {
  FrameRange frames{};     // frames to write; with a step the key times keep the clip's speed
  bool binary = true;      // GLB; false: glTF JSON text with the buffer as a base64 data URI
  bool end_sites = true;   // End Sites as leaf nodes
  std::string animation_name = "motion";
};

// The bytes of a glTF 2.0 asset (GLB or JSON text). Throws Error on an empty frame range or a
// non-finite channel value (naming the frame and joint).
std::string write_gltf(const Skeleton& skeleton, const Motion& motion, const GltfWriteOptions& options = {});

// The motion file format an output name asks for: ".glb" or ".gltf" (any case) is glTF, everything
// else (and "-", standard output) BVH.
enum class MotionFormat { bvh, glb, gltf };
MotionFormat motion_format_for(std::string_view path);

// write_bvh or write_gltf, as the name asks (BvhWriteOptions' order and sanitize_names concern BVH
// only: glTF keeps quaternions and any UTF-8 name; its frames apply to both).
std::string write_motion_for(std::string_view path, const Skeleton& skeleton, const Motion& motion,
                             const BvhWriteOptions& options = {});

}  // namespace vtmotion
