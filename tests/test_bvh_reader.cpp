// BVH reader on the variations real files have, and on every real file in shared/data.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "test_data.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/kinematics.hpp"

namespace vtmotion {
namespace {

namespace fs = std::filesystem;
using C = Channel;

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
  return s;
}

// Six joints, one per rotation order, with 6, 3 and 0 channels and position channels below the root.
const char* kSixOrders =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "\tOFFSET 0 0 0\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation\n"
    "\tJOINT A\n"
    "\t{\n"
    "\t\tOFFSET 1 0 0\n"
    "\t\tCHANNELS 3 Xrotation Zrotation Yrotation\n"
    "\t\tJOINT B\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 1 0\n"
    "\t\t\tCHANNELS 3 Yrotation Xrotation Zrotation\n"
    "\t\t\tJOINT Fixed\n"
    "\t\t\t{\n"
    "\t\t\t\tOFFSET 0 0 1\n"
    "\t\t\t\tCHANNELS 0\n"
    "\t\t\t\tEnd Site\n"
    "\t\t\t\t{\n"
    "\t\t\t\t\tOFFSET 0 0 0.5\n"
    "\t\t\t\t}\n"
    "\t\t\t}\n"
    "\t\t}\n"
    "\t}\n"
    "\tJOINT C\n"
    "\t{\n"
    "\t\tOFFSET -1 0 0\n"
    "\t\tCHANNELS 6 Zposition Yposition Xposition Yrotation Zrotation Xrotation\n"
    "\t\tJOINT D\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 -1 0\n"
    "\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\t\tJOINT E\n"
    "\t\t\t{\n"
    "\t\t\t\tOFFSET 0 -1 0\n"
    "\t\t\t\tCHANNELS 3 Zrotation Yrotation Xrotation\n"
    "\t\t\t\tEnd Site\n"
    "\t\t\t\t{\n"
    "\t\t\t\t\tOFFSET 0 -0.5 0\n"
    "\t\t\t\t}\n"
    "\t\t\t}\n"
    "\t\t}\n"
    "\t}\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.0333333\n"
    "1 2 3 10 20 30 11 21 31 12 22 32 -1 0.5 0.25 13 23 33 14 24 34 15 25 35\n"
    "4 5 6 40 50 60 41 51 61 42 52 62 -2 0.5 0.75 43 53 63 44 54 64 45 55 65\n";

void expect_same(const MotionFile& a, const MotionFile& b) {
  ASSERT_EQ(a.skeleton.joint_count(), b.skeleton.joint_count());
  for (int i = 0; i < a.skeleton.joint_count(); ++i) {
    const Joint& x = a.skeleton.joint(i);
    const Joint& y = b.skeleton.joint(i);
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.offset, y.offset);
    EXPECT_EQ(x.channels, y.channels);
    EXPECT_EQ(x.end_sites, y.end_sites);
  }
  EXPECT_EQ(a.motion.frame_count, b.motion.frame_count);
  EXPECT_EQ(a.motion.frame_time, b.motion.frame_time);
  EXPECT_EQ(a.motion.values, b.motion.values);
}

