// The command-line tool against inputs and arguments a new user or an adversary gives it: frame steps,
// exit codes, outputs that are inputs, write errors, CSV quoting, names that are not UTF-8, model limits.
#include <sys/stat.h>

#include <cstdlib>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/text.hpp"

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


// A chain Hips -> Spine -> Chest -> `neck` -> Head (bent, so every joint has defined angles), `frames` frames.
std::string chain_bvh(const std::string& neck, int frames = 3) {
  std::string s = "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  const char* names[] = {"Spine", "Chest", nullptr, "Head"};
  const char* offsets[] = {"0 10 0", "1 10 0", "0 10 1", "1 8 0"};
  std::string close;
  for (int i = 0; i < 4; ++i) {
    s += "JOINT " + std::string(names[i] ? names[i] : neck.c_str()) + "\n{\nOFFSET " + offsets[i] +
         "\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
    close += "}\n";
  }
  s += "End Site\n{\nOFFSET 0 5 0\n}\n" + close + "}\nMOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: 0.01\n";
  for (int f = 0; f < frames; ++f) {
    s += "0 0 0 0 0 0";
    for (int j = 0; j < 4; ++j) s += " " + std::to_string(5 * f + j) + " " + std::to_string(3 * j) + " " + std::to_string(f);
    s += "\n";
  }
  return s;
}

// Rows of RFC 4180 CSV text (quoted fields, doubled quotes).
std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false, any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') field += '"', ++i;
      else if (c == '"') quoted = false;
      else field += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      row.push_back(field), field.clear();
    } else if (c == '\n') {
      row.push_back(field), field.clear();
      rows.push_back(row), row.clear();
    } else {
      field += c;
    }
    any = true;
  }
  if (any && (!field.empty() || !row.empty())) row.push_back(field), rows.push_back(row);
  return rows;
}

bool have_python3() { return std::system("python3 -c 'import xml.etree.ElementTree' >/dev/null 2>&1") == 0; }

// Whether python3's XML parser accepts the file (well-formed XML, valid UTF-8).
bool xml_well_formed(const fs::path& file) {
  const std::string cmd = "python3 -c 'import sys, xml.etree.ElementTree as E; E.parse(sys.argv[1])' " + test::sh_quote(file.string()) + " 2>&1";
  return std::system(cmd.c_str()) == 0;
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

// Write errors give the real reason; overwriting keeps the file's mode and writes through symlinks.
TEST_F(CliHardening, WriteErrorsGiveTheReason) {
  const fs::path in = write("in.bvh", small_bvh());
  fs::create_directories(dir_ / "isdir");
  const auto d = run("convert " + q(in) + " -o " + q(dir_ / "isdir"));
  EXPECT_EQ(d.status, 1);
  EXPECT_NE(d.err.find("it is a folder"), std::string::npos) << d.err;
  EXPECT_EQ(d.err.find("Success"), std::string::npos) << d.err;
  const auto m = run("convert " + q(in) + " -o " + q(dir_ / "missing" / "out.bvh"));
  EXPECT_EQ(m.status, 1);
  EXPECT_NE(m.err.find("does not exist"), std::string::npos) << m.err;
  // Nothing but the input and the folder is left (no temporary).
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_ / "isdir")) ++entries;
  EXPECT_EQ(entries, 0);
}

