// Reader hardening: BVH header spellings found in the wild, truncated AMC files, pipes and standard
// input, the root OFFSET of iClone files (replace / add / auto).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "vtmotion/asf_amc.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/file_text.hpp"
#include "vtmotion/kinematics.hpp"

namespace vtmotion {
namespace {

namespace fs = std::filesystem;

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const size_t p = s.find(from);
  if (p == std::string::npos) throw std::logic_error("test text not found: " + from);
  s.replace(p, from.size(), to);
  return s;
}

// Root with 6 channels and one child with 3: 9 values a frame.
const std::string kSmall =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 0 0 0\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
    "  JOINT Leg\n"
    "  {\n"
    "    OFFSET 0 -4 0\n"
    "    CHANNELS 3 Zrotation Yrotation Xrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 -3 0\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.0083\n"
    "1 2 3 0 0 0 0 0 0\n"
    "4 5 6 0 0 0 0 0 0\n";

void expect_parse_error(const std::string& text, int line, int column, const std::string& fragment) {
  try {
    parse_bvh(text, "bad.bvh");
    ADD_FAILURE() << "no error; expected " << line << ":" << column << " " << fragment;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_EQ(e.where().column, column) << e.what();
    EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
  }
}

// ---- BVH header spellings -------------------------------------------------------------------------

TEST(IoHardeningBvhHeader, FramesAndFrameTimeWithoutSpaceAfterTheColon) {
  for (const char* frames : {"Frames:2", "Frames :2", "Frames\t:\t2", "FRAMES: 2"}) {
    for (const char* time : {"Frame Time:0.0083", "Frame Time :0.0083", "Frame  Time:\t0.0083", "frame time: 0.0083"}) {
      const std::string text = replaced(replaced(kSmall, "Frames: 2", frames), "Frame Time: 0.0083", time);
      const MotionFile m = parse_bvh(text, "ok.bvh");
      EXPECT_EQ(m.motion.frame_count, 2) << frames << " / " << time;
      EXPECT_EQ(m.motion.frame_time, 0.0083) << frames << " / " << time;
      EXPECT_EQ(m.motion.frame(1)[2], 6.0);
    }
  }
}

TEST(IoHardeningBvhHeader, WordsThatOnlyStartLikeTheKeywordsAreStillRefused) {
  expect_parse_error(replaced(kSmall, "Frames: 2", "Frames2"), 17, 1, "expected 'Frames:', found 'Frames2'");
  expect_parse_error(replaced(kSmall, "Frames: 2", "Frames 2"), 17, 8, "expected ':' after Frames");
  expect_parse_error(replaced(kSmall, "Frames: 2", "Frames:x2"), 17, 8, "Frames: needs a non-negative whole number, found 'x2'");
  expect_parse_error(replaced(kSmall, "Frame Time: 0.0083", "Frame Timer: 0.0083"), 18, 1, "expected 'Frame Time:', found 'Frame'");
  expect_parse_error(replaced(kSmall, "Frame Time: 0.0083", "FrameTime: 0.0083"), 18, 1, "expected 'Frame Time:', found 'FrameTime:'");
  expect_parse_error(replaced(kSmall, "Frame Time: 0.0083", "Frame Time 0.0083"), 18, 1, "expected 'Frame Time:'");
  expect_parse_error(replaced(kSmall, "Frame Time: 0.0083", "Frame Time:fast"), 18, 12, "Frame Time: expected a number, found 'fast'");
}

// ---- truncated AMC --------------------------------------------------------------------------------

// Root + "a" (up, length 2, rz) + "b" (along +X, length 1, rx ry).
const char* kAsf =
    ":version 1.10\n"
    ":name tiny\n"
    ":units\n"
    "  mass 1.0\n"
    "  length 1.0\n"
    "  angle deg\n"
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
    "  end\n"
    "  begin\n"
    "     id 2\n"
    "     name b\n"
    "     direction 1 0 0\n"
    "     length 1\n"
    "     axis 0 0 0 XYZ\n"
    "     dof rx ry\n"
    "  end\n"
    ":hierarchy\n"
    "  begin\n"
    "    root a\n"
    "    a b\n"
    "  end\n";

const std::string kAmc =
    ":FULLY-SPECIFIED\n"
    ":DEGREES\n"
    "1\n"
    "root 1 2 3 0 0 0\n"
    "a 10\n"
    "b 20 30\n"
    "2\n"
    "root 4 5 6 0 0 0\n"
    "a 11\n"
    "b 21 31\n";

TEST(IoHardeningAmc, WholeFileReads) {
  const AsfSkeleton s = parse_asf(kAsf, "t.asf");
  const MotionFile m = parse_amc(s, kAmc, "t.amc");
  EXPECT_EQ(m.motion.frame_count, 2);
  EXPECT_TRUE(m.warnings.empty());
}

TEST(IoHardeningAmc, LastFrameCutAtALineEndIsALocatedError) {
  const AsfSkeleton s = parse_asf(kAsf, "t.asf");
  // Cut after "a 11\n": the file ends on line 10, column 1, inside frame 2, whose bone b is missing.
  const std::string cut = kAmc.substr(0, kAmc.find("b 21 31"));
  try {
    parse_amc(s, cut, "cut.amc");
    ADD_FAILURE() << "a cut last frame was accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().file, "cut.amc");
    EXPECT_EQ(e.where().line, 10) << e.what();
    EXPECT_EQ(e.where().column, 1) << e.what();
    EXPECT_NE(e.message().find("file ends inside frame 2: bone 'b'"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("truncated file?"), std::string::npos) << e.what();
  }
  // Cut with no final newline, after "a 11": line 9, column 5.
  try {
    parse_amc(s, kAmc.substr(0, kAmc.find("\nb 21 31")), "cut.amc");
    ADD_FAILURE() << "a cut last frame was accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().line, 9) << e.what();
    EXPECT_EQ(e.where().column, 5) << e.what();
  }
  // Cut right after the frame number: every bone is missing.
  try {
    parse_amc(s, kAmc.substr(0, kAmc.find("root 4")), "cut.amc");
    ADD_FAILURE() << "a cut last frame was accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().line, 8) << e.what();
    EXPECT_NE(e.message().find("bone 'root'"), std::string::npos) << e.what();
  }
  // Cut inside a bone line: too few values, located at the cut.
  try {
    parse_amc(s, kAmc.substr(0, kAmc.size() - 4), "cut.amc");
    ADD_FAILURE() << "a cut last frame was accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().line, 10) << e.what();
    EXPECT_EQ(e.where().column, 5) << e.what();
    EXPECT_NE(e.message().find("bone 'b' has 1 values for its 2 dof"), std::string::npos) << e.what();
  }
}

TEST(IoHardeningAmc, BoneMissingInAMiddleFrameStaysAWarning) {
  const AsfSkeleton s = parse_asf(kAsf, "t.asf");
  const std::string amc = replaced(kAmc, "b 20 30\n", "") + "3\nroot 0 0 0 0 0 0\na 0\nb 0 0\n";
  const MotionFile m = parse_amc(s, amc, "t.amc");
  EXPECT_EQ(m.motion.frame_count, 3);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].message.find("'b'"), std::string::npos);
}

