// Agreement with real client programs (Blender, three.js, Assimp) that read BVH.
//
// - ClientsBlenderFixture: our forward kinematics of real files against world positions that
//   Blender's own importer computed (tests/fixtures/blender/, made by tools/make_blender_fixture.sh;
//   Blender is too big for CI, so it is checked against stored output).
// - ClientsThreeJs / ClientsAssimp: our write_bvh output of real files, loaded live by three.js's
//   BVHLoader (in Node) and by libassimp through the probes in <shared>/tools/clients/, must give the
//   world positions of our own FK of the ORIGINAL file to 1e-4 file units per 100 units of rig size
//   (the clients keep keys in float32, Assimp also computes in float32). three.js is run plain
//   (its BVHLoader adds OFFSET to position channels, our writer puts OFFSET 0 on every joint with
//   position channels, so plain three.js must agree) and without the
//   probe's name sanitising (our writer's sanitize_names must make Mixamo names bindable itself).
// - ClientsBlenderLive: the same with Blender, opt-in (VTMOTION_BLENDER_LIVE=1), never in CI.
//
// Missing clients make the tests skip with a message; with VTMOTION_REQUIRE_CLIENTS=1 in the
// environment (CI) a missing client is a failure instead. three.js is found in $VTMOTION_THREE_DIR
// (a folder with build/three.module.js, or an npm prefix holding node_modules/three), else in
// <build folder>/threejs, else /tmp/threejs-client. tools/install_clients.sh installs everything.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "test_data.hpp"
#include "vtmotion/asf_amc.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/retarget.hpp"
#include "vtmotion/sample_motion.hpp"
#include "vtmotion/kinematics.hpp"

namespace fs = std::filesystem;
using vtmotion::MotionFile;
using vtmotion::Skeleton;