TEST_F(CliHardening, WriteIntoAReadOnlyFolderSaysPermissionDenied) {
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: a read-only folder is writable";
  const fs::path in = write("in.bvh", small_bvh());
  fs::create_directories(dir_ / "ro");
  fs::permissions(dir_ / "ro", fs::perms::owner_read | fs::perms::owner_exec);
  const auto r = run("convert " + q(in) + " -o " + q(dir_ / "ro" / "out.bvh"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("Permission denied"), std::string::npos) << r.err;
}

TEST_F(CliHardening, OverwritingKeepsTheModeAndWritesThroughASymlink) {
  const fs::path in = write("in.bvh", small_bvh());
  const fs::path out = write("out.bvh", "old");
  ::chmod(out.c_str(), 0640);
  ASSERT_EQ(run("convert " + q(in) + " -o " + q(out)).status, 0);
  struct stat st {};
  ASSERT_EQ(::stat(out.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  EXPECT_EQ(read_bvh(out).motion.frame_count, 6);
  // A symlink (relative, into a sub-folder) stays a link; its target gets the content and keeps its mode.
  fs::create_directories(dir_ / "real");
  const fs::path target = write("real/target.bvh", "old");
  ::chmod(target.c_str(), 0600);
  const fs::path link = dir_ / "link.bvh";
  fs::create_symlink("real/target.bvh", link);
  const auto r = run("convert " + q(in) + " -o " + q(link));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(fs::read_symlink(link), fs::path("real/target.bvh"));
  EXPECT_EQ(read_bvh(target).motion.frame_count, 6);
  ASSERT_EQ(::stat(target.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_ / "real")) ++entries;
  EXPECT_EQ(entries, 1);  // no temporary left
}

// An output that is an input is refused (exit 2) and the input is left alone, whatever name reaches it.
TEST_F(CliHardening, OutputThatIsAnInputIsRefused) {
  const std::string text = small_bvh();
  const fs::path in = write("same.bvh", text);
  fs::create_symlink("same.bvh", dir_ / "link.bvh");
  fs::create_hard_link(in, dir_ / "hard.bvh");
  for (const fs::path& out : {in, dir_ / "link.bvh", dir_ / "hard.bvh", dir_ / "." / "same.bvh"}) {
    const auto r = run("convert " + q(in) + " -o " + q(out) + " --frames 0:2");
    EXPECT_EQ(r.status, 2) << out << ": " << r.err;
    EXPECT_NE(r.err.find("the same file"), std::string::npos) << r.err;
    EXPECT_EQ(read_text_file(in), text);
    for (const char* cmd : {"positions", "angles"}) EXPECT_EQ(run(std::string(cmd) + " " + q(in) + " -o " + q(out)).status, 2) << cmd;
    EXPECT_EQ(run("render " + q(in) + " -o " + q(out)).status, 2);
    EXPECT_EQ(read_text_file(in), text);
  }
  // learn: an input file, or a @list, as the model.
  const fs::path list = write("list.txt", in.string() + "\n");
  EXPECT_EQ(run("learn " + q(in) + " -o " + q(dir_ / "hard.bvh")).status, 2);
  EXPECT_EQ(run("learn @" + list.string() + " -o " + q(list)).status, 2);
  EXPECT_EQ(read_text_file(in), text);
  EXPECT_EQ(read_text_file(list), in.string() + "\n");
}

TEST_F(CliHardening, MergeRefusesItsInputAsOutputAndWarnsAboutAModelWithItself) {
  const fs::path m = dir_ / "m.json";
  RegionModel model(30.0);
  JointHistogram& h = model.get_or_add("Head", {"Neck", "Spine1", "Spine"}, true);
  h.counts[7] = 5;
  model.provenance.frames = 5;
  write_region_model(model, m);
  const std::string before = read_text_file(m);
  const auto refused = run("merge " + q(m) + " " + q(m) + " -o " + q(m));
  EXPECT_EQ(refused.status, 2) << refused.err;
  EXPECT_EQ(read_text_file(m), before);
  fs::create_symlink("m.json", dir_ / "alias.json");
  const auto r = run("merge " + q(m) + " " + q(dir_ / "alias.json") + " -o " + q(dir_ / "out.json"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("with itself"), std::string::npos) << r.err;
  EXPECT_EQ(read_region_model(dir_ / "out.json").find("Head")->counts[7], 10u);  // still merged, as asked
}

// RFC 4180: a joint named Left,Up"Leg is one quoted field.
TEST_F(CliHardening, CsvFieldsAreQuoted) {
  const std::string name = "Left,Up\"Leg";
  const fs::path in = write("q.bvh", chain_bvh(name, 2));
  const auto p = run("positions " + q(in));
  ASSERT_EQ(p.status, 0) << p.err;
  const auto rows = parse_csv(p.out);
  ASSERT_EQ(rows.size(), 1u + 2 * 5);
  int named = 0;
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 5u) << p.out;
    named += row[1] == name;
  }
  EXPECT_EQ(named, 2);
  EXPECT_NE(p.out.find(",\"Left,Up\"\"Leg\","), std::string::npos) << p.out;
  const auto a = run("angles " + q(in));
  ASSERT_EQ(a.status, 0) << a.err;
  const auto arows = parse_csv(a.out);
  ASSERT_GT(arows.size(), 1u);
  named = 0;
  for (const auto& row : arows) {
    ASSERT_EQ(row.size(), 4u) << a.out;
    named += row[1] == name;
  }
  EXPECT_EQ(named, 2) << a.out;  // Head (refs Left,Up"Leg, Chest, Spine) is a joint; Left,Up"Leg is one too
}

// Names are bytes; every output carries a Windows-1252 name as the same valid UTF-8 (text.hpp).
TEST(Utf8FromBytes, KeepsUtf8AndReadsOtherBytesAsWindows1252) {
  EXPECT_EQ(utf8_from_bytes("Hips"), "Hips");
  EXPECT_EQ(utf8_from_bytes("B\xC3\xAD" "ceps"), "B\xC3\xAD" "ceps");  // valid UTF-8 kept
  EXPECT_EQ(utf8_from_bytes("B\xED" "ceps"), "B\xC3\xAD" "ceps");        // 0xED = U+00ED
  EXPECT_EQ(utf8_from_bytes("\x80\x9F"), "\xE2\x82\xAC\xC5\xB8");        // U+20AC, U+0178
  EXPECT_EQ(utf8_from_bytes("\x81"), "\xEF\xBF\xBD");                    // undefined in 1252
  EXPECT_EQ(utf8_from_bytes("\xC3("), "\xC3\x83(");                      // a cut sequence is bytes
  EXPECT_EQ(utf8_from_bytes("\xED\xA0\x80"), "\xC3\xAD\xC2\xA0\xE2\x82\xAC");  // a surrogate is not UTF-8
  EXPECT_EQ(utf8_from_bytes("\xC0\xAF"), "\xC3\x80\xC2\xAF");            // overlong
  EXPECT_TRUE(is_valid_utf8("\xF0\x9F\x98\x80"));
  EXPECT_FALSE(is_valid_utf8("\xF4\x90\x80\x80"));                       // above U+10FFFF
  EXPECT_TRUE(is_valid_utf8(utf8_from_bytes("\xFF\xFE\x00\x9D\xC3")));
}

const char* kNeck1252 = "N\xE9" "ck&<1>";         // bytes E9 = e-acute in Windows-1252, and XML's specials
const char* kNeckUtf8 = "N\xC3\xA9" "ck&<1>";

TEST_F(CliHardening, Windows1252NamesInEveryOutputOfASmallRig) {
  const fs::path in = write("w.bvh", chain_bvh(kNeck1252, 3));
  // info --json
  const auto info = run("info --json " + q(in));
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_EQ(info.err.find("type_error"), std::string::npos) << info.err;
  EXPECT_NE(info.err.find("not UTF-8"), std::string::npos) << info.err;  // said once, as a warning
  const auto ij = nlohmann::json::parse(info.out);
  EXPECT_EQ(ij["joints"][3]["name"], kNeckUtf8);
  EXPECT_EQ(ij["joints"][4]["parent"], kNeckUtf8);
  // refs --json: as joint and as reference
  const auto refs = run("refs --json " + q(in));
  ASSERT_EQ(refs.status, 0) << refs.err;
  bool seen_joint = false, seen_ref = false;
  for (const auto& r : nlohmann::json::parse(refs.out)) {
    seen_joint = seen_joint || r["joint"] == kNeckUtf8;
    for (const auto& x : r["refs"]) seen_ref = seen_ref || x == kNeckUtf8;
  }
  EXPECT_TRUE(seen_joint && seen_ref) << refs.out;
  // positions and angles CSV
  const auto pos = run("positions " + q(in));
  ASSERT_EQ(pos.status, 0) << pos.err;
  EXPECT_TRUE(is_valid_utf8(pos.out));
  EXPECT_NE(pos.out.find(std::string(",") + kNeckUtf8 + ","), std::string::npos);
  const auto ang = run("angles " + q(in));
  ASSERT_EQ(ang.status, 0) << ang.err;
  EXPECT_TRUE(is_valid_utf8(ang.out));
  EXPECT_NE(ang.out.find(std::string(",") + kNeckUtf8 + ","), std::string::npos) << ang.out;
  // convert writes the UTF-8 name
  ASSERT_EQ(run("convert " + q(in) + " -o " + q(dir_ / "c.bvh")).status, 0);
  EXPECT_TRUE(read_bvh(dir_ / "c.bvh").skeleton.find(kNeckUtf8).has_value());
  // render --highlight with the file's bytes or with the UTF-8 name: well-formed SVG naming the joint
  for (const char* name : {kNeck1252, kNeckUtf8}) {
    const fs::path svg = dir_ / "r.svg";
    const auto r = run("render " + q(in) + " -o " + q(svg) + " --highlight " + test::sh_quote(name) + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const std::string text = read_text_file(svg);
    EXPECT_TRUE(is_valid_utf8(text));
    EXPECT_NE(text.find("N\xC3\xA9" "ck&amp;&lt;1&gt;"), std::string::npos);
    if (have_python3()) {
      EXPECT_TRUE(xml_well_formed(svg)) << text.substr(0, 2000);
    }
  }
}

// The outputs of the region commands on a real rig with one joint named in Windows-1252.
TEST_F(CliHardening, Windows1252NamesInModelsChecksAndPlots) {
  const fs::path cmu = fs::path(VTMOTION_SHARED_DIR) / "data/cmu-mb/02_01.bvh";
  if (!fs::exists(cmu)) GTEST_SKIP() << "shared data absent: " << cmu;
  std::string text = read_text_file(cmu);
  // LeftHandIndex1 is analysed with --all-joints; renamed, no profile knows it, so the model keeps the rig's name.
  const std::string from = "LeftHandIndex1", to = "LeftH\xE4ndIndex1", to_utf8 = "LeftH\xC3\xA4ndIndex1";
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at)) text.replace(at, from.size(), to);
  const fs::path in = write("w.bvh", text);
  const fs::path model = dir_ / "model.json";
  const auto learn = run("learn --all-joints --json " + q(in) + " -o " + q(model));
  ASSERT_EQ(learn.status, 0) << learn.err;
  EXPECT_TRUE(nlohmann::json::parse(learn.out)["joints"].dump().find(to_utf8) != std::string::npos) << learn.out;
  const std::string model_text = read_text_file(model);
  EXPECT_TRUE(is_valid_utf8(model_text));
  const auto mj = nlohmann::json::parse(model_text);
  bool named = false;
  for (const auto& j : mj["joints"]) named = named || j["name"] == to_utf8;
  EXPECT_TRUE(named);
  const RegionModel m = read_region_model(model);
  ASSERT_NE(m.find(to_utf8), nullptr);
  // check --json against that model finds the joint under the same name
  const auto check = run("check --json " + q(in) + " --model " + q(model));
  ASSERT_EQ(check.status, 0) << check.err;
  const auto cj = nlohmann::json::parse(check.out);
  bool checked = false;
  for (const auto& j : cj["joints"]) checked = checked || (j["joint"] == to_utf8 && j["frames"].get<int>() > 0);
  EXPECT_TRUE(checked) << check.out.substr(0, 3000);
  // plot --json, and every SVG well-formed
  const auto plot = run("plot " + q(model) + " -o " + q(dir_ / "plots") + " --json --overlay " + q(in));
  ASSERT_EQ(plot.status, 0) << plot.err;
  EXPECT_NE(plot.out.find(to_utf8), std::string::npos);
  EXPECT_TRUE(is_valid_utf8(read_text_file(dir_ / "plots" / "index.html")));
  EXPECT_NE(read_text_file(dir_ / "plots" / "index.html").find(to_utf8), std::string::npos);
  int svgs = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "plots")) {
    if (e.path().extension() != ".svg") continue;
    ++svgs;
    EXPECT_TRUE(is_valid_utf8(read_text_file(e.path()))) << e.path();
    if (have_python3()) {
      EXPECT_TRUE(xml_well_formed(e.path())) << e.path();
    }
  }
  EXPECT_EQ(svgs, static_cast<int>(m.joints.size()));
  // validate --json on a folder whose file names are not UTF-8 either
  fs::create_directories(dir_ / "data");
  fs::copy_file(in, dir_ / "data" / "02_\xE9.bvh");
  fs::copy_file(in, dir_ / "data" / "03_\xE9.bvh");
  const auto v = run("validate --json --data " + q(dir_ / "data") + " --train-subjects 02 --test-subjects 03 --random 10 -o " + q(dir_ / "v.md"));
  ASSERT_EQ(v.status, 0) << v.err;
  EXPECT_NO_THROW({ const auto parsed = nlohmann::json::parse(v.out); (void)parsed; }) << v.out;
  EXPECT_TRUE(is_valid_utf8(read_text_file(dir_ / "v.md")));
}

