// The benchmark: CSV round trip and bad CSV, pooling, shards, the subject split, the report's verdicts,
// charts; on the real files: a small run scored from the written files, shards merged into the same
// rows, the commercial trial, and the CC_Base heading.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "cli_run.hpp"
#include "test_data.hpp"
#include "vtmotion/benchmark.hpp"
#include "vtmotion/charts.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/metrics.hpp"

namespace vtmotion {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

BenchRow row(std::string body, std::string motion, std::string method, std::vector<std::pair<std::string, double>> cols,
             bool ok = true) {
  BenchRow r;
  r.kind = "suite";
  r.body = std::move(body);
  r.motion = std::move(motion);
  r.method = std::move(method);
  r.ok = ok;
  r.frames = 10;
  r.seconds = 0.25;
  r.columns = std::move(cols);
  return r;
}

TEST(BenchCsv, RoundTripKeepsTextNumbersAndMissingValues) {
  std::vector<BenchRow> rows = {row("short arms, hands absolute", "walk \"02_01\"", "vt", {{"drift_mean_L", 0.00123456789}, {"jerk_ratio", kNaN}}),
                                row("child", "run", "copy", {{"drift_mean_L", 0.5}, {"jerk_ratio", 1.25}}, false)};
  rows[1].error = "line 1\nline 2, with a comma";
  rows[0].output = "cases/x/y.vt.bvh";
  const std::string csv = bench_csv(rows);
  const auto back = read_bench_csv(csv, "r.csv");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].body, "short arms, hands absolute");
  EXPECT_EQ(back[0].motion, "walk \"02_01\"");
  EXPECT_EQ(back[0].output, "cases/x/y.vt.bvh");
  EXPECT_TRUE(back[0].ok);
  EXPECT_FALSE(back[1].ok);
  EXPECT_EQ(back[1].error, "line 1\nline 2, with a comma");
  EXPECT_DOUBLE_EQ(back[0].value("drift_mean_L"), 0.00123456789);
  EXPECT_TRUE(std::isnan(back[0].value("jerk_ratio")));
  EXPECT_DOUBLE_EQ(back[1].value("jerk_ratio"), 1.25);
  EXPECT_DOUBLE_EQ(back[0].seconds, 0.25);
  EXPECT_EQ(back[0].frames, 10);
  EXPECT_EQ(bench_csv(back), csv);  // writing what was read gives the same text
}

// Bone lengths are scored against the body as written to its file (bodies/BODY/MOTION.bvh), not against
// the solver's skeleton (which the output carries by construction: that error was 0 in every row).
// The body file is changed between the two cases of one body: the second case must see it.
TEST(BenchBoneLengths, AreScoredAgainstTheWrittenBodyFile) {
  struct {
    fs::path path = fs::temp_directory_path() / ("vtmotion-bench-bones-" + std::to_string(::getpid()));
  } tmp;
  fs::remove_all(tmp.path);
  struct Cleanup {
    fs::path p;
    ~Cleanup() { std::error_code ec; fs::remove_all(p, ec); }
  } cleanup{tmp.path};
  BenchOptions o;
  o.motions = {{"walk", fs::path(VTMOTION_SOURCE_DIR) / "examples" / "02_01.bvh"}};
  o.bodies = {{"child", "head=1.3,legs=0.75,arms=0.8,spine=0.8", {}, false, false, ""}};
  o.methods = {RetargetMethod::ik, RetargetMethod::copy};  // ik runs first (the solving cases lead)
  o.max_frames = 20;
  o.threads = 1;
  o.out_dir = tmp.path;
  const fs::path body = tmp.path / "bodies" / "child" / "walk.bvh";
  Eigen::Vector3d thigh = Eigen::Vector3d::Zero();
  o.on_case = [&](int done, int, const BenchRow&) {
    if (done != 1) return;
    MotionFile b = read_bvh(body);
    std::vector<Joint> joints = b.skeleton.joints();
    for (Joint& j : joints)
      if (j.name == "LeftLeg") thigh = j.offset, j.offset *= 1.1;
    write_text_file_atomic(body, write_bvh(Skeleton(std::move(joints)), b.motion));
  };
  const std::vector<BenchRow> rows = run_bench(o);
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& r : rows) ASSERT_TRUE(r.ok) << r.error;
  ASSERT_GT(thigh.norm(), 0);
  const BenchRow& ik = rows[0].method == "ik" ? rows[0] : rows[1];
  const BenchRow& copy = rows[0].method == "copy" ? rows[0] : rows[1];
  EXPECT_LT(ik.value("bone_length_error_H"), 1e-6);
  // The copy's thigh is 0.1 of a thigh shorter than the (changed) body file's.
  const double height = read_measured_motion({(tmp.path / copy.output).string()}).height;
  EXPECT_NEAR(copy.value("bone_length_error_H"), 0.1 * thigh.norm() / height, 1e-5 * thigh.norm() / height);
}