TEST(BvhReader, SixOrdersInOneFile) {
  const MotionFile m = parse_bvh(kSixOrders, "six.bvh");
  const Skeleton& sk = m.skeleton;
  ASSERT_EQ(sk.joint_count(), 7);
  const char* names[] = {"Hips", "A", "B", "Fixed", "C", "D", "E"};
  const int parents[] = {-1, 0, 1, 2, 0, 4, 5};
  const int firsts[] = {0, 6, 9, 12, 12, 18, 21};
  const std::optional<EulerOrder> orders[] = {EulerOrder::XYZ, EulerOrder::XZY, EulerOrder::YXZ, std::nullopt,
                                              EulerOrder::YZX, EulerOrder::ZXY, EulerOrder::ZYX};
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(sk.joint(i).name, names[i]);
    EXPECT_EQ(sk.parent(i), parents[i]) << names[i];
    EXPECT_EQ(sk.joint(i).first_channel, firsts[i]) << names[i];
    EXPECT_EQ(sk.rotation_order(i), orders[i]) << names[i];
  }
  EXPECT_EQ(sk.channel_count(), 24);
  EXPECT_EQ(sk.joint(4).channels,
            (std::vector<Channel>{C::Zposition, C::Yposition, C::Xposition, C::Yrotation, C::Zrotation, C::Xrotation}));
  EXPECT_EQ(sk.joint(3).channels.size(), 0u);
  EXPECT_EQ(sk.joint(1).offset, Eigen::Vector3d(1, 0, 0));
  ASSERT_EQ(sk.joint(3).end_sites.size(), 1u);
  EXPECT_EQ(sk.joint(3).end_sites[0], Eigen::Vector3d(0, 0, 0.5));
  EXPECT_EQ(sk.joint(6).end_sites[0], Eigen::Vector3d(0, -0.5, 0));
  EXPECT_TRUE(sk.joint(5).end_sites.empty());
  EXPECT_EQ(m.motion.frame_count, 2);
  EXPECT_EQ(m.motion.channel_count, 24);
  EXPECT_EQ(m.motion.frame_time, 0.0333333);
  EXPECT_EQ(m.motion.frame(1)[0], 4);
  EXPECT_EQ(m.motion.frame(1)[23], 65);
  EXPECT_EQ(m.motion.frame(0)[14], 0.25);
  EXPECT_TRUE(m.warnings.empty());
  // Each joint's local rotation is the product in its listed order.
  const double* row = m.motion.frame(0).data();
  for (int i = 0; i < 7; ++i) {
    if (!orders[i]) continue;
    const auto& l = sk.layout(i);
    const Eigen::Vector3d a(row[l.rotation_channel[0]], row[l.rotation_channel[1]], row[l.rotation_channel[2]]);
    EXPECT_LT((local_rotation(l, row) - euler_to_matrix<double>(*orders[i], a)).cwiseAbs().maxCoeff(), 1e-15) << names[i];
  }
  // Position channels on C (a non-root joint, listed Z Y X) replace its OFFSET: (0.25, 0.5, -1).
  EXPECT_EQ(local_translation(sk.joint(4), sk.layout(4), row), Eigen::Vector3d(0.25, 0.5, -1));
  KinematicsWorkspace<double> ws;
  forward_kinematics_fast(sk, row, ws);
  const Eigen::Vector3d c_world = Eigen::Vector3d(1, 2, 3) + euler_to_matrix<double>(EulerOrder::XYZ, Eigen::Vector3d(10, 20, 30)) *
                                                               Eigen::Vector3d(0.25, 0.5, -1);
  EXPECT_LT((ws.world_position[4] - c_world).norm(), 1e-13);
}

TEST(BvhReader, LineEndsTabsBomTrailingSpace) {
  const MotionFile lf = parse_bvh(kSixOrders, "lf.bvh");
  // CRLF everywhere.
  expect_same(lf, parse_bvh(replace_all(kSixOrders, "\n", "\r\n"), "crlf.bvh"));
  // UTF-8 byte-order mark.
  expect_same(lf, parse_bvh(std::string("\xEF\xBB\xBF") + kSixOrders, "bom.bvh"));
  // Spaces instead of tabs, tabs between numbers and keywords, several blanks.
  std::string t = replace_all(kSixOrders, "\t", "  ");
  t = replace_all(t, " ", " \t ");
  expect_same(lf, parse_bvh(t, "tabs.bvh"));
  // Trailing whitespace on every line, and trailing empty rows at the end (with and without CRLF).
  std::string trailing = replace_all(kSixOrders, "\n", " \t \n") + "\n\n   \n";
  const MotionFile tr = parse_bvh(trailing, "trailing.bvh");
  expect_same(lf, tr);
  EXPECT_TRUE(tr.warnings.empty());
  expect_same(lf, parse_bvh(replace_all(trailing, "\n", "\r\n"), "trailing-crlf.bvh"));
  // No newline after the last row.
  std::string no_final(kSixOrders);
  no_final.pop_back();
  expect_same(lf, parse_bvh(no_final, "nofinal.bvh"));
  // An empty line between header lines and before the motion rows.
  expect_same(lf, parse_bvh(replace_all(replace_all(kSixOrders, "MOTION\n", "\nMOTION\n\n"), "0.0333333\n", "0.0333333\n\n"), "blank.bvh"));
}

TEST(BvhReader, ExponentNotationAndSigns) {
  std::string t = kSixOrders;
  t = replace_all(t, "OFFSET 1 0 0", "OFFSET 1e0 -0.0E+00 +0");
  t = replace_all(t, "OFFSET 0 0 0.5", "OFFSET 0 0 5E-1");
  t = replace_all(t, "1 2 3 10 20 30", "1.0e0 +2 3.000000e+00 1e1 2.0E1 30.");
  t = replace_all(t, "-1 0.5 0.25", "-1e+0 .5 2.5e-1");
  expect_same(parse_bvh(kSixOrders, "a.bvh"), parse_bvh(t, "b.bvh"));
  const MotionFile tiny = parse_bvh(replace_all(kSixOrders, "4 5 6 40", "4 5 6 1.5e-300"), "tiny.bvh");
  EXPECT_EQ(tiny.motion.frame(1)[3], 1.5e-300);
}

