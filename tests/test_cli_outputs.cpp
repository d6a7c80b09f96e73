// What the commands write: an output never overwrites an input or another output (the same file through
// any spelling or link), usage mistakes exit 2 before any work, and bench survives motions that cannot be
// retargeted. Each runs the built binary (VTMOTION_TEST_CLI runs them against another build).
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "vtmotion/benchmark.hpp"
#include "vtmotion/bvh.hpp"

namespace vtmotion {
namespace {

namespace fs = std::filesystem;
using test::CliResult;
using test::CliTest;

const fs::path kExamples = fs::path(VTMOTION_SOURCE_DIR) / "examples";

// Frames 1 to `frames` of the CMU walk (examples/02_01.bvh), a valid humanoid clip small enough to retarget fast.
MotionFile walk_clip(int frames) {
  MotionFile m = read_bvh(kExamples / "02_01.bvh");
  Motion cut;
  cut.channel_count = m.motion.channel_count;
  cut.frame_time = m.motion.frame_time;
  for (int f = 1; f <= frames; ++f) {
    const auto row = m.motion.frame(f);
    cut.values.insert(cut.values.end(), row.begin(), row.end());
    ++cut.frame_count;
  }
  m.motion = std::move(cut);
  return m;
}

class CliOutputs : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    walk_ = dir_ / "walk.bvh";
    put_walk(walk_, 12);
    walk_text_ = read_text_file(walk_);
  }
  void put_walk(const fs::path& path, int frames) const {
    fs::create_directories(path.parent_path());
    const MotionFile m = walk_clip(frames);
    write_text_file_atomic(path, write_bvh(m.skeleton, m.motion));
  }
  // `retarget walk.bvh --scale all=1.1 --method copy REST`, run in the test's folder.
  CliResult retarget(const std::string& rest) const {
    return shell("cd " + q(dir_) + " && " + test::sh_quote(cli()) + " retarget walk.bvh --scale all=1.1 --method copy " + rest);
  }
  CliResult in_dir(const std::string& args) const { return shell("cd " + q(dir_) + " && " + test::sh_quote(cli()) + " " + args); }
  bool walk_untouched() const { return read_text_file(walk_) == walk_text_; }
  fs::path walk_;
  std::string walk_text_;
};

TEST_F(CliOutputs, RetargetNeverWritesOverItsSource) {
  fs::create_directories(dir_ / "sub");
  fs::create_symlink("walk.bvh", dir_ / "link.bvh");
  fs::create_hard_link(walk_, dir_ / "hard.bvh");
  for (const std::string args : {"-o out.bvh --summary walk.bvh", "-o out.bvh --filmstrip walk.bvh", "-o out.bvh --view walk.bvh",
                                 "-o out.bvh --summary link.bvh", "-o hard.bvh", "-o sub/../walk.bvh", "-o ./walk.bvh"}) {
    const CliResult r = retarget(args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("the same file"), std::string::npos) << args << ": " << r.err;
    EXPECT_TRUE(walk_untouched()) << args;
    EXPECT_FALSE(fs::exists(dir_ / "out.bvh")) << args;
  }
}

TEST_F(CliOutputs, RetargetNeverWritesOverItsTarget) {
  fs::copy_file(kExamples / "bodies" / "child.bvh", dir_ / "body.bvh");
  const std::string body = read_text_file(dir_ / "body.bvh");
  const CliResult r = in_dir("retarget walk.bvh --target body.bvh --method copy -o body.bvh");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--target 'body.bvh'"), std::string::npos) << r.err;
  EXPECT_EQ(read_text_file(dir_ / "body.bvh"), body);
}