namespace {

const fs::path kShared = VTMOTION_SHARED_DIR;
const fs::path kProbes = fs::path(VTMOTION_SHARED_DIR "/tools/clients");
const fs::path kFixtures = fs::path(VTMOTION_SOURCE_DIR) / "tests" / "fixtures" / "blender";

// Skips (or fails when VTMOTION_REQUIRE_CLIENTS=1) with the reason.
#define CLIENT_REQUIRE(reason)                                                                     \
  do {                                                                                             \
    const std::optional<std::string> why_ = (reason);                                              \
    if (why_) {                                                                                    \
      const char* req_ = std::getenv("VTMOTION_REQUIRE_CLIENTS");                                  \
      if (req_ && std::string(req_) == "1") FAIL() << *why_ << " (VTMOTION_REQUIRE_CLIENTS=1)";    \
      GTEST_SKIP() << *why_;                                                                       \
    }                                                                                              \
  } while (0)

#define REQUIRE_SHARED()                                                                     \
  do {                                                                                       \
    if (!fs::exists(kShared / "data")) GTEST_SKIP() << kShared << " not found (shared data)"; \
  } while (0)

std::string quote(const fs::path& p) {
  std::string s = "'";
  for (char c : p.string()) {
    if (c == '\'')
      s += "'\\''";
    else
      s += c;
  }
  return s + "'";
}

// Runs a shell command with stdout+stderr into `log`; returns the exit status (-1 if not exited).
int run(const std::string& command, const fs::path& log) {
  const std::string full = command + " > " + quote(log) + " 2>&1";
  const int status = std::system(full.c_str());
  if (status == -1 || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool on_path(const std::string& program) {
  return std::system(("command -v " + program + " > /dev/null 2>&1").c_str()) == 0;
}

// A temporary folder removed at scope exit.
struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    path = fs::temp_directory_path() /
           ("vtmotion_clients_" + std::to_string(::getpid()) + "_" + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

using Key = std::pair<int, std::string>;  // (frame, joint or "<joint>_EndSite[N]")
using Positions = std::map<Key, Eigen::Vector3d>;

// Reads a probe CSV "frame,joint,x,y,z".
Positions read_probe_csv(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  Positions out;
  std::string line;
  std::getline(in, line);
  if (line.rfind("frame,joint,x,y,z", 0) != 0) throw std::runtime_error(path.string() + ": unexpected header '" + line + "'");
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    // The joint name is between the first comma and the third comma from the end.
    const size_t c1 = line.find(',');
    const size_t c4 = line.rfind(',');
    const size_t c3 = c4 == std::string::npos || c4 == 0 ? std::string::npos : line.rfind(',', c4 - 1);
    const size_t c2 = c3 == std::string::npos || c3 == 0 ? std::string::npos : line.rfind(',', c3 - 1);
    if (c1 == std::string::npos || c2 == std::string::npos || c2 < c1)
      throw std::runtime_error(path.string() + ": bad line '" + line + "'");
    const int frame = std::stoi(line.substr(0, c1));
    const std::string joint = line.substr(c1 + 1, c2 - c1 - 1);
    const Eigen::Vector3d p(std::stod(line.substr(c2 + 1, c3 - c2 - 1)), std::stod(line.substr(c3 + 1, c4 - c3 - 1)),
                            std::stod(line.substr(c4 + 1)));
    if (!out.emplace(Key{frame, joint}, p).second)
      throw std::runtime_error(path.string() + ": duplicate row for frame " + std::to_string(frame) + " " + joint);
  }
  return out;
}

std::string end_site_name(const std::string& joint, int k) {
  return joint + "_EndSite" + (k == 0 ? std::string() : std::to_string(k + 1));
}

// Our FK of `m` for frames [begin, end). Joint i is reported as names[i]. With end_sites, the End
// Sites are added as the probes name them; `writer_end_sites` adds the zero End Site write_bvh puts on
// a leaf joint that had none.
Positions our_positions(const MotionFile& m, const std::vector<std::string>& names, int begin, int end,
                        bool end_sites, bool writer_end_sites) {
  const Skeleton& sk = m.skeleton;
  Positions out;
  vtmotion::KinematicsWorkspace<double> ws;
  ws.resize(sk.joint_count());
  for (int f = begin; f < end; ++f) {
    vtmotion::forward_kinematics_fast(sk, m.motion.frame(f).data(), ws);
    for (int i = 0; i < sk.joint_count(); ++i) {
      out[{f, names[i]}] = ws.world_position[i];
      if (!end_sites) continue;
      std::vector<Eigen::Vector3d> ends = sk.joint(i).end_sites;
      if (writer_end_sites && ends.empty() && sk.children(i).empty()) ends.emplace_back(Eigen::Vector3d::Zero());
      for (int k = 0; k < static_cast<int>(ends.size()); ++k)
        out[{f, end_site_name(names[i], k)}] = ws.world_position[i] + ws.world_from_joint_rotation[i] * ends[k];
    }
  }
  return out;
}

std::vector<std::string> joint_names(const Skeleton& sk) {
  std::vector<std::string> n;
  for (const auto& j : sk.joints()) n.push_back(j.name);
  return n;
}

struct Agreement {
  double max_diff = 0;
  Key worst;
  int matched = 0;
  std::vector<Key> only_ours, only_client;
};

Agreement compare(const Positions& ours, const Positions& client) {
  Agreement a;
  for (const auto& [k, p] : ours) {
    auto it = client.find(k);
    if (it == client.end()) {
      a.only_ours.push_back(k);
      continue;
    }
    ++a.matched;
    const double d = (it->second - p).cwiseAbs().maxCoeff();
    if (!(d <= a.max_diff)) {  // also catches NaN
      a.max_diff = d;
      a.worst = k;
    }
  }
  for (const auto& [k, p] : client)
    if (!ours.count(k)) a.only_client.push_back(k);
  return a;
}

std::string describe(const Agreement& a) {
  std::ostringstream s;
  s << "max |diff| " << a.max_diff << " at frame " << a.worst.first << " " << a.worst.second << ", " << a.matched
    << " rows matched";
  if (!a.only_ours.empty())
    s << "; " << a.only_ours.size() << " rows missing in the client, e.g. frame " << a.only_ours[0].first << " "
      << a.only_ours[0].second;
  if (!a.only_client.empty())
    s << "; " << a.only_client.size() << " extra client rows, e.g. frame " << a.only_client[0].first << " "
      << a.only_client[0].second;
  return s.str();
}

void expect_agreement(const Positions& ours, const Positions& client, double tol, const std::string& what) {
  const Agreement a = compare(ours, client);
  std::printf("[ clients  ] %s: %s (tolerance %g)\n", what.c_str(), describe(a).c_str(), tol);
  EXPECT_TRUE(a.only_ours.empty() && a.only_client.empty()) << what << ": " << describe(a);
  EXPECT_GT(a.matched, 0) << what;
  EXPECT_LE(a.max_diff, tol) << what << ": " << describe(a);
}

// ---------------------------------------------------------------------------------------------
// Blender, against the stored fixture.

struct Fixture {
  std::string csv, source;
  int begin = 0, end = 0;
  bool quaternion = false, end_sites = false;
};

std::vector<Fixture> read_manifest() {
  std::ifstream in(kFixtures / "fixtures.txt");
  std::vector<Fixture> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    Fixture f;
    std::string frames, opt;
    ls >> f.csv >> f.source >> frames;
    const size_t colon = frames.find(':');
    if (colon == std::string::npos) throw std::runtime_error("fixtures.txt: bad frames '" + frames + "'");
    f.begin = std::stoi(frames.substr(0, colon));
    f.end = std::stoi(frames.substr(colon + 1));
    while (ls >> opt) {
      if (opt == "--quaternion")
        f.quaternion = true;
      else if (opt == "--end-sites")
        f.end_sites = true;
      else
        throw std::runtime_error("fixtures.txt: unknown option '" + opt + "'");
    }
    out.push_back(f);
  }
  return out;
}

TEST(ClientsBlenderFixture, OurKinematicsMatchesBlendersImporter) {
  const std::vector<Fixture> fixtures = read_manifest();
  ASSERT_GE(fixtures.size(), 4u) << "tests/fixtures/blender/fixtures.txt missing or short";
  // Without ../shared, the fixtures whose source the project carries (cmu-mb/02_01.bvh: examples/).
  int compared = 0;
  for (const Fixture& fx : fixtures) {
    SCOPED_TRACE(fx.csv);
    const fs::path source = vtmotion::testing_data::data_file(fx.source);
    if (!fs::exists(kShared / "data") && !fs::exists(source)) continue;
    ++compared;
    const MotionFile m = vtmotion::read_bvh(source);
    ASSERT_LE(fx.end, m.motion.frame_count);
    const Positions client = read_probe_csv(kFixtures / fx.csv);
    const Positions ours = our_positions(m, joint_names(m.skeleton), fx.begin, fx.end, fx.end_sites, false);
    // README of the probes: Blender keeps float32; QUATERNION mode agrees to 2e-3 file units, the
    // default NATIVE mode (bone-local Euler in float32, bad near +-90 degrees) to 1e-2.
    const double tol = fx.quaternion ? 2e-3 : 1e-2;
    expect_agreement(ours, client, tol,
                     "Blender " + std::string(fx.quaternion ? "QUATERNION" : "NATIVE") + " " + fx.source + " frames " +
                         std::to_string(fx.begin) + ":" + std::to_string(fx.end));
  }
  if (compared == 0) GTEST_SKIP() << "no fixture source found (shared data absent)";
}

// The NATIVE fixture is the window around the largest Blender NATIVE error on that file (Hand_R,
// frame 1140, about 8.7e-3 cm): if our FK were right to only 1e-2 this would not show it, so check
// the quaternion import is tighter on the same file, as the probe README claims.
TEST(ClientsBlenderFixture, QuaternionImportIsTighterThanNative) {
  REQUIRE_SHARED();
  const std::vector<Fixture> fixtures = read_manifest();
  double native = -1, quaternion = -1;
  for (const Fixture& fx : fixtures) {
    if (fx.source != "bandai-namco/dataset-1_dance-short_normal_001.bvh") continue;
    const MotionFile m = vtmotion::read_bvh(kShared / "data" / fx.source);
    const Agreement a = compare(our_positions(m, joint_names(m.skeleton), fx.begin, fx.end, false, false),
                                read_probe_csv(kFixtures / fx.csv));
    (fx.quaternion ? quaternion : native) = a.max_diff;
  }
  ASSERT_GE(native, 0) << "no NATIVE fixture for the Bandai dance file";
  ASSERT_GE(quaternion, 0) << "no QUATERNION fixture for the Bandai dance file";
  EXPECT_GT(native, 1e-3);  // Blender's own float32 Euler error is visible there
  EXPECT_LT(quaternion, 2e-3);
}

// ---------------------------------------------------------------------------------------------
// Live clients on our written files.

struct Case {
  const char* source;  // under shared/data
  bool sanitize = false;
  const char* order = nullptr;  // rewrite every joint in this order
  int frames = 30;              // compare the last `frames` frames (all if fewer)
};

const Case kCases[] = {
    {"cmu-mb/02_01.bvh"},                                        // CMU, root OFFSET 0
    {"cmu-daz/02_03.bvh"},                                       // Daz names, ZYX root, ZXY joints
    {"bandai-namco/dataset-2_wave-both-hands_youthful_001.bvh"},  // 6 channels on every joint, cm
    {"other-rigs/Malcolm_Gangnam-Style.bvh", true},               // mixamorig: names, root OFFSET != 0
    {"other-rigs/samba_dancing.bvh", true},                       // four rotation orders, Beta: names
    {"other-rigs/samba_dancing.bvh", true, "ZXY"},                // the same, every joint converted to ZXY
    {"other-rigs/Crabnew_Crab-dance-long.bvh"},                   // crab, metres, root OFFSET != 0
    {"other-rigs/Geno_stance.bvh"},                               // CRLF, 6 channels everywhere, 2 frames
    {"other-rigs/test_mocapbank.bvh"},                            // CRLF, ZXY
};

std::string case_name(const Case& c) {
  std::string s = c.source;
  if (c.sanitize) s += " (sanitize_names)";
  if (c.order) s += std::string(" (order ") + c.order + ")";
  return s;
}

// Our output file of a case, plus what the clients must report for it.
struct Written {
  fs::path bvh;
  MotionFile original;
  std::vector<std::string> names;  // output name of each original joint
  int begin = 0, end = 0;          // compared frames
  int end_site_count = 0;          // End Sites in the written file
};

// Fills names, End Site count and the compared frames from the written text.
void finish_written(Written& w, const std::string& text, int compared_frames) {
  // The writer keeps the joints in order; its names are read back from the file itself.
  const MotionFile back = vtmotion::parse_bvh(text, w.bvh.string());
  if (back.skeleton.joint_count() != w.original.skeleton.joint_count())
    throw std::runtime_error("the written file has a different joint count");
  if (back.motion.frame_count != w.original.motion.frame_count)
    throw std::runtime_error("the written file has a different frame count");
  w.names = joint_names(back.skeleton);
  for (const auto& j : back.skeleton.joints()) w.end_site_count += static_cast<int>(j.end_sites.size());
  w.end = w.original.motion.frame_count;
  w.begin = std::max(0, w.end - compared_frames);
}

Written write_case(const Case& c, const fs::path& dir) {
  Written w;
  w.original = vtmotion::read_bvh(kShared / "data" / c.source);
  vtmotion::BvhWriteOptions opt;
  opt.sanitize_names = c.sanitize;
  if (c.order) opt.order = vtmotion::parse_euler_order(c.order);
  const std::string text = vtmotion::write_bvh(w.original.skeleton, w.original.motion, opt);
  w.bvh = dir / (fs::path(c.source).stem().string() + ".out.bvh");
  vtmotion::write_text_file_atomic(w.bvh, text);
  finish_written(w, text, c.frames);
  return w;
}

// ASF/AMC: converted by the CLI (`vtmotion convert SKELETON.asf MOTION.amc -o OUT.bvh`); "ours" is
// our FK of read_asf_amc's skeleton and motion.
struct AsfCase {
  const char* asf;  // under shared/data
  const char* amc;
};
const AsfCase kAsfCases[] = {
    {"cmu-asfamc/02.asf", "cmu-asfamc/02_01.amc"},
    {"cmu-asfamc/49.asf", "cmu-asfamc/49_18.amc"},
};

std::string case_name(const AsfCase& c) { return std::string(c.asf) + " + " + c.amc; }

// nullopt (and `skip` set) while the ASF/AMC reader is still the placeholder.
std::optional<Written> convert_asf_case(const AsfCase& c, const fs::path& dir, std::string& skip) {
  Written w;
  const fs::path asf = kShared / "data" / c.asf, amc = kShared / "data" / c.amc;
  try {
    w.original = vtmotion::read_asf_amc(asf, amc);
  } catch (const vtmotion::ParseError& e) {
    if (std::string(e.what()).find("not implemented") == std::string::npos) throw;
    skip = e.what();
    return std::nullopt;
  }
  w.bvh = dir / (fs::path(c.amc).stem().string() + ".amc.bvh");
  const fs::path log = dir / "convert.log";
  const std::string command =
      std::string(quote(VTMOTION_CLI)) + " convert " + quote(asf) + " " + quote(amc) + " -o " + quote(w.bvh);
  if (run(command, log) != 0) throw std::runtime_error(command + " failed:\n" + slurp(log));
  finish_written(w, slurp(w.bvh), 30);
  return w;
}

// Tolerance for three.js and Assimp: 1e-4 file units (the probe README's figure) per 100 units of
// rig size. Both clients compute in float32 (relative rounding 6e-8 per operation, tens of
// operations along a chain); Assimp reaches 1.3e-4 on the 193-unit samba rig rewritten in ZXY.
double client_tolerance(const Skeleton& sk) { return 1e-4 * std::max(1.0, sk.rest_height() / 100.0); }

std::string frames_arg(const Written& w) { return std::to_string(w.begin) + ":" + std::to_string(w.end); }

// three.js: $VTMOTION_THREE_DIR if set, else <build>/threejs (tools/install_clients.sh's default
// when the build folder is build/), else /tmp/threejs-client. Each may be the three folder itself or
// an npm prefix holding node_modules/three.
std::optional<fs::path> three_dir() {
  std::vector<fs::path> candidates;
  const char* env = std::getenv("VTMOTION_THREE_DIR");
  if (env && *env) {
    candidates.emplace_back(env);
  } else {
    candidates.push_back(fs::path(VTMOTION_CLI).parent_path() / "threejs");
    candidates.emplace_back("/tmp/threejs-client");
  }
  for (const fs::path& c : candidates)
    for (const fs::path& d : {c, c / "node_modules" / "three"})
      if (fs::exists(d / "build/three.module.js") && fs::exists(d / "examples/jsm/loaders/BVHLoader.js")) return d;
  return std::nullopt;
}

std::optional<std::string> threejs_missing() {
  if (!fs::exists(kProbes / "threejs_probe.mjs")) return "three.js probe not found in " + kProbes.string();
  if (!on_path("node")) return std::string("node not on PATH (apt-get install nodejs npm, or tools/install_clients.sh)");
  if (!three_dir())
    return std::string(
        "three.js not found: run tools/install_clients.sh, or set VTMOTION_THREE_DIR, or "
        "npm install --prefix /tmp/threejs-client three@0.187.0");
  return std::nullopt;
}

// Builds the Assimp probe once next to the test's CLI (the build folder); returns its path.
const fs::path& assimp_probe_path() {
  static const fs::path path = fs::path(VTMOTION_CLI).parent_path() / "assimp_probe";
  return path;
}

std::optional<std::string> assimp_missing() {
  static std::optional<std::string> reason = [] () -> std::optional<std::string> {
    const fs::path src = kProbes / "assimp_probe.cpp";
    if (!fs::exists(src)) return "Assimp probe not found in " + kProbes.string();
    if (!on_path("assimp")) return std::string("assimp CLI not on PATH (apt-get install assimp-utils)");
    const fs::path exe = assimp_probe_path();
    std::error_code ec;
    if (fs::exists(exe) && fs::last_write_time(exe, ec) >= fs::last_write_time(src, ec)) return std::nullopt;
    TempDir tmp;
    const fs::path built = exe.string() + ".tmp" + std::to_string(::getpid());
    const char* cxx = std::getenv("CXX");
    const std::string compiler = cxx && *cxx ? cxx : "g++";
    if (run(compiler + " -O2 -std=c++17 " + quote(src) + " -o " + quote(built) + " -lassimp", tmp.path / "log") != 0)
      return "cannot build the Assimp probe (apt-get install libassimp-dev): " + slurp(tmp.path / "log");
    fs::rename(built, exe, ec);  // atomic: parallel test processes may race here
    if (ec) return "cannot place the Assimp probe at " + exe.string() + ": " + ec.message();
    return std::nullopt;
  }();
  return reason;
}

// Runs `command` writing `csv`; on failure reports the log.
::testing::AssertionResult run_probe(const std::string& command, const fs::path& log) {
  const int rc = run(command, log);
  if (rc == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "exit " << rc << ": " << command << "\n" << slurp(log);
}

void check_threejs(const Written& w, const fs::path& dir, const std::string& what) {
  const fs::path csv = dir / "three.csv";
  // Plain BVHLoader reading (OFFSET + channel; our OFFSET is 0 there) and no name sanitising
  // by the probe: what a three.js user gets.
  ASSERT_TRUE(run_probe("node " + quote(kProbes / "threejs_probe.mjs") + " " + quote(w.bvh) + " " + quote(csv) +
                            " --frames " + frames_arg(w) + " --end-sites --no-sanitize --three " + quote(*three_dir()),
                        dir / "three.log"));
  const Positions ours = our_positions(w.original, w.names, w.begin, w.end, true, true);
  expect_agreement(ours, read_probe_csv(csv), client_tolerance(w.original.skeleton), "three.js " + what);
}

void check_assimp(const Written& w, const fs::path& dir, const std::string& what) {
  const fs::path csv = dir / "assimp.csv";
  ASSERT_TRUE(run_probe(quote(assimp_probe_path()) + " " + quote(w.bvh) + " " + quote(csv) + " --frames " +
                            frames_arg(w) + " --end-sites",
                        dir / "assimp.log"));
  const Positions ours = our_positions(w.original, w.names, w.begin, w.end, true, true);
  expect_agreement(ours, read_probe_csv(csv), client_tolerance(w.original.skeleton), "Assimp " + what);
}

// `assimp info` (the stock CLI) sees every joint as a node with an animation channel and every End
// Site as one more node.
void check_assimp_info(const Written& w, const fs::path& dir) {
  const fs::path log = dir / "info.log";
  ASSERT_EQ(run("assimp info " + quote(w.bvh), log), 0) << slurp(log);
  std::istringstream in(slurp(log));
  std::string line;
  int nodes = -1, channels = -1, animations = -1;
  while (std::getline(in, line)) {
    auto value = [&](const char* key) {
      const std::string k = key;
      return line.rfind(k, 0) == 0 ? std::stoi(line.substr(k.size())) : -1;
    };
    if (int v = value("Nodes:"); v >= 0) nodes = v;
    if (int v = value("Animation Channels:"); v >= 0) channels = v;
    if (int v = value("Animations:"); v >= 0) animations = v;
  }
  const int joints = w.original.skeleton.joint_count();
  EXPECT_EQ(nodes, joints + w.end_site_count);
  EXPECT_EQ(channels, joints);
  EXPECT_EQ(animations, 1);
}

std::optional<std::string> assimp_cli_missing() {
  if (on_path("assimp")) return std::nullopt;
  return std::string("assimp CLI not on PATH (apt-get install assimp-utils)");
}

TEST(ClientsThreeJs, LoadsOurBvhWithOurWorldPositions) {
  REQUIRE_SHARED();
  CLIENT_REQUIRE(threejs_missing());
  TempDir tmp;
  for (const Case& c : kCases) {
    SCOPED_TRACE(case_name(c));
    check_threejs(write_case(c, tmp.path), tmp.path, case_name(c));
  }
}

TEST(ClientsThreeJs, LoadsOurAsfAmcConversion) {
  REQUIRE_SHARED();
  CLIENT_REQUIRE(threejs_missing());
  TempDir tmp;
  for (const AsfCase& c : kAsfCases) {
    SCOPED_TRACE(case_name(c));
    std::string skip;
    const std::optional<Written> w = convert_asf_case(c, tmp.path, skip);
    if (!w) GTEST_SKIP() << skip;
    check_threejs(*w, tmp.path, case_name(c));
  }
}

// Negative control: plain three.js on the ORIGINAL Mixamo file adds the root OFFSET to the root's
// position channels (probe README quirk 1), so every joint is shifted by exactly that OFFSET. This is
// why write_bvh puts OFFSET 0 on joints with position channels; it also shows the comparison above
// can fail.
TEST(ClientsThreeJs, OriginalMixamoFileIsShiftedByRootOffset) {
  REQUIRE_SHARED();
  CLIENT_REQUIRE(threejs_missing());
  TempDir tmp;
  const fs::path src = kShared / "data/other-rigs/Malcolm_Gangnam-Style.bvh";
  const MotionFile m = vtmotion::read_bvh(src);
  const Eigen::Vector3d root_offset = m.skeleton.joint(0).offset;
  ASSERT_GT(root_offset.norm(), 100);
  const fs::path csv = tmp.path / "three.csv";
  ASSERT_TRUE(run_probe("node " + quote(kProbes / "threejs_probe.mjs") + " " + quote(src) + " " + quote(csv) +
                            " --frames 0:5 --three " + quote(*three_dir()),
                        tmp.path / "three.log"));
  const Positions client = read_probe_csv(csv);
  const Positions ours = our_positions(m, joint_names(m.skeleton), 0, 5, false, false);
  ASSERT_EQ(client.size(), ours.size());
  double worst = 0;
  for (const auto& [k, p] : ours) {
    ASSERT_TRUE(client.count(k)) << k.second;
    worst = std::max(worst, (client.at(k) - p - root_offset).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, 1e-3);  // three.js = ours + root OFFSET
}

TEST(ClientsAssimp, LoadsOurBvhWithOurWorldPositions) {
  REQUIRE_SHARED();
  CLIENT_REQUIRE(assimp_missing());
  TempDir tmp;
  for (const Case& c : kCases) {
    SCOPED_TRACE(case_name(c));
    check_assimp(write_case(c, tmp.path), tmp.path, case_name(c));
  }
}

TEST(ClientsAssimp, InfoCountsNodesAndChannels) {
  REQUIRE_SHARED();
  CLIENT_REQUIRE(assimp_cli_missing());
  TempDir tmp;
  for (const Case& c : kCases) {
    SCOPED_TRACE(case_name(c));
    check_assimp_info(write_case(c, tmp.path), tmp.path);
  }
}

TEST(ClientsAssimp, LoadsOurAsfAmcConversion) {
  REQUIRE_SHARED();
  CLIENT_REQUIRE(assimp_missing());
  TempDir tmp;
  for (const AsfCase& c : kAsfCases) {
    SCOPED_TRACE(case_name(c));
    std::string skip;
    const std::optional<Written> w = convert_asf_case(c, tmp.path, skip);
    if (!w) GTEST_SKIP() << skip;
    check_assimp(*w, tmp.path, case_name(c));
    check_assimp_info(*w, tmp.path);
  }
}

// Blender, live: opt-in with VTMOTION_BLENDER_LIVE=1 (about 20 s; CI does not install Blender, the
// stored fixture test covers it there).
void check_blender(const Written& w, const fs::path& dir, const std::string& what) {
  const fs::path csv = dir / "blender.csv";
  // No --end-sites: Blender moves the tail of a zero-length leaf bone (our zero End Sites) by 0.1.
  ASSERT_TRUE(run_probe("blender -b --factory-startup --python " + quote(kProbes / "blender_probe.py") + " -- " +
                            quote(w.bvh) + " " + quote(csv) + " --quaternion --frames " + frames_arg(w),
                        dir / "blender.log"));
  const Positions ours = our_positions(w.original, w.names, w.begin, w.end, false, false);
  expect_agreement(ours, read_probe_csv(csv), 2e-3, "Blender QUATERNION " + what);
}

TEST(ClientsBlenderLive, LoadsOurBvhWithOurWorldPositions) {
  REQUIRE_SHARED();
  const char* live = std::getenv("VTMOTION_BLENDER_LIVE");
  if (!live || std::string(live) != "1") GTEST_SKIP() << "set VTMOTION_BLENDER_LIVE=1 to run Blender live (optional)";
  if (!on_path("blender")) GTEST_SKIP() << "blender not installed (apt-get install --no-install-recommends blender)";
  TempDir tmp;
  for (const Case& c : kCases) {
    SCOPED_TRACE(case_name(c));
    check_blender(write_case(c, tmp.path), tmp.path, case_name(c));
  }
  for (const AsfCase& c : kAsfCases) {
    SCOPED_TRACE(case_name(c));
    std::string skip;
    const std::optional<Written> w = convert_asf_case(c, tmp.path, skip);
    if (!w) GTEST_SKIP() << skip;
    check_blender(*w, tmp.path, case_name(c));
  }
}

// A cross-rig retarget (CMU walk onto CC_Base and Bandai Namco) loads in three.js and Assimp with the
// world positions of our kinematics of the written motion.
Written write_retarget_case(const std::string& target, const fs::path& dir) {
  const MotionFile source = vtmotion::read_bvh(kShared / "data" / "cmu-mb" / "02_01.bvh");
  const MotionFile tgt = vtmotion::read_bvh(kShared / "data" / target);
  vtmotion::RetargetOptions opt;
  opt.method = vtmotion::RetargetMethod::ik;
  opt.frames = {0, 60, 1};
  const vtmotion::RetargetResult r = vtmotion::retarget(source, tgt, opt);
  Written w;
  w.original.skeleton = r.skeleton;
  w.original.motion = r.motion;
  const std::string text = vtmotion::write_bvh(r.skeleton, r.motion);
  w.bvh = dir / ("retarget_" + fs::path(target).stem().string() + ".bvh");
  vtmotion::write_text_file_atomic(w.bvh, text);
  finish_written(w, text, 30);
  return w;
}

const char* const kRetargetTargets[] = {"cmu-ccbase/002_01.bvh", "bandai-namco/dataset-1_bow_proud_001.bvh"};

TEST(ClientsThreeJs, LoadsACrossRigRetarget) {
  REQUIRE_SHARED();
  CLIENT_REQUIRE(threejs_missing());
  TempDir tmp;
  for (const char* t : kRetargetTargets) {
    SCOPED_TRACE(t);
    check_threejs(write_retarget_case(t, tmp.path), tmp.path, std::string("retarget onto ") + t);
  }
}

// A random motion sampled from the regions (vtmotion sample --motion) on the CMU skeleton, and 60 random
// postures on Bandai Namco's (its sampler reaches no key of a motion, which is refused): three.js plays them
// with our positions.
Written write_sampled_motion_case(const std::string& skeleton, const fs::path& dir, bool postures) {
  const MotionFile file = vtmotion::read_bvh(kShared / "data" / skeleton);
  const vtmotion::RegionModel model = vtmotion::read_default_model();
  const vtmotion::PostureSampler sampler(file, &model, {});
  vtmotion::Motion m;
  if (postures) {
    vtmotion::SampleCounts counts;
    m = sampler.sample_postures(60, counts);
  } else {
    vtmotion::MotionSampleOptions mo;
    mo.frames = 60;
    vtmotion::MotionSampleReport report;
    m = vtmotion::sample_motion(sampler, vtmotion::read_default_joint_speeds(), mo, 3, report);
  }
  Written w;
  w.original.skeleton = sampler.skeleton();
  w.original.motion = m;
  const std::string text = vtmotion::write_bvh(sampler.skeleton(), m);
  w.bvh = dir / ("sampled_" + fs::path(skeleton).stem().string() + ".bvh");
  vtmotion::write_text_file_atomic(w.bvh, text);
  finish_written(w, text, 60);
  return w;
}

TEST(ClientsThreeJs, PlaysASampledMotion) {
  REQUIRE_SHARED();
  CLIENT_REQUIRE(threejs_missing());
  TempDir tmp;
  for (const char* t : {"cmu-mb/02_01.bvh", "bandai-namco/dataset-1_bow_proud_001.bvh"}) {
    SCOPED_TRACE(t);
    const bool postures = std::string(t).starts_with("bandai");
    check_threejs(write_sampled_motion_case(t, tmp.path, postures), tmp.path,
                  std::string(postures ? "sampled postures on " : "sampled motion on ") + t);
  }
}

TEST(ClientsAssimp, LoadsACrossRigRetarget) {
  REQUIRE_SHARED();
  CLIENT_REQUIRE(assimp_missing());
  TempDir tmp;
  for (const char* t : kRetargetTargets) {
    SCOPED_TRACE(t);
    check_assimp(write_retarget_case(t, tmp.path), tmp.path, std::string("retarget onto ") + t);
  }
}

// ---------------------------------------------------------------------------------------------
// glTF 2.0 (`-o OUT.glb`): three.js's GLTFLoader live (CI) and Blender's glTF importer (opt-in,
// VTMOTION_BLENDER_LIVE=1) load our files with the world positions of our kinematics of the original
// motion, to 1e-4 of the body height H (the rest height; glTF keeps keys in float32). The probes are
// the project's own tools/gltf_probe_three.mjs and tools/gltf_probe_blender.py (frame k = the clip's
// k-th key, every node).

const fs::path kTools = fs::path(VTMOTION_SOURCE_DIR) / "tools";

struct GltfCase {
  fs::path source;
  int begin, end, step;  // the frames written (convert --frames A:B:STEP)
};

// Three synthetic rigs (Mixamo names with ':', Bandai's 6 channels on every joint, iClone's CC_Base with
// a non-zero root OFFSET) and the CMU walk: all in the project, no shared data needed.
std::vector<GltfCase> gltf_cases() {
  namespace td = vtmotion::testing_data;
  return {{td::synthetic_file("mixamo_02_01.bvh"), 0, 40, 4},
          {td::synthetic_file("bandai_02_01.bvh"), 10, 50, 5},
          {td::synthetic_file("ccbase_02_01.bvh"), 0, 30, 3},
          {fs::path(VTMOTION_SOURCE_DIR) / "examples" / "02_01.bvh", 100, 343, 9}};
}

// Our positions of the written frames (frame k = source frame begin + k * step), End Sites named as the
// glTF nodes.
Positions our_gltf_positions(const MotionFile& m, int begin, int end, int step) {
  Positions out;
  const Positions all = our_positions(m, joint_names(m.skeleton), begin, end, true, false);
  for (const auto& [key, p] : all)
    if ((key.first - begin) % step == 0) out[{(key.first - begin) / step, key.second}] = p;
  return out;
}

std::string frames_text(int begin, int end, int step) {
  return std::to_string(begin) + ":" + std::to_string(end) + ":" + std::to_string(step);
}

void check_gltf_client(const std::string& probe, const fs::path& glb, const Positions& ours, double height,
                       const fs::path& dir, const std::string& what) {
  const fs::path csv = dir / "gltf.csv";
  ASSERT_TRUE(run_probe(probe + " " + quote(glb) + " " + quote(csv), dir / "gltf.log"));
  const Agreement a = compare(ours, read_probe_csv(csv));
  std::printf("[ clients  ] %s: max |diff| %.3g H\n", what.c_str(), a.max_diff / height);
  expect_agreement(ours, read_probe_csv(csv), 1e-4 * height, what);
}

std::string three_gltf_probe() {
  return "node " + quote(kTools / "gltf_probe_three.mjs") + " --three " + quote(*three_dir());
}
std::string blender_gltf_probe() {
  return "blender -b --factory-startup --python " + quote(kTools / "gltf_probe_blender.py") + " --";
}

// `vtmotion convert IN -o OUT.glb --frames A:B:STEP` for every case, checked by `probe`.
void check_converted_gltf(const std::string& probe, const std::string& client) {
  TempDir tmp;
  for (const GltfCase& c : gltf_cases()) {
    SCOPED_TRACE(c.source.string());
    const fs::path glb = tmp.path / (c.source.stem().string() + ".glb");
    ASSERT_TRUE(run_probe(quote(VTMOTION_CLI) + " convert " + quote(c.source) + " -o " + quote(glb) + " --frames " +
                              frames_text(c.begin, c.end, c.step),
                          tmp.path / "convert.log"));
    const MotionFile m = vtmotion::read_bvh(c.source);
    check_gltf_client(probe, glb, our_gltf_positions(m, c.begin, c.end, c.step), m.skeleton.rest_height(), tmp.path,
                      client + " glTF " + c.source.filename().string());
  }
}

std::optional<std::string> threejs_gltf_missing() {
  if (!on_path("node")) return std::string("node not on PATH (apt-get install nodejs npm, or tools/install_clients.sh)");
  if (!three_dir() || !fs::exists(*three_dir() / "examples/jsm/loaders/GLTFLoader.js"))
    return std::string("three.js not found: run tools/install_clients.sh, or set VTMOTION_THREE_DIR");
  return std::nullopt;
}

TEST(ClientsThreeJs, LoadsOurGltfWithOurWorldPositions) {
  CLIENT_REQUIRE(threejs_gltf_missing());
  check_converted_gltf(three_gltf_probe(), "three.js");
}

TEST(ClientsBlenderLive, LoadsOurGltfWithOurWorldPositions) {
  const char* live = std::getenv("VTMOTION_BLENDER_LIVE");
  if (!live || std::string(live) != "1") GTEST_SKIP() << "set VTMOTION_BLENDER_LIVE=1 to run Blender live (optional)";
  if (!on_path("blender")) GTEST_SKIP() << "blender not installed (apt-get install --no-install-recommends blender)";
  check_converted_gltf(blender_gltf_probe(), "Blender");
}

// `retarget ... -o OUT.glb` and `sample ... -o OUT.glb` write glTF; the same command with -o OUT.bvh
// writes the BVH of the same motion (both are deterministic), which three.js must play from the glTF.
void check_command_gltf(const std::string& command, const std::string& what) {
  TempDir tmp;
  const fs::path glb = tmp.path / "out.glb", bvh = tmp.path / "out.bvh";
  ASSERT_TRUE(run_probe(quote(VTMOTION_CLI) + " " + command + " -o " + quote(glb), tmp.path / "glb.log"));
  ASSERT_TRUE(run_probe(quote(VTMOTION_CLI) + " " + command + " -o " + quote(bvh), tmp.path / "bvh.log"));
  const std::string head = slurp(glb).substr(0, 4);
  EXPECT_EQ(head, "glTF") << "a .glb output starts with the GLB magic";
  const MotionFile m = vtmotion::read_bvh(bvh);
  check_gltf_client(three_gltf_probe(), glb, our_gltf_positions(m, 0, m.motion.frame_count, 1),
                    m.skeleton.rest_height(), tmp.path, "three.js glTF " + what);
}

TEST(ClientsThreeJs, RetargetAndSampleWriteGltf) {
  CLIENT_REQUIRE(threejs_gltf_missing());
  const fs::path walk = fs::path(VTMOTION_SOURCE_DIR) / "examples" / "02_01.bvh";
  check_command_gltf("retarget " + quote(walk) + " --scale legs=1.2 --method copy --frames 0:12", "retarget");
  check_command_gltf("sample --skeleton " + quote(walk) + " --count 6 --seed 3", "sample");
}

}  // namespace