TEST(BvhReader, BraceOnTheSameLine) {
  std::string t = replace_all(kSixOrders, "\n\t{\n", " {\n");
  t = replace_all(t, "\n\t\t{\n", " {\n");
  t = replace_all(t, "\n\t\t\t{\n", "{\n");  // no space before the brace either
  t = replace_all(t, "\n\t\t\t\t{\n", " {\n");
  t = replace_all(t, "ROOT Hips\n{\n", "ROOT Hips {\n");
  ASSERT_EQ(t.find("\n\t{"), std::string::npos);
  const MotionFile a = parse_bvh(kSixOrders, "a.bvh");
  const MotionFile b = parse_bvh(t, "b.bvh");
  expect_same(a, b);
  EXPECT_EQ(b.skeleton.joint(2).name, "B");  // not "B{"
}

TEST(BvhReader, CaseOfKeywordsAndNamesWithSpaces) {
  std::string t = replace_all(kSixOrders, "JOINT D", "JOINT Left Knee");
  t = replace_all(t, "HIERARCHY", "hierarchy");
  t = replace_all(t, "Frame Time:", "Frame Time :");
  const MotionFile m = parse_bvh(t, "case.bvh");
  EXPECT_EQ(m.skeleton.joint(5).name, "Left Knee");
  EXPECT_EQ(m.motion.frame_time, 0.0333333);
  // "Frames :" with a blank before the colon, and a tab after it (test_mocapbank.bvh has "Frames:\t").
  const MotionFile f = parse_bvh(replace_all(kSixOrders, "Frames: 2", "Frames :\t2"), "frames.bvh");
  EXPECT_EQ(f.motion.frame_count, 2);
}

TEST(BvhReader, ZeroFramesAndZeroChannels) {
  const std::string hier = std::string(kSixOrders).substr(0, std::string(kSixOrders).find("Frames:"));
  const MotionFile z = parse_bvh(hier + "Frames: 0\nFrame Time: 0.01\n", "zero.bvh");
  EXPECT_EQ(z.motion.frame_count, 0);
  EXPECT_TRUE(z.motion.values.empty());
  const MotionFile nc = parse_bvh(
      "HIERARCHY\nROOT a\n{\nOFFSET 1 2 3\nCHANNELS 0\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 0\nFrame Time: 0.5\n", "nc.bvh");
  EXPECT_EQ(nc.skeleton.channel_count(), 0);
  EXPECT_EQ(nc.skeleton.rest_positions()[0], Eigen::Vector3d(1, 2, 3));
}

TEST(BvhReader, MissingFileIsAParseErrorWithoutLine) {
  try {
    read_bvh("/nonexistent/dir/x.bvh");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().line, 0);
    EXPECT_EQ(e.where().file, "/nonexistent/dir/x.bvh");
    EXPECT_NE(e.message().find("cannot open"), std::string::npos) << e.what();
  }
}

// All *.bvh files under shared/data.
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

// Independent count of motion rows: non-blank lines after the "Frame Time" line; also the first row's
// numbers by strtod.
struct RowCount {
  int rows = 0;
  int declared = -1;
  std::vector<double> first_row;
};
RowCount count_rows(const std::string& text) {
  RowCount rc;
  std::istringstream in(text);
  std::string line;
  bool in_motion = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto b = line.find_first_not_of(" \t");
    if (b == std::string::npos) continue;
    const std::string s = line.substr(b);
    if (!in_motion) {
      if (s.rfind("Frames:", 0) == 0) rc.declared = std::atoi(s.c_str() + 7);
      if (s.rfind("Frame Time", 0) == 0) in_motion = true;
      continue;
    }
    if (rc.rows == 0) {
      const char* p = s.c_str();
      char* e = nullptr;
      for (double v = std::strtod(p, &e); e != p; v = std::strtod(p, &e)) {
        rc.first_row.push_back(v);
        p = e;
      }
    }
    ++rc.rows;
  }
  return rc;
}

