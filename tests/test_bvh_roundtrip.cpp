// BVH writer: exact output for a small file, normalisations, and read -> write -> read on every real
// file in shared/data (same skeleton up to the documented normalisation, same world positions,
// bit-identical rotation channels, idempotent text, and the same positions after --order ZXY).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "test_data.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/kinematics.hpp"

namespace vtmotion {
namespace {

namespace fs = std::filesystem;

const char* kSmall =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 1 2 3\n"
    "  CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "  JOINT Arm.L\n"
    "  {\n"
    "    OFFSET 0.5 0 0\n"
    "    CHANNELS 0\n"
    "  }\n"
    "  JOINT Leg\n"
    "  {\n"
    "    OFFSET 0.25 -1 0\n"
    "    CHANNELS 4 Yposition Xrotation Yrotation Zrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 -2 1e-7\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.1\n"
    "10 -0 30 7 1 2 3\n"
    "11 20 31 7 4 5 6.5\n";

// Written out by hand from the rules in DOMAIN.md section 1: root OFFSET 0 with 6 channels (its OFFSET
// becomes the position values), 3 rotation channels elsewhere (zeros for a joint that had none, in
// X Y Z order), a constant position channel folded into OFFSET, an End Site on the chain that had
// none, tabs, LF, shortest numbers, no "-0".
const char* kSmallWritten =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "\tOFFSET 0 0 0\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "\tJOINT Arm.L\n"
    "\t{\n"
    "\t\tOFFSET 0.5 0 0\n"
    "\t\tCHANNELS 3 Xrotation Yrotation Zrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 0 0\n"
    "\t\t}\n"
    "\t}\n"
    "\tJOINT Leg\n"
    "\t{\n"
    "\t\tOFFSET 0.25 7 0\n"
    "\t\tCHANNELS 3 Xrotation Yrotation Zrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 -2 1e-07\n"
    "\t\t}\n"
    "\t}\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.1\n"
    "1 2 3 10 0 30 0 0 0 1 2 3\n"
    "1 2 3 11 20 31 0 0 0 4 5 6.5\n";

TEST(BvhWriter, SmallFileExactText) {
  const MotionFile m = parse_bvh(kSmall, "small.bvh");
  EXPECT_EQ(write_bvh(m.skeleton, m.motion), kSmallWritten);
  // Frames A:B:STEP.
  BvhWriteOptions o;
  o.frames = FrameRange{1, 2, 1};
  const std::string one = write_bvh(m.skeleton, m.motion, o);
  EXPECT_NE(one.find("Frames: 1\nFrame Time: 0.1\n1 2 3 11 20 31 0 0 0 4 5 6.5\n"), std::string::npos) << one;
  EXPECT_EQ(one.find("1 2 3 10 0 30"), std::string::npos);
  o.frames = FrameRange{0, -1, 2};  // every 2nd frame: each lasts two original frames
  EXPECT_NE(write_bvh(m.skeleton, m.motion, o).find("Frames: 1\nFrame Time: 0.2\n1 2 3 10 0 30"), std::string::npos);
  o.frames = FrameRange{0, 3, 1};
  EXPECT_THROW(write_bvh(m.skeleton, m.motion, o), Error);
  // --sanitize-names.
  BvhWriteOptions s;
  s.sanitize_names = true;
  const std::string sanitized = write_bvh(m.skeleton, m.motion, s);
  EXPECT_NE(sanitized.find("\tJOINT Arm_L\n"), std::string::npos);
  EXPECT_EQ(sanitized.find("Arm.L"), std::string::npos);
}

TEST(BvhWriter, NumbersAndRefusals) {
  std::string s;
  for (double v : {0.1, -0.0, 1e-7, 123456789.0, -2.5e300, 1.0 / 3.0}) {
    s.clear();
    append_number(s, v);
    EXPECT_EQ(std::stod(s), v) << s;
    EXPECT_EQ(s.find_first_of(" ,"), std::string::npos);
  }
  s.clear();
  append_number(s, -0.0);
  EXPECT_EQ(s, "0");
  s.clear();
  append_number(s, 0.30000000000000004);
  EXPECT_EQ(s, "0.30000000000000004");
  s.clear();
  append_number(s, 1.0 / 3.0);
  EXPECT_EQ(s, "0.3333333333333333");
  EXPECT_THROW(append_number(s, std::nan("")), Error);
  EXPECT_THROW(append_number(s, INFINITY), Error);
  MotionFile m = parse_bvh(kSmall, "small.bvh");
  m.motion.values[3] = std::nan("");
  EXPECT_THROW(write_bvh(m.skeleton, m.motion), Error);
  m.motion.values[3] = 7;
  m.motion.frame_time = 0;
  EXPECT_THROW(write_bvh(m.skeleton, m.motion), Error);
  m.motion.frame_time = 0.1;
  m.motion.channel_count = 6;
  EXPECT_THROW(write_bvh(m.skeleton, m.motion), Error);
}

TEST(BvhWriter, ZeroFramesAndVaryingChildPositions) {
  // A child with varying position channels keeps 6 channels with OFFSET 0; with no frames, OFFSET stays.
  const std::string text =
      "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      "JOINT c\n{\nOFFSET 1 2 3\nCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      "End Site\n{\nOFFSET 0 1 0\n}\n}\n}\nMOTION\n";
  const MotionFile zero = parse_bvh(text + "Frames: 0\nFrame Time: 0.5\n", "zero.bvh");
  const std::string w0 = write_bvh(zero.skeleton, zero.motion);
  EXPECT_NE(w0.find("\tJOINT c\n\t{\n\t\tOFFSET 1 2 3\n\t\tCHANNELS 3 Zrotation Yrotation Xrotation\n"), std::string::npos) << w0;
  EXPECT_NE(w0.find("Frames: 0\nFrame Time: 0.5\n"), std::string::npos);
  const MotionFile varying = parse_bvh(text + "Frames: 2\nFrame Time: 0.5\n0 0 0 0 0 0 1 2 3 0 0 0\n0 0 0 0 0 0 1 2.5 3 0 0 0\n", "v.bvh");
  const std::string wv = write_bvh(varying.skeleton, varying.motion);
  EXPECT_NE(wv.find("\tJOINT c\n\t{\n\t\tOFFSET 0 0 0\n\t\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"),
            std::string::npos) << wv;
  EXPECT_NE(wv.find("\n0 0 0 0 0 0 1 2.5 3 0 0 0\n"), std::string::npos) << wv;
}

TEST(BvhWriter, KeepPositionChannelsKeepsTheRigsChannelList) {
  // keep_position_channels (a retarget's output): constant position channels stay, with the OFFSET kept
  // (the rig's own layout); varying ones keep OFFSET 0 as always; without the option they are dropped.
  const std::string text =
      "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      "JOINT c\n{\nOFFSET 1 2 3\nCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      "End Site\n{\nOFFSET 0 1 0\n}\n}\n}\nMOTION\n";
  const MotionFile still = parse_bvh(text + "Frames: 2\nFrame Time: 0.5\n0 0 0 0 0 0 1 2 3 0 0 5\n0 0 0 0 0 0 1 2 3 0 0 6\n", "s.bvh");
  BvhWriteOptions keep;
  keep.keep_position_channels = true;
  const std::string w = write_bvh(still.skeleton, still.motion, keep);
  EXPECT_NE(w.find("\tJOINT c\n\t{\n\t\tOFFSET 1 2 3\n\t\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"),
            std::string::npos) << w;
  EXPECT_NE(w.find("\n0 0 0 0 0 0 1 2 3 0 0 6\n"), std::string::npos) << w;
  const MotionFile back = parse_bvh(w, "back.bvh");
  EXPECT_EQ(back.skeleton.joint(1).channels, still.skeleton.joint(1).channels);
  EXPECT_EQ(back.skeleton.joint(1).offset, still.skeleton.joint(1).offset);
  const std::string plain = write_bvh(still.skeleton, still.motion);
  EXPECT_NE(plain.find("\t\tOFFSET 1 2 3\n\t\tCHANNELS 3 Zrotation Yrotation Xrotation\n"), std::string::npos) << plain;
  const MotionFile varying = parse_bvh(text + "Frames: 2\nFrame Time: 0.5\n0 0 0 0 0 0 1 2 3 0 0 0\n0 0 0 0 0 0 1 2.5 3 0 0 0\n", "v.bvh");
  const std::string wv = write_bvh(varying.skeleton, varying.motion, keep);
  EXPECT_NE(wv.find("\tJOINT c\n\t{\n\t\tOFFSET 0 0 0\n\t\tCHANNELS 6 Xposition"), std::string::npos) << wv;
}

TEST(BvhWriter, PartialRotationChannelsAreConverted) {
  // One and two rotation channels become three (listed axes first), with the same local rotation.
  const std::string text =
      "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 2 Yrotation Xrotation\nJOINT c\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n"
      "End Site\n{\nOFFSET 1 0 0\n}\n}\n}\nMOTION\nFrames: 3\nFrame Time: 0.5\n30 40 50\n-120 10 170\n200 -95 -190\n";
  const MotionFile a = parse_bvh(text, "partial.bvh");
  const std::string w = write_bvh(a.skeleton, a.motion);
  EXPECT_NE(w.find("CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\n"), std::string::npos) << w;
  EXPECT_NE(w.find("CHANNELS 3 Zrotation Xrotation Yrotation\n"), std::string::npos) << w;
  const MotionFile b = parse_bvh(w, "partial-out.bvh");
  for (int f = 0; f < 3; ++f)
    for (int i = 0; i < 2; ++i)
      EXPECT_LT((local_rotation(a.skeleton.layout(i), a.motion.frame(f).data()) -
                 local_rotation(b.skeleton.layout(i), b.motion.frame(f).data())).cwiseAbs().maxCoeff(),
                1e-14);
  // Frame 0 of the child: a single Z rotation of 50 is (50, 0, 0) in ZXY.
  EXPECT_NEAR(b.motion.frame(0)[6], 50, 1e-12);
  EXPECT_NEAR(b.motion.frame(0)[7], 0, 1e-12);
  EXPECT_NEAR(b.motion.frame(0)[8], 0, 1e-12);
  // Curves never jump: frame 2's Z (-190, after 170) stays near the previous value.
  EXPECT_NEAR(b.motion.frame(2)[6], 170, 1e-9);
}

TEST(BvhWriter, AtomicFileWrite) {
  const fs::path dir = fs::temp_directory_path() / ("vtmotion-writer-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path p = dir / "out.bvh";
  write_text_file_atomic(p, "first");
  write_text_file_atomic(p, "second");
  EXPECT_EQ(read_text_file(p), "second");
  EXPECT_THROW(write_text_file_atomic(dir / "missing" / "x.bvh", "z"), Error);
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);  // no temporary left behind
  fs::remove_all(dir);
}

// ---- Every real file -------------------------------------------------------------------------------

std::vector<fs::path> shared_bvh_files() {
  std::vector<fs::path> out;
  const fs::path root = fs::path(VTMOTION_SHARED_DIR) / "data";
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return testing_data::project_bvh_files();  // no ../shared: the project's files
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file() && e.path().extension() == ".bvh") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// World positions of joints then end sites, for every frame.
std::vector<Eigen::Vector3d> all_points(const MotionFile& m) {
  std::vector<Eigen::Vector3d> out, ends;
  KinematicsWorkspace<double> ws;
  for (int f = 0; f < m.motion.frame_count; ++f) {
    forward_kinematics_fast(m.skeleton, m.motion.frame(f).data(), ws);
    end_site_positions(m.skeleton, ws, ends);
    out.insert(out.end(), ws.world_position.begin(), ws.world_position.end());
    out.insert(out.end(), ends.begin(), ends.end());
  }
  return out;
}

// End sites of the re-read file: the input's, plus one at 0 0 0 on each leaf that had none.
std::vector<Eigen::Vector3d> expected_end_sites(const Skeleton& sk, int i) {
  auto e = sk.joint(i).end_sites;
  if (e.empty() && sk.children(i).empty()) e.push_back(Eigen::Vector3d::Zero());
  return e;
}

bool position_channels_vary(const MotionFile& m, int i) {
  const Joint& j = m.skeleton.joint(i);
  const JointLayout& l = m.skeleton.layout(i);
  if (!l.has_position() || m.motion.frame_count == 0) return false;
  const Eigen::Vector3d first = local_translation(j, l, m.motion.frame(0).data());
  for (int f = 1; f < m.motion.frame_count; ++f)
    if (local_translation(j, l, m.motion.frame(f).data()) != first) return true;
  return false;
}

TEST(BvhRoundTrip, EverySharedFile) {
  const auto files = shared_bvh_files();
  if (files.empty()) GTEST_SKIP() << "no BVH files under " << VTMOTION_SHARED_DIR << "/data (shared folder absent)";
  int checked = 0, converted_rotations = 0, folded = 0, kept_positions = 0;
  double worst_all = 0, worst_zxy_all = 0;
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const MotionFile a = read_bvh(f);
    const Skeleton& sa = a.skeleton;
    const std::string text = write_bvh(sa, a.motion);
    const MotionFile b = parse_bvh(text, "written.bvh");
    const Skeleton& sb = b.skeleton;
    ASSERT_TRUE(b.warnings.empty());
    // Idempotent.
    ASSERT_EQ(write_bvh(sb, b.motion), text) << "second write differs";
    // Skeleton, up to the writer's normalisation.
    ASSERT_EQ(sb.joint_count(), sa.joint_count());
    ASSERT_EQ(b.motion.frame_count, a.motion.frame_count);
    EXPECT_EQ(b.motion.frame_time, a.motion.frame_time);
    for (int i = 0; i < sa.joint_count(); ++i) {
      const Joint& ja = sa.joint(i);
      const Joint& jb = sb.joint(i);
      ASSERT_EQ(jb.name, ja.name);
      ASSERT_EQ(jb.parent, ja.parent);
      const bool varies = position_channels_vary(a, i);
      if (ja.parent < 0) {
        EXPECT_EQ(jb.offset, Eigen::Vector3d::Zero()) << ja.name;
        EXPECT_EQ(jb.channels.size(), 6u);
      } else if (varies) {
        EXPECT_EQ(jb.offset, Eigen::Vector3d::Zero()) << ja.name;
        EXPECT_EQ(jb.channels.size(), 6u) << ja.name;
        ++kept_positions;
      } else if (sa.layout(i).has_position()) {
        // Constant position channels folded into OFFSET.
        EXPECT_EQ(jb.offset, local_translation(ja, sa.layout(i), a.motion.frame(0).data())) << ja.name;
        EXPECT_EQ(jb.channels.size(), 3u) << ja.name;
        ++folded;
      } else {
        EXPECT_EQ(jb.offset, ja.offset) << ja.name;
        EXPECT_EQ(jb.channels.size(), 3u) << ja.name;
      }
      EXPECT_EQ(jb.end_sites, expected_end_sites(sa, i)) << ja.name;
      // Rotation channels bit-identical where the order is preserved.
      const auto order = sa.rotation_order(i);
      if (order) {
        ASSERT_EQ(sb.rotation_order(i), order) << ja.name;
        const JointLayout& la = sa.layout(i);
        const JointLayout& lb = sb.layout(i);
        for (int fr = 0; fr < a.motion.frame_count; ++fr)
          for (int k = 0; k < 3; ++k)
            ASSERT_EQ(b.motion.frame(fr)[lb.rotation_channel[k]], a.motion.frame(fr)[la.rotation_channel[k]])
                << ja.name << " frame " << fr;
      } else if (sa.layout(i).rotation_count > 0) {
        ++converted_rotations;
      }
    }
    // World positions of all joints and end sites (the re-read file has extra end sites on leaves
    // that had none; those sit on their joint).
    const std::vector<Eigen::Vector3d> pa = all_points(a), pb = all_points(b);
    const double height = std::max(sa.rest_height(), 1e-12);
    size_t ka = 0, kb = 0;
    double worst = 0;
    for (int fr = 0; fr < a.motion.frame_count; ++fr) {
      const size_t base_a = ka;
      for (int i = 0; i < sa.joint_count(); ++i, ++ka, ++kb)
        worst = std::max(worst, (pa[ka] - pb[kb]).norm() / (height + pa[ka].norm()));
      for (int i = 0; i < sa.joint_count(); ++i) {
        for (size_t e = 0; e < sa.joint(i).end_sites.size(); ++e, ++ka, ++kb)
          worst = std::max(worst, (pa[ka] - pb[kb]).norm() / (height + pa[ka].norm()));
        if (sa.joint(i).end_sites.empty() && sa.children(i).empty()) {
          worst = std::max(worst, (pb[kb] - pa[base_a + i]).norm() / (height + pa[base_a + i].norm()));
          ++kb;
        }
      }
    }
    ASSERT_EQ(ka, pa.size());
    ASSERT_EQ(kb, pb.size());
    EXPECT_LE(worst, 1e-9) << "world positions differ";
    // --order ZXY: every joint rewritten; same positions to 1e-9 of the height.
    BvhWriteOptions zxy;
    zxy.order = EulerOrder::ZXY;
    const std::string text_zxy = write_bvh(sa, a.motion, zxy);
    const MotionFile c = parse_bvh(text_zxy, "zxy.bvh");
    for (int i = 0; i < c.skeleton.joint_count(); ++i) ASSERT_EQ(c.skeleton.rotation_order(i), EulerOrder::ZXY);
    EXPECT_EQ(write_bvh(c.skeleton, c.motion, zxy), text_zxy) << "ZXY rewrite is not idempotent";
    const std::vector<Eigen::Vector3d> pc = all_points(c);
    ASSERT_EQ(pc.size(), pb.size());
    double worst_zxy = 0;
    for (size_t k = 0; k < pb.size(); ++k) worst_zxy = std::max(worst_zxy, (pb[k] - pc[k]).norm());
    EXPECT_LE(worst_zxy, 1e-9 * height) << "after --order ZXY (height " << height << ")";
    worst_all = std::max(worst_all, worst);
    worst_zxy_all = std::max(worst_zxy_all, worst_zxy / height);
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(files.size()));
  EXPECT_GT(folded, 0);          // Bandai Namco / Geno: constant child position channels
  EXPECT_GT(kept_positions, 0);  // Elephant: animated child position channels
  RecordProperty("folded", folded);
  RecordProperty("kept_positions", kept_positions);
  RecordProperty("converted_rotations", converted_rotations);
  std::printf("round trip: %d files, worst relative position difference %.3g; after --order ZXY %.3g of the height\n",
              checked, worst_all, worst_zxy_all);
}

}  // namespace
}  // namespace vtmotion
