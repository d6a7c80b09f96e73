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

namespace {

const char* const kTail = "\t{\n\t\tOFFSET 0 1 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 1 0\n"
                          "\t\t}\n\t}\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n1 2 3 4 5 6 7 8 9\n";

std::string with_child_line(const std::string& child_line) {
  return "HIERARCHY\nROOT r\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n" +
         child_line + "\n" + kTail;
}

// fuzz_bvh (a mutated Mixamo file): "JOINT mixamorig:HeadTo\t\tEnd Site{\t{" was read as the joint
// "mixamorig:HeadTo\t\tEnd Site{" (only the last '{' opens the block); write_bvh wrote that name
// back followed by "\n{", and reading the written file failed with "unbalanced braces". A brace
// in a joint name is now a located ParseError.
TEST(FuzzRegressions, BraceInsideJointNameIsRejectedAtTheBrace) {
  const std::string text = with_child_line("\tJOINT mixamorig:HeadTo\t\tEnd Site{\t{");
  try {
    vtmotion::parse_bvh(text, "brace.bvh");
    FAIL() << "a joint name with a brace was accepted";
  } catch (const vtmotion::ParseError& e) {
    EXPECT_EQ(e.where().line, 6);
    EXPECT_EQ(e.where().column, 34);  // after tab + "JOINT " + 16-character name + 2 tabs + "End Site" = 33
    EXPECT_NE(e.message().find("contains a brace"), std::string::npos) << e.message();
  }
  for (const char* line : {"\tJOINT a{ {", "\tJOINT }", "\tJOINT x { y", "\tJOINT {a"}) {
    EXPECT_THROW(vtmotion::parse_bvh(with_child_line(line), "brace.bvh"), vtmotion::ParseError) << line;
  }
}

// The names the reader does accept (spaces, tabs, ':' and '.') survive write_bvh + parse_bvh.
TEST(FuzzRegressions, NamesWithBlanksRoundTrip) {
  for (const char* name : {"Left Hand", "mixamorig:HeadTo\t\tEnd Site", "a.b:c"}) {
    const auto in = parse_bvh(with_child_line(std::string("\tJOINT ") + name), "names.bvh");
    ASSERT_EQ(in.skeleton.joint(1).name, name);
    const auto again = parse_bvh(write_bvh(in.skeleton, in.motion), "names-rewritten.bvh");
    EXPECT_EQ(again.skeleton.joint(1).name, name);
  }
}

}  // namespace