TEST(BenchCsv, BadTextIsAnErrorWithItsLine) {
  const std::string header = "kind,body,motion,method,ok,error,frames,seconds,output,drift_mean_L\n";
  auto line_of = [](const std::string& text) {
    try {
      read_bench_csv(text, "bad.csv");
    } catch (const ParseError& e) {
      return e.where().line;
    }
    return -1;
  };
  EXPECT_EQ(line_of(""), 1);
  EXPECT_EQ(line_of("a,b,c\n"), 1);                                     // not our header
  EXPECT_EQ(line_of(header + "suite,b,m,vt,1,,3,0.1,o,0.5\nsuite,b,m\n"), 3);  // short row
  EXPECT_EQ(line_of(header + "suite,b,m,vt,1,,3,0.1,o,zero\n"), 2);         // not a number
  EXPECT_EQ(line_of(header + "suite,b,m,vt,yes,,3,0.1,o,1\n"), 2);          // ok must be 0 or 1
  EXPECT_EQ(line_of(header + "suite,\"b,m,vt,1,,3,0.1,o,1\n"), 2);          // unclosed quote
  EXPECT_EQ(line_of(header + "suite,b,m,vt,1,,3,0.1,o,nan\n"), 2);          // NaN is written empty, never "nan"
}

TEST(BenchPool, MeansOverMotionsMaximaByMaximumFailedLeftOut) {
  std::vector<BenchRow> rows = {
      row("child", "walk", "vt", {{"drift_mean_L", 0.002}, {"penetration_max_H", 0.001}}),
      row("child", "run", "vt", {{"drift_mean_L", 0.004}, {"penetration_max_H", 0.003}}),
      row("child", "jump", "vt", {{"drift_mean_L", 9.0}, {"penetration_max_H", 9.0}}, false),
      row("child", "walk", "copy", {{"drift_mean_L", 0.03}, {"penetration_max_H", kNaN}}),
  };
  const auto p = pool_bench_rows(rows);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].method, "vt");
  EXPECT_EQ(p[0].cases, 3);
  EXPECT_EQ(p[0].failed, 1);
  EXPECT_DOUBLE_EQ(p[0].value("drift_mean_L"), 0.003);
  EXPECT_DOUBLE_EQ(p[0].value("penetration_max_H"), 0.003);
  EXPECT_DOUBLE_EQ(p[1].value("drift_mean_L"), 0.03);
  EXPECT_TRUE(std::isnan(p[1].value("penetration_max_H")));
}

TEST(BenchCases, ShardsPartitionTheCases) {
  BenchOptions o;
  o.bodies = {{"a", "all=0.8", {}, false, false, ""}, {"b", "all=1.2", {}, false, false, ""}};
  o.motions = {{"m1", "x.bvh"}, {"m2", "y.bvh"}, {"m3", "z.bvh"}};
  o.commercial = {{"002_01", "s.bvh", "c.bvh", {}}};
  const auto all = bench_cases(o);
  ASSERT_EQ(all.size(), 2u * 3 * 3 + 4);
  EXPECT_EQ(all.back().method, "commercial");
  std::multiset<std::string> seen;
  for (int k = 1; k <= 4; ++k)
    for (const auto& c : shard_cases(all, k, 4)) seen.insert(c.kind + c.body + c.motion + c.method);
  std::multiset<std::string> expected;
  for (const auto& c : all) expected.insert(c.kind + c.body + c.motion + c.method);
  EXPECT_EQ(seen, expected);
  EXPECT_THROW(shard_cases(all, 0, 4), Error);
  EXPECT_THROW(shard_cases(all, 5, 4), Error);
  EXPECT_EQ(bench_output_path(all[0]).generic_string(), "cases/a/m1.copy.bvh");
  EXPECT_EQ(bench_file_stem("knee shift, source root height"), "knee_shift_source_root_height");
}

