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

struct MotionFile {
  Skeleton skeleton;
  Motion motion;
  std::vector<Warning> warnings;
  std::string source;  // file name the data came from
};

struct BvhReadOptions {
  int max_depth = 256;
  int max_joints = 100000;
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
};

// Writes a BVH that Blender, Assimp and three.js all load: root with 6 channels (position first,
// OFFSET 0), other joints 3 rotation channels (6 with OFFSET 0 where position channels vary),
// an End Site at every chain end, shortest round-trip numbers.
std::string write_bvh(const Skeleton& skeleton, const Motion& motion, const BvhWriteOptions& options = {});
// Writes atomically (temporary file in the same folder, then rename). Throws Error.
void write_text_file_atomic(const std::filesystem::path& path, std::string_view content);

// Shortest round-trip text of a double (std::to_chars), "0" for -0.
void append_number(std::string& out, double v);

}  // namespace vtmotion
