#pragma once
// A motion: frames x channels values (BVH units: positions in file units, rotations in degrees).
#include <cstddef>
#include <span>
#include <vector>

namespace vtmotion {

struct Motion {
  int frame_count = 0;
  int channel_count = 0;
  double frame_time = 1.0 / 120.0;  // seconds, > 0
  std::vector<double> values;       // row-major, frame_count * channel_count

  std::span<const double> frame(int f) const {
    return {values.data() + static_cast<std::size_t>(f) * channel_count, static_cast<std::size_t>(channel_count)};
  }
  std::span<double> frame(int f) {
    return {values.data() + static_cast<std::size_t>(f) * channel_count, static_cast<std::size_t>(channel_count)};
  }
  double duration() const { return frame_count * frame_time; }
};

// Half-open frame range with a step, as the CLI writes "A:B[:STEP]".
struct FrameRange {
  int begin = 0;
  int end = -1;  // -1 = to the last frame
  int step = 1;
};
// Parses "A:B", "A:", ":B", "A:B:S"; throws vtmotion::Error on bad text.
FrameRange parse_frame_range(const char* text, bool allow_step);
// Clamps to [0, frame_count); throws Error if empty or out of range.
FrameRange resolve(const FrameRange& r, int frame_count);

}  // namespace vtmotion