TEST(BenchSplit, SubjectsAlternateAndNoPersonIsOnBothSides) {
  std::vector<MotionInput> in;
  for (const char* f : {"02_01.bvh", "02_02.bvh", "05_01.bvh", "07_01.bvh", "49_06.bvh", "49_07.bvh"}) in.push_back({f, {}});
  const SubjectSplit s = split_by_subject(in);
  EXPECT_EQ(s.solver_subjects, (std::vector<std::string>{"02", "07"}));
  EXPECT_EQ(s.judge_subjects, (std::vector<std::string>{"05", "49"}));
  EXPECT_EQ(s.solver_inputs.size(), 3u);
  EXPECT_EQ(s.judge_inputs.size(), 3u);
  for (const auto& a : s.solver_inputs)
    for (const auto& b : s.judge_inputs) EXPECT_NE(motion_subject(a.motion), motion_subject(b.motion));
}

TEST(BenchReportText, VerdictsNameTheBodiesWhereVtLoses) {
  std::vector<BenchRow> rows;
  for (const char* body : {"child", "big torso"}) {
    const bool loses = std::string(body) == "big torso";
    rows.push_back(row(body, "walk", "copy", {{"drift_mean_L", 0.03}, {"floor_offset_H", -0.01}}));
    rows.push_back(row(body, "walk", "vt", {{"drift_mean_L", loses ? 0.05 : 0.001}, {"floor_offset_H", 0.002}}));
  }
  const BenchReport rep = bench_report(rows, {});
  EXPECT_NE(rep.markdown.find("`vt` beats `copy` on 1 of 2 bodies; NOT on big torso (0.0500 vt against 0.0300 copy)"),
            std::string::npos)
      << rep.markdown;
  EXPECT_NE(rep.markdown.find("**|floor offset|**: `vt` beats `copy` on 2 of 2 bodies."), std::string::npos);
  bool drift_plot = false;
  for (const auto& [file, svg] : rep.files)
    if (file == "plots/drift_mean_L.svg") {
      drift_plot = true;
      EXPECT_NE(svg.find("data-value=\"0.05\""), std::string::npos);
      EXPECT_NE(svg.find("data-value=\"0.001\""), std::string::npos);
    }
  EXPECT_TRUE(drift_plot);
}

TEST(Charts, BarsCarryTheirValuesAndMismatchedSeriesAreAnError) {
  BarChart c;
  c.title = "t";
  c.groups = {"a", "b"};
  c.series = {{"vt", "#ff0000", {1.5, kNaN}}};
  const std::string svg = draw_bar_chart(c);
  EXPECT_NE(svg.find("data-value=\"1.5\""), std::string::npos);
  EXPECT_NE(svg.find("n/a"), std::string::npos);
  c.series[0].values.pop_back();
  EXPECT_THROW(draw_bar_chart(c), Error);
  EXPECT_EQ(nice_ticks(0, 1, 5), (std::vector<double>{0, 0.2, 0.4, 0.6000000000000001, 0.8, 1}));
  const auto t = nice_ticks(-0.003, 0.017, 5);
  EXPECT_DOUBLE_EQ(t.front(), -0.005);
  EXPECT_NEAR(t.back(), 0.02, 1e-12);
}

// ---- On the real files.

class BenchReal : public test::CliTest {
 protected:
  void SetUp() override {
    if (!testing_data::have_shared_data()) GTEST_SKIP() << "needs ../shared/data (VTMOTION_SHARED_DIR): not present";
    CliTest::SetUp();
  }
};

