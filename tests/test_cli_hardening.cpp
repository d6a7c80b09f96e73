// The command-line tool against inputs and arguments a new user or an adversary gives it: frame steps,
// exit codes, outputs that are inputs, write errors, CSV quoting, names that are not UTF-8, model limits.
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "vtmotion/bvh.hpp"

namespace vtmotion {
namespace {

namespace fs = std::filesystem;
using test::CliTest;

// Three joints, 6 frames at 1/120 s; `leg` names the second child.
std::string small_bvh(const std::string& leg = "Leg", int frames = 6) {
  std::string s =
      "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "\tJOINT Chest\n\t{\n\t\tOFFSET 0 5.5 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
      "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 3 0\n\t\t}\n\t}\n"
      "\tJOINT " + leg + "\n\t{\n\t\tOFFSET 1 -2 0.25\n\t\tCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 -4 0\n\t\t}\n\t}\n}\n"
      "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: 0.008333333\n";
  for (int f = 0; f < frames; ++f) s += std::to_string(f) + " 10 0 " + std::to_string(5 * f) + " 0 0 0 0 0 0 0 0\n";
  return s;
}

using CliHardening = CliTest;

TEST_F(CliHardening, ConvertFrameStepMultipliesTheFrameTime) {
  const fs::path in = write("in.bvh", small_bvh("Leg", 6));
  const fs::path out = dir_ / "out.bvh";
  const auto r = run("convert " + q(in) + " -o " + q(out) + " --frames 1:6:2");
  ASSERT_EQ(r.status, 0) << r.err;
  const MotionFile m = read_bvh(out);
  ASSERT_EQ(m.motion.frame_count, 3);  // frames 1, 3, 5
  EXPECT_DOUBLE_EQ(m.motion.frame_time, 2 * 0.008333333);
  EXPECT_DOUBLE_EQ(m.motion.frame(1)[0], 3.0);  // the root's X position is the frame number
  // Without a step the frame time is kept.
  ASSERT_EQ(run("convert " + q(in) + " -o " + q(out) + " --frames 1:6").status, 0);
  EXPECT_DOUBLE_EQ(read_bvh(out).motion.frame_time, 0.008333333);
}

// Every command-line mistake exits with 2 and a short message; CLI11's own codes (105, 106, 109, 114...)
// never leak. Bad input files exit with 1.
TEST_F(CliHardening, UsageErrorsExitWithTwo) {
  const fs::path f = write("in.bvh", small_bvh());
  const std::string file = q(f);
  const std::vector<std::string> usage = {
      "",                                         // no command
      "nosuchcmd",                                // unknown command
      "info",                                     // FILE is required
      "info " + file + " --bogus",                // unknown option
      "info " + file + " a b",                    // too many arguments
      "check " + file + " --worst -1",            // out of range
      "check " + file + " --worst abc",           // not a number
      "check " + file + " --mass 2",              // out of range
      "learn " + file + " -o m.json --bin abc",   // not a number
      "learn " + file + " -o m.json --shard 3",   // malformed
      "convert " + file + " -o x.bvh --frames 3", // malformed range
      "convert " + file + " -o x.bvh --order QXZ",
      "positions " + file + " --frames 0:2:1",    // no step here
      "render " + file + " -o x.svg --views top",
      "refs " + file + " --table nosuch",
      "plot -o d --model-mass 0",
  };
  for (const auto& args : usage) {
    const auto r = run(args);
    EXPECT_EQ(r.status, 2) << "vtmotion " << args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << "vtmotion " << args << "\n" << r.err;
    EXPECT_LT(r.err.size(), 400u) << "vtmotion " << args << "\n" << r.err;
  }
  // The range is said briefly, not with DBL_MAX's 309 digits.
  const auto worst = run("check " + file + " --worst -1");
  EXPECT_NE(worst.err.find("must be 0 or more, not -1"), std::string::npos) << worst.err;
  // An unknown command is named, and the commands are listed.
  const auto unknown = run("nosuchcmd");
  EXPECT_NE(unknown.err.find("unknown command 'nosuchcmd'"), std::string::npos) << unknown.err;
  for (const char* c : {"angles", "check", "convert", "info", "learn", "merge", "plot", "positions", "refs", "render", "validate"})
    EXPECT_NE(unknown.err.find(c), std::string::npos) << c << " not listed: " << unknown.err;
  // Help and version still exit 0.
  EXPECT_EQ(run("--help").status, 0);
  EXPECT_EQ(run("--version").status, 0);
  EXPECT_EQ(run("info --help").status, 0);
  // A bad or missing input file is not bad usage: 1, with the location.
  const fs::path bad = write("bad.bvh", "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 nope 0\n");
  const auto b = run("info " + q(bad));
  EXPECT_EQ(b.status, 1) << b.err;
  EXPECT_NE(b.err.find("bad.bvh:4:"), std::string::npos) << b.err;
  EXPECT_EQ(run("info " + q(dir_ / "missing.bvh")).status, 1);
}

}  // namespace
}  // namespace vtmotion