TEST(IoHardeningAmc, CutFileThroughReadAsfAmcIsAnError) {
  const fs::path dir = fs::temp_directory_path() / ("vtmotion-io-amc-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "t.asf") << kAsf;
  std::ofstream(dir / "t.amc") << kAmc.substr(0, kAmc.find("b 21 31"));
  EXPECT_THROW(read_asf_amc(dir / "t.asf", dir / "t.amc"), ParseError);
  fs::remove_all(dir);
}

// ---- pipes, FIFOs and standard input ---------------------------------------------------------------

class IoHardeningStreams : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vtmotion-io-streams-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Makes a FIFO and a thread that writes `text` into it once a reader opens it (giving up after 60 s
  // so that a reader that never comes fails the test instead of hanging it).
  fs::path fifo_with_writer(const std::string& name, const std::string& text) {
    const fs::path f = dir_ / name;
    EXPECT_EQ(::mkfifo(f.c_str(), 0600), 0);
    writer_ = std::thread([f, text] {
      int fd = -1;
      for (int tries = 0; tries < 60000 && fd < 0; ++tries) {
        fd = ::open(f.c_str(), O_WRONLY | O_NONBLOCK);  // ENXIO until a reader has it open
        if (fd < 0) ::usleep(1000);
      }
      if (fd < 0) return;
      ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
      size_t done = 0;
      while (done < text.size()) {
        const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
        if (n <= 0) break;
        done += static_cast<size_t>(n);
      }
      ::close(fd);
    });
    return f;
  }
  void join() {
    if (writer_.joinable()) writer_.join();
  }

  struct Run {
    int status = -1;
    std::string out, err;
  };
  // Runs a shell command line (sh -c), capturing stdout and stderr.
  Run shell(const std::string& command) const {
    const fs::path err = dir_ / "stderr.txt";
    Run r;
    FILE* p = ::popen((command + " 2>'" + err.string() + "'").c_str(), "r");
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
  static std::string cli() { return std::string("'") + VTMOTION_CLI + "'"; }

  fs::path dir_;
  std::thread writer_;
};

// A text larger than a pipe's buffer (64 KiB), so that the reader must read in several pieces.
std::string large_small_file() {
  std::string rows;
  const int frames = 5000;
  for (int f = 0; f < frames; ++f) rows += std::to_string(f) + " 2 3 0 0 0 0 0 " + std::to_string(f % 7) + "\n";
  return replaced(kSmall.substr(0, kSmall.find("1 2 3 0")), "Frames: 2", "Frames: " + std::to_string(frames)) + rows;
}

TEST_F(IoHardeningStreams, LibraryReadsAFifo) {
  const std::string text = large_small_file();
  const fs::path f = fifo_with_writer("motion.bvh", text);
  const MotionFile m = read_bvh(f);
  join();
  EXPECT_EQ(m.motion.frame_count, 5000);
  EXPECT_EQ(m.motion.frame(4999)[0], 4999.0);
  EXPECT_EQ(m.motion.frame(4999)[8], 4999 % 7);
  EXPECT_EQ(m.source, f.string());
}

TEST_F(IoHardeningStreams, FileTextReadsRegularFilesWholeAndMapsLargeOnes) {
  const std::string small = kSmall;
  const fs::path a = write("a.bvh", small);
  const FileText ta = FileText::read_file(a);
  EXPECT_EQ(ta.text(), small);
  std::string big = large_small_file();
  while (big.size() < (2u << 20)) big += "1 2 3 0 0 0 0 0 0\n";
  const fs::path b = write("b.bvh", big);
  const FileText tb = FileText::read_file(b);
  EXPECT_TRUE(tb.mapped());
  EXPECT_EQ(tb.text(), big);
  const fs::path e = write("empty.bvh", "");
  EXPECT_EQ(FileText::read_file(e).text(), "");
  EXPECT_THROW(FileText::read_file(dir_), ParseError);
  EXPECT_THROW(FileText::read_file(dir_ / "missing.bvh"), ParseError);
}

TEST_F(IoHardeningStreams, CliInfoReadsAFifo) {
  const fs::path f = fifo_with_writer("motion.bvh", large_small_file());
  const Run r = shell(cli() + " info --json '" + f.string() + "'");
  join();
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"frames\": 5000"), std::string::npos) << r.out.substr(0, 400);
}