TEST_F(BenchReal, ScoresComeFromTheWrittenFilesAndVtPlantsFeet) {
  const fs::path data = fs::path(VTMOTION_SHARED_DIR) / "data";
  BenchOptions o;
  for (const auto& b : builtin_bench_bodies(data))
    if (b.name == "uniform 1.25" || b.name == "CC_Base") o.bodies.push_back(b);
  ASSERT_EQ(o.bodies.size(), 2u);
  o.motions = {builtin_bench_motions(data).front()};
  o.methods = {RetargetMethod::copy, RetargetMethod::vt};
  o.max_frames = 150;
  o.out_dir = dir_;
  const RegionModel model = read_default_model();
  const RegionPenaltyModel fields(model);
  o.solver_model = o.judge_model = &model;
  o.solver_fields = &fields;
  const auto rows = run_bench(o);
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& r : rows) {
    ASSERT_TRUE(r.ok) << r.error;
    // The row is what score measures on the written file.
    ScoreOptions so;
    so.time_offset = 0.0;
    so.model = &model;
    const ScoreResult s = score_files({o.motions[0].file.string()}, {(dir_ / r.output).string()}, so);
    const auto cols = score_columns(s);
    for (const auto& [k, v] : cols) {
      if (k == "bone_length_error_H") continue;  // the benchmark compares with the target body, score here with itself
      if (std::isnan(v)) {
        EXPECT_TRUE(std::isnan(r.value(k))) << k;
      } else {
        EXPECT_NEAR(r.value(k), v, 1e-12) << r.body << " " << r.method << " " << k;
      }
    }
    EXPECT_EQ(r.frames, 150);
    EXPECT_LT(r.value("bone_length_error_H"), 1e-4) << r.body << " " << r.method;
  }
  for (const char* body : {"uniform 1.25", "CC_Base"}) {
    double copy = 0, vt = 0;
    for (const auto& r : rows)
      if (r.body == body) (r.method == "vt" ? vt : copy) = r.value("drift_mean_L");
    EXPECT_LT(vt, 0.25 * copy) << body;
    EXPECT_LT(vt, 0.005) << body;
  }
}

TEST_F(BenchReal, ShardsMergeIntoTheRowsOfOneRun) {
  const std::string data = (fs::path(VTMOTION_SHARED_DIR) / "data").string();
  const std::string common = " --bodies \"uniform 0.8,child\" --methods copy,vt --no-commercial --no-split --quick --data " +
                             test::sh_quote(data);
  ASSERT_EQ(run("bench" + common + " -o " + test::sh_quote((dir_ / "all").string())).status, 0);
  ASSERT_EQ(run("bench" + common + " --shard 1/2 -o " + test::sh_quote((dir_ / "s1").string())).status, 0);
  ASSERT_EQ(run("bench" + common + " --shard 2/2 -o " + test::sh_quote((dir_ / "s2").string())).status, 0);
  const auto m = run("bench --merge " + test::sh_quote((dir_ / "s1").string()) + " " + test::sh_quote((dir_ / "s2").string()) +
                     " -o " + test::sh_quote((dir_ / "merged").string()) + " --bodies \"uniform 0.8,child\" --quick --data " +
                     test::sh_quote(data));
  ASSERT_EQ(m.status, 0) << m.err;
  auto rows_of = [&](const char* d) { return read_bench_csv(read_text_file(dir_ / d / "results.csv"), d); };
  const auto all = rows_of("all"), merged = rows_of("merged");
  ASSERT_EQ(all.size(), 4u);
  ASSERT_EQ(merged.size(), all.size());
  for (const auto& a : all) {
    bool found = false;
    for (const auto& b : merged)
      if (a.body == b.body && a.motion == b.motion && a.method == b.method) {
        found = true;
        for (const auto& [k, v] : a.columns)
          if (std::isfinite(v)) {
            EXPECT_NEAR(b.value(k), v, 1e-9 * (1 + std::abs(v))) << k;
          }
      }
    EXPECT_TRUE(found) << a.body << " " << a.method;
  }
  const std::string report = read_text_file(dir_ / "merged" / "report.md");
  EXPECT_NE(report.find("Merged from 2 shards"), std::string::npos);
  EXPECT_NE(report.find("| child | vt |"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "merged" / "plots" / "drift_mean_L.svg"));
  EXPECT_TRUE(fs::exists(dir_ / "merged" / "filmstrips" / "child.svg"));  // the merged report finds the shards' files
  EXPECT_TRUE(fs::exists(dir_ / "all" / "plots" / "trace_foot_height.svg"));
  if (const char* three = std::getenv("VTMOTION_THREE_DIR"); three && *three) {
    // One viewer page per body: source, copy and vt side by side.
    const std::string page = read_text_file(dir_ / "all" / "pages" / "child.html");
    EXPECT_NE(page.find("copy on child"), std::string::npos);
    EXPECT_NE(page.find("vt on child"), std::string::npos);
    EXPECT_NE(page.find("source: walk 02_01"), std::string::npos);
  }
  // Bad usage: exit 2, nothing written.
  const auto bad = run("bench --methods copy,magic -o " + test::sh_quote((dir_ / "bad").string()));
  EXPECT_EQ(bad.status, 2);
  EXPECT_FALSE(fs::exists(dir_ / "bad" / "results.csv"));
}

