#pragma once
// BVH reading and writing.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vtmotion/error.hpp"
#include "vtmotion/motion.hpp"
#include "vtmotion/skeleton.hpp"

namespace vtmotion {

struct Warning {
  SourceLocation where;
  std::string message;
};

// How a BVH root's position channels combine with its OFFSET (docs/notes/root-offset.md).
// - replace: the channels are the root's position; its OFFSET counts only on axes without a channel
//   (Blender's and Assimp's reading, and the MotionBuilder/CMU files', whose root OFFSET is 0);
// - add: the position is OFFSET + channels (three.js's reading; iClone's CC_Base_Hip-rooted exports
//   need it: OFFSET (0, 105.2, 0), channels near 0);
// - automatic ("auto"): add when the first root's OFFSET O is non-zero on its position-channel axes
//   and, with the channels replacing O, the lowest point of the body (joints and End Sites, measured
//   along O's direction from the floor, the plane through the origin across O; the median over up to
//   15 frames spread over the clip, the rest pose when there are none) lies more than |O|/2 below the
//   floor, and adding O (which lifts every point by |O|) brings it nearer the floor; else replace.
//   iClone's CC_Base_Hip files: toes at -98 replaced, +7 added: add. Mixamo-style files whose
//   channels already hold the hip height, and every file with a root OFFSET of 0: replace.
// Only the roots are concerned; position channels of other joints always replace their OFFSET.
enum class RootOffset { replace, add, automatic };
std::string_view to_string(RootOffset r);                        // "replace", "add", "auto"
std::optional<RootOffset> parse_root_offset(std::string_view s);  // the same names

struct MotionFile {
  Skeleton skeleton;
  Motion motion;
  std::vector<Warning> warnings;
  std::string source;  // file name the data came from
  // The root reading used: replace or add, never automatic. With add, the roots' position channel
  // values in `motion` already hold OFFSET + channel (the skeleton keeps the OFFSET as written), so
  // every consumer that treats position channels as replacing OFFSET sees the added position.
  RootOffset root_offset = RootOffset::replace;
  std::string root_offset_reason;  // why that reading (e.g. what `auto` measured); "" for ASF/AMC
};

struct BvhReadOptions {
  // Joints nested deeper than this (the root is level 1) are a ParseError at the joint's name: it
  // bounds the reader's recursion and every recursive consumer. 256 is far above real rigs (CMU: 11
  // levels, iClone CC_Base: 14).
  int max_depth = 256;
  int max_joints = 100000;
  RootOffset root_offset = RootOffset::automatic;
};

// Parses BVH text; `file_name` is used for error locations. Throws ParseError.
MotionFile parse_bvh(std::string_view text, const std::string& file_name, const BvhReadOptions& options = {});
// Reads a file from disk (throws ParseError with line 0 if it cannot be read).
MotionFile read_bvh(const std::filesystem::path& path, const BvhReadOptions& options = {});
// Reads a whole file into memory; throws ParseError if it cannot.
std::string read_text_file(const std::filesystem::path& path);

struct BvhWriteOptions {
  std::optional<EulerOrder> order;  // rewrite every joint's rotation in this order
  bool sanitize_names = false;      // replace ':' and '.' (three.js cannot bind them) with '_'
  FrameRange frames{};              // frames to write
  // Every joint with position channels keeps them, varying or not, so that a file written for a rig has the
  // rig's own channel list (Bandai Namco: every joint has six). Where they do not vary the OFFSET is kept
  // too (the rig's own layout: readers that replace OFFSET by the channels, Blender, Assimp and ours, read
  // it right; three.js adds them and doubles such bones, as on the rig's own files).
  bool keep_position_channels = false;
};

// Writes a BVH that Blender, Assimp and three.js all load: root with 6 channels (position first,
// OFFSET 0), other joints 3 rotation channels (6 with OFFSET 0 where position channels vary),
// an End Site at every chain end, shortest round-trip numbers.
std::string write_bvh(const Skeleton& skeleton, const Motion& motion, const BvhWriteOptions& options = {});
// Writes atomically (temporary file in the same folder, then rename), keeping an existing file's mode;
// a symbolic link is written through to its target (the link stays); a device or pipe is written into.
// Throws Error with the reason ("it is a folder", "Permission denied", "the folder 'd' does not exist").
void write_text_file_atomic(const std::filesystem::path& path, std::string_view content);

// Shortest round-trip text of a double (std::to_chars), "0" for -0.
void append_number(std::string& out, double v);

}  // namespace vtmotion