TEST_F(IoHardeningStreams, CliReadsStandardInputForDash) {
  const std::string text = large_small_file();
  const fs::path f = write("motion.bvh", text);
  // Redirected from a file (a seekable standard input) and through a pipe (not seekable).
  for (const std::string& command : {cli() + " info --json - < '" + f.string() + "'",
                                     "cat '" + f.string() + "' | " + cli() + " info --json -"}) {
    const Run r = shell(command);
    ASSERT_EQ(r.status, 0) << command << "\n" << r.err;
    EXPECT_NE(r.out.find("\"frames\": 5000"), std::string::npos) << command;
    EXPECT_NE(r.out.find("\"file\": \"<stdin>\""), std::string::npos) << command;
  }
  // positions from standard input to standard output.
  const Run p = shell("cat '" + f.string() + "' | " + cli() + " positions - -o - --frames 4999:5000");
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_NE(p.out.find("4999,Hips,4999,2,3"), std::string::npos) << p.out.substr(0, 400);
  // convert from standard input to standard output, and back.
  const Run c = shell("cat '" + f.string() + "' | " + cli() + " convert - -o - | " + cli() + " info --json -");
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_NE(c.out.find("\"frames\": 5000"), std::string::npos);
  // Errors in standard input are located in "<stdin>".
  const Run bad = shell("printf 'HIERARCHY\\nROOT a\\n{\\n' | " + cli() + " info -");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find("<stdin>:"), std::string::npos) << bad.err;
  // A process substitution (/dev/fd/N, a pipe) when bash is there.
  if (std::system("command -v bash >/dev/null 2>&1") == 0) {
    const Run b = shell("bash -c \"" + cli() + " info --json <(cat '" + f.string() + "')\"");
    ASSERT_EQ(b.status, 0) << b.err;
    EXPECT_NE(b.out.find("\"frames\": 5000"), std::string::npos);
  }
}