TEST_F(BenchReal, CommercialTrialIsScoredWithItsOwnTimeBaseAndCcBaseHeadingIsKept) {
  const fs::path data = fs::path(VTMOTION_SHARED_DIR) / "data";
  BenchOptions o;
  const auto trials = commercial_trials(data);
  // 16 of the 18 cmu-ccbase trials have a cmu-mb twin; 003_01 and 003_02 come from CMU's ASF/AMC.
  ASSERT_EQ(trials.size(), 18u);
  int amc = 0;
  for (const auto& t : trials) amc += t.source_skeleton.empty() ? 0 : 1;
  EXPECT_EQ(amc, 2);
  o.commercial = {trials.front()};
  ASSERT_EQ(o.commercial[0].name, "002_01");
  o.methods = {RetargetMethod::ik};
  o.out_dir = dir_;
  const auto rows = run_bench(o);
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& r : rows) ASSERT_TRUE(r.ok) << r.error;
  const BenchRow& ik = rows[0];
  const BenchRow& commercial = rows[1];
  EXPECT_EQ(commercial.method, "commercial");
  // iClone's 60 fps file starts 1/60 s late (DOMAIN 6).
  EXPECT_NEAR(commercial.value("time_offset_s"), 1.0 / 60, 1e-6);
  // Ours: same time base, and the pelvis faces where the source's does (the reference posture keeps the
  // target's unmapped pelvis at rest, as the output does).
  EXPECT_EQ(ik.value("time_offset_s"), 0.0);
  EXPECT_LT(std::abs(ik.value("heading_deg")), 1.0);
  EXPECT_LT(ik.value("pose_thigh_mean_deg"), 1.5);
  EXPECT_LT(ik.value("pose_upper_arm_mean_deg"), 0.5);
  EXPECT_LT(ik.value("drift_mean_L"), 0.25 * commercial.value("drift_mean_L"));
}

}  // namespace
}  // namespace vtmotion

namespace vtmotion {
namespace {

// The README's recipe for spreading a run over processes (or machines) with GNU parallel, then merging.
TEST_F(BenchReal, GnuParallelRecipeGivesOneReport) {
  if (shell("command -v parallel").status != 0) {
    if (const char* r = std::getenv("VTMOTION_REQUIRE_CLIENTS"); r && std::string(r) == "1")
      FAIL() << "GNU parallel is not installed (tools/install_deps.sh installs it)";
    GTEST_SKIP() << "GNU parallel is not installed";
  }
  const std::string data = test::sh_quote((fs::path(VTMOTION_SHARED_DIR) / "data").string());
  const std::string out = test::sh_quote(dir_.string());
  const std::string opts = " --bodies child --methods copy,vt --no-commercial --no-split --quick --data " + data;
  const auto p = shell("parallel --will-cite -j 2 " + test::sh_quote(cli()) + " bench --jobs 1" + opts +
                       " --shard {}/2 -o " + out + "/shard{} ::: 1 2");
  ASSERT_EQ(p.status, 0) << p.err;
  const auto m = run("bench --merge " + out + "/shard1 " + out + "/shard2 -o " + out + "/all" + opts);
  ASSERT_EQ(m.status, 0) << m.err;
  const auto rows = read_bench_csv(read_text_file(dir_ / "all" / "results.csv"), "all");
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& r : rows) EXPECT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(fs::exists(dir_ / "all" / "report.md"));
}

}  // namespace
}  // namespace vtmotion
