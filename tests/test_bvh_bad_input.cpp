// Bad BVH input: every error is a ParseError at the exact line and column, with a plain message;
// nothing crashes, hangs or allocates what the file cannot hold.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "test_data.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/kinematics.hpp"

namespace vtmotion {
namespace {

namespace fs = std::filesystem;

// Line numbers of the base file, for reference:
//  1 HIERARCHY
//  2 ROOT Hips
//  3 {
//  4 <tab>OFFSET 0 0 0
//  5 <tab>CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
//  6 <tab>JOINT Chest
//  7 <tab>{
//  8 <tab><tab>OFFSET 0 5 0
//  9 <tab><tab>CHANNELS 3 Zrotation Xrotation Yrotation
// 10 <tab><tab>End Site
// 11 <tab><tab>{
// 12 <tab><tab><tab>OFFSET 0 3 0
// 13 <tab><tab>}
// 14 <tab>}
// 15 }
// 16 MOTION
// 17 Frames: 2
// 18 Frame Time: 0.033333
// 19 0 1 2 3 4 5 6 7 8
// 20 9 8 7 6 5 4 3 2 1
const std::string kBase =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "\tOFFSET 0 0 0\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "\tJOINT Chest\n"
    "\t{\n"
    "\t\tOFFSET 0 5 0\n"
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 3 0\n"
    "\t\t}\n"
    "\t}\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.033333\n"
    "0 1 2 3 4 5 6 7 8\n"
    "9 8 7 6 5 4 3 2 1\n";

std::string replaced(const std::string& from, const std::string& to, std::string s = kBase) {
  const size_t p = s.find(from);
  if (p == std::string::npos) throw std::logic_error("test text not found: " + from);
  s.replace(p, from.size(), to);
  return s;
}

// Parses and expects a ParseError at line:column whose message contains `fragment`.
void expect_error(const std::string& text, int line, int column, const std::string& fragment,
                  const BvhReadOptions& options = {}) {
  try {
    parse_bvh(text, "bad.bvh", options);
    ADD_FAILURE() << "no error; expected " << line << ":" << column << " " << fragment;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().file, "bad.bvh");
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_EQ(e.where().column, column) << e.what();
    EXPECT_NE(e.message().find(fragment), std::string::npos) << "message: " << e.message() << "\nwanted: " << fragment;
    const std::string where = "bad.bvh:" + std::to_string(line) + ":" + std::to_string(column) + ": ";
    EXPECT_EQ(std::string(e.what()).rfind(where, 0), 0u) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a ParseError: " << e.what();
  }
}

TEST(BvhBadInput, BaseFileIsValid) {
  const MotionFile m = parse_bvh(kBase, "base.bvh");
  EXPECT_EQ(m.skeleton.joint_count(), 2);
  EXPECT_EQ(m.motion.frame_count, 2);
  EXPECT_EQ(m.motion.frame(1)[0], 9);
}

TEST(BvhBadInput, EmptyAndMissingBlocks) {
  expect_error("", 1, 1, "empty file");
  expect_error("  \n\t\n", 3, 1, "empty file");
  expect_error("\xEF\xBB\xBF", 1, 1, "empty file");
  expect_error(replaced("HIERARCHY\n", ""), 1, 1, "expected HIERARCHY, found 'ROOT'");
  expect_error(replaced("HIERARCHY", "HIERARCHIE"), 1, 1, "expected HIERARCHY");
  expect_error("HIERARCHY\n", 2, 1, "missing MOTION");
  // The whole MOTION block gone: the file ends after the hierarchy.
  expect_error(kBase.substr(0, kBase.find("MOTION")), 16, 1, "missing MOTION");
  // Only the MOTION line gone.
  expect_error(replaced("MOTION\n", ""), 16, 1, "missing MOTION before 'Frames:'");
  expect_error("HIERARCHY\nMOTION\nFrames: 0\nFrame Time: 1\n", 2, 1, "MOTION before any ROOT");
  expect_error(replaced("Frames: 2\n", ""), 17, 1, "expected 'Frames:', found 'Frame'");
  expect_error(kBase.substr(0, kBase.find("Frames:")), 17, 1, "missing 'Frames:'");
  expect_error(replaced("Frames: 2", "Frames 2"), 17, 8, "expected ':' after Frames");
  expect_error(replaced("Frames: 2", "Frames: two"), 17, 9, "Frames: needs a non-negative whole number, found 'two'");
  expect_error(replaced("Frames: 2", "Frames: -2"), 17, 9, "non-negative");
  expect_error(replaced("Frames: 2", "Frames: 2.5"), 17, 9, "whole number");
  expect_error(replaced("Frames: 2", "Frames: 99999999999999999999999"), 17, 9, "whole number");
  expect_error(replaced("Frames: 2", "Frames:"), 17, 8, "Frames: needs");
  expect_error(replaced("Frame Time: 0.033333\n", ""), 18, 1, "expected 'Frame Time:', found '0'");
  expect_error(kBase.substr(0, kBase.find("Frame Time")), 17, 9, "Frames: 2 rows of 9 values cannot fit in the 1 bytes left");
  const std::string no_frames = replaced("Frames: 2", "Frames: 0");
  expect_error(no_frames.substr(0, no_frames.find("Frame Time")), 18, 1, "missing 'Frame Time:'");
  expect_error(replaced("Frame Time: 0.033333", "Frame Time: fast"), 18, 13, "Frame Time: expected a number, found 'fast'");
  expect_error(replaced("Frame Time: 0.033333", "Frame Time:"), 18, 12, "Frame Time: needs a number");
  expect_error(replaced("Frame Time: 0.033333", "Frame Time: 0.033333 s"), 18, 22, "unexpected text after Frame Time");
}

TEST(BvhBadInput, FrameTimeZeroOrNegative) {
  expect_error(replaced("Frame Time: 0.033333", "Frame Time: 0"), 18, 13, "Frame Time must be positive, found 0");
  expect_error(replaced("Frame Time: 0.033333", "Frame Time: -0.0"), 18, 13, "must be positive");
  expect_error(replaced("Frame Time: 0.033333", "Frame Time: -0.033"), 18, 13, "must be positive, found -0.033");
  expect_error(replaced("Frame Time: 0.033333", "Frame Time: 1e-400"), 18, 13, "out of range");
}

TEST(BvhBadInput, UnbalancedBraces) {
  // Missing '}' (Chest's): MOTION is met inside Hips.
  expect_error(replaced("\t}\n}\n", "}\n"), 15, 1, "unbalanced braces: MOTION inside joint 'Hips' (missing '}')");
  // Missing the last '}' and everything after: end of file inside a joint.
  expect_error(kBase.substr(0, kBase.find("}\nMOTION")), 15, 1, "unexpected end of file inside joint 'Hips': missing '}'");
  // One '}' too many.
  expect_error(replaced("}\nMOTION", "}\n}\nMOTION"), 16, 1, "unbalanced braces: '}' without a matching '{'");
  // One '{' too many.
  expect_error(replaced("\t{\n\t\tOFFSET 0 5 0", "\t{\n\t{\n\t\tOFFSET 0 5 0"), 8, 2, "unbalanced braces: '{' without a joint");
  // No '{' after a joint name.
  expect_error(replaced("\t{\n\t\tOFFSET 0 5 0", "\t\tOFFSET 0 5 0"), 7, 3, "expected '{', found 'OFFSET'");
  // An End Site without its '}'.
  // (Chest's '}' closes the End Site, Hips' closes Chest, and MOTION is met inside Hips.)
  expect_error(replaced("\t\t\tOFFSET 0 3 0\n\t\t}\n", "\t\t\tOFFSET 0 3 0\n"), 15, 1, "MOTION inside joint 'Hips'");
  // ROOT inside a joint.
  expect_error(replaced("\tJOINT Chest", "\tROOT Chest"), 6, 2, "unbalanced braces: ROOT inside joint 'Hips'");
}

TEST(BvhBadInput, UnknownKeywordsAndChannels) {
  expect_error(replaced("\t\tOFFSET 0 5 0\n", "\t\tOFFSET 0 5 0\n\t\tROTATION 1 2 3\n"), 9, 3, "unknown keyword 'ROTATION' in joint 'Chest'");
  expect_error(replaced("ROOT Hips", "BONE Hips"), 2, 1, "unknown keyword 'BONE' (expected ROOT or MOTION)");
  expect_error(replaced("\t\tEnd Site", "\t\tEnd Sight"), 10, 6, "expected 'End Site'");
  expect_error(replaced("\t\t\tOFFSET 0 3 0", "\t\t\tCHANNELS 0"), 12, 4, "unexpected 'CHANNELS' in End Site");
  expect_error(replaced("CHANNELS 3 Zrotation", "CHANNELS 3 Zrotatoin"), 9, 14, "unknown channel name 'Zrotatoin'");
  expect_error(replaced("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 3 Zrotation Xrotation Zrotation"), 9, 34,
               "channel 'Zrotation' listed twice");
  expect_error(replaced("CHANNELS 3 Zrotation", "CHANNELS three Zrotation"), 9, 12, "CHANNELS needs a count, found 'three'");
  expect_error(replaced("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 7 Zrotation Xrotation Yrotation"), 9, 12,
               "at most 6 channels");
  expect_error(replaced("CHANNELS 3 Zrotation", "CHANNELS -3 Zrotation"), 9, 12, "CHANNELS needs a count");
  // No OFFSET, or two.
  expect_error(replaced("\t\tOFFSET 0 5 0\n", ""), 13, 2, "joint 'Chest' has no OFFSET");
  expect_error(replaced("\t\tOFFSET 0 5 0\n", "\t\tOFFSET 0 5 0\n\t\tOFFSET 0 5 0\n"), 9, 3, "second OFFSET in joint 'Chest'");
  expect_error(replaced("\t\tCHANNELS 3", "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n\t\tCHANNELS 3"), 10, 3, "second CHANNELS");
  // A joint without a name.
  expect_error(replaced("JOINT Chest", "JOINT"), 6, 7, "joint without a name");
  expect_error(replaced("JOINT Chest", "JOINT {"), 6, 8, "joint without a name");
}

TEST(BvhBadInput, ChannelCountDoesNotMatchNames) {
  // Fewer names than the count: the error is where the next name should be (end of the line).
  expect_error(replaced("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 3 Zrotation Xrotation"), 9, 33,
               "CHANNELS 3 lists only 2 channel names");
  expect_error(replaced("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 3"), 9, 13, "CHANNELS 3 lists only 0");
  // More names than the count: the error is at the first extra name.
  expect_error(replaced("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 2 Zrotation Xrotation Yrotation"), 9, 34,
               "CHANNELS 2 is followed by more names than its count ('Yrotation')");
  expect_error(replaced("CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 0 Zrotation Xrotation Yrotation"), 9, 14,
               "more names than its count");
}

TEST(BvhBadInput, BadOffsets) {
  expect_error(replaced("\t\tOFFSET 0 5 0", "\t\tOFFSET 0 5"), 8, 13, "OFFSET needs 3 numbers");
  expect_error(replaced("\t\tOFFSET 0 5 0", "\t\tOFFSET 0 5 0 1"), 8, 16, "OFFSET has more than 3 numbers");
  expect_error(replaced("\t\tOFFSET 0 5 0", "\t\tOFFSET 0 five 0"), 8, 12, "OFFSET: expected a number, found 'five'");
  expect_error(replaced("\t\tOFFSET 0 5 0", "\t\tOFFSET 0 nan 0"), 8, 12, "OFFSET: non-finite number 'nan'");
  expect_error(replaced("\t\tOFFSET 0 5 0", "\t\tOFFSET 0 -inf 0"), 8, 12, "non-finite number '-inf'");
  expect_error(replaced("\t\tOFFSET 0 5 0", "\t\tOFFSET 0 1e999 0"), 8, 12, "number '1e999' is out of range");
  expect_error(replaced("\t\t\tOFFSET 0 3 0", "\t\t\tOFFSET 0 3 NaN"), 12, 15, "non-finite number 'NaN'");
}

TEST(BvhBadInput, DuplicateJointNames) {
  expect_error(replaced("JOINT Chest", "JOINT Hips"), 6, 8, "duplicate joint name 'Hips'");
  const std::string two = replaced("\t}\n}\n", "\t}\n\tJOINT Chest\n\t{\n\t\tOFFSET 1 1 1\n\t}\n}\n");
  expect_error(two, 15, 8, "duplicate joint name 'Chest'");
}

TEST(BvhBadInput, RowsWithWrongValueCounts) {
  // Too few: the error is at the end of the row, where the next value should be.
  expect_error(replaced("0 1 2 3 4 5 6 7 8\n", "0 1 2 3 4 5 6 7\n"), 19, 16, "frame 0 has 8 values, the hierarchy's channels need 9");
  expect_error(replaced("0 1 2 3 4 5 6 7 8\n", "0 1 2 3 4 5 6 7\r\n"), 19, 16, "frame 0 has 8 values");
  expect_error(replaced("0 1 2 3 4 5 6 7 8\n", "0 1 2 3 4 5 6 7 \t \n"), 19, 16, "frame 0 has 8 values");
  // Too many: the error is at the first value too many.
  expect_error(replaced("9 8 7 6 5 4 3 2 1\n", "9 8 7 6 5 4 3 2 1 0\n"), 20, 19, "frame 1 has more than the 9 values");
  expect_error(replaced("9 8 7 6 5 4 3 2 1\n", "9 8 7 6 5 4 3 2 1\t\t-0.5e3\n"), 20, 20, "frame 1 has more than the 9 values");
  // Not a number, and numbers glued to text.
  expect_error(replaced("0 1 2 3 4 5 6 7 8", "0 1 2 x 4 5 6 7 8"), 19, 7, "frame 0: expected a number, found 'x'");
  expect_error(replaced("0 1 2 3 4 5 6 7 8", "0 1 2 3,5 4 5 6 7"), 19, 7, "expected a number, found '3,5'");
  expect_error(replaced("0 1 2 3 4 5 6 7 8", "0 1 2 3 4 5 6 7 8e"), 19, 17, "expected a number, found '8e'");
}

TEST(BvhBadInput, NonFiniteNumbersInRows) {
  expect_error(replaced("9 8 7 6 5", "9 8 7 nan 5"), 20, 7, "frame 1: non-finite number 'nan'");
  expect_error(replaced("9 8 7 6 5", "9 8 7 -nan 5"), 20, 7, "non-finite number '-nan'");
  expect_error(replaced("9 8 7 6 5", "9 8 7 inf 5"), 20, 7, "non-finite number 'inf'");
  expect_error(replaced("9 8 7 6 5", "9 8 7 -Infinity 5"), 20, 7, "non-finite number '-Infinity'");
  expect_error(replaced("9 8 7 6 5", "9 8 7 1e999 5"), 20, 7, "number '1e999' is out of range");
  expect_error(replaced("9 8 7 6 5", "9 8 7 -1e999 5"), 20, 7, "out of range");
  expect_error(replaced("9 8 7 6 5", "9 8 7 +inf 5"), 20, 7, "non-finite number '+inf'");
}

TEST(BvhBadInput, TruncatedFiles) {
  // Fewer rows than Frames.
  expect_error(replaced("Frames: 2", "Frames: 3"), 21, 1, "file ends after 2 frames but Frames: says 3 (truncated file?)");
  // Cut after the first row.
  expect_error(kBase.substr(0, kBase.find("9 8 7")), 20, 1, "file ends after 1 frames but Frames: says 2");
  // Cut in the middle of a row: the error is just after the last value.
  expect_error(kBase.substr(0, kBase.find("9 8 7") + 6), 20, 6, "frame 1 has 3 values");
  // Cut in the middle of a number that is no longer one.
  expect_error(replaced("9 8 7 6 5 4 3 2 1\n", "9 8 7 6 5 4 3 2 1e"), 20, 17, "expected a number, found '1e'");
  // Cut in the hierarchy.
  expect_error(kBase.substr(0, kBase.find("\t\tCHANNELS 3")), 9, 1, "unexpected end of file inside joint 'Chest'");
  expect_error(kBase.substr(0, kBase.find(" 5 0") + 2), 8, 13, "OFFSET needs 3 numbers");
  expect_error(kBase.substr(0, kBase.find("\t\t}\n\t}")), 13, 1, "unexpected end of file inside End Site");
}

TEST(BvhBadInput, MoreRowsThanFramesIsAWarning) {
  const MotionFile m = parse_bvh(replaced("Frames: 2", "Frames: 1"), "extra.bvh");
  EXPECT_EQ(m.motion.frame_count, 1);
  EXPECT_EQ(m.motion.frame(0)[8], 8);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_EQ(m.warnings[0].where.line, 20);
  EXPECT_EQ(m.warnings[0].where.column, 1);
  EXPECT_NE(m.warnings[0].message.find("1 row after the 1 frames that Frames: declares ignored"), std::string::npos)
      << m.warnings[0].message;
  const MotionFile z = parse_bvh(replaced("Frames: 2", "Frames: 0"), "extra.bvh");
  EXPECT_EQ(z.motion.frame_count, 0);
  ASSERT_EQ(z.warnings.size(), 1u);
  EXPECT_EQ(z.warnings[0].where.line, 19);
  EXPECT_NE(z.warnings[0].message.find("2 rows after"), std::string::npos) << z.warnings[0].message;
  // Trailing blank lines are not rows.
  EXPECT_TRUE(parse_bvh(kBase + "\n \n\t\n", "blank.bvh").warnings.empty());
}

TEST(BvhBadInput, NulBytes) {
  std::string t = kBase;
  t[t.find("OFFSET 0 5 0") + 4] = '\0';
  expect_error(t, 8, 7, "NUL byte");
  std::string first = kBase;
  first[0] = '\0';
  expect_error(first, 1, 1, "NUL byte");
  expect_error(std::string("\xEF\xBB\xBF") + first, 1, 1, "NUL byte");
  std::string row = kBase;
  row[row.size() - 2] = '\0';
  expect_error(row, 20, 17, "NUL byte");
}

TEST(BvhBadInput, AbsurdSizes) {
  // Frames: 2000000000 in a small file fails at once (no 2e9 x 9 allocation).
  expect_error(replaced("Frames: 2", "Frames: 2000000000"), 17, 9, "cannot fit");
  expect_error(replaced("Frames: 2", "Frames: 9000000000000000000"), 17, 9, "cannot fit");
  expect_error(replaced("Frames: 2", "Frames: 1000"), 17, 9, "truncated file?");
  // Lots of frames and no channels: no rows can satisfy it, an error and no hang.
  expect_error("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n}\nMOTION\nFrames: 400000000\nFrame Time: 1\n", 9, 1,
               "file ends after 0 frames but Frames: says 400000000");
  expect_error("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n}\nMOTION\nFrames: 2000000000\nFrame Time: 1\n", 7, 9, "cannot fit");
}

// "ROOT j0 { OFFSET 0 0 0 JOINT j1 { OFFSET ..." nested `levels` deep (not closed).
std::string nested(int levels) {
  std::string s = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\n";
  s.reserve(static_cast<size_t>(levels) * 32);
  for (int i = 1; i < levels; ++i) s += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 0 1\n";
  return s;
}

TEST(BvhBadInput, DeepNestingDoesNotOverflowTheStack) {
  // Joint k (0-based) is on line 2 + 3k; the 257th level (j256) is refused, at its name.
  expect_error(nested(100000), 2 + 3 * 256, 7, "joints nested deeper than 256 levels");
  expect_error(nested(1000000), 2 + 3 * 256, 7, "nested deeper than 256");
  // 256 levels, closed, are fine.
  std::string ok = nested(256) + "End Site\n{\nOFFSET 0 0 1\n}\n";
  for (int i = 0; i < 256; ++i) ok += "}\n";
  ok += "MOTION\nFrames: 0\nFrame Time: 0.01\n";
  const MotionFile m = parse_bvh(ok, "deep.bvh");
  EXPECT_EQ(m.skeleton.joint_count(), 256);
  EXPECT_EQ(m.skeleton.parent(255), 254);
  EXPECT_DOUBLE_EQ(m.skeleton.rest_height(), 256.0);
  // A smaller limit by option.
  BvhReadOptions o;
  o.max_depth = 3;
  expect_error(ok, 2 + 3 * 3, 7, "deeper than 3", o);
}

TEST(BvhBadInput, TooManyJoints) {
  // 200000 sibling joints: refused at the 100001st (JOINT number k is on line 5 + 4 (k - 1)),
  // quickly (no quadratic name check).
  std::string s = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\n";
  for (int k = 1; k <= 200000; ++k) s += "JOINT j" + std::to_string(k) + "\n{\nOFFSET 0 0 1\n}\n";
  s += "}\nMOTION\nFrames: 0\nFrame Time: 1\n";
  expect_error(s, 5 + 4 * 99999, 7, "more than 100000 joints");
  BvhReadOptions o;
  o.max_joints = 300000;
  const MotionFile m = parse_bvh(s, "many.bvh", o);
  EXPECT_EQ(m.skeleton.joint_count(), 200001);
  o.max_joints = 10;
  expect_error(s, 5 + 4 * 9, 7, "more than 10 joints", o);
}

fs::path shared_file(const char* rel) { return fs::path(VTMOTION_SHARED_DIR) / "data" / rel; }

// Line and column (1-based) of byte offset p in text, counting columns in bytes.
std::pair<int, int> line_col(const std::string& text, size_t p) {
  int line = 1;
  size_t start = 0;
  for (size_t i = 0; i < p; ++i)
    if (text[i] == '\n') {
      ++line;
      start = i + 1;
    }
  return {line, static_cast<int>(p - start) + 1};
}

TEST(BvhBadInput, RealFileCut) {
  const fs::path f = testing_data::data_file("cmu-mb/02_01.bvh");  // or examples/02_01.bvh, identical
  if (!fs::exists(f)) GTEST_SKIP() << "shared data absent: " << f;
  const std::string text = read_text_file(f);
  const MotionFile full = parse_bvh(text, "bad.bvh");
  const int channels = full.skeleton.channel_count();
  // In the middle of row 171 (0-based), right after a value's separating space; the error is just
  // after that value.
  const size_t motion = text.find("Frame Time");
  size_t row = motion;
  for (int r = 0; r <= 171; ++r) row = text.find('\n', row) + 1;
  size_t cut = row;
  for (int v = 0; v < 40; ++v) cut = text.find(' ', cut) + 1;
  const auto [line, col] = line_col(text, cut - 1);
  expect_error(text.substr(0, cut), line, col, "frame 171 has 40 values, the hierarchy's channels need " + std::to_string(channels));
  // In the middle of a number: "-12.3" cut to "-" is no number.
  size_t minus = text.find(" -", row) + 2;
  const auto [ml, mc] = line_col(text, minus - 1);
  expect_error(text.substr(0, minus), ml, mc, "frame 171: expected a number, found '-'");
  // At the end of a row: one frame short.
  const auto [rl, rc] = line_col(text, row);
  expect_error(text.substr(0, row), rl, rc, "file ends after 171 frames but Frames: says " + std::to_string(full.motion.frame_count));
  // In the middle of the hierarchy: inside the OFFSET of the joint "LeftLeg".
  const size_t leg = text.find("OFFSET", text.find("JOINT LeftLeg"));
  const size_t in_offset = text.find(' ', leg + 7) + 1;  // after "OFFSET x "
  const auto [hl, hc] = line_col(text, in_offset);
  expect_error(text.substr(0, in_offset), hl, hc, "OFFSET needs 3 numbers");
  const size_t after_offset_line = text.find('\n', leg) + 1;
  const auto [al, ac] = line_col(text, after_offset_line);
  expect_error(text.substr(0, after_offset_line), al, ac, "unexpected end of file inside joint 'LeftLeg': missing '}'");
}

TEST(BvhBadInput, RandomMutationsOnlyEverThrowParseError) {
  fs::path f = shared_file("other-rigs/test_freebvh.bvh");
  // Without ../shared: the project's synthetic Mixamo-style rig (tests/data/synthetic).
  if (!fs::exists(f)) f = testing_data::synthetic_file("mixamo_02_01.bvh");
  const std::string text = read_text_file(f);
  const size_t hierarchy_end = text.find("MOTION");
  std::mt19937 rng(2024);
  int ok = 0, errors = 0;
  auto attempt = [&](const std::string& t, const std::string& what) {
    try {
      const MotionFile m = parse_bvh(t, "mutated.bvh");
      ASSERT_EQ(m.motion.values.size(), static_cast<size_t>(m.motion.frame_count) * m.skeleton.channel_count()) << what;
      ASSERT_EQ(m.motion.channel_count, m.skeleton.channel_count()) << what;
      KinematicsWorkspace<double> ws;
      for (int fr = 0; fr < m.motion.frame_count; ++fr) forward_kinematics_fast(m.skeleton, m.motion.frame(fr).data(), ws);
      for (const auto& p : ws.world_position) ASSERT_TRUE(p.allFinite()) << what;
      ++ok;
    } catch (const ParseError& e) {
      ASSERT_GE(e.where().line, 1) << what << ": " << e.what();
      ASSERT_GE(e.where().column, 1) << what << ": " << e.what();
      ++errors;
    } catch (const std::exception& e) {
      FAIL() << what << ": not a ParseError: " << e.what();
    }
  };
  // Truncation at 200 random points, half of them inside the hierarchy.
  for (int n = 0; n < 200; ++n) {
    const size_t cut = n % 2 ? std::uniform_int_distribution<size_t>(0, hierarchy_end)(rng)
                             : std::uniform_int_distribution<size_t>(0, text.size() - 1)(rng);
    attempt(text.substr(0, cut), "cut at " + std::to_string(cut));
  }
  EXPECT_GE(errors, 195);  // only a cut in the final row's trailing whitespace can parse
  // Byte flips: 1 to 8 random bytes set to random values (including NUL, newlines and braces).
  const char specials[] = {'\0', '\n', '\r', '{', '}', ' ', '\t', '-', 'e', '.', ':', '9'};
  for (int n = 0; n < 600; ++n) {
    std::string t = text;
    const int flips = 1 + n % 8;
    std::string what = "flips";
    for (int k = 0; k < flips; ++k) {
      const size_t p = n % 3 ? std::uniform_int_distribution<size_t>(0, hierarchy_end)(rng)
                             : std::uniform_int_distribution<size_t>(0, t.size() - 1)(rng);
      const int r = std::uniform_int_distribution<int>(0, 255 + static_cast<int>(sizeof specials))(rng);
      t[p] = r < 256 ? static_cast<char>(r) : specials[r - 256];
      what += " " + std::to_string(p);
    }
    attempt(t, what);
  }
  EXPECT_GT(ok, 0);
  EXPECT_GT(errors, 300);
}

}  // namespace
}  // namespace vtmotion
