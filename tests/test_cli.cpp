// The command-line tool, run as a separate process (VTMOTION_CLI is the built binary).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_data.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/kinematics.hpp"

namespace vtmotion {
namespace {

namespace fs = std::filesystem;

struct Result {
  int status = -1;  // exit code
  std::string out, err;
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vtmotion-cli-test-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `vtmotion ARGS`, capturing stdout and stderr.
  Result run(const std::string& args) const {
    const fs::path err = dir_ / "stderr.txt";
    const std::string cmd = quote(VTMOTION_CLI) + " " + args + " 2>" + quote(err.string());
    Result r;
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[65536];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    const int st = ::pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.err = read_text_file(err);
    return r;
  }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  fs::path dir_;
};

const char* kFile =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "\tOFFSET 0 0 0\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "\tJOINT Chest\n"
    "\t{\n"
    "\t\tOFFSET 0 5.5 0\n"
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 3 0\n"
    "\t\t}\n"
    "\t}\n"
    "\tJOINT Leg\n"
    "\t{\n"
    "\t\tOFFSET 1 -2 0.25\n"
    "\t\tCHANNELS 3 Xrotation Yrotation Zrotation\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 -4 0\n"
    "\t\t}\n"
    "\t}\n"
    "}\n"
    "MOTION\n"
    "Frames: 4\n"
    "Frame Time: 0.025\n"
    "0 10 0 0 0 0 0 0 0 0 0 0\n"
    "1 10 0 90 0 0 30 0 0 0 0 45\n"
    "2 10 0 0 90 0 0 0 10 -20 0 0\n"
    "3 10 0 0 0 90 0 0 0 0 0 0\n";

TEST_F(Cli, InfoJson) {
  const fs::path f = write("walk.bvh", kFile);
  const Result r = run("info " + quote(f.string()) + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 4);
  EXPECT_EQ(j["frame_time"].get<double>(), 0.025);
  ASSERT_EQ(j["joints"].size(), 3u);
  EXPECT_EQ(j["joints"][0]["name"], "Hips");
  EXPECT_TRUE(j["joints"][0]["parent"].is_null());
  EXPECT_EQ(j["joints"][1]["name"], "Chest");
  EXPECT_EQ(j["joints"][1]["parent"], "Hips");
  EXPECT_EQ(j["joints"][2]["parent"], "Hips");
  EXPECT_EQ(j["joints"][1]["offset"], nlohmann::json::array({0.0, 5.5, 0.0}));
  EXPECT_EQ(j["joints"][2]["offset"], nlohmann::json::array({1.0, -2.0, 0.25}));
  EXPECT_EQ(j["joints"][0]["channels"],
            nlohmann::json::array({"Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"}));
  EXPECT_EQ(j["joints"][2]["channels"], nlohmann::json::array({"Xrotation", "Yrotation", "Zrotation"}));
  EXPECT_TRUE(j["warnings"].empty());
  // People's table.
  const Result t = run("info " + quote(f.string()));
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("frames      4"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("Chest"), std::string::npos);
}

TEST_F(Cli, InfoJsonOnARealFile) {
  const fs::path f = testing_data::data_file("cmu-mb/02_01.bvh");  // or examples/02_01.bvh, identical
  if (!fs::exists(f)) GTEST_SKIP() << "shared data absent: " << f;
  const Result r = run("info --json " + quote(f.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const MotionFile m = read_bvh(f);
  EXPECT_EQ(j["frames"], m.motion.frame_count);
  EXPECT_EQ(j["frame_time"].get<double>(), m.motion.frame_time);
  ASSERT_EQ(j["joints"].size(), static_cast<size_t>(m.skeleton.joint_count()));
  for (int i = 0; i < m.skeleton.joint_count(); ++i) {
    const Joint& jt = m.skeleton.joint(i);
    const auto& o = j["joints"][i];
    EXPECT_EQ(o["name"], jt.name);
    if (jt.parent < 0)
      EXPECT_TRUE(o["parent"].is_null());
    else
      EXPECT_EQ(o["parent"], m.skeleton.joint(jt.parent).name);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(o["offset"][a].get<double>(), jt.offset[a]);
    ASSERT_EQ(o["channels"].size(), jt.channels.size());
    for (size_t k = 0; k < jt.channels.size(); ++k) EXPECT_EQ(o["channels"][k], std::string(to_string(jt.channels[k])));
  }
}

TEST_F(Cli, PositionsFrameRange) {
  const fs::path f = write("walk.bvh", kFile);
  const fs::path out = dir_ / "pos.csv";
  const Result r = run("positions " + quote(f.string()) + " --frames 1:3 -o " + quote(out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string csv = read_text_file(out);
  // Also to standard output, the same text.
  const Result s = run("positions " + quote(f.string()) + " --frames 1:3");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_EQ(s.out, csv);
  std::istringstream in(csv);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "frame,joint,x,y,z");
  const MotionFile m = parse_bvh(kFile, "walk.bvh");
  std::vector<std::string> rows;
  while (std::getline(in, line)) rows.push_back(line);
  ASSERT_EQ(rows.size(), 2u * m.skeleton.joint_count());
  KinematicsWorkspace<double> ws;
  size_t k = 0;
  for (int fr = 1; fr <= 2; ++fr) {
    forward_kinematics_fast(m.skeleton, m.motion.frame(fr).data(), ws);
    for (int i = 0; i < m.skeleton.joint_count(); ++i, ++k) {
      std::istringstream row(rows[k]);
      std::string field[5];
      for (auto& x : field) std::getline(row, x, ',');
      EXPECT_EQ(field[0], std::to_string(fr)) << rows[k];
      EXPECT_EQ(field[1], m.skeleton.joint(i).name) << rows[k];
      for (int a = 0; a < 3; ++a) EXPECT_EQ(std::stod(field[2 + a]), ws.world_position[i][a]) << rows[k];
    }
  }
  // Hand check of frame 1: Hips at (1, 10, 0) turned 90 about Z, so Chest (OFFSET 0 5.5 0) is at (-4.5, 10, 0).
  EXPECT_EQ(rows[1], "1,Chest,-4.5,10,0");
  // Bad ranges are errors with a message, not crashes.
  const Result bad = run("positions " + quote(f.string()) + " --frames 3:9");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find("frame range"), std::string::npos) << bad.err;
  EXPECT_NE(run("positions " + quote(f.string()) + " --frames x").status, 0);
}

TEST_F(Cli, ConvertBadFileFailsAndWritesNothing) {
  std::string text = kFile;
  text.replace(text.find("2 10 0 0 90"), 11, "2 10 0 0 nan");  // line 30, column 10
  const fs::path bad = write("bad.bvh", text);
  const fs::path out = dir_ / "out.bvh";
  const Result r = run("convert " + quote(bad.string()) + " -o " + quote(out.string()));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find(bad.string() + ":30:10:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("non-finite"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // An existing output is left as it was.
  { std::ofstream(out) << "precious"; }
  const Result again = run("convert " + quote(bad.string()) + " -o " + quote(out.string()));
  EXPECT_NE(again.status, 0);
  EXPECT_EQ(read_text_file(out), "precious");
  // Nothing else was left in the folder (no temporary files).
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"bad.bvh", "out.bvh", "stderr.txt"}));
  // A missing input likewise.
  const Result missing = run("convert " + quote((dir_ / "nope.bvh").string()) + " -o " + quote(out.string()));
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.err.find("nope.bvh"), std::string::npos) << missing.err;
  EXPECT_EQ(read_text_file(out), "precious");
}

TEST_F(Cli, AnglesCalibratedNeedsAStandingPoseAndWritesNothingOtherwise) {
  // This two-leg toy has no LeftUpLeg/RightUpLeg: no body frame, so no calibration; the raw angles work.
  const fs::path in = write("toy.bvh", kFile);
  const fs::path out = dir_ / "angles.csv";
  const Result r = run("angles " + quote(in.string()) + " --calibrated -o " + quote(out.string()));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("--calibrated: LeftUpLeg, RightUpLeg and Head, Neck or Spine1 are not all mapped"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run("angles " + quote(in.string()) + " -o " + quote(out.string())).status, 0);
  EXPECT_TRUE(fs::exists(out));
}

TEST_F(Cli, ConvertWritesWhatTheLibraryWrites) {
  const fs::path f = write("walk.bvh", kFile);
  const fs::path out = dir_ / "out.bvh";
  const Result r = run("convert " + quote(f.string()) + " -o " + quote(out.string()) + " --order ZXY --frames 0:4:2");
  ASSERT_EQ(r.status, 0) << r.err;
  const MotionFile m = parse_bvh(kFile, "walk.bvh");
  BvhWriteOptions o;
  o.order = EulerOrder::ZXY;
  o.frames = FrameRange{0, 4, 2};
  EXPECT_EQ(read_text_file(out), write_bvh(m.skeleton, m.motion, o));
  const Result bad_order = run("convert " + quote(f.string()) + " -o " + quote(out.string()) + " --order XXY");
  EXPECT_NE(bad_order.status, 0);
  EXPECT_NE(bad_order.err.find("--order"), std::string::npos) << bad_order.err;
}

// Subcommand names from `vtmotion --help` (CLI11 lists them under "Subcommands:").
std::vector<std::string> subcommands(const std::string& help) {
  std::vector<std::string> names;
  std::istringstream in(help);
  std::string line;
  bool in_list = false;
  while (std::getline(in, line)) {
    if (line.rfind("Subcommands:", 0) == 0 || line.rfind("SUBCOMMANDS:", 0) == 0) {
      in_list = true;
      continue;
    }
    if (!in_list) continue;
    if (line.size() < 3 || line[0] != ' ') {
      if (!names.empty()) break;
      continue;
    }
    std::istringstream w(line);
    std::string name;
    w >> name;
    if (!name.empty()) names.push_back(name);
  }
  return names;
}

TEST_F(Cli, HelpForEverySubcommand) {
  const Result top = run("--help");
  ASSERT_EQ(top.status, 0) << top.err;
  const auto names = subcommands(top.out);
  ASSERT_GE(names.size(), 3u) << top.out;
  for (const char* must : {"convert", "info", "positions"})
    EXPECT_NE(std::find(names.begin(), names.end(), must), names.end()) << must;
  for (const auto& n : names) {
    const Result h = run(n + " --help");
    EXPECT_EQ(h.status, 0) << n << ": " << h.err;
    EXPECT_NE(h.out.find("Usage:"), std::string::npos) << n << ":\n" << h.out;
    EXPECT_NE(h.out.find(n), std::string::npos) << n;
    EXPECT_NE(h.out.find("--help"), std::string::npos) << n;
    EXPECT_GT(h.out.size(), 100u) << n << " has no description:\n" << h.out;
  }
  EXPECT_NE(run("").status, 0);                 // a subcommand is required
  EXPECT_NE(run("no-such-command").status, 0);
  EXPECT_NE(run("info").status, 0);             // FILE is required
  const Result conv = run("convert --help");
  EXPECT_NE(conv.out.find("three.js"), std::string::npos) << "--sanitize-names must say why";
}

}  // namespace
}  // namespace vtmotion
