// Inputs found by the libFuzzer targets (fuzz/, tools/fuzz.sh), minimised, with the expected
// behaviour: a located ParseError or a correct result, never a crash.
#include <gtest/gtest.h>

#include <string>

#include "vtmotion/bvh.hpp"

namespace {

using vtmotion::parse_bvh;
using vtmotion::write_bvh;

// fuzz_bvh, seed "head0" (a real file cut to 0 frames): a non-root joint with position
// channels and no frames made write_bvh read the first row of an empty motion (null pointer).
TEST(FuzzRegressions, WriteZeroFramesWithPositionChannelsOnChild) {
  const std::string text =
      "HIERARCHY\nROOT a\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "\tJOINT b\n\t{\n\t\tOFFSET 4.5 91.25 -427\n\t\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 1 0\n\t\t}\n\t}\n}\nMOTION\nFrames: 0\nFrame Time: 0.0333333\n";
  const auto in = parse_bvh(text, "zero.bvh");
  ASSERT_EQ(in.motion.frame_count, 0);
  const std::string out = write_bvh(in.skeleton, in.motion);
  const auto again = parse_bvh(out, "zero-rewritten.bvh");
  EXPECT_EQ(again.motion.frame_count, 0);
  ASSERT_EQ(again.skeleton.joint_count(), 2);
  // With no frames the position channels cannot vary: b keeps its OFFSET and 3 rotation channels.
  EXPECT_EQ(again.skeleton.joint(1).offset, Eigen::Vector3d(4.5, 91.25, -427));
  EXPECT_EQ(again.skeleton.joint(1).channels.size(), 3u);
  EXPECT_EQ(again.skeleton.channel_count(), 9);
}

}  // namespace
