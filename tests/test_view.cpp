// The viewer page (view_page.hpp, vtmotion view, retarget --view): the pieces in C++, and the page itself
// in a real browser. The browser tests run headless Chromium through tools/view_page_probe.py (the
// DevTools protocol on a pipe, Python's standard library) and compare what the page reports (frame
// counts, the joint positions three.js computed from the embedded channels, joint states, contacts)
// with our own forward kinematics, check and contact detection; any console error fails them. They skip
// when Chromium, Python or three.js is missing, unless VTMOTION_REQUIRE_CLIENTS=1 (CI).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli_run.hpp"
#include "test_data.hpp"
#include "vtmotion/body_scale.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/check.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/view_page.hpp"

namespace fs = std::filesystem;
using vtmotion::test::CliTest;
using vtmotion::test::sh_quote;

namespace {

#define VIEW_REQUIRE(reason)                                                                       \
  do {                                                                                             \
    const std::optional<std::string> why_ = (reason);                                              \
    if (why_) {                                                                                    \
      const char* req_ = std::getenv("VTMOTION_REQUIRE_CLIENTS");                                  \
      if (req_ && std::string(req_) == "1") FAIL() << *why_ << " (VTMOTION_REQUIRE_CLIENTS=1)";    \
      GTEST_SKIP() << *why_;                                                                       \
    }                                                                                              \
  } while (0)

bool on_path(const std::string& name) {
  return std::system(("command -v " + name + " > /dev/null 2>&1").c_str()) == 0;
}

// three.js as the CLI would find it: $VTMOTION_THREE_DIR, <build>/threejs, /tmp/threejs-client.
std::optional<fs::path> three_dir() {
  const char* env = std::getenv("VTMOTION_THREE_DIR");
  std::vector<fs::path> candidates;
  if (env && *env) candidates.emplace_back(env);
  candidates.push_back(fs::path(VTMOTION_CLI).parent_path() / "threejs");
  candidates.emplace_back("/tmp/threejs-client");
  for (const auto& c : candidates)
    if (auto p = vtmotion::find_three_package(c)) return p;
  return std::nullopt;
}

std::optional<std::string> three_missing() {
  if (!three_dir())
    return std::string("three.js not found: run tools/install_clients.sh or set VTMOTION_THREE_DIR");
  return std::nullopt;
}

std::string chromium() {
  if (const char* c = std::getenv("VTMOTION_CHROMIUM"); c && *c) return c;
  for (const char* n : {"chromium", "chromium-browser", "google-chrome"})
    if (on_path(n)) return n;
  return "";
}

std::optional<std::string> browser_missing() {
  if (auto t = three_missing()) return t;
  if (!on_path("python3")) return std::string("python3 not on PATH");
  if (chromium().empty()) return std::string("Chromium not found (apt-get install chromium, or tools/install_clients.sh)");
  return std::nullopt;
}

const fs::path kProbe = fs::path(VTMOTION_SOURCE_DIR) / "tools" / "view_page_probe.py";

// A real file of a rig, or the project's synthetic copy of that rig when ../shared is absent.
fs::path rig_file(const std::string& shared_rel, const std::string& synthetic) {
  const fs::path shared = fs::path(VTMOTION_SHARED_DIR) / "data" / shared_rel;
  return fs::exists(shared) ? shared : vtmotion::testing_data::synthetic_file(synthetic);
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

double body_height(const vtmotion::Skeleton& sk) {
  return vtmotion::body_measures(sk, vtmotion::map_humanoid(sk)).body_height;
}

// Our world positions of every joint, then every End Site, at frame f.
std::vector<Eigen::Vector3d> our_positions(const vtmotion::MotionFile& m, int f) {
  vtmotion::KinematicsWorkspace<double> ws;
  vtmotion::forward_kinematics(m.skeleton, m.motion.frame(f).data(), ws);
  std::vector<Eigen::Vector3d> out = ws.world_position, ends;
  vtmotion::end_site_positions(m.skeleton, ws, ends);
  out.insert(out.end(), ends.begin(), ends.end());
  return out;
}

class ViewTest : public CliTest {
 protected:
  // Runs the probe on a page; returns its JSON (the test fails on console errors separately).
  nlohmann::json probe(const fs::path& page, const std::string& args) {
    const fs::path out = dir_ / (page.stem().string() + ".probe.json");
    const auto r = shell("python3 " + sh_quote(kProbe.string()) + " " + q(page) + " " + q(out) + " --chromium " +
                         sh_quote(chromium()) + " " + args);
    EXPECT_TRUE(fs::exists(out)) << r.err;
    if (!fs::exists(out)) return nlohmann::json::object();
    EXPECT_EQ(r.status, 0) << r.err;
    return read_json(out);
  }
  std::string three_arg() const { return " --three " + q(*three_dir()); }
};

}  // namespace

// ---- Pieces

TEST(ViewPage, StripJavascriptKeepsStringsTemplatesAndRegularExpressions) {
  const std::string src =
      "// a comment line\n"
      "    const a = \"// not a comment\", b = '/* nor this */';\n"
      "\t\tconst c = `line 1\n    kept indent ${ x /* gone */ + `in${y}` } // kept`; // gone\n"
      "/** block\n * comment */\n"
      "const r = /\\/*[/]x/g.test(s), d = a / 2 / b;\n"
      "return/* c */x;\n"
      "\n\n   \n"
      "if (a) { b(); }   \n";
  const std::string want =
      "const a = \"// not a comment\", b = '/* nor this */';\n"
      "const c = `line 1\n    kept indent ${ x  + `in${y}` } // kept`;\n"
      "const r = /\\/*[/]x/g.test(s), d = a / 2 / b;\n"
      "return x;\n"
      "if (a) { b(); }\n";
  EXPECT_EQ(vtmotion::strip_javascript(src), want);
  EXPECT_THROW(vtmotion::strip_javascript("const s = 'open;\n"), vtmotion::Error);
  EXPECT_THROW(vtmotion::strip_javascript("const t = `open"), vtmotion::Error);
  EXPECT_THROW(vtmotion::strip_javascript("/* open"), vtmotion::Error);
}

TEST(ViewPage, Base64IsRfc4648) {
  EXPECT_EQ(vtmotion::base64_encode(""), "");
  EXPECT_EQ(vtmotion::base64_encode("f"), "Zg==");
  EXPECT_EQ(vtmotion::base64_encode("fo"), "Zm8=");
  EXPECT_EQ(vtmotion::base64_encode("foo"), "Zm9v");
  EXPECT_EQ(vtmotion::base64_encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(vtmotion::base64_encode(std::string("\xff\x00\x80", 3)), "/wCA");
}

// deflate_raw against an independent inflater (Python's zlib, raw stream): empty input, bytes of every
// value (the 9-bit literals), runs longer than the longest match (258), matches at the far end of the
// window (distance codes 28 and 29), pseudo-random bytes without matches, and three.js-like text.
TEST_F(ViewTest, DeflateRoundTripsThroughZlib) {
  if (!on_path("python3")) GTEST_SKIP() << "python3 not on PATH";
  std::vector<std::string> inputs = {"", "a", std::string(1000, 'x')};
  std::string all;
  for (int i = 0; i < 256; ++i) all += static_cast<char>(i);
  inputs.push_back(all + all);
  std::string far_match;
  unsigned x = 12345;
  for (int i = 0; i < 30000; ++i) {
    x = x * 1103515245u + 12345u;
    far_match += static_cast<char>(x >> 24);
  }
  const std::string random = far_match;
  far_match += far_match.substr(0, 500);  // a match 30,000 bytes back
  inputs.push_back(random);
  inputs.push_back(far_match);
  std::string text;
  for (int i = 0; i < 2000; ++i) text += "function f" + std::to_string(i % 37) + "(a, b) { return a * " + std::to_string(i) + " + b; }\n";
  inputs.push_back(text);
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    SCOPED_TRACE("input " + std::to_string(k));
    const fs::path z = write("in" + std::to_string(k) + ".z", vtmotion::deflate_raw(inputs[k]));
    const fs::path back = dir_ / ("out" + std::to_string(k));
    const auto r = shell("python3 -c \"import sys, zlib; open(sys.argv[2], 'wb').write(zlib.decompress(open(sys.argv[1], 'rb').read(), -15))\" " +
                         q(z) + " " + q(back));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(vtmotion::read_text_file(back), inputs[k]);
    if (k == 6) {
      EXPECT_LT(fs::file_size(z), inputs[k].size() / 4);  // repetitive text shrinks
    }
  }
}

TEST(ViewPage, MissingThreeIsAnErrorNamingTheFolder) {
  vtmotion::ViewMotion vm;
  vm.name = "walk";
  vm.motion = vtmotion::read_bvh(vtmotion::testing_data::data_file("cmu-mb/02_01.bvh"));
  vtmotion::ViewPageOptions opt;
  opt.three_dir = "/nonexistent/three-folder";
  try {
    vtmotion::build_view_page({vm}, opt);
    FAIL() << "no error";
  } catch (const vtmotion::Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/three-folder"), std::string::npos) << e.what();
  }
  EXPECT_THROW(vtmotion::build_view_page({}, opt), vtmotion::Error);
}

TEST(ViewPage, PageEmbedsThreeWithItsLicenceAndNoNetwork) {
  VIEW_REQUIRE(three_missing());
  vtmotion::ViewMotion vm;
  vm.name = "walk";
  vm.motion = vtmotion::read_bvh(vtmotion::testing_data::data_file("cmu-mb/02_01.bvh"));
  vtmotion::ViewPageOptions opt;
  opt.three_dir = *three_dir();
  opt.title = "walk <02_01>";
  const vtmotion::ViewPage page = vtmotion::build_view_page({vm}, opt);
  const std::string& h = page.html;
  std::ifstream lic(*three_dir() / "LICENSE");
  std::string first_line;
  std::getline(lic, first_line);
  EXPECT_NE(h.find("The MIT License"), std::string::npos);
  EXPECT_NE(h.find(first_line), std::string::npos);
  EXPECT_EQ(h.find("<script src"), std::string::npos);
  EXPECT_EQ(h.find("<link"), std::string::npos);
  EXPECT_NE(h.find("walk &lt;02_01&gt;"), std::string::npos);  // the title escaped
  ASSERT_EQ(page.motions.size(), 1u);
  EXPECT_EQ(page.motions[0].frames, vm.motion.motion.frame_count);
  EXPECT_EQ(page.motions[0].up_axis, 1);
  EXPECT_GT(page.motions[0].contact_runs, 4);  // a walk: contacts detected
}

// ---- The command line

TEST_F(ViewTest, CliRefusesMissingThreeWithExitOneAndNoPage) {
  const fs::path page = dir_ / "page.html";
  const std::string walk = q(vtmotion::testing_data::data_file("cmu-mb/02_01.bvh"));
  auto r = run("view " + walk + " -o " + q(page) + " --three /nonexistent/three");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("three.js not found"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(page));
  r = shell("VTMOTION_THREE_DIR=/nonexistent/three " + sh_quote(cli()) + " view " + walk + " -o " + q(page));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("VTMOTION_THREE_DIR"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(page));
}

TEST_F(ViewTest, CliUsageErrorsExitTwo) {
  const std::string walk = q(vtmotion::testing_data::data_file("cmu-mb/02_01.bvh"));
  EXPECT_EQ(run("view " + walk).status, 2);  // no -o
  EXPECT_EQ(run("view " + walk + " -o " + q(dir_ / "p.html") + " --name a --name b").status, 2);
  EXPECT_EQ(run("view " + q(vtmotion::testing_data::data_file("cmu-asfamc/02.asf")) + " -o " + q(dir_ / "p.html")).status, 2);
  EXPECT_EQ(run("view " + walk + " -o " + walk).status, 2);  // the output is an input
  const auto help = run("view --help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("self-contained"), std::string::npos);
}

TEST_F(ViewTest, CliBadInputExitsOne) {
  VIEW_REQUIRE(three_missing());
  const fs::path bad = write("bad.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n");
  const auto r = run("view " + q(bad) + " -o " + q(dir_ / "p.html") + three_arg());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("bad.bvh:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "p.html"));
}

// ---- In the browser

// Three rigs on one page (CMU, CC_Base, Bandai Namco: real files, or the project's synthetic rigs without
// ../shared); the CMU walk has one frame bent outside its region by hand.
TEST_F(ViewTest, BrowserPoseAgreesWithOurKinematicsOnThreeRigs) {
  VIEW_REQUIRE(browser_missing());
  vtmotion::MotionFile cmu = vtmotion::read_bvh(vtmotion::testing_data::data_file("cmu-mb/02_01.bvh"));
  // The known-outside joint: at frame 40 the left upper arm (whose direction LeftForeArm's angles
  // describe: the elbow seen from the shoulder) turned 120 degrees about the shoulder's Y axis.
  constexpr int kBent = 40;
  const int arm = *cmu.skeleton.find("LeftArm");
  {
    const auto& l = cmu.skeleton.layout(arm);
    auto row = cmu.motion.frame(kBent);
    for (int k = 0; k < l.rotation_count; ++k) row[l.rotation_channel[k]] = l.rotation_axis[k] == 1 ? 120 : 0;
  }
  const vtmotion::CheckResult check = vtmotion::check_motion(cmu, vtmotion::read_default_model());
  const vtmotion::JointCheck* jc = nullptr;
  for (const auto& j : check.joints)
    if (j.joint == "LeftForeArm") jc = &j;
  ASSERT_NE(jc, nullptr);
  ASSERT_FALSE(jc->worst.empty());
  ASSERT_EQ(jc->worst[0].frame, kBent) << "the bent frame must be the joint's worst (premise of the test)";
  const fs::path cmu_path = dir_ / "02_01_bent.bvh";
  vtmotion::write_text_file_atomic(cmu_path, vtmotion::write_bvh(cmu.skeleton, cmu.motion));
  const fs::path cc = rig_file("cmu-ccbase/002_01.bvh", "ccbase_02_01.bvh");
  const fs::path bn = rig_file("bandai-namco/dataset-1_walk_normal_001.bvh", "bandai_02_01.bvh");
  const std::vector<fs::path> files = {cmu_path, cc, bn};
  std::vector<vtmotion::MotionFile> ours;
  for (const auto& f : files) ours.push_back(vtmotion::read_bvh(f));

  const fs::path page = dir_ / "rigs.html";
  const auto made = run("view " + q(cmu_path) + " " + q(cc) + " " + q(bn) + " -o " + q(page) + three_arg());
  ASSERT_EQ(made.status, 0) << made.err;
  const int last = ours[0].motion.frame_count - 1;
  const nlohmann::json r = probe(page, "--frames 0,1," + std::to_string(kBent) + ",77," + std::to_string(last) +
                                           " --states LeftForeArm,LeftUpLeg --screenshot " + q(dir_ / "rigs.png") +
                                           " --frame " + std::to_string(kBent) + " --hover 0:LeftForeArm --select 0:LeftForeArm");
  ASSERT_TRUE(r.value("ready", false)) << r.dump().substr(0, 2000);
  EXPECT_TRUE(r["console_errors"].empty()) << r["console_errors"].dump();
  EXPECT_TRUE(r["error"].is_null()) << r["error"].dump();
  EXPECT_EQ(r["three_revision"], "187");
  ASSERT_EQ(r["motions"].size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(files[i].string());
    EXPECT_EQ(r["motions"][i]["frames"].get<int>(), ours[i].motion.frame_count);
    EXPECT_EQ(r["motions"][i]["joints"].get<int>(), ours[i].skeleton.joint_count());
    EXPECT_EQ(r["motions"][i]["checked"].get<int>(), 18);
    const double H = body_height(ours[i].skeleton);
    double worst = 0;
    for (const auto& [frame_text, per_motion] : r["frames"].items()) {
      // Each motion at the page's time (other frame rates: CC_Base 60, Bandai Namco 30 fps).
      const int f = r["frame_of"][frame_text][i].get<int>();
      const double t = std::stoi(frame_text) * ours[0].motion.frame_time;
      EXPECT_EQ(f, std::min(ours[i].motion.frame_count - 1, static_cast<int>(std::floor(t / ours[i].motion.frame_time + 1e-6))));
      const auto mine = our_positions(ours[i], f);
      const auto& page_pos = per_motion[i];
      ASSERT_EQ(page_pos.size(), mine.size()) << "frame " << f;
      for (std::size_t k = 0; k < mine.size(); ++k) {
        const Eigen::Vector3d p(page_pos[k][1].get<double>(), page_pos[k][2].get<double>(), page_pos[k][3].get<double>());
        worst = std::max(worst, (p - mine[k]).norm());
      }
    }
    std::cout << "[ view ] " << files[i].filename().string() << ": largest difference three.js - ours " << worst
              << " file units = " << worst / H << " H\n";
    EXPECT_LT(worst, 1e-4 * H);
  }
  // The bent elbow: outside in the page, red, with the distance check measured (to the 0.1 degree step).
  const auto& bent = r["states"][std::to_string(kBent)][0];
  EXPECT_EQ(bent["LeftForeArm"], "outside");
  EXPECT_EQ(r["colours"][std::to_string(kBent)][0]["LeftForeArm"], "#d7261e");
  const auto& a = r["angles"][std::to_string(kBent)][0]["LeftForeArm"];
  EXPECT_NEAR(a["distance"].get<double>(), jc->worst[0].distance_deg, 0.1);
  EXPECT_NEAR(a["zeta"].get<double>(), jc->worst[0].zeta_deg, 0.1);
  EXPECT_EQ(r["states"]["1"][0]["LeftForeArm"], "inside");
  EXPECT_NE(r.value("panel", "").find("LeftForeArm"), std::string::npos);
  // Hover (a real mouse event at the elbow): the tooltip and the panel name the joint and say outside.
  ASSERT_TRUE(r.contains("hover")) << r.dump().substr(0, 1000);
  const std::string tip = r["hover"]["tip"].is_string() ? r["hover"]["tip"].get<std::string>() : "";
  EXPECT_NE(tip.find("LeftForeArm"), std::string::npos) << tip;
  EXPECT_NE(tip.find("outside"), std::string::npos) << tip;
  const std::string hover_panel = r["hover"]["panel"].is_string() ? r["hover"]["panel"].get<std::string>() : "";
  EXPECT_NE(hover_panel.find("outside"), std::string::npos) << hover_panel;
  // Contacts: the page's planted feet at frame 77 are the ones detected on the walk.
  const auto contacts = vtmotion::detect_view_contacts(ours[0]);
  std::vector<std::string> want;
  for (const auto& c : contacts)
    for (const auto& [b, e] : c.runs)
      if (b <= 77 && 77 < e) want.push_back(c.joint);
  EXPECT_FALSE(want.empty());
  EXPECT_EQ(r["contacts"]["77"][0].get<std::vector<std::string>>(), want);
  // The screenshot: a real PNG.
  std::ifstream png(dir_ / "rigs.png", std::ios::binary);
  char magic[8] = {};
  png.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_GT(fs::file_size(dir_ / "rigs.png"), 10000u);
  if (const char* keep = std::getenv("VTMOTION_VIEW_SCREENSHOT"); keep && *keep) fs::copy_file(dir_ / "rigs.png", keep, fs::copy_options::overwrite_existing);
}

// retarget --view: source and result side by side with the retarget's contacts; view --summary draws the same.
TEST_F(ViewTest, BrowserRetargetPageShowsSourceAndResultWithItsContacts) {
  VIEW_REQUIRE(browser_missing());
  const fs::path walk = vtmotion::testing_data::data_file("cmu-mb/02_01.bvh");
  const fs::path out = dir_ / "small.bvh", page = dir_ / "retarget.html", summary = dir_ / "s.json";
  const auto made = shell("VTMOTION_THREE_DIR=" + q(*three_dir()) + " " + sh_quote(cli()) + " retarget " + q(walk) +
                          " --scale all=0.8 --method copy --frames 10:200 -o " + q(out) + " --summary " + q(summary) +
                          " --view " + q(page));
  ASSERT_EQ(made.status, 0) << made.err;
  const nlohmann::json s = read_json(summary);
  ASSERT_EQ(s["first_frame"], 10);
  const nlohmann::json r = probe(page, "--frames 0,60,70,120");
  ASSERT_TRUE(r.value("ready", false)) << r.dump().substr(0, 2000);
  EXPECT_TRUE(r["console_errors"].empty()) << r["console_errors"].dump();
  ASSERT_EQ(r["motions"].size(), 2u);
  EXPECT_EQ(r["motions"][0]["frames"], 190);
  EXPECT_EQ(r["motions"][1]["frames"], 190);
  EXPECT_EQ(r["motions"][1]["joints"], 31);
  for (const char* f : {"0", "60", "70", "120"}) {
    std::vector<std::string> want;
    for (const auto& c : s["contacts"])
      for (const auto& run : c["intervals"])
        if (run[0].get<int>() <= std::stoi(f) && std::stoi(f) < run[1].get<int>()) want.push_back(c["joint"]);
    EXPECT_EQ(r["contacts"][f][0].get<std::vector<std::string>>(), want) << "frame " << f;
    EXPECT_EQ(r["contacts"][f][1].get<std::vector<std::string>>(), want) << "frame " << f;
  }
  // view with the summary: the source's contacts in its own frames (shifted by first_frame).
  const fs::path page2 = dir_ / "view.html";
  const auto v = run("view " + q(walk) + " " + q(out) + " --summary " + q(summary) + " -o " + q(page2) + three_arg());
  ASSERT_EQ(v.status, 0) << v.err;
  const nlohmann::json r2 = probe(page2, "--frames 70");
  ASSERT_TRUE(r2.value("ready", false));
  EXPECT_EQ(r2["contacts"]["70"][0], r["contacts"]["60"][0]);  // source frame 70 = output frame 60
  EXPECT_EQ(r2["contacts"]["70"][1], r["contacts"]["70"][1]);  // the output in its own frames
}

// Point 5: a 1-minute 120 fps CMU clip gives a page under 3 MB; with three figures the page's own frame
// timer is read and printed (no timing assertion: docs/notes/viewer.md reports the figures).
TEST_F(ViewTest, BrowserOneMinuteClipPageSizeAndFrameTimer) {
  VIEW_REQUIRE(browser_missing());
  // 7,200 frames: the CMU walks of subject 02 one after the other (the same skeleton), or 02_01 repeated.
  vtmotion::MotionFile clip = vtmotion::read_bvh(vtmotion::testing_data::data_file("cmu-mb/02_01.bvh"));
  clip.motion.values.clear();
  clip.motion.frame_count = 0;
  std::vector<fs::path> parts;
  for (const char* n : {"02_01", "02_02", "02_03", "02_04", "02_05", "02_06", "02_07", "02_08", "02_09", "02_10"}) {
    const fs::path p = fs::path(VTMOTION_SHARED_DIR) / "data" / "cmu-mb" / (std::string(n) + ".bvh");
    if (fs::exists(p)) parts.push_back(p);
  }
  if (parts.empty()) parts.push_back(vtmotion::testing_data::data_file("cmu-mb/02_01.bvh"));
  while (clip.motion.frame_count < 7200)
    for (const auto& p : parts) {
      const vtmotion::MotionFile m = vtmotion::read_bvh(p);
      ASSERT_EQ(m.motion.channel_count, clip.motion.channel_count);
      const int take = std::min(m.motion.frame_count - 1, 7200 - clip.motion.frame_count);  // frame 0: the T-pose
      clip.motion.values.insert(clip.motion.values.end(), m.motion.values.begin() + m.motion.channel_count,
                                m.motion.values.begin() + static_cast<std::ptrdiff_t>(take + 1) * m.motion.channel_count);
      clip.motion.frame_count += take;
      if (clip.motion.frame_count >= 7200) break;
    }
  const fs::path clip_path = dir_ / "minute.bvh";
  vtmotion::write_text_file_atomic(clip_path, vtmotion::write_bvh(clip.skeleton, clip.motion));
  const fs::path page = dir_ / "minute.html";
  const auto made = run("view " + q(clip_path) + " -o " + q(page) + three_arg());
  ASSERT_EQ(made.status, 0) << made.err;
  const auto bytes = fs::file_size(page);
  std::cout << "[ view ] one minute at 120 fps (7,200 frames, " << parts.size() << " clips): page " << bytes << " bytes\n"
            << made.out;
  EXPECT_LT(bytes, 3'000'000u);
  const fs::path page3 = dir_ / "minute3.html";
  ASSERT_EQ(run("view " + q(clip_path) + " " + q(clip_path) + " " + q(clip_path) + " -o " + q(page3) + three_arg()).status, 0);
  for (const fs::path& p : {page, page3}) {
    const nlohmann::json r = probe(p, "--frames 7199 --play-seconds 5");
    ASSERT_TRUE(r.value("ready", false)) << r.dump().substr(0, 2000);
    EXPECT_TRUE(r["console_errors"].empty()) << r["console_errors"].dump();
    EXPECT_EQ(r["motions"][0]["frames"], 7200);
    std::cout << "[ view ] " << p.filename().string() << " (" << r["motions"].size() << " figures): load " << r["load_ms"]
              << " ms to ready, start-up " << r["timings"].dump() << ", frame timer " << r["stats"].dump() << "\n";
  }
}

namespace {
// Frames 1 to `frames` of the CMU walk in examples/ (no shared data needed), written to `path`.
void write_walk_clip(const fs::path& path, int frames) {
  vtmotion::MotionFile m = vtmotion::read_bvh(fs::path(VTMOTION_SOURCE_DIR) / "examples" / "02_01.bvh");
  vtmotion::Motion cut;
  cut.channel_count = m.motion.channel_count;
  cut.frame_time = m.motion.frame_time;
  for (int f = 1; f <= frames; ++f) {
    const auto row = m.motion.frame(f);
    cut.values.insert(cut.values.end(), row.begin(), row.end());
    ++cut.frame_count;
  }
  vtmotion::write_text_file_atomic(path, vtmotion::write_bvh(m.skeleton, cut));
}
}  // namespace

// The clock, scrub bar, End and arrows follow the longest motion: with a 1-frame motion first they stopped
// at its length ("0 / 0"), and no other motion could be shown past its frame 0.
TEST_F(ViewTest, BrowserClockFollowsTheLongestMotion) {
  VIEW_REQUIRE(browser_missing());
  write_walk_clip(dir_ / "one.bvh", 1);
  write_walk_clip(dir_ / "twelve.bvh", 12);
  const fs::path page = dir_ / "clock.html";
  const auto made = run("view " + q(dir_ / "one.bvh") + " " + q(dir_ / "twelve.bvh") + " -o " + q(page) + three_arg());
  ASSERT_EQ(made.status, 0) << made.err;
  const nlohmann::json r = probe(page, "--frames 11 --eval " + sh_quote("document.getElementById('scrub').max"));
  ASSERT_TRUE(r.value("ready", false)) << r.dump().substr(0, 2000);
  EXPECT_EQ(r["frame_of"]["11"], nlohmann::json::parse("[0, 11]")) << r["frame_of"].dump();
  EXPECT_EQ(r["eval"], "11");
}

// Twenty figures side by side all lie inside the view the page starts with (four were cut off at the
// sides): both hands and the head of every figure, at frame 0, in a 1280 x 720 view; their names do not
// overlap.
TEST_F(ViewTest, BrowserTwentyFiguresAllInTheStartingViewWithTheirNamesApart) {
  VIEW_REQUIRE(browser_missing());
  write_walk_clip(dir_ / "walk.bvh", 12);
  std::string args, names;
  for (int i = 0; i < 20; ++i) {
    args += " " + q(dir_ / "walk.bvh");
    names += " --name " + sh_quote("figure " + std::to_string(i + 1) + " walking");
  }
  args += names;
  const fs::path page = dir_ / "twenty.html";
  const auto made = run("view" + args + " -o " + q(page) + three_arg());
  ASSERT_EQ(made.status, 0) << made.err;
  const std::string expr =
      "({at: vtmotionView.motions.map((m, i) => ['LeftHand', 'RightHand', 'Head'].map((j) => vtmotionView.screenOf(i, j))), "
      "labels: Array.from(document.querySelectorAll('.label')).map((e) => { const r = e.getBoundingClientRect(); "
      "return [r.left, r.top, r.right, r.bottom]; })})";
  const nlohmann::json r = probe(page, "--frames 0 --size 1280x720 --eval " + sh_quote(expr));
  ASSERT_TRUE(r.value("ready", false)) << r.dump().substr(0, 2000);
  ASSERT_EQ(r["eval"]["at"].size(), 20u);
  // The names above the heads do not overlap (they did at frame 0 with many figures).
  const auto& labels = r["eval"]["labels"];
  ASSERT_EQ(labels.size(), 20u);
  for (std::size_t i = 0; i < labels.size(); ++i)
    for (std::size_t k = i + 1; k < labels.size(); ++k) {
      const bool apart = labels[i][2].get<double>() <= labels[k][0].get<double>() || labels[k][2].get<double>() <= labels[i][0].get<double>() ||
                         labels[i][3].get<double>() <= labels[k][1].get<double>() || labels[k][3].get<double>() <= labels[i][1].get<double>();
      EXPECT_TRUE(apart) << "labels " << i << " and " << k << ": " << labels[i].dump() << " " << labels[k].dump();
    }
  for (std::size_t i = 0; i < 20; ++i)
    for (const auto& at : r["eval"]["at"][i]) {
      EXPECT_GE(at["x"].get<double>(), 0.0) << "figure " << i;
      EXPECT_LE(at["x"].get<double>(), 1280.0) << "figure " << i;
      EXPECT_GE(at["y"].get<double>(), 0.0) << "figure " << i;
      EXPECT_LE(at["y"].get<double>(), 720.0) << "figure " << i;
    }
}