TEST(BvhReader, EverySharedFileLoads) {
  const auto files = shared_bvh_files();
  if (files.empty()) GTEST_SKIP() << "no BVH files under " << VTMOTION_SHARED_DIR << "/data (shared folder absent)";
  const bool shared = testing_data::have_shared_data();
  EXPECT_GE(files.size(), shared ? 100u : 8u);  // the project's: 4 examples, 4 synthetic rigs
  long long frames = 0;
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const std::string text = read_text_file(f);
    MotionFile m;
    BvhReadOptions as_written;  // the values as the file writes them (auto adds iClone's root OFFSET)
    as_written.root_offset = RootOffset::replace;
    ASSERT_NO_THROW(m = parse_bvh(text, f.string(), as_written)) << f;
    const RowCount rc = count_rows(text);
    EXPECT_EQ(m.motion.frame_count, rc.rows);
    EXPECT_EQ(m.motion.frame_count, rc.declared);
    EXPECT_TRUE(m.warnings.empty());
    EXPECT_EQ(m.source, f.string());
    ASSERT_EQ(m.motion.values.size(), static_cast<size_t>(m.motion.frame_count) * m.skeleton.channel_count());
    ASSERT_EQ(rc.first_row.size(), static_cast<size_t>(m.skeleton.channel_count()));
    for (size_t c = 0; c < rc.first_row.size(); ++c) ASSERT_EQ(m.motion.frame(0)[c], rc.first_row[c]) << c;
    EXPECT_GT(m.motion.frame_time, 0.0);
    EXPECT_LT(m.motion.frame_time, 0.1);
    EXPECT_GT(m.skeleton.rest_height(), 0.0);
    // The last frame's positions are finite.
    KinematicsWorkspace<double> ws;
    forward_kinematics_fast(m.skeleton, m.motion.frame(m.motion.frame_count - 1).data(), ws);
    for (const auto& p : ws.world_position) ASSERT_TRUE(p.allFinite());
    frames += m.motion.frame_count;
  }
  EXPECT_GT(frames, shared ? 58000 : 1900);  // examples 1,437 frames, synthetic rigs 4 x 120
}

TEST(BvhReader, SharedFileFacts) {
  const fs::path d = fs::path(VTMOTION_SHARED_DIR) / "data";
  if (!fs::exists(d / "other-rigs/samba_dancing.bvh")) GTEST_SKIP() << "shared data absent";
  // Facts from shared/data/other-rigs/README.md.
  const MotionFile samba = read_bvh(d / "other-rigs/samba_dancing.bvh");
  EXPECT_EQ(samba.skeleton.joint_count(), 53);
  EXPECT_EQ(samba.motion.frame_count, 717);
  int counts[6] = {};
  for (int i = 1; i < samba.skeleton.joint_count(); ++i) ++counts[static_cast<int>(*samba.skeleton.rotation_order(i))];
  EXPECT_EQ(counts[static_cast<int>(EulerOrder::XYZ)], 14);
  EXPECT_EQ(counts[static_cast<int>(EulerOrder::ZXY)], 34);
  EXPECT_EQ(counts[static_cast<int>(EulerOrder::XZY)], 2);
  EXPECT_EQ(counts[static_cast<int>(EulerOrder::ZYX)], 2);
  EXPECT_EQ(samba.skeleton.rotation_order(0), EulerOrder::YXZ);
  const MotionFile mocapbank = read_bvh(d / "other-rigs/test_mocapbank.bvh");  // CRLF, "Frames:\t"
  EXPECT_EQ(mocapbank.skeleton.joint_count(), 19);
  EXPECT_EQ(mocapbank.motion.frame_count, 455);
  const MotionFile geno = read_bvh(d / "other-rigs/Geno_stance.bvh");
  EXPECT_EQ(geno.skeleton.joint_count(), 75);
  EXPECT_EQ(geno.skeleton.channel_count(), 75 * 6);
  EXPECT_EQ(geno.motion.frame_count, 2);
  int ends = 0;
  for (const auto& j : geno.skeleton.joints()) ends += static_cast<int>(j.end_sites.size());
  EXPECT_EQ(ends, 21);
  const MotionFile malcolm = read_bvh(d / "other-rigs/Malcolm_Gangnam-Style.bvh");
  EXPECT_EQ(malcolm.skeleton.joint(0).name, "mixamorig:Hips");
  EXPECT_EQ(malcolm.skeleton.joint(0).offset, Eigen::Vector3d(0, 201.63942, 0));
  // Replace, not add: the Hips sit near y = 200, not 400.
  KinematicsWorkspace<double> ws;
  forward_kinematics_fast(malcolm.skeleton, malcolm.motion.frame(0).data(), ws);
  EXPECT_GT(ws.world_position[0].y(), 150);
  EXPECT_LT(ws.world_position[0].y(), 250);
}

}  // namespace
}  // namespace vtmotion