// One size limit for learning, writing, merging and reading, checked before learning.
TEST(ModelSizeLimit, SmallestBinAndTheCheck) {
  // At most 1365 rows fit 18 joints (18 * 2 * 1365^2 <= 2^26 < 18 * 2 * 1366^2); the largest row count
  // below that giving a bin of at most 3 decimals is 1250 (180000 = 2^5 3^2 5^4): 0.144 degrees.
  EXPECT_DOUBLE_EQ(smallest_bin_deg(18), 0.144);
  EXPECT_LE(18u * 2 * 1365 * 1365, kMaxModelCells);
  EXPECT_GT(18u * 2 * 1366 * 1366, kMaxModelCells);
  EXPECT_DOUBLE_EQ(smallest_bin_deg(1), 0.1);     // capped by the 1800-row grid
  EXPECT_NO_THROW(check_model_size(0.144, 18));
  EXPECT_NO_THROW(check_model_size(0.1, 10));     // 10 * 6.48e6 <= 2^26
  EXPECT_THROW(check_model_size(0.1, 11), ModelSizeError);
  try {
    check_model_size(0.1, 18);
    FAIL();
  } catch (const ModelSizeError& e) {
    EXPECT_NE(std::string(e.what()).find("smallest bin for 18 joints is 0.144 degrees"), std::string::npos) << e.what();
  }
  // The reader refuses the same models, with the location of "joints", before allocating them.
  std::string text = "{\"format\": \"vtmotion-regions\", \"version\": 1, \"bin_deg\": 0.1,\n\"joints\": [";
  for (int k = 0; k < 11; ++k) text += std::string(k ? "," : "") + "{\"name\": \"J" + std::to_string(k) + "\", \"refs\": [\"a\", \"b\", \"c\"], \"counts\": []}";
  text += "]}";
  try {
    (void)region_model_from_json(text, "big.json");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().line, 2) << e.what();
    EXPECT_NE(std::string(e.what()).find("2^26"), std::string::npos) << e.what();
  }
}