TEST_F(IoHardeningStreams, CliReadsAnAmcFromStandardInput) {
  const fs::path asf = write("t.asf", kAsf);
  const fs::path amc = write("t.amc", kAmc);
  for (const std::string& args : {"'" + asf.string() + "' -", "- '" + asf.string() + "'"}) {
    const Run r = shell(cli() + " info --json " + args + " < '" + amc.string() + "'");
    ASSERT_EQ(r.status, 0) << args << "\n" << r.err;
    EXPECT_NE(r.out.find("\"frames\": 2"), std::string::npos) << r.out.substr(0, 300);
  }
  const Run cut = shell("head -c 60 '" + amc.string() + "' | " + cli() + " info '" + asf.string() + "' -");
  EXPECT_NE(cut.status, 0);
  EXPECT_NE(cut.err.find("<stdin>:"), std::string::npos) << cut.err;
  EXPECT_NE(cut.err.find("truncated file?"), std::string::npos) << cut.err;
}

// ---- root OFFSET: replace, add, auto -----------------------------------------------------------------

// iClone-style: the root's OFFSET holds the hip height (Y up), its position channels the motion about it.
// Rest pose: hips at OFFSET + channels, thigh 50 below, foot 45 below that, toe End Site 5 lower: the
// lowest point is 100 below the hips.
std::string root_offset_file(double offset_y, double channel_y) {
  std::string s =
      "HIERARCHY\n"
      "ROOT Hip\n"
      "{\n"
      "  OFFSET 0 " + std::to_string(offset_y) + " 0\n"
      "  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      "  JOINT Thigh\n"
      "  {\n"
      "    OFFSET 10 -50 0\n"
      "    CHANNELS 3 Zrotation Yrotation Xrotation\n"
      "    JOINT Foot\n"
      "    {\n"
      "      OFFSET 0 -45 0\n"
      "      CHANNELS 3 Zrotation Yrotation Xrotation\n"
      "      End Site\n"
      "      {\n"
      "        OFFSET 0 -5 3\n"
      "      }\n"
      "    }\n"
      "  }\n"
      "}\n"
      "MOTION\n"
      "Frames: 2\n"
      "Frame Time: 0.016667\n";
  s += "1 " + std::to_string(channel_y) + " 2 0 0 0 0 0 0 0 0 0\n";
  s += "3 " + std::to_string(channel_y + 2) + " 4 0 0 0 0 0 0 0 0 0\n";
  return s;
}

Eigen::Vector3d world(const MotionFile& m, int frame, const std::string& joint) {
  const auto p = world_positions(m.skeleton, m.motion, {frame, frame + 1, 1});
  return p.at(static_cast<size_t>(*m.skeleton.find(joint)));
}