TEST_F(CliOutputs, RetargetRefusesTwoOutputsInOneFile) {
  const CliResult same = retarget("-o x.json --summary x.json");
  EXPECT_EQ(same.status, 2) << same.err;
  EXPECT_NE(same.err.find("are the same file"), std::string::npos) << same.err;
  EXPECT_FALSE(fs::exists(dir_ / "x.json"));
  // A dangling link to where the BVH goes is that file too (the writer follows links).
  fs::create_symlink("out.bvh", dir_ / "dangling.json");
  const CliResult link = retarget("-o out.bvh --summary dangling.json");
  EXPECT_EQ(link.status, 2) << link.err;
  EXPECT_FALSE(fs::exists(dir_ / "out.bvh"));
}

TEST_F(CliOutputs, RetargetOfSeveralSourcesNeverWritesOverASourceOrTwiceIntoOneFile) {
  put_walk(dir_ / "a" / "s1" / "walk.bvh", 12);
  put_walk(dir_ / "a" / "s2" / "walk.bvh", 16);
  const std::string s1 = read_text_file(dir_ / "a" / "s1" / "walk.bvh");
  // s2's result would replace the source s1/walk.bvh.
  const CliResult over = in_dir("retarget a/s2/walk.bvh a/s1/walk.bvh --scale all=1.1 --method copy -o a/s1");
  EXPECT_EQ(over.status, 2) << over.err;
  EXPECT_EQ(read_text_file(dir_ / "a" / "s1" / "walk.bvh"), s1);
  // Two sources of one name: both results would be out/walk.bvh.
  const CliResult twice = in_dir("retarget a/s1/walk.bvh a/s2/walk.bvh --scale all=1.1 --method copy -o out");
  EXPECT_EQ(twice.status, 2) << twice.err;
  EXPECT_NE(twice.err.find("are the same file"), std::string::npos) << twice.err;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "walk.bvh"));
  EXPECT_TRUE(twice.out.empty()) << twice.out;
}

