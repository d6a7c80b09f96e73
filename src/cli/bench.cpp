// vtmotion bench [--motions FILES|DIR] [--bodies SUITE|FILES] [--methods copy,ik,vt] -o DIR [--quick]
//               [--shard K/N] [--merge DIR...]: the adaptation-quality benchmark.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>

#include "cli/arguments.hpp"
#include "cli/common.hpp"
#include "cli/outputs.hpp"
#include "cli/view_options.hpp"
#include "vtmotion/benchmark.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/learn.hpp"

namespace vtmotion::cli {
namespace {

namespace fs = std::filesystem;

struct BenchArgs {
  std::vector<std::string> motions, bodies, merge;
  std::string methods = "copy,ik,vt", output, data, shard, solver_model, judge_model, three, weights;
  bool quick = false, no_commercial = false, no_split = false;
  int jobs = 0;
  std::string command_line;
};

fs::path data_dir(const BenchArgs& a) {
  if (!a.data.empty()) return a.data;
  if (const char* e = std::getenv("VTMOTION_SHARED_DIR"); e && *e) return fs::path(e) / "data";
  for (const char* p : {"../shared/data", "shared/data"})
    if (fs::is_directory(p)) return p;
  // Beside the project the binary was built in (build/vtmotion -> ../shared/data of the checkout).
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    for (const fs::path& p : {exe.parent_path() / ".." / ".." / "shared" / "data", exe.parent_path() / ".." / "shared" / "data"})
      if (fs::is_directory(p)) return fs::weakly_canonical(p);
  return "../shared/data";
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::vector<BenchMotion> choose_motions(const BenchArgs& a, const fs::path& data) {
  if (a.motions.empty()) {
    auto m = builtin_bench_motions(data);
    if (m.empty()) throw Error("no motions: the built-in suite needs " + (data / "cmu-mb").string() + " (or give --motions)");
    if (a.quick) m.resize(1);
    return m;
  }
  std::vector<BenchMotion> m;
  for (const auto& in : collect_motion_inputs(a.motions)) {
    if (!in.skeleton.empty()) throw Error(in.motion.string() + ": the benchmark takes BVH motions");
    const std::string name = in.motion.stem().string();
    // Rows and case files are named by the motion: two motions of one name would overwrite each other.
    for (const auto& other : m)
      if (bench_file_stem(other.name) == bench_file_stem(name))
        throw UsageError("--motions: '" + other.file.string() + "' and '" + in.motion.string() +
                         "' are both named '" + name + "' (rows and case files are named by the motion); rename one");
    m.push_back({name, in.motion});
  }
  if (m.empty()) throw Error("--motions " + join(a.motions) + ": no BVH motions there");
  return m;
}

// One --bodies value: suite names separated by commas (a name that holds commas, "short arms, hands
// absolute", is matched whole) and BVH files.
std::vector<BenchBody> parse_bodies(const std::string& item, const std::vector<BenchBody>& suite) {
  auto trimmed = [](std::string t) {
    t.erase(0, t.find_first_not_of(' '));
    return t;
  };
  auto suite_body = [&](const std::string& name) -> const BenchBody* {
    for (const auto& b : suite)
      if (b.name == name) return &b;
    return nullptr;
  };
  std::vector<std::string> pieces;
  std::stringstream in(item);
  for (std::string piece; std::getline(in, piece, ',');) pieces.push_back(piece);
  std::vector<BenchBody> out;
  std::error_code ec;
  if (!suite_body(item) && fs::is_regular_file(item, ec)) return {{fs::path(item).stem().string(), "", item, false, false, ""}};
  for (std::size_t i = 0; i < pieces.size();) {
    // The longest run of pieces that names a suite body, else one piece that is a file.
    const BenchBody* found = nullptr;
    std::size_t used = 1;
    std::string name;
    for (std::size_t k = i; k < pieces.size(); ++k) {
      name += (k > i ? "," : "") + pieces[k];
      if (const BenchBody* b = suite_body(trimmed(name))) found = b, used = k - i + 1;
    }
    const std::string piece = trimmed(pieces[i]);
    if (found) {
      out.push_back(*found);
    } else if (!piece.empty()) {
      if (!fs::is_regular_file(piece, ec)) {
        std::string names;
        for (const auto& b : suite) names += (names.empty() ? "" : "; ") + b.name;
        throw UsageError("--bodies: '" + piece + "' is neither a file nor a body of the suite (" + names + ")");
      }
      out.push_back({fs::path(piece).stem().string(), "", piece, false, false, ""});
    }
    i += used;
  }
  return out;
}

std::vector<BenchBody> choose_bodies(const BenchArgs& a, const fs::path& data) {
  const std::vector<BenchBody> suite = builtin_bench_bodies(data);
  if (a.bodies.empty() || (a.bodies.size() == 1 && a.bodies[0] == "suite")) {
    if (!a.quick) return suite;
    std::vector<BenchBody> q;
    for (const auto& b : suite)
      if (b.name == "uniform 1.25" || b.name == "knee shift" || b.name == "CC_Base") q.push_back(b);
    return q;
  }
  std::vector<BenchBody> out;
  for (const auto& item : a.bodies)
    for (BenchBody& b : parse_bodies(item, suite)) {
      // Rows and files are named by the body: two bodies of one name would overwrite each other.
      for (const auto& other : out)
        if (bench_file_stem(other.name) == bench_file_stem(b.name))
          throw UsageError("--bodies: '" + b.name + "' given twice" +
                           (other.name == b.name ? std::string() : " (as '" + other.name + "')") +
                           " (rows and files are named by the body)");
      out.push_back(std::move(b));
    }
  if (out.empty()) throw UsageError("--bodies: give 'suite', names of the suite or BVH files");
  return out;
}

std::vector<RetargetMethod> choose_methods(const std::string& s) {
  std::vector<RetargetMethod> m;
  for (const auto& item : split_list(s)) {
    const auto k = parse_retarget_method(item);
    if (!k) throw UsageError("--methods: '" + item + "' is not copy, ik or vt");
    if (std::find(m.begin(), m.end(), *k) != m.end()) throw UsageError("--methods: '" + item + "' given twice");
    m.push_back(*k);
  }
  if (m.empty()) throw UsageError("--methods: give at least one of copy, ik, vt");
  return m;
}

// A model learned from one half of the people of cmu-mb, cached in DIR/models.
RegionModel learned_model(const std::vector<MotionInput>& inputs, const fs::path& cache, const std::string& what) {
  if (fs::exists(cache)) return read_region_model(cache);
  if (stderr_is_terminal()) std::cerr << "bench: learning the " << what << " model from " << inputs.size() << " files\n";
  LearnOptions lo;
  LearnResult r = learn_regions(inputs, lo);
  fs::create_directories(cache.parent_path());
  write_region_model(r.model, cache);
  return std::move(r.model);
}

void write_report(const fs::path& out, const std::vector<BenchRow>& rows, const BenchReportInfo& info, const BenchOptions* o,
                  const RegionModel* heat_model, const std::string& three) {
  BenchReport rep = bench_report(rows, info);
  if (o) {
    BenchFigureOptions fo;
    fo.model = heat_model;
    try {
      fo.three_dir = resolve_three_dir(three);
    } catch (const std::exception& e) {
      if (!three.empty()) throw;
      rep.markdown += std::string("\nNo viewer pages: ") + e.what() + "\n";
    }
    try {
      bench_figures(*o, rows, fo, rep);
    } catch (const std::exception& e) {
      rep.markdown += std::string("\nThe pictures from the written files could not be made: ") + e.what() + "\n";
    }
  }
  for (const auto& [rel, content] : rep.files) {
    fs::create_directories((out / rel).parent_path());
    write_text_file_atomic(out / rel, content);
  }
  write_text_file_atomic(out / "report.md", rep.markdown);
  write_text_file_atomic(out / "results.csv", bench_csv(rows));
}

void print_summary(const std::vector<BenchRow>& rows, const fs::path& out, double seconds) {
  int failed = 0;
  for (const auto& r : rows) failed += r.ok ? 0 : 1;
  std::cout << fmt::format("{} cases, {} failed, {:.1f} s; report: {}\n", rows.size(), failed, seconds,
                           (out / "report.md").string());
  for (const auto& r : rows)
    if (!r.ok) std::cout << fmt::format("  failed: {} / {} / {}: {}\n", r.body, r.motion, r.method, r.error);
}

// The folders a run writes in -o DIR (the library's cases/ and bodies/, the report's plots/, filmstrips/ and
// pages/) and its two files, against everything it reads, before any work (outputs.hpp).
void check_bench_files(const BenchArgs& a, const BenchOptions* o, const std::vector<fs::path>& merged_csv) {
  RunFiles files;
  const fs::path out = a.output;
  for (const char* folder : {"cases", "bodies", "plots", "filmstrips", "pages"})
    files.output_folder((out / folder).string(), "the output folder");
  files.output((out / "report.md").string(), "the report");
  files.output((out / "results.csv").string(), "the results");
  for (const auto& m : a.motions) {
    std::error_code ec;
    if (fs::is_directory(m, ec)) files.input_folder(m, "--motions folder");
  }
  if (o) {
    for (const auto& m : o->motions) files.input(m.file.string(), "motion");
    for (const auto& b : o->bodies)
      if (!b.target_file.empty()) files.input(b.target_file.string(), "body");
    for (const auto& t : o->commercial) {
      files.input(t.source.string(), "commercial trial's source");
      files.input(t.file.string(), "commercial trial");
    }
  }
  if (!a.solver_model.empty()) files.input(a.solver_model, "--solver-model");
  if (!a.judge_model.empty()) files.input(a.judge_model, "--judge-model");
  for (std::size_t i = 0; i < merged_csv.size(); ++i) {
    for (std::size_t k = 0; k < i; ++k)
      if (same_file(merged_csv[i].string(), merged_csv[k].string()))
        throw UsageError("--merge: '" + merged_csv[i].string() + "' is given twice (its rows would be counted twice)");
    files.input(merged_csv[i].string(), "--merge shard");
  }
  files.check();
}

int run_merge(const BenchArgs& a) {
  std::vector<BenchRow> rows;
  const fs::path out = a.output;
  std::vector<fs::path> shards;
  for (const auto& dir : a.merge) {
    const fs::path csv = fs::is_directory(dir) ? fs::path(dir) / "results.csv" : fs::path(dir);
    if (!fs::exists(csv)) throw Error(csv.string() + ": no such file (give shard folders or their results.csv)");
    shards.push_back(csv);
  }
  check_bench_files(a, nullptr, shards);
  fs::create_directories(out);
  for (const fs::path& csv : shards) {
    auto part = read_bench_csv(read_text_file(csv), csv.string());
    for (auto& r : part) {
      // Outputs relative to the merged folder, so the pictures find them.
      if (!r.output.empty() && fs::path(r.output).is_relative()) {
        std::error_code ec;
        const fs::path rel = fs::relative(csv.parent_path() / r.output, out, ec);
        if (!ec) r.output = rel.generic_string();
      }
      for (const auto& seen : rows)
        if (seen.kind == r.kind && seen.body == r.body && seen.motion == r.motion && seen.method == r.method)
          throw Error(csv.string() + ": the case " + r.body + " / " + r.motion + " / " + r.method +
                      " is in two shards (merge each shard once)");
      rows.push_back(std::move(r));
    }
  }
  BenchReportInfo info;
  info.command = a.command_line;
  info.notes.push_back("Merged from " + std::to_string(a.merge.size()) + " shards: " + join(a.merge) + ".");
  const fs::path data = data_dir(a);
  std::optional<BenchOptions> o;
  std::optional<RegionModel> heat;
  try {
    BenchOptions bo;
    bo.motions = choose_motions(a, data);
    bo.bodies = choose_bodies(a, data);
    bo.out_dir = out;
    o = std::move(bo);
    heat = read_default_model();
  } catch (const std::exception&) {
    // Without the suite's files the merged report has the tables and plots only.
  }
  write_report(out, rows, info, o ? &*o : nullptr, heat ? &*heat : nullptr, a.three);
  print_summary(rows, out, 0);
  return 0;
}

int run_bench(const BenchArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!a.merge.empty()) return run_merge(a);
  const fs::path data = data_dir(a);
  const fs::path out = a.output;
  BenchOptions o;
  o.methods = choose_methods(a.methods);
  o.motions = choose_motions(a, data);
  o.bodies = choose_bodies(a, data);
  if (!a.no_commercial) {
    o.commercial = commercial_trials(data);
    if (a.quick && o.commercial.size() > 1) o.commercial.resize(1);
  }
  if (!a.shard.empty()) {
    try {
      std::tie(o.shard_index, o.shard_count) = parse_shard(a.shard);
    } catch (const Error& e) {
      throw UsageError(std::string("--shard: ") + e.what());
    }
  }
  if (a.quick) o.max_frames = 240;
  if (!a.weights.empty()) parse_weights(a.weights, o.weights);
  o.out_dir = out;
  o.threads = a.jobs;
  check_bench_files(a, &o, {});
  fs::create_directories(out);

  // Models: the solver's, and two judges (the shipped model, and one learned from people the solver's
  // model did not include).
  BenchReportInfo info;
  info.command = a.command_line;
  const RegionModel shipped = read_default_model();
  std::optional<RegionModel> solver, judge2;
  const fs::path mb = data / "cmu-mb";
  if (!a.solver_model.empty()) solver = read_region_model(a.solver_model);
  if (!a.judge_model.empty()) judge2 = read_region_model(a.judge_model);
  if (!a.no_split && (!solver || !judge2) && fs::is_directory(mb)) {
    const SubjectSplit split = split_by_subject(collect_motion_inputs({mb.string()}));
    info.notes.push_back(fmt::format(
        "Subject split of {}: the solver's model (`vt`'s penalty) learned from subjects {} ({} files); the held-out "
        "judge learned from subjects {} ({} files). The outside share is judged twice: by the shipped model "
        "(`model_*` columns, which saw every subject) and by the held-out judge (`model2_*`).",
        mb.string(), join(split.solver_subjects), split.solver_inputs.size(), join(split.judge_subjects),
        split.judge_inputs.size()));
    std::cout << fmt::format("subject split: solver {} | judge {}\n", join(split.solver_subjects), join(split.judge_subjects));
    if (!solver) solver = learned_model(split.solver_inputs, out / "models" / "solver.json", "solver's");
    if (!judge2) judge2 = learned_model(split.judge_inputs, out / "models" / "judge.json", "held-out judge's");
  }
  if (!solver) {
    solver = shipped;
    info.notes.push_back("The solver's model is the shipped model (no subject split: " +
                         std::string(a.no_split ? "--no-split" : mb.string() + " not found") + ").");
  }
  const RegionPenaltyModel fields(*solver);
  o.solver_model = &*solver;
  o.solver_fields = &fields;
  o.judge_model = &shipped;
  o.judge_name = "shipped";
  if (judge2) {
    o.judge_model2 = &*judge2;
    o.judge2_name = "held-out";
  }
  const int total = static_cast<int>(shard_cases(bench_cases(o), o.shard_index, o.shard_count).size());
  std::unique_ptr<Progress> bar = std::make_unique<Progress>("bench", std::max(1, total));
  o.on_case = [&](int done, int, const BenchRow&) { bar->update(done); };
  const std::vector<BenchRow> rows = run_bench(o);
  bar->finish();
  info.notes.push_back(fmt::format("{} motions, {} bodies, methods {}, {} commercial trials{}{}; {} threads.", o.motions.size(),
                                   o.bodies.size(), a.methods, o.commercial.size(),
                                   o.max_frames > 0 ? fmt::format(", the first {} frames of each motion", o.max_frames) : "",
                                   o.shard_count > 1 ? fmt::format(", shard {}/{}", o.shard_index, o.shard_count) : "",
                                   o.threads > 0 ? o.threads : static_cast<int>(std::thread::hardware_concurrency())));
  write_report(out, rows, info, &o, &shipped, a.three);
  print_summary(rows, out, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  int failed = 0;
  for (const auto& r : rows) failed += r.ok ? 0 : 1;
  return failed ? 1 : 0;
}

void setup(CLI::App& app, Runner& run) {
  app.description(
      "The adaptation-quality benchmark: every method retargets every motion onto every body, each output is written "
      "as BVH and scored from the written files (as `vtmotion score`), and a commercial retargeter's CC_Base files are "
      "scored against the same sources. Writes DIR/report.md, DIR/results.csv (one row per body, motion and method), "
      "SVG plots, traces, a heat map and filmstrips. The built-in suite reads ../shared/data (or --data, or "
      "$VTMOTION_SHARED_DIR/data).");
  auto a = std::make_shared<BenchArgs>();
  app.add_option("--motions", a->motions, "source motions: BVH files or folders (default: walk, run, jump, dance, cartwheel of cmu-mb)");
  app.add_option("--bodies", a->bodies,
                 "target bodies: 'suite' (default), names of the suite (comma-separated, e.g. \"child,CC_Base\"), or BVH files");
  app.add_option("--methods", a->methods, "methods, comma-separated (default copy,ik,vt)");
  app.add_option("-o,--output", a->output, "output folder")->required();
  app.add_flag("--quick", a->quick, "a small run for CI: one walk (240 frames), three bodies, one commercial trial");
  app.add_option("--data", a->data, "the data folder holding cmu-mb, cmu-ccbase, bandai-namco (default ../shared/data)");
  app.add_flag("--no-commercial", a->no_commercial, "leave out the commercial comparison");
  app.add_flag("--no-split", a->no_split, "the solver uses the shipped model; no held-out judge");
  app.add_option("--solver-model", a->solver_model, "the solver's model (default: learned from half of cmu-mb's subjects)");
  app.add_option("--judge-model", a->judge_model, "the held-out judge's model (default: learned from the other half)");
  app.add_option("--shard", a->shard, "run only shard K of N: cases i (0-based, fixed order) with i % N == K-1");
  app.add_option("--merge", a->merge, "join shard folders (their results.csv) into one report in -o DIR");
  app.add_option("--jobs", a->jobs, "parallel cases (default 0: all cores)")->check(non_negative());
  app.add_option("--weights", a->weights, "the solver's term weights, as retarget --weights (e.g. feasibility=30)");
  app.add_option("--three", a->three,
                 "three.js package folder for the viewer pages (default: $VTMOTION_THREE_DIR, build/threejs; none found: no pages)");
  run = [a] {
    // The command as a user would retype it (for the report).
    std::string& c = a->command_line;
    c = "vtmotion bench";
    for (const auto& m : a->motions) c += " --motions " + m;
    for (const auto& b : a->bodies) c += " --bodies \"" + b + "\"";
    if (a->methods != "copy,ik,vt") c += " --methods " + a->methods;
    if (a->quick) c += " --quick";
    if (!a->data.empty()) c += " --data " + a->data;
    if (!a->solver_model.empty()) c += " --solver-model " + a->solver_model;
    if (!a->judge_model.empty()) c += " --judge-model " + a->judge_model;
    if (!a->weights.empty()) c += " --weights " + a->weights;
    if (a->no_commercial) c += " --no-commercial";
    if (a->no_split) c += " --no-split";
    if (!a->shard.empty()) c += " --shard " + a->shard;
    for (const auto& m : a->merge) c += " --merge " + m;
    c += " -o " + a->output;
    return run_bench(*a);
  };
}
Register reg("bench", setup);

}  // namespace
}  // namespace vtmotion::cli