TEST(IoHardeningRootOffset, AutoAddsAnOffsetThatReplacingWouldSinkBelowTheFloor) {
  const std::string text = root_offset_file(100, 1);
  const MotionFile a = parse_bvh(text, "cc.bvh");  // default: auto
  EXPECT_EQ(a.root_offset, RootOffset::add);
  EXPECT_NE(a.root_offset_reason.find("auto"), std::string::npos) << a.root_offset_reason;
  EXPECT_EQ(world(a, 0, "Hip"), Eigen::Vector3d(1, 101, 2));
  EXPECT_EQ(world(a, 0, "Foot"), Eigen::Vector3d(11, 6, 2));
  EXPECT_EQ(world(a, 1, "Hip"), Eigen::Vector3d(3, 103, 4));
  EXPECT_EQ(a.skeleton.joint(0).offset, Eigen::Vector3d(0, 100, 0));  // the OFFSET as written
  // Replace (Blender's and Assimp's reading): the channels alone; the foot 94 below the floor.
  BvhReadOptions replace;
  replace.root_offset = RootOffset::replace;
  const MotionFile r = parse_bvh(text, "cc.bvh", replace);
  EXPECT_EQ(r.root_offset, RootOffset::replace);
  EXPECT_EQ(world(r, 0, "Hip"), Eigen::Vector3d(1, 1, 2));
  EXPECT_EQ(world(r, 0, "Foot"), Eigen::Vector3d(11, -94, 2));
  BvhReadOptions add;
  add.root_offset = RootOffset::add;
  const MotionFile d = parse_bvh(text, "cc.bvh", add);
  EXPECT_EQ(d.root_offset, RootOffset::add);
  EXPECT_EQ(d.motion.values, a.motion.values);
}

TEST(IoHardeningRootOffset, AutoKeepsReplaceWhenTheChannelsAlreadyHoldTheHeight) {
  // Mixamo-style: OFFSET 100 and channels 100: adding would float the feet 100 above the floor.
  const MotionFile m = parse_bvh(root_offset_file(100, 100), "mixamo.bvh");
  EXPECT_EQ(m.root_offset, RootOffset::replace);
  EXPECT_EQ(world(m, 0, "Hip"), Eigen::Vector3d(1, 100, 2));
  // OFFSET 0 (CMU): both readings agree; auto says replace.
  const MotionFile z = parse_bvh(root_offset_file(0, 17), "cmu.bvh");
  EXPECT_EQ(z.root_offset, RootOffset::replace);
  EXPECT_EQ(world(z, 0, "Hip"), Eigen::Vector3d(1, 17, 2));
  // Explicit add still adds.
  BvhReadOptions add;
  add.root_offset = RootOffset::add;
  EXPECT_EQ(world(parse_bvh(root_offset_file(100, 100), "m.bvh", add), 0, "Hip"), Eigen::Vector3d(1, 200, 2));
  // A root without position channels: its OFFSET is its position whatever the option.
  std::string no_pos = replaced(root_offset_file(100, 1), "CHANNELS 6 Xposition Yposition Zposition Zrotation", "CHANNELS 3 Zrotation");
  no_pos = no_pos.substr(0, no_pos.find("MOTION")) + "MOTION\nFrames: 1\nFrame Time: 1\n0 0 0 0 0 0 0 0 0\n";
  for (RootOffset o : {RootOffset::replace, RootOffset::add, RootOffset::automatic}) {
    BvhReadOptions opt;
    opt.root_offset = o;
    const MotionFile n = parse_bvh(no_pos, "n.bvh", opt);
    EXPECT_EQ(world(n, 0, "Hip"), Eigen::Vector3d(0, 100, 0));
  }
}

TEST(IoHardeningRootOffset, NamesRoundTrip) {
  for (RootOffset o : {RootOffset::replace, RootOffset::add, RootOffset::automatic})
    EXPECT_EQ(parse_root_offset(to_string(o)), o);
  EXPECT_EQ(parse_root_offset("automatic"), std::nullopt);
}

