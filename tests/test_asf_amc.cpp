// ASF/AMC reader: hand-computed tiny cases, bad input, and parity with the CMU MotionBuilder BVHs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <unistd.h>

#include "test_data.hpp"
#include "vtmotion/asf_amc.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/kinematics.hpp"

using namespace vtmotion;
namespace fs = std::filesystem;

namespace {

// Root + "a" (up, length 2, rz) + "b" (along +X, length 1, axis rotated 90 about Z, rx).
const char* kTinyAsf =
    "# tiny\n"
    ":version 1.10\n"
    ":name tiny\n"
    ":units\n"
    "  mass 1.0\n"
    "  length 1.0\n"
    "  angle deg\n"
    ":documentation\n"
    "  free text : with colons\n"
    ":root\n"
    "   order TX TY TZ RX RY RZ\n"
    "   axis XYZ\n"
    "   position 0 0 0\n"
    "   orientation 0 0 0\n"
    ":bonedata\n"
    "  begin\n"
    "     id 1\n"
    "     name a\n"
    "     direction 0 1 0\n"
    "     length 2\n"
    "     axis 0 0 0 XYZ\n"
    "     dof rz\n"
    "     limits (-180.0 180.0)\n"
    "  end\n"
    "  begin\n"
    "     id 2\n"
    "     name b\n"
    "     direction 1 0 0\n"
    "     length 1\n"
    "     axis 0 0 90 XYZ\n"
    "     dof rx ry\n"
    "     limits (-10 170)\n"
    "            ( -20  30 )\n"
    "  end\n"
    ":hierarchy\n"
    "  begin\n"
    "    root a\n"
    "    a b\n"
    "  end\n";

std::string shared_dir() { return VTMOTION_SHARED_DIR; }

// Positions of every joint and end site of one frame.
struct Pose {
  std::vector<Eigen::Vector3d> joints, ends;
  std::vector<Eigen::Matrix3d> rotations;
};
Pose pose_of(const MotionFile& m, int frame) {
  KinematicsWorkspace<double> ws;
  forward_kinematics(m.skeleton, m.motion.frame(frame).data(), ws);
  Pose p;
  p.joints = ws.world_position;
  p.rotations = ws.world_from_joint_rotation;
  end_site_positions(m.skeleton, ws, p.ends);
  return p;
}

void expect_near(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x(), b.x(), tol) << a.transpose() << " vs " << b.transpose();
  EXPECT_NEAR(a.y(), b.y(), tol) << a.transpose() << " vs " << b.transpose();
  EXPECT_NEAR(a.z(), b.z(), tol) << a.transpose() << " vs " << b.transpose();
}

// Expects parse to throw ParseError at line:column with a message containing `what`.
template <typename F>
void expect_parse_error(F&& parse, int line, int column, const std::string& what) {
  try {
    parse();
    ADD_FAILURE() << "no ParseError, expected '" << what << "' at " << line << ":" << column;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().line, line) << e.what();
    if (column > 0) {
      EXPECT_EQ(e.where().column, column) << e.what();
    }
    EXPECT_NE(e.message().find(what), std::string::npos) << e.what();
  }
}

void expect_asf_error(const std::string& text, int line, int column, const std::string& what) {
  expect_parse_error([&] { parse_asf(text, "t.asf"); }, line, column, what);
}

