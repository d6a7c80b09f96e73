#pragma once
// The adaptation-quality benchmark: methods x motions x bodies, every output written as BVH and scored
// from the written files (metrics.hpp, never from the solver's state), plus a commercial retargeter's
// files scored against the same sources. Rows go to CSV; the report (Markdown, SVG plots) is made from
// rows alone, so shards run on other machines merge into one report.
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "vtmotion/learn.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/region_penalty.hpp"
#include "vtmotion/retarget.hpp"

namespace vtmotion {

// A target body: the source's own skeleton scaled by segment, or another file's hierarchy.
struct BenchBody {
  std::string name;                   // "uniform 0.8", "CC_Base", ...
  std::string scale;                  // segment scale spec (body_scale.hpp); empty when target_file is set
  std::filesystem::path target_file;  // a BVH whose hierarchy and offsets are the target
  bool hands_absolute = false;        // hands at the source's scaled hand positions
  bool root_height_from_source = false;
  std::string conflict;               // for cases whose goals pull against nature: what pulls
};

struct BenchMotion {
  std::string name;  // "walk 02_01"
  std::filesystem::path file;
};

// A commercial retargeter's output with its source: the file is scored, not made.
struct CommercialTrial {
  std::string name;                    // "002_01"
  std::filesystem::path source, file;  // the source (BVH, or the AMC of source_skeleton), the commercial output
  std::filesystem::path source_skeleton;  // the .asf when the source is an .amc; empty for BVH
};

// The built-in suite under a data folder holding cmu-mb, cmu-ccbase and bandai-namco (../shared/data):
// uniform 0.8 and 1.25, long legs, short arms, child, big torso, knee shift, another subject (07),
// CC_Base, Bandai Namco, and two conflict cases (short arms with absolute hands, knee shift with the
// source's root height). Bodies whose file is missing are left out.
std::vector<BenchBody> builtin_bench_bodies(const std::filesystem::path& data_dir);
// Walk, run, jump, dance and cartwheel from cmu-mb (those present).
std::vector<BenchMotion> builtin_bench_motions(const std::filesystem::path& data_dir);
// The cmu-ccbase trials whose source exists: the cmu-mb twin ("002_01" <- "02_01"), else the CMU
// ASF/AMC original in cmu-asfamc ("003_01" <- 03.asf + 03_01.amc).
std::vector<CommercialTrial> commercial_trials(const std::filesystem::path& data_dir);

// People split in two for judging with a model the solver never saw: the sorted subjects alternate
// (first to the solver, second to the judge, ...).
struct SubjectSplit {
  std::vector<std::string> solver_subjects, judge_subjects;
  std::vector<MotionInput> solver_inputs, judge_inputs;
};
SubjectSplit split_by_subject(const std::vector<MotionInput>& inputs);

// One row of the benchmark: a (kind, body, motion, method) case and its scores.
struct BenchRow {
  std::string kind;    // "suite" or "commercial"
  std::string body, motion, method;  // method: copy, ik, vt, or "commercial" (the file scored as given)
  bool ok = false;
  std::string error;
  int frames = 0;
  double seconds = 0;  // making the output (retarget) plus scoring, wall time of the case
  std::string output;  // the scored output file, relative to the benchmark folder (or as given)
  std::vector<std::pair<std::string, double>> columns;  // score_columns(), NaN = not measured
  double value(std::string_view column) const;          // NaN when absent
};

struct BenchCase {
  std::string kind, body, motion, method;
  int body_index = -1, motion_index = -1, trial_index = -1;
};

struct BenchOptions {
  std::vector<BenchMotion> motions;
  std::vector<BenchBody> bodies;
  std::vector<RetargetMethod> methods{RetargetMethod::copy, RetargetMethod::ik, RetargetMethod::vt};
  std::vector<CommercialTrial> commercial;  // each retargeted onto its file's skeleton with every method
  std::filesystem::path out_dir;            // outputs go to out_dir/cases/...
  int shard_index = 1, shard_count = 1;     // this run does the cases i with i % count == index - 1
  int threads = 0;                          // 0 = all cores
  int max_frames = 0;                       // > 0: only the first max_frames source frames of each motion
  RetargetWeights weights;                  // the solver's term weights (retarget.hpp)
  // The solver's model (vt's penalty) and the judges of the outside share.
  const RegionModel* solver_model = nullptr;
  const RegionPenaltyModel* solver_fields = nullptr;  // built from solver_model
  const RegionModel* judge_model = nullptr;           // first judge (score's model)
  const RegionModel* judge_model2 = nullptr;          // second judge (a model of people the solver's did not see)
  std::string judge_name, judge2_name;
  std::function<void(int done, int total, const BenchRow& row)> on_case;  // called one at a time
};

// Every case in a fixed order (suite: body, motion, method; then commercial: trial, method + the
// commercial file), before sharding.
std::vector<BenchCase> bench_cases(const BenchOptions& options);
// The cases of this shard.
std::vector<BenchCase> shard_cases(const std::vector<BenchCase>& cases, int index, int count);

// Runs this shard's cases on a pool of threads; a failing case gets ok = false and its error (a motion
// with no frames among them). Writes the outputs (BVH) under out_dir/cases and, for scaled bodies, the
// body's skeleton under out_dir/bodies; bone lengths are scored against the body as read from its file
// (the scaled body's file, the target file, the commercial file), never the solver's skeleton.
std::vector<BenchRow> run_bench(const BenchOptions& options);

// A file-name-safe form of a label: letters, digits, '-', '_' and '.' kept, others '_'.
std::string bench_file_stem(std::string_view label);
// Where run_bench writes a case's output, relative to out_dir.
std::filesystem::path bench_output_path(const BenchCase& c);
// Where run_bench writes a scaled body (its skeleton and one posture of the source) for a suite case,
// relative to out_dir: the file the case's bone lengths are scored against.
std::filesystem::path bench_body_path(const BenchCase& c);

// CSV: kind, body, motion, method, ok, error, frames, seconds, output, then every score column (the
// union of the rows' columns, in first-seen order). Quoted as RFC 4180; NaN written empty.
std::string bench_csv(const std::vector<BenchRow>& rows);
// Reads bench_csv text. Throws ParseError (file:line:column) on malformed text.
std::vector<BenchRow> read_bench_csv(const std::string& text, const std::string& file_name);

// The report: Markdown text plus SVG plots (name -> content), made from rows alone.
struct BenchReportInfo {
  std::string command;              // how the rows were made, shown in the report
  std::vector<std::string> notes;   // paragraphs (the subject split, the models)
  std::string judge_name = "model", judge2_name = "model2";
};
struct BenchReport {
  std::string markdown;
  std::vector<std::pair<std::string, std::string>> files;  // relative path -> content (plots)
};
BenchReport bench_report(const std::vector<BenchRow>& rows, const BenchReportInfo& info);

// Pictures that need the written files (made by the run that has them): foot-height and plant-drift
// traces over time of one walk on one body, one joint's heat map with the source's and each method's
// trajectories, and per body a filmstrip of one motion with source, copy and vt in rows. Appends their
// Markdown to `markdown`; files are relative paths -> content. Cases that failed or are missing are
// left out (said in the Markdown).
struct BenchFigureOptions {
  std::string trace_body = "long legs";      // falls back to the first body with a walk
  std::string heatmap_body = "short arms, hands absolute";  // falls back to the trace body
  std::string heatmap_joint = "RightForeArm";
  const RegionModel* model = nullptr;        // for the heat map and the pages' colours (nullptr: none)
  // The three.js package for the viewer pages (view_page.hpp): per body, the walk with source, copy and
  // vt side by side in pages/BODY.html. Empty: no pages.
  std::filesystem::path three_dir;
};
void bench_figures(const BenchOptions& options, const std::vector<BenchRow>& rows, const BenchFigureOptions& figures,
                   BenchReport& report);

// Pooled figures per (kind, body, method): the mean over motions of each column, except maxima
// (columns ending "_max_*") pooled by their maximum; failed rows left out.
struct PooledRow {
  std::string kind, body, method;
  int cases = 0, failed = 0;
  std::vector<std::pair<std::string, double>> columns;
  double value(std::string_view column) const;
};
std::vector<PooledRow> pool_bench_rows(const std::vector<BenchRow>& rows);

}  // namespace vtmotion