TEST_F(CliHardening, LearnAndValidateRefuseATooFineBinBeforeAnyWork) {
  const fs::path in = write("in.bvh", small_bvh());
  const auto l = run("learn " + q(in) + " -o " + q(dir_ / "m.json") + " --bin 0.1");
  EXPECT_EQ(l.status, 2) << l.err;
  EXPECT_NE(l.err.find("0.144"), std::string::npos) << l.err;
  EXPECT_FALSE(fs::exists(dir_ / "m.json"));
  const auto v = run("validate --data " + q(dir_) + " --bin 0.1");
  EXPECT_EQ(v.status, 2) << v.err;
  EXPECT_NE(v.err.find("0.144"), std::string::npos) << v.err;
  EXPECT_EQ(run("learn " + q(in) + " -o " + q(dir_ / "m.json") + " --bin 0.7").status, 2);  // does not divide 180
}

// Counts are checked exactly, not modulo 2^64.
TEST(ModelCounts, AWrappedTotalIsRefusedWithItsLocation) {
  const std::string big = "9223372036854775808";  // 2^63: two of them wrap to 0
  const std::string text = "{\"format\": \"vtmotion-regions\", \"version\": 1, \"bin_deg\": 30,\n\"joints\": [{\"name\": \"Head\", "
                           "\"refs\": [\"Neck\", \"Spine1\", \"Spine\"], \"total\": 0,\n\"counts\": [[0, 0, " + big + "],\n[0, 1, " + big + "]]}]}";
  try {
    (void)region_model_from_json(text, "wrap.json");
    FAIL() << "accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().line, 4) << e.what();
    EXPECT_NE(std::string(e.what()).find("2^64"), std::string::npos) << e.what();
  }
}