void expect_amc_error(const std::string& amc, int line, int column, const std::string& what,
                      const std::string& asf_text = kTinyAsf) {
  const AsfSkeleton asf = parse_asf(asf_text, "t.asf");
  expect_parse_error([&] { parse_amc(asf, amc, "t.amc"); }, line, column, what);
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const size_t p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
TEST(AsfAmcParse, TinySkeletonFields) {
  const AsfSkeleton s = parse_asf(kTinyAsf, "t.asf");
  EXPECT_EQ(s.name, "tiny");
  EXPECT_TRUE(s.angles_in_degrees);
  ASSERT_EQ(s.root_order.size(), 6u);
  EXPECT_EQ(s.root_order[0], AsfDof::tx);
  EXPECT_EQ(s.root_order[5], AsfDof::rz);
  ASSERT_EQ(s.bones.size(), 2u);
  EXPECT_EQ(s.bones[0].name, "a");
  EXPECT_EQ(s.bones[0].parent, -1);
  EXPECT_EQ(s.bones[1].name, "b");
  EXPECT_EQ(s.bones[1].parent, 0);
  EXPECT_EQ(s.bones[1].id, 2);
  EXPECT_DOUBLE_EQ(s.bones[1].axis_deg.z(), 90.0);
  ASSERT_EQ(s.bones[1].dofs.size(), 2u);
  EXPECT_EQ(s.bones[1].dofs[1], AsfDof::ry);
  ASSERT_EQ(s.bones[1].limits.size(), 2u);
  EXPECT_DOUBLE_EQ(s.bones[1].limits[0].first, -10.0);
  EXPECT_DOUBLE_EQ(s.bones[1].limits[0].second, 170.0);
  EXPECT_DOUBLE_EQ(s.bones[1].limits[1].first, -20.0);
  EXPECT_DOUBLE_EQ(s.bones[1].limits[1].second, 30.0);
  EXPECT_EQ(s.bones[1].where.line, 25);
}

TEST(AsfAmcParse, AxisRotationAppliesAnglesInWrittenOrder) {
  // XYZ: C = Rz * Ry * Rx. With (90, 0, 90): x -> Rx -> x -> Rz -> y; y -> Rx -> z -> Rz -> z.
  const Eigen::Matrix3d c = asf_axis_rotation({90, 0, 90}, EulerOrder::XYZ);
  expect_near(c * Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  expect_near(c * Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ());
  // ZYX: C = Rx * Ry * Rz. x -> Rz -> y -> Rx -> z.
  const Eigen::Matrix3d d = asf_axis_rotation({90, 0, 90}, EulerOrder::ZYX);
  expect_near(d * Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
}

TEST(AsfAmcParse, DepthFirstOrderAndLimitsWithoutPairsPerLine) {
  // Hierarchy lists children out of bone order; bones come out depth-first; limits glued on one line.
  const std::string asf =
      ":root\n order TX TY TZ RX RY RZ\n axis XYZ\n position 0 0 0\n orientation 0 0 0\n"
      ":bonedata\n"
      "begin\n name c\n direction 0 0 1\n length 1\n axis 0 0 0 XYZ\n dof rx rz\n limits (-inf inf)(0 1)\nend\n"
      "begin\n name p\n direction 0 1 0\n length 1\n axis 0 0 0 XYZ\n dof ry\nend\n"
      "begin\n name q\n direction 1 0 0\n length 1\n axis 0 0 0 XYZ\nend\n"
      ":hierarchy\nbegin\n root q p\n p c\nend\n";
  const AsfSkeleton s = parse_asf(asf, "t.asf");
  ASSERT_EQ(s.bones.size(), 3u);
  EXPECT_EQ(s.bones[0].name, "q");
  EXPECT_EQ(s.bones[1].name, "p");
  EXPECT_EQ(s.bones[2].name, "c");
  EXPECT_EQ(s.bones[2].parent, 1);
  EXPECT_TRUE(std::isinf(s.bones[2].limits[0].first) && s.bones[2].limits[0].first < 0);
  EXPECT_DOUBLE_EQ(s.bones[2].limits[1].second, 1.0);
  // p has a dof and no limits: unbounded.
  ASSERT_EQ(s.bones[1].limits.size(), 1u);
  EXPECT_TRUE(std::isinf(s.bones[1].limits[0].second));
}

TEST(AsfAmcConvert, TinyHandComputedPositions) {
  const AsfSkeleton asf = parse_asf(kTinyAsf, "t.asf");
  const std::string amc =
      "#!OML:ASF t.asf\n:FULLY-SPECIFIED\n:DEGREES\n"
      "1\nroot 1 2 3 0 0 0\na 90\nb 90 0\n"
      "2\nroot 0 0 0 0 0 90\na 0\nb 0 0\n"
      "3\nroot 0 0 0 0 0 0\na 0\nb 0 90\n";
  const MotionFile m = parse_amc(asf, amc, "t.amc");
  ASSERT_EQ(m.skeleton.joint_count(), 3);
  EXPECT_EQ(m.skeleton.joint(0).name, "root");
  EXPECT_EQ(m.skeleton.joint(1).name, "a");
  EXPECT_EQ(m.skeleton.joint(2).name, "b");
  EXPECT_EQ(m.skeleton.channel_count(), 12);
  expect_near(m.skeleton.joint(2).offset, {0, 2, 0});
  ASSERT_EQ(m.skeleton.joint(2).end_sites.size(), 1u);
  expect_near(m.skeleton.joint(2).end_sites[0], {1, 0, 0});
  ASSERT_EQ(m.motion.frame_count, 3);
  EXPECT_TRUE(m.warnings.empty());

  // Frame 1: a rotates Rz(90): its end = (1,2,3) + Rz90 (0,2,0) = (-1,2,3).
  // b: C = Rz90, M = Rx(90): L = rotation of 90 about C x = +Y; G_b = Rz90 * Ry90.
  // b's end = (-1,2,3) + Rz90 Ry90 (1,0,0) = (-1,2,3) + Rz90 (0,0,-1) = (-1,2,2).
  Pose p = pose_of(m, 0);
  expect_near(p.joints[0], {1, 2, 3});
  expect_near(p.joints[1], {1, 2, 3});
  expect_near(p.joints[2], {-1, 2, 3});
  expect_near(p.ends[0], {-1, 2, 2});
  // The root's ZYX channels of frame 2 hold its rz = 90 directly (C_root = I).
  EXPECT_NEAR(m.motion.frame(1)[3], 90.0, 1e-12);
  p = pose_of(m, 1);
  expect_near(p.joints[2], {-2, 0, 0});
  expect_near(p.ends[0], {-2, 1, 0});
  // Frame 3: b's ry = 90: L = rotation of 90 about C y = -X; (1,0,0) stays.
  // Check with a vector that moves: G_b (0,1,0) = Rx(-90)(0,1,0) = (0,0,-1).
  p = pose_of(m, 2);
  expect_near(p.ends[0], {1, 2, 0});
  expect_near(p.rotations[2] * Eigen::Vector3d::UnitY(), {0, 0, -1});
}

TEST(AsfAmcConvert, RestPoseIsAsfRestPose) {
  const AsfSkeleton asf = parse_asf(kTinyAsf, "t.asf");
  const MotionFile m = parse_amc(asf, "1\nroot 0 0 0 0 0 0\na 0\nb 0 0\n", "t.amc");
  const auto rest = m.skeleton.rest_positions();
  expect_near(rest[2], {0, 2, 0});
  for (double v : m.motion.values) EXPECT_EQ(v, 0.0);
}

TEST(AsfAmcConvert, RadiansFrameNumbersAndMissingBones) {
  const std::string asf = replace(kTinyAsf, "angle deg", "angle rad");
  const AsfSkeleton s = parse_asf(asf, "t.asf");
  EXPECT_FALSE(s.angles_in_degrees);
  EXPECT_NEAR(s.bones[1].axis_deg.z(), 90.0 * 180.0 / M_PI, 1e-9);  // "90" radians, in degrees
  EXPECT_NEAR(s.bones[1].limits[0].second, 170.0 * 180.0 / M_PI, 1e-9);
  const std::string tiny_rad = replace(replace(kTinyAsf, "angle deg", "angle rad"), "axis 0 0 90 XYZ",
                                       "axis 0 0 1.5707963267948966 XYZ");
  const AsfSkeleton r = parse_asf(tiny_rad, "t.asf");
  // Frames start at 7; frame 8 lacks bone b: zeros and a warning (a last frame without it would be a
  // cut file: an error, tested in test_io_hardening.cpp).
  const MotionFile m = parse_amc(r, "7\nroot 1 2 3 0 0 0\na 1.5707963267948966\nb 1.5707963267948966 0\n8\nroot 0 0 0 0 0 0\na 0\n"
                                    "9\nroot 0 0 0 0 0 0\na 0\nb 0 0\n", "t.amc");
  ASSERT_EQ(m.motion.frame_count, 3);
  expect_near(pose_of(m, 0).ends[0], {-1, 2, 2}, 1e-12);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_EQ(m.warnings[0].where.line, 5);
  EXPECT_NE(m.warnings[0].message.find("'b'"), std::string::npos);
  for (int c = 6; c < 12; ++c) EXPECT_EQ(m.motion.frame(1)[c], 0.0);
  // :DEGREES in the AMC header overrides the ASF's rad.
  const MotionFile d = parse_amc(r, ":DEGREES\n1\nroot 0 0 0 0 0 90\na 0\nb 0 0\n", "t.amc");
  expect_near(pose_of(d, 0).joints[2], {-2, 0, 0}, 1e-12);
}

TEST(AsfAmcConvert, TranslationDofOnBone) {
  // a gets tx ty rz; axis rotated 90 about Z: tx moves it along world +Y.
  std::string asf = replace(kTinyAsf, "     axis 0 0 0 XYZ\n     dof rz\n     limits (-180.0 180.0)\n",
                            "     axis 0 0 90 XYZ\n     dof tx ty rz\n     limits (-1 1) (-1 1)\n (-180 180)\n");
  const AsfSkeleton s = parse_asf(asf, "t.asf");
  const MotionFile m = parse_amc(s, "1\nroot 0 0 0 0 0 0\na 0.5 0.25 0\nb 0 0\n", "t.amc");
  EXPECT_EQ(m.skeleton.joint(1).channels.size(), 6u);
  const Pose p = pose_of(m, 0);
  expect_near(p.joints[1], {-0.25, 0.5, 0});
  expect_near(p.joints[2], {-0.25, 2.5, 0});
}

TEST(AsfAmcConvert, RootOrientationAndOrder) {
  // Root values in order RZ TX TY TZ; orientation 0 0 90 (C_root = Rz90); root rx = 90 then rotates
  // about C x = +Y: a's end (0,2,0) is unchanged, b's end (0,2,0)+(1,0,0) -> (0,2,-1).
  std::string asf = replace(kTinyAsf, "order TX TY TZ RX RY RZ", "order RX TX TY TZ");
  asf = replace(asf, "orientation 0 0 0", "orientation 0 0 90");
  const AsfSkeleton s = parse_asf(asf, "t.asf");
  const MotionFile m = parse_amc(s, "1\nroot 90 0 0 0\na 0\nb 0 0\n", "t.amc");
  const Pose p = pose_of(m, 0);
  expect_near(p.joints[2], {0, 2, 0});
  expect_near(p.ends[0], {0, 2, -1});
}

TEST(AsfAmcConvert, EulerChannelsAreContinuous) {
  // b spins about its rx over frames: L = rotation about +Y; ZYX Euler would wrap at 180 without continuity.
  const AsfSkeleton asf = parse_asf(kTinyAsf, "t.asf");
  std::string amc;
  for (int f = 0; f < 40; ++f)
    amc += std::to_string(f) + "\nroot 0 0 0 0 0 0\na 0\nb " + std::to_string(f * 10) + " 0\n";
  const MotionFile m = parse_amc(asf, amc, "t.amc");
  for (int f = 1; f < m.motion.frame_count; ++f)
    for (int c = 9; c < 12; ++c) EXPECT_LT(std::abs(m.motion.frame(f)[c] - m.motion.frame(f - 1)[c]), 20.0) << f;
}

// ---------------------------------------------------------------------------------------------
TEST(AsfAmcErrors, UnknownSection) { expect_asf_error(std::string(kTinyAsf) + ":bogus\n", 40, 1, "unknown section"); }

TEST(AsfAmcErrors, UnknownKeywordInBone) {
  expect_asf_error(replace(kTinyAsf, "     id 2\n", "     id 2\n     colour red\n"), 27, 6, "unknown keyword 'colour'");
}

TEST(AsfAmcErrors, UnknownKeywordInRootAndUnits) {
  expect_asf_error(replace(kTinyAsf, "   axis XYZ\n", "   axes XYZ\n"), 12, 4, "unknown keyword 'axes'");
  expect_asf_error(replace(kTinyAsf, "  angle deg\n", "  angle grad\n"), 7, 9, "deg or rad");
  expect_asf_error(replace(kTinyAsf, "  mass 1.0\n", "  weight 1.0\n"), 5, 3, "unknown keyword 'weight'");
}

TEST(AsfAmcErrors, MissingNameDirectionLength) {
  expect_asf_error(replace(kTinyAsf, "     name b\n", ""), 25, 3, "no name");
  expect_asf_error(replace(kTinyAsf, "     direction 1 0 0\n", ""), 25, 3, "'b' has no direction");
  expect_asf_error(replace(kTinyAsf, "     length 1\n", ""), 25, 3, "'b' has no length");
}

TEST(AsfAmcErrors, UnknownBoneInHierarchy) {
  expect_asf_error(replace(kTinyAsf, "    a b\n", "    a b x\n"), 38, 9, "unknown bone 'x'");
  expect_asf_error(replace(kTinyAsf, "    a b\n", "    z b\n"), 38, 5, "unknown bone 'z'");
}

TEST(AsfAmcErrors, CyclesAndUnreachableBones) {
  // a <-> b: neither reachable from root.
  expect_asf_error(replace(kTinyAsf, "    root a\n    a b\n", "    a b\n    b a\n"), 38, 7, "cycle");
  // b has no parent.
  expect_asf_error(replace(kTinyAsf, "    a b\n", ""), 25, 3, "'b' is not reachable from root");
  // Self-parent, root as a child, two parents.
  expect_asf_error(replace(kTinyAsf, "    a b\n", "    a b\n    b b\n"), 39, 7, "second parent");
  expect_asf_error(replace(kTinyAsf, "    a b\n", "    a b root\n"), 38, 9, "'root' cannot be the child");
  expect_asf_error(replace(kTinyAsf, "    a b\n", "    b b\n"), 38, 7, "its own parent");
}

TEST(AsfAmcErrors, LimitsCountDiffersFromDofCount) {
  expect_asf_error(replace(kTinyAsf, "            ( -20  30 )\n", ""), 32, 6, "1 limits for 2 dof");
  expect_asf_error(replace(kTinyAsf, "            ( -20  30 )\n", "            ( -20  30 ) (1 2)\n"), 32, 6,
                   "3 limits for 2 dof");
  expect_asf_error(replace(kTinyAsf, "( -20  30 )", "( -20  30 40 )"), 33, 23, "expected ')' after 2 numbers, found '40'");
  expect_asf_error(replace(kTinyAsf, "( -20  30 )", "( 30 -20 )"), 33, 22, "lower bound above upper");
  expect_asf_error(replace(kTinyAsf, "( -20  30 )", "( -20  30"), 34, 3, "found 'end'");
}

TEST(AsfAmcErrors, NonFiniteNumbers) {
  expect_asf_error(replace(kTinyAsf, "direction 1 0 0", "direction 1 nan 0"), 28, 18, "non-finite number 'nan'");
  expect_asf_error(replace(kTinyAsf, "length 1\n", "length inf\n"), 29, 13, "non-finite");
  expect_asf_error(replace(kTinyAsf, "length 1\n", "length 1e999\n"), 29, 13, "out of range");
  expect_asf_error(replace(kTinyAsf, "axis 0 0 90 XYZ", "axis 0 0 9x0 XYZ"), 30, 15, "expected a number");
  expect_asf_error(replace(kTinyAsf, "(-10 170)", "(-10 nan)"), 32, 18, "non-finite");
  // A doubled sign is bad text, not a negative number.
  expect_asf_error(replace(kTinyAsf, "length 1\n", "length +-1\n"), 29, 13, "expected a number, found '+-1'");
  expect_amc_error("1\nroot 0 0 +-2 0 0 0\n", 2, 10, "expected a number");
  expect_amc_error("+-1\nroot 0 0 0 0 0 0\n", 1, 1, "expected a frame number");
}

TEST(AsfAmcErrors, DuplicateBoneNames) {
  expect_asf_error(replace(kTinyAsf, "     name b\n", "     name a\n"), 27, 11, "duplicate bone name 'a'");
  expect_asf_error(replace(kTinyAsf, "     name b\n", "     name root\n"), 27, 11, "cannot be named 'root'");
}

TEST(AsfAmcErrors, OtherBadAsf) {
  expect_asf_error(replace(kTinyAsf, "dof rx ry", "dof rx qq"), 31, 13, "'qq' is not one of");
  expect_asf_error(replace(kTinyAsf, "dof rx ry", "dof rx rx"), 31, 13, "twice");
  expect_asf_error(replace(kTinyAsf, "axis 0 0 90 XYZ", "axis 0 0 90 XYQ"), 30, 18, "not an axis order");
  expect_asf_error(replace(kTinyAsf, ":hierarchy\n  begin\n    root a\n    a b\n  end\n", ":hierarchy\n  begin\n    root a\n"),
                   38, 0, "missing 'end'");
  expect_asf_error(replace(kTinyAsf, "  end\n  begin\n     id 2\n", "  begin\n     id 2\n"), 24, 3, "'begin' inside a bone");
  expect_asf_error(std::string("#only a comment\n"), 2, 0, "missing :root");
  expect_asf_error(std::string(kTinyAsf) + ":root\n", 40, 1, "given twice");
  expect_asf_error(std::string(":root\n order TX TY\n\0x", 21), 3, 0, "NUL");
  expect_asf_error(replace(kTinyAsf, "     length 2\n", "     length 2 3\n"), 20, 15, "unexpected '3'");
}

TEST(AsfAmcErrors, AmcUnknownBone) {
  expect_amc_error("1\nroot 0 0 0 0 0 0\nfoo 1\n", 3, 1, "unknown bone 'foo'");
}

TEST(AsfAmcErrors, AmcWrongValueCount) {
  expect_amc_error("1\nroot 0 0 0 0 0 0\na 1 2\n", 3, 5, "more than its 1 dof values");
  expect_amc_error("1\nroot 0 0 0 0 0\n", 2, 0, "5 values for its 6 dof");
  expect_amc_error("1\nroot 0 0 0 0 0 0\nb 1\n", 3, 0, "1 values for its 2 dof");
}

TEST(AsfAmcErrors, AmcFramesNotConsecutive) {
  expect_amc_error("1\nroot 0 0 0 0 0 0\n3\nroot 0 0 0 0 0 0\n", 3, 1, "frame number 3 follows frame 1");
  expect_amc_error("1\nroot 0 0 0 0 0 0\n1\n", 3, 1, "consecutive");
  expect_amc_error("1\nroot 0 0 0 0 0 0\n99999999999999999999\n", 3, 1, "out of range");
}

TEST(AsfAmcErrors, AmcOtherBadInput) {
  expect_amc_error("root 0 0 0 0 0 0\n", 1, 1, "before the first frame number");
  expect_amc_error("hello\n", 1, 1, "expected a frame number");
  expect_amc_error("1\nroot 0 0 0 0 0 0\nroot 0 0 0 0 0 0\n", 3, 1, "appears twice");
  expect_amc_error("1\nroot 0 0 nan 0 0 0\n", 2, 10, "non-finite");
  expect_amc_error(":FULLY-SPECIFIED\n", 2, 0, "no frames");
  expect_amc_error("1\nroot 0 0 0 0 0 0\n:DEGREES\n", 3, 1, "after the first frame");
  // A bone without dof in the ASF.
  const std::string asf = replace(kTinyAsf, "     dof rz\n     limits (-180.0 180.0)\n", "");
  expect_amc_error("1\nroot 0 0 0 0 0 0\na 1\n", 3, 1, "has no dof", asf);
}

TEST(AsfAmcErrors, AmcStretchDofUnsupported) {
  const std::string asf = replace(kTinyAsf, "dof rx ry", "dof rx l");
  expect_amc_error("1\nroot 0 0 0 0 0 0\n", 25, 3, "dof 'l'", asf);
}

// Truncations and byte flips of a real file must give a skeleton or a ParseError, never a crash.
TEST(AsfAmcErrors, TruncatedAndMutatedFilesNeverCrash) {
  const fs::path dir = testing_data::data_folder("cmu-asfamc");  // tests/data holds 02.asf and 02_01.amc
  if (!fs::exists(dir / "02.asf")) GTEST_SKIP() << "needs " << dir << " (shared data absent)";
  const std::string asf = read_text_file(dir / "02.asf");
  const std::string amc = read_text_file(dir / "02_01.amc").substr(0, 4000);
  const AsfSkeleton full = parse_asf(asf, "02.asf");
  int ok = 0, errors = 0;
  auto attempt = [&](auto&& f) {
    try {
      f();
      ++ok;
    } catch (const ParseError&) {
      ++errors;
    }
  };
  for (size_t n = 0; n < asf.size(); n += 3) attempt([&] { parse_asf(std::string_view(asf).substr(0, n), "t"); });
  for (size_t n = 0; n < amc.size(); n += 2) attempt([&] { parse_amc(full, std::string_view(amc).substr(0, n), "t"); });
  const char flips[] = {'(', ')', ':', '#', '\n', ' ', 'x', '9', '-', 'e', '\r', 'r'};
  unsigned state = 12345;
  for (int k = 0; k < 3000; ++k) {
    state = state * 1103515245u + 12345u;
    std::string a = asf;
    a[(state >> 8) % a.size()] = flips[(state >> 4) % sizeof(flips)];
    attempt([&] { parse_amc(parse_asf(a, "t"), amc, "t"); });
  }
  EXPECT_GT(ok, 0);
  EXPECT_GT(errors, 0);
}

// ---------------------------------------------------------------------------------------------
namespace {

const std::map<std::string, std::string>& bvh_to_asf() {
  static const std::map<std::string, std::string> m = [] {
    std::map<std::string, std::string> r = {{"Hips", "root"}, {"LowerBack", "lowerback"}, {"Spine", "upperback"},
                                            {"Spine1", "thorax"}, {"Neck", "lowerneck"}, {"Neck1", "upperneck"},
                                            {"Head", "head"}};
    const std::pair<const char*, const char*> sided[] = {
        {"HipJoint", "hipjoint"}, {"UpLeg", "femur"},      {"Leg", "tibia"},      {"Foot", "foot"},
        {"ToeBase", "toes"},      {"Shoulder", "clavicle"}, {"Arm", "humerus"},   {"ForeArm", "radius"},
        {"Hand", "wrist"},        {"FingerBase", "hand"},   {"HandIndex1", "fingers"}};
    for (const auto& [b, a] : sided) {
      const std::string bb = b;
      const std::string lb = bb == "HipJoint" ? "LHipJoint" : "Left" + bb;
      const std::string rb = bb == "HipJoint" ? "RHipJoint" : "Right" + bb;
      r[lb] = std::string("l") + a;
      r[rb] = std::string("r") + a;
    }
    r["LThumb"] = "lthumb";
    r["RThumb"] = "rthumb";
    return r;
  }();
  return m;
}

bool position_compared(const std::string& bvh_joint) {
  static const char* names[] = {"Hips", "LHipJoint", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
                                "RHipJoint", "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase",
                                "LowerBack", "Spine", "Spine1"};
  for (const char* n : names)
    if (bvh_joint == n) return true;
  return false;
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

struct Parity {
  double max_position_error = 0;  // units
  double height = 0;
  double max_direction_error = 0;  // radians
  long long positions = 0, directions = 0;
};

// World end of ASF bone `joint` (our converted skeleton): its first child's position, or its end site.
Eigen::Vector3d bone_end(const MotionFile& m, const Pose& p, int joint) {
  const auto& ch = m.skeleton.children(joint);
  if (!ch.empty()) return p.joints[ch[0]];
  int e = 0;
  for (int j = 0; j < joint; ++j) e += static_cast<int>(m.skeleton.joint(j).end_sites.size());
  return p.ends[e];
}

Parity compare_with_bvh(const MotionFile& ours, const MotionFile& ref) {
  Parity r;
  r.height = ref.skeleton.rest_height();
  const auto& map = bvh_to_asf();
  // Per BVH joint: our joint index, and its BVH bones (children or end sites with a non-zero offset).
  std::vector<int> our_index(ref.skeleton.joint_count(), -1);
  for (int j = 0; j < ref.skeleton.joint_count(); ++j) {
    auto it = map.find(ref.skeleton.joint(j).name);
    EXPECT_NE(it, map.end()) << ref.skeleton.joint(j).name;
    if (it == map.end()) continue;
    const auto k = ours.skeleton.find(it->second);
    EXPECT_TRUE(k.has_value()) << it->second;
    if (k) our_index[j] = *k;
  }
  std::vector<int> end_first(ref.skeleton.joint_count(), 0);
  for (int j = 1; j < ref.skeleton.joint_count(); ++j)
    end_first[j] = end_first[j - 1] + static_cast<int>(ref.skeleton.joint(j - 1).end_sites.size());
  for (int f = 0; f < ours.motion.frame_count; ++f) {
    const Pose a = pose_of(ours, f);
    const Pose b = pose_of(ref, f + 1);
    for (int j = 0; j < ref.skeleton.joint_count(); ++j) {
      const int o = our_index[j];
      if (o < 0) continue;
      const std::string& name = ref.skeleton.joint(j).name;
      if (position_compared(name)) {
        r.max_position_error = std::max(r.max_position_error, (a.joints[o] - b.joints[j]).norm());
        ++r.positions;
      }
      const Eigen::Vector3d our_dir = bone_end(ours, a, o) - a.joints[o];
      if (our_dir.norm() < 1e-9) continue;
      std::vector<Eigen::Vector3d> ref_dirs;
      for (int c : ref.skeleton.children(j))
        if (ref.skeleton.joint(c).offset.norm() > 1e-9) ref_dirs.push_back(b.joints[c] - b.joints[j]);
      for (size_t e = 0; e < ref.skeleton.joint(j).end_sites.size(); ++e)
        if (ref.skeleton.joint(j).end_sites[e].norm() > 1e-9) ref_dirs.push_back(b.ends[end_first[j] + e] - b.joints[j]);
      for (const auto& d : ref_dirs) {
        const double err = angle_between(our_dir, d);
        if (err > r.max_direction_error) r.max_direction_error = err;
        ++r.directions;
      }
    }
  }
  return r;
}

}  // namespace

TEST(AsfAmcParity, CmuMotionBuilderBvh) {
  // Without ../shared: 02.asf and 02_01.amc from tests/data, 02_01.bvh from examples/ (identical copies).
  const fs::path asfamc = testing_data::data_folder("cmu-asfamc");
  if (!fs::exists(asfamc / "02.asf") || !fs::exists(testing_data::data_file("cmu-mb/02_01.bvh")))
    GTEST_SKIP() << "needs " << asfamc << " and cmu-mb/02_01.bvh (shared data absent)";
  const char* pairs[][2] = {{"02", "02_01"}, {"02", "02_02"}, {"02", "02_03"}, {"02", "02_04"},
                            {"02", "02_05"}, {"49", "49_18"}, {"49", "49_19"}, {"49", "49_20"}};
  int compared = 0;
  for (const auto& [subject, trial] : pairs) {
    const fs::path asf = asfamc / (std::string(subject) + ".asf");
    const fs::path amc = asfamc / (std::string(trial) + ".amc");
    const fs::path bvh = testing_data::data_file("cmu-mb/" + std::string(trial) + ".bvh");
    if (!fs::exists(asf) || !fs::exists(amc) || !fs::exists(bvh)) continue;
    SCOPED_TRACE(trial);
    const MotionFile ours = read_asf_amc(asf, amc);
    const MotionFile ref = read_bvh(bvh);
    ASSERT_EQ(ref.motion.frame_count, ours.motion.frame_count + 1);
    EXPECT_EQ(ours.skeleton.joint_count(), 31);
    const Parity p = compare_with_bvh(ours, ref);
    EXPECT_EQ(p.positions, 14LL * ours.motion.frame_count);
    EXPECT_GT(p.directions, 20LL * ours.motion.frame_count);
    EXPECT_LT(p.max_position_error, 1e-4 * p.height) << "max position error " << p.max_position_error << " of height " << p.height;
    EXPECT_LT(p.max_direction_error, 1e-5) << "max direction error " << p.max_direction_error << " rad";
    std::printf("[parity] %s: %d frames, max position error %.3g units = %.3g height (height %.4g), max direction error %.3g rad over %lld bones\n",
                trial, ours.motion.frame_count, p.max_position_error, p.max_position_error / p.height, p.height,
                p.max_direction_error, p.directions);
    ++compared;
  }
  EXPECT_EQ(compared, testing_data::have_shared_data() ? 8 : 1);
}

// The BVH we write from an ASF/AMC re-reads to the same positions (via the library and via the CLI).
TEST(AsfAmcParity, ConvertedBvhRereadsToSamePositions) {
  const fs::path asfamc = testing_data::data_folder("cmu-asfamc");
  if (!fs::exists(asfamc / "02.asf")) GTEST_SKIP() << "needs " << asfamc << " (shared data absent)";
  const MotionFile ours = read_asf_amc(asfamc / "02.asf", asfamc / "02_01.amc");
  const fs::path out = fs::temp_directory_path() / ("vtmotion_asf_test_" + std::to_string(::getpid()) + ".bvh");
  const std::string cmd = std::string("\"") + VTMOTION_CLI + "\" convert \"" + (asfamc / "02.asf").string() + "\" \"" +
                          (asfamc / "02_01.amc").string() + "\" -o \"" + out.string() + "\"";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const MotionFile cli = read_bvh(out);
  fs::remove(out);
  const MotionFile lib = parse_bvh(write_bvh(ours.skeleton, ours.motion), "mem.bvh");
  const double height = ours.skeleton.rest_height();
  for (const MotionFile* m : {&cli, &lib}) {
    ASSERT_EQ(m->skeleton.joint_count(), ours.skeleton.joint_count());
    ASSERT_EQ(m->motion.frame_count, ours.motion.frame_count);
    double worst = 0;
    for (int f = 0; f < ours.motion.frame_count; ++f) {
      const Pose a = pose_of(ours, f), b = pose_of(*m, f);
      for (int j = 0; j < ours.skeleton.joint_count(); ++j) worst = std::max(worst, (a.joints[j] - b.joints[j]).norm());
      for (size_t e = 0; e < a.ends.size(); ++e) worst = std::max(worst, (a.ends[e] - b.ends[e]).norm());
    }
    EXPECT_LT(worst, 1e-9 * height);
  }
}

// Every CMU ASF/AMC pair in shared/ converts without warnings, with the frame counts of its README.
TEST(AsfAmcParity, AllSharedCmuFilesConvert) {
  const fs::path dir = fs::path(shared_dir()) / "data/cmu-asfamc";
  if (!fs::exists(dir / "01.asf")) GTEST_SKIP() << "needs " << dir << " (shared data absent)";
  const std::pair<const char*, int> trials[] = {{"01_08", 2610}, {"01_14", 2338}, {"02_01", 343}, {"02_02", 298},
                                                {"02_03", 173},  {"02_04", 483},  {"02_05", 1854}, {"03_01", 432},
                                                {"03_02", 365},  {"49_18", 1102}, {"49_19", 957},  {"49_20", 898}};
  for (const auto& [trial, frames] : trials) {
    SCOPED_TRACE(trial);
    const std::string subject = std::string(trial).substr(0, 2);
    const MotionFile m = read_asf_amc(dir / (subject + ".asf"), dir / (std::string(trial) + ".amc"));
    EXPECT_EQ(m.motion.frame_count, frames);
    EXPECT_EQ(m.skeleton.joint_count(), 31);
    EXPECT_EQ(m.skeleton.channel_count(), 96);
    EXPECT_TRUE(m.warnings.empty()) << m.warnings.front().message;
    const AsfSkeleton asf = read_asf(dir / (subject + ".asf"));
    EXPECT_DOUBLE_EQ(asf.length_unit, 0.45);
    EXPECT_EQ(asf.bones.size(), 30u);
    // lfemur: dof rx ry rz with limits (-160 20) (-70 70) (-60 70) in every CMU skeleton read here.
    const auto& femur = *std::find_if(asf.bones.begin(), asf.bones.end(), [](const AsfBone& b) { return b.name == "lfemur"; });
    ASSERT_EQ(femur.limits.size(), 3u);
    EXPECT_DOUBLE_EQ(femur.limits[0].first, -160.0);
    EXPECT_DOUBLE_EQ(femur.limits[2].second, 70.0);
  }
}
