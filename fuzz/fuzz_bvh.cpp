// libFuzzer target for the BVH reader and writer.
// Any input: parse_bvh either succeeds or throws ParseError. On success the motion is written
// with write_bvh and read back, which must succeed with the same joints, frames and world positions
// (first 16 frames, forward_kinematics_fast); writing the re-read file again must give the same
// channel layout (the writer's output is a fixed point).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "vtmotion/bvh.hpp"
#include "vtmotion/kinematics.hpp"

namespace {

[[noreturn]] void fail(const char* what, const std::string& detail = {}) {
  std::fprintf(stderr, "fuzz_bvh invariant broken: %s %s\n", what, detail.c_str());
  std::abort();
}

void check_motion(const vtmotion::MotionFile& m, const char* stage) {
  if (m.motion.channel_count != m.skeleton.channel_count()) fail(stage, "motion channel_count != skeleton channel_count");
  if (m.motion.values.size() != static_cast<size_t>(m.motion.frame_count) * static_cast<size_t>(m.motion.channel_count))
    fail(stage, "values size != frames * channels");
  if (!(m.motion.frame_time > 0) || !std::isfinite(m.motion.frame_time)) fail(stage, "frame time not positive and finite");
  for (double v : m.motion.values)
    if (!std::isfinite(v)) fail(stage, "non-finite value");
}

// The writer may change channels and rotation orders but must keep every joint's world position.
void check_same_pose(const vtmotion::MotionFile& a, const vtmotion::MotionFile& b) {
  vtmotion::KinematicsWorkspace<double> wa, wb;
  const int frames = std::min(a.motion.frame_count, 16);
  for (int f = 0; f < frames; ++f) {
    const double* row = a.motion.frame(f).data();
    // Every world position is bounded by the sum of the translations along the way.
    double scale = 1;
    for (int i = 0; i < a.skeleton.joint_count(); ++i) {
      const auto t = vtmotion::local_translation(a.skeleton.joint(i), a.skeleton.layout(i), row);
      scale += t.cwiseAbs().sum();
    }
    if (!std::isfinite(scale) || scale > 1e150) return;  // products could overflow: nothing to compare
    vtmotion::forward_kinematics_fast(a.skeleton, row, wa);
    vtmotion::forward_kinematics_fast(b.skeleton, b.motion.frame(f).data(), wb);
    for (int i = 0; i < a.skeleton.joint_count(); ++i) {
      const double d = (wa.world_position[i] - wb.world_position[i]).cwiseAbs().maxCoeff();
      if (!(d <= 1e-7 * scale))
        fail("world position changed on round trip:",
             "frame " + std::to_string(f) + " joint " + a.skeleton.joint(i).name + " by " + std::to_string(d) +
                 " (scale " + std::to_string(scale) + ")");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  vtmotion::MotionFile parsed;
  try {
    parsed = vtmotion::parse_bvh(text, "fuzz.bvh");
  } catch (const vtmotion::ParseError&) {
    return 0;  // rejected with a located message: fine
  }
  check_motion(parsed, "parse");

  std::string written;
  try {
    written = vtmotion::write_bvh(parsed.skeleton, parsed.motion);
  } catch (const std::exception& e) {
    fail("write_bvh threw on a file parse_bvh accepted:", e.what());
  }
  vtmotion::MotionFile again;
  try {
    again = vtmotion::parse_bvh(written, "rewritten.bvh");
  } catch (const std::exception& e) {
    fail("re-parsing write_bvh output failed:", e.what());
  }
  check_motion(again, "re-parse");
  if (again.skeleton.joint_count() != parsed.skeleton.joint_count()) fail("joint count changed on round trip");
  if (again.motion.frame_count != parsed.motion.frame_count) fail("frame count changed on round trip");
  for (int i = 0; i < parsed.skeleton.joint_count(); ++i) {
    if (again.skeleton.parent(i) != parsed.skeleton.parent(i)) fail("parent changed on round trip");
    if (again.skeleton.joint(i).name != parsed.skeleton.joint(i).name) fail("joint name changed on round trip", parsed.skeleton.joint(i).name);
  }
  check_same_pose(parsed, again);

  // The writer's output is in its normal form: writing it again keeps the channel count.
  std::string twice;
  try {
    twice = vtmotion::write_bvh(again.skeleton, again.motion);
  } catch (const std::exception& e) {
    fail("second write_bvh threw:", e.what());
  }
  vtmotion::MotionFile third;
  try {
    third = vtmotion::parse_bvh(twice, "rewritten2.bvh");
  } catch (const std::exception& e) {
    fail("re-parsing the second write failed:", e.what());
  }
  if (third.motion.channel_count != again.motion.channel_count) fail("channel count changed on second round trip");
  return 0;
}