TEST(ModelCounts, MergeRefusesCountsThatWouldWrapAndChangesNothing) {
  RegionModel a(30.0), b(30.0);
  a.get_or_add("Head", {"Neck", "Spine1", "Spine"}, true).counts[13] = std::uint64_t{1} << 63;
  b.get_or_add("Head", {"Neck", "Spine1", "Spine"}, true).counts[13] = std::uint64_t{1} << 63;
  try {
    a.merge(b);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("joint Head, cell [1, 1]"), std::string::npos) << e.what();  // 13 = 1 * 12 + 1
  }
  EXPECT_EQ(a.find("Head")->counts[13], std::uint64_t{1} << 63);
  // Cells that fit but a total that does not.
  RegionModel c(30.0);
  c.get_or_add("Head", {"Neck", "Spine1", "Spine"}, true).counts[14] = std::uint64_t{1} << 63;
  EXPECT_THROW(a.merge(c), Error);
  EXPECT_EQ(a.find("Head")->counts[14], 0u);
  RegionModel d(30.0);
  d.provenance.frames = ~std::uint64_t{0};
  a.provenance.frames = 1;
  EXPECT_THROW(a.merge(d), Error);
}

TEST_F(CliHardening, MergeOfWrappingModelsIsALocatedError) {
  RegionModel a(30.0);
  a.get_or_add("Head", {"Neck", "Spine1", "Spine"}, true).counts[13] = std::uint64_t{1} << 63;
  write_region_model(a, dir_ / "a.json");
  write_region_model(a, dir_ / "b.json");
  const auto r = run("merge " + q(dir_ / "a.json") + " " + q(dir_ / "b.json") + " -o " + q(dir_ / "m.json"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("b.json: joint Head, cell [1, 1]"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "m.json"));
}

// The small ones.
TEST_F(CliHardening, PositionsOfAZeroFrameFileIsAHeaderOnlyCsv) {
  const fs::path in = write("zero.bvh", small_bvh("Leg", 0));
  const auto r = run("positions " + q(in));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "frame,joint,x,y,z\n");
  EXPECT_NE(run("positions " + q(in) + " --frames 0:1").status, 0);  // an explicit range must exist
}