TEST_F(IoHardeningStreams, CliRootOffsetOptionAndInfo) {
  const fs::path f = write("cc.bvh", root_offset_file(100, 1));
  const Run info = shell(cli() + " info '" + f.string() + "'");
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_NE(info.out.find("root offset add (auto: root OFFSET (0, 100, 0)"), std::string::npos) << info.out;
  const Run json = shell(cli() + " info --json --root-offset replace '" + f.string() + "'");
  ASSERT_EQ(json.status, 0) << json.err;
  EXPECT_NE(json.out.find("\"root_offset\": \"replace\""), std::string::npos) << json.out;
  const Run pa = shell(cli() + " positions '" + f.string() + "' --frames 0:1");
  ASSERT_EQ(pa.status, 0) << pa.err;
  EXPECT_NE(pa.out.find("0,Hip,1,101,2"), std::string::npos) << pa.out;
  const Run pr = shell(cli() + " positions --root-offset replace '" + f.string() + "' --frames 0:1");
  ASSERT_EQ(pr.status, 0) << pr.err;
  EXPECT_NE(pr.out.find("0,Hip,1,1,2"), std::string::npos) << pr.out;
  const Run bad = shell(cli() + " info --root-offset sideways '" + f.string() + "'");
  EXPECT_NE(bad.status, 0);
  // convert writes the reading it used: the copy has OFFSET 0 and the added height in its channels.
  const Run c = shell(cli() + " convert '" + f.string() + "' -o - | " + cli() + " positions - --frames 0:1");
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_NE(c.out.find("0,Hip,1,101,2"), std::string::npos) << c.out;
}

// The 14 CC_Base_Hip-rooted iClone files: auto reads them as OFFSET + channels, hips near 105 cm and
// feet near the floor; the 4 RL_BoneRoot files (root OFFSET 0) stay replace with the same heights.
TEST(IoHardeningRootOffset, IcloneCcBaseFilesStandOnTheFloor) {
  const fs::path dir = fs::path(VTMOTION_SHARED_DIR) / "data/cmu-ccbase";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "needs ../shared/data/cmu-ccbase (VTMOTION_SHARED_DIR)";
  int hip_rooted = 0, bone_rooted = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".bvh") continue;
    const MotionFile m = read_bvh(e.path());
    const bool hip_root = m.skeleton.joint(0).name == "CC_Base_Hip";
    (hip_root ? hip_rooted : bone_rooted) += 1;
    EXPECT_EQ(m.root_offset, hip_root ? RootOffset::add : RootOffset::replace) << e.path();
    const int hip = *m.skeleton.find("CC_Base_Hip");
    const auto p = world_positions(m.skeleton, m.motion);
    const int n = m.skeleton.joint_count();
    double hip_sum = 0, lowest = 1e300, lowest_sum = 0;
    for (int f = 0; f < m.motion.frame_count; ++f) {
      hip_sum += p[static_cast<size_t>(f) * n + hip].y();
      double low = 1e300;
      for (int j = 0; j < n; ++j) low = std::min(low, p[static_cast<size_t>(f) * n + j].y());
      lowest = std::min(lowest, low);
      lowest_sum += low;
    }
    const double hip_mean = hip_sum / m.motion.frame_count, lowest_mean = lowest_sum / m.motion.frame_count;
    // The hips stand a leg above the lowest joint (a toe), and the toes come down near the floor
    // (subject 03 walks on raised blocks: its lowest toe stays 10-19 cm up). Read with replace, the
    // lowest toe is near -98.
    EXPECT_GT(hip_mean - lowest_mean, 85) << e.path();
    EXPECT_LT(hip_mean - lowest_mean, 110) << e.path();
    EXPECT_GT(lowest, -15) << e.path();
    EXPECT_LT(lowest, 25) << e.path();
  }
  EXPECT_EQ(hip_rooted, 14);
  EXPECT_EQ(bone_rooted, 4);
}

// auto changes nothing on the other real rigs: every file reads as replace.
TEST(IoHardeningRootOffset, AutoIsReplaceOnEveryOtherSharedRig) {
  const fs::path data = fs::path(VTMOTION_SHARED_DIR) / "data";
  if (!fs::is_directory(data)) GTEST_SKIP() << "needs ../shared/data (VTMOTION_SHARED_DIR)";
  int files = 0;
  for (const char* folder : {"cmu-mb", "cmu-daz", "bandai-namco", "other-rigs"}) {
    if (!fs::is_directory(data / folder)) continue;
    for (const auto& e : fs::directory_iterator(data / folder)) {
      if (e.path().extension() != ".bvh") continue;
      const MotionFile m = read_bvh(e.path());
      EXPECT_EQ(m.root_offset, RootOffset::replace) << e.path() << ": " << m.root_offset_reason;
      ++files;
    }
  }
  EXPECT_GT(files, 90);
}

}  // namespace
}  // namespace vtmotion
