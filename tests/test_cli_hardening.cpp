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

}  // namespace
}  // namespace vtmotion