TEST_F(CliOutputs, RetargetWithSeveralSourcesRefusesWhatShowsOneRetarget) {
  put_walk(dir_ / "b.bvh", 12);
  for (const std::string args : {"-o out --view page.html", "-o out --filmstrip f.svg", "-o x.bvh", "-o out --summary s.json"}) {
    const CliResult r = in_dir("retarget walk.bvh b.bvh --scale all=1.1 --method copy " + args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << args;
    EXPECT_FALSE(fs::exists(dir_ / "x.bvh")) << args;
    EXPECT_FALSE(fs::exists(dir_ / "s.json")) << args;
  }
}

TEST_F(CliOutputs, RetargetChecksWhereItWritesBeforeTheWork) {
  // Before: the BVH was written, then the filmstrip failed, leaving half of the outputs.
  const CliResult r = retarget("-o out.bvh --filmstrip nosuch/f.svg");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("the folder 'nosuch' does not exist"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out.bvh"));
  fs::create_directories(dir_ / "sub");
  const CliResult is_folder = retarget("-o out.bvh --summary sub");
  EXPECT_EQ(is_folder.status, 1) << is_folder.err;
  EXPECT_NE(is_folder.err.find("it is a folder"), std::string::npos) << is_folder.err;
  EXPECT_FALSE(fs::exists(dir_ / "out.bvh"));
}

// Every mistake on the command line exits 2 before the source is read: the source here does not exist,
// so reading it first would give exit 1.
TEST_F(CliOutputs, RetargetUsageErrorsExitTwoBeforeAnyFileIsRead) {
  const std::string base = "retarget nosuch.bvh -o out.bvh ";
  const std::pair<std::string, std::string> cases[] = {
      {"--scale all=1.1 --method magic", "--method"},
      {"--scale all=1.1 --frames 3", "--frames"},
      {"--scale all=1.1 --hands sideways", "--hands"},
      {"--scale all=1.1 --weights nosuch=1", "--weights"},
      {"--scale thigh=abc", "--scale"},
      {"--scale all=1.1 --target t.bvh", "not both"},
      {"", "--target"},
      {"--scale all=1.1 --jobs -1", "--jobs"},
      {"--scale thigh=1.2,shin=1.1,thigh=0.8", "'thigh' is given twice"},
  };
  for (const auto& [args, says] : cases) {
    const CliResult r = in_dir(base + args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << args << ": " << r.err;
  }
  const CliResult empty = in_dir("retarget walk.bvh --scale all=1.1 -o ''");
  EXPECT_EQ(empty.status, 2) << empty.err;
  EXPECT_TRUE(empty.out.empty()) << "the BVH went to standard output";
  const CliResult self = retarget("-o walk.bvh");
  EXPECT_EQ(self.status, 2) << self.err;
  EXPECT_TRUE(walk_untouched());
}

TEST_F(CliOutputs, RetargetRefusalOfANonHumanoidNamesRetargetsOwnOption) {
  // The walk's skeleton with both legs pointing up, at rest and in every frame.
  MotionFile m = walk_clip(12);
  std::vector<Joint> joints = m.skeleton.joints();
  for (Joint& j : joints)
    if (j.name == "LeftLeg" || j.name == "RightLeg" || j.name == "LeftFoot" || j.name == "RightFoot") j.offset.y() = -j.offset.y();
  m.skeleton = Skeleton(std::move(joints));
  write_text_file_atomic(dir_ / "upside.bvh", write_bvh(m.skeleton, m.motion));
  const CliResult r = in_dir("retarget walk.bvh --target upside.bvh --method copy -o out.bvh");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("upside.bvh: not a humanoid"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--map generic"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("--profile"), std::string::npos) << "retarget has no --profile: " << r.err;
  const CliResult src = in_dir("retarget upside.bvh --target walk.bvh --method copy -o out.bvh");
  EXPECT_EQ(src.status, 1) << src.err;
  EXPECT_NE(src.err.find("--source-map generic"), std::string::npos) << src.err;
  EXPECT_FALSE(fs::exists(dir_ / "out.bvh"));
}

TEST_F(CliOutputs, SmallMessagesNameTheFileAndAForeignSummaryIsRefused) {
  // A profile whose "name" is a number: located, in plain words (it was a bare json type_error.302).
  write("bad-map.json", R"({"name": 3, "joints": {"Hips": "Hips"}})");
  const CliResult map = retarget("--map bad-map.json -o out.bvh");
  EXPECT_EQ(map.status, 1) << map.err;
  EXPECT_NE(map.err.find("bad-map.json"), std::string::npos) << map.err;
  EXPECT_EQ(map.err.find("[json.exception"), std::string::npos) << map.err;
  // A source with no frames names the file (it said "frame range [0, 0) is empty").
  MotionFile m = walk_clip(1);
  m.motion.values.clear();
  m.motion.frame_count = 0;
  write_text_file_atomic(dir_ / "f0.bvh", write_bvh(m.skeleton, m.motion));
  const CliResult empty = in_dir("retarget f0.bvh --scale all=1.1 --method copy -o out.bvh");
  EXPECT_EQ(empty.status, 1) << empty.err;
  EXPECT_NE(empty.err.find("f0.bvh: the motion has no frames"), std::string::npos) << empty.err;
  EXPECT_FALSE(fs::exists(dir_ / "out.bvh"));
  // view --summary of a retarget whose files are not on the page (its contacts were drawn anyway).
  write("other.json", R"({"source": "x.bvh", "output": "y.bvh", "first_frame": 0, "frame_step": 1, "contacts": []})");
  const CliResult view = in_dir("view walk.bvh --summary other.json -o page.html");
  EXPECT_EQ(view.status, 2) << view.err;
  EXPECT_NE(view.err.find("neither file is among the motions given"), std::string::npos) << view.err;
  EXPECT_FALSE(fs::exists(dir_ / "page.html"));
}

// bench: no suite data (the body `child` is the source scaled), copy only, small clips.
class BenchOutputs : public CliOutputs {
 protected:
  CliResult bench(const std::string& args) const {
    const bool methods = args.find("--methods") != std::string::npos;
    return in_dir("bench --no-commercial --no-split --data nodata " + std::string(methods ? "" : "--methods copy ") + args);
  }
};

TEST_F(BenchOutputs, AZeroFrameMotionFailsItsCaseWithoutACrash) {
  MotionFile m = walk_clip(1);
  m.motion.values.clear();
  m.motion.frame_count = 0;
  write_text_file_atomic(dir_ / "f0.bvh", write_bvh(m.skeleton, m.motion));
  const CliResult alone = bench("--motions f0.bvh --bodies child -o out0");
  EXPECT_EQ(alone.status, 1) << alone.err;  // was a segmentation fault (139)
  const CliResult both = bench("--motions f0.bvh --motions walk.bvh --bodies child -o out");
  EXPECT_EQ(both.status, 1) << both.err;
  ASSERT_TRUE(fs::exists(dir_ / "out" / "results.csv")) << both.err;
  const auto rows = read_bench_csv(read_text_file(dir_ / "out" / "results.csv"), "results.csv");
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& r : rows) {
    EXPECT_EQ(r.ok, r.motion == "walk") << r.motion << ": " << r.error;
    if (r.motion == "f0") {
      EXPECT_NE(r.error.find("f0.bvh: the motion has no frames"), std::string::npos) << r.error;
    }
  }
  EXPECT_TRUE(fs::exists(dir_ / "out" / "report.md"));
}

TEST_F(BenchOutputs, SameNamesAndRepeatsAreRefusedBeforeAnyWork) {
  put_walk(dir_ / "a" / "walk.bvh", 12);
  const std::pair<std::string, std::string> cases[] = {
      {"--motions walk.bvh --motions a/walk.bvh --bodies child -o out", "both named 'walk'"},
      {"--motions walk.bvh --bodies child,child -o out", "given twice"},
      {"--motions walk.bvh --bodies child --methods copy,copy -o out", "given twice"},
      {"--motions walk.bvh --bodies child,nosuch -o out", "'nosuch' is neither a file nor a body"},
      {"--motions a --bodies child -o a/out", "--motions folder 'a'"},
      {"--motions walk.bvh --bodies child --jobs -1 -o out", "--jobs"},
  };
  for (const auto& [args, says] : cases) {
    const CliResult r = bench(args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << args;
    EXPECT_FALSE(fs::exists(dir_ / "a" / "out")) << args;
  }
  fs::create_directories(dir_ / "empty");
  const CliResult empty = bench("--motions empty --bodies child -o out");
  EXPECT_EQ(empty.status, 1) << "0 cases is not a benchmark: " << empty.out;
  EXPECT_NE(empty.err.find("no BVH motions"), std::string::npos) << empty.err;
}

TEST_F(BenchOutputs, SuiteNamesWithCommasAreSelectedAndTheReportKeepsTheCommand) {
  const CliResult r = bench("--motions walk.bvh --bodies 'child,short arms, hands absolute' -o out");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = read_bench_csv(read_text_file(dir_ / "out" / "results.csv"), "results.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].body, "child");
  EXPECT_EQ(rows[1].body, "short arms, hands absolute");
  EXPECT_NE(read_text_file(dir_ / "out" / "report.md").find("--data nodata"), std::string::npos);
  // One shard merged twice would count its rows twice.
  const CliResult twice = in_dir("bench --merge out out -o merged");
  EXPECT_EQ(twice.status, 2) << twice.err;
  EXPECT_FALSE(fs::exists(dir_ / "merged" / "results.csv"));
  // The merged report replaces the shard's own files.
  const CliResult onto = in_dir("bench --merge out -o out");
  EXPECT_EQ(onto.status, 2) << onto.err;
}

}  // namespace
}  // namespace vtmotion

namespace vtmotion {
namespace {

// score: the heading option, the residual heading error and the warnings on standard error and in JSON.
TEST_F(CliOutputs, ScoreWarnsAndReportsTheResidualHeading) {
  put_walk(dir_ / "long.bvh", 200);
  {
    MotionFile m = read_bvh(dir_ / "long.bvh");
    Motion late;
    late.channel_count = m.motion.channel_count;
    late.frame_time = m.motion.frame_time;
    for (int f = 100; f < 140; ++f) {
      const auto row = m.motion.frame(f);
      late.values.insert(late.values.end(), row.begin(), row.end());
      ++late.frame_count;
    }
    write_text_file_atomic(dir_ / "late.bvh", write_bvh(m.skeleton, late));
  }
  const CliResult same = in_dir("score long.bvh long.bvh --no-model --json");
  ASSERT_EQ(same.status, 0) << same.err;
  const auto j = nlohmann::json::parse(same.out);
  EXPECT_EQ(j["heading_error_deg"].get<double>(), 0.0);
  EXPECT_TRUE(j["warnings"].empty());
  EXPECT_EQ(same.err.find("warning"), std::string::npos) << same.err;
  // Frames 100 to 139 start 0.83 s into the source, outside the +-0.25 s searched.
  const CliResult late = in_dir("score long.bvh late.bvh --no-model --json");
  ASSERT_EQ(late.status, 0) << late.err;
  EXPECT_NE(late.err.find("warning: the best time offset"), std::string::npos) << late.err;
  EXPECT_EQ(nlohmann::json::parse(late.out)["warnings"].size(), 1u);
  const CliResult given = in_dir("score long.bvh late.bvh --no-model --time-offset 0.8333333 --heading exact");
  ASSERT_EQ(given.status, 0) << given.err;
  EXPECT_EQ(given.err.find("warning"), std::string::npos) << given.err;
  EXPECT_NE(given.out.find("residual heading error 0.00 deg"), std::string::npos) << given.out;
  EXPECT_EQ(in_dir("score long.bvh late.bvh --heading sideways").status, 2);
}

}  // namespace
}  // namespace vtmotion

namespace vtmotion {
namespace {

// sample: a seed is the number written (CLI11 read -1, 1e23 and 2^64 all as 2^64 - 1, one file), and a
// sampler that cannot move the skeleton fails instead of writing a motion that stands still.
TEST_F(CliOutputs, SampleSeedsAreExactAndAStillMotionIsAFailure) {
  for (const std::string seed : {"-1", "1e23", "18446744073709551616", "1.5", "x"}) {
    const CliResult r = in_dir("sample --skeleton walk.bvh --count 2 --method uniform --seed " + seed + " -o s.bvh");
    EXPECT_EQ(r.status, 2) << seed << ": " << r.err;
    EXPECT_NE(r.err.find("--seed"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "s.bvh"));
  const CliResult top = in_dir("sample --skeleton walk.bvh --count 2 --method uniform --seed 18446744073709551615 -o s.bvh");
  EXPECT_EQ(top.status, 0) << top.err;
  // Bandai Namco's rig: before, 0 keys reached, 240 redrawn, exit 0 and no channel ever changed
  // (SampleMotion.ASamplerThatReachesNoKeyIsAnError covers it without the shared data).
  const fs::path bandai = fs::path(VTMOTION_SHARED_DIR) / "data" / "bandai-namco" / "dataset-1_bow_proud_001.bvh";
  if (!fs::exists(bandai)) GTEST_SKIP() << "shared data absent: " << bandai;
  const CliResult still = in_dir("sample --skeleton " + q(bandai) + " --motion --frames 40 -o m.bvh");
  EXPECT_EQ(still.status, 1) << still.err;
  EXPECT_NE(still.err.find("could not move this skeleton"), std::string::npos) << still.err;
  EXPECT_FALSE(fs::exists(dir_ / "m.bvh"));
}

}  // namespace
}  // namespace vtmotion