TEST_F(CliHardening, HelpTextsSayWhatTheCommandsDo) {
  const auto c = run("convert --help");
  EXPECT_NE(c.out.find("or 6 with OFFSET 0 where their position channels vary"), std::string::npos) << c.out;
  // plot takes --mass like check; --model-mass is a hidden alias.
  const auto p = run("plot --help");
  EXPECT_NE(p.out.find("--mass"), std::string::npos);
  EXPECT_EQ(p.out.find("--model-mass"), std::string::npos) << p.out;
  EXPECT_NE(run("check --help").out.find("--mass"), std::string::npos);
}

TEST_F(CliHardening, LearnSummaryStartsOnItsOwnLineOnATerminal) {
  const fs::path cmu = fs::path(VTMOTION_SHARED_DIR) / "data/cmu-mb/02_01.bvh";
  if (!fs::exists(cmu)) GTEST_SKIP() << "shared data absent: " << cmu;
  if (std::system("script --version >/dev/null 2>&1") != 0) GTEST_SKIP() << "no script(1) to give the run a terminal";
  // script(1) runs the command on a pseudo-terminal: stderr is a terminal, so the progress line shows.
  const std::string inner = test::sh_quote(cli()) + " learn " + q(cmu) + " -o " + q(dir_ / "m.json");
  const auto r = shell("script -qec " + test::sh_quote(inner) + " /dev/null");
  const std::string& out = r.out;
  const auto at = out.find("learned 1 files");
  ASSERT_NE(at, std::string::npos) << out;
  EXPECT_NE(out.find("learn 100%"), std::string::npos) << out;
  ASSERT_GT(at, 0u);
  EXPECT_EQ(out[at - 1], '\n') << out;
}

}  // namespace
}  // namespace vtmotion
