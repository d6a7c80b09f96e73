#include <gtest/gtest.h>
#include "vtmotion/bvh.hpp"
TEST(Smoke, ParsesMinimal) {
  auto m = vtmotion::parse_bvh("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n1 2 3\n", "t");
  EXPECT_EQ(m.motion.frame_count, 1);
}
