// Running the benchmark's cases: retarget, write, score from the written files.
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <set>
#include <thread>

#include "vtmotion/benchmark.hpp"
#include "vtmotion/body_scale.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/check.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/metrics.hpp"

namespace vtmotion {

namespace fs = std::filesystem;

namespace {

constexpr const char* kCommercialBody = "CC_Base (commercial trials)";

double column_value(const std::vector<std::pair<std::string, double>>& columns, std::string_view name) {
  for (const auto& [k, v] : columns)
    if (k == name) return v;
  return std::numeric_limits<double>::quiet_NaN();
}

struct Judges {
  FeasibleRegions regions, regions2;
};

BenchRow run_case(const BenchOptions& o, const BenchCase& c, const Judges& judges) {
  const auto t0 = std::chrono::steady_clock::now();
  BenchRow row;
  row.kind = c.kind;
  row.body = c.body;
  row.motion = c.motion;
  row.method = c.method;
  try {
    fs::path source_file, source_skeleton, target_file;
    const BenchBody* body = nullptr;
    if (c.kind == "suite") {
      body = &o.bodies.at(static_cast<std::size_t>(c.body_index));
      source_file = o.motions.at(static_cast<std::size_t>(c.motion_index)).file;
      target_file = body->target_file;
    } else {
      const CommercialTrial& t = o.commercial.at(static_cast<std::size_t>(c.trial_index));
      source_file = t.source;
      source_skeleton = t.source_skeleton;
      target_file = t.file;
    }
    ScoreOptions so;
    so.model = o.judge_model;
    so.model2 = o.judge_model2;
    so.model_name = o.judge_name;
    so.model2_name = o.judge2_name;
    so.regions = o.judge_model ? &judges.regions : nullptr;
    so.regions2 = o.judge_model2 ? &judges.regions2 : nullptr;
    fs::path scored;
    Skeleton target_skeleton;  // the body the output must carry, read from its file (never the solver's)
    if (c.method == "commercial") {
      scored = target_file;
      row.output = target_file.string();
      target_skeleton = read_bvh(target_file).skeleton;
      // The commercial file has its own frame rate and start: the offset is searched.
    } else {
      const auto method = parse_retarget_method(c.method);
      if (!method) throw Error("unknown method '" + c.method + "'");
      const MotionFile source = load_motion_input({source_file, source_skeleton});
      if (source.motion.frame_count == 0) throw Error(source_file.string() + ": the motion has no frames");
      MotionFile target;
      RetargetOptions ro;
      ro.method = *method;
      ro.weights = o.weights;
      ro.model = o.solver_model;
      ro.fields = o.solver_fields;
      if (o.max_frames > 0) ro.frames = FrameRange{0, std::min(o.max_frames, source.motion.frame_count), 1};
      if (body && target_file.empty()) {
        const HumanoidMapping ms = map_humanoid(source.skeleton);
        target.skeleton = scale_skeleton(source.skeleton, ms, parse_scale_spec(body->scale));
        target.motion = source.motion;
        target.source = "scaled(" + body->scale + ")";
        ro.target_profile = nullptr;
      } else {
        target = read_bvh(target_file);
      }
      if (body) {
        ro.hands_absolute = body->hands_absolute;
        ro.root_height_from_source = body->root_height_from_source;
      }
      if (ro.method == RetargetMethod::vt && (!ro.model || !ro.fields)) throw Error("method vt needs the solver's model");
      const RetargetResult r = retarget(source, target, ro);
      if (body && target_file.empty()) {
        const fs::path written = o.out_dir / bench_body_path(c);
        if (!fs::exists(written)) throw Error("the body file " + written.string() + " was not written");
        target_skeleton = read_bvh(written).skeleton;
      } else {
        target_skeleton = target.skeleton;
      }
      const fs::path rel = bench_output_path(c);
      scored = o.out_dir / rel;
      row.output = rel.generic_string();
      fs::create_directories(scored.parent_path());
      write_text_file_atomic(scored, write_bvh(r.skeleton, r.motion, retarget_write_options()));
      so.time_offset = 0.0;  // one output frame per source frame, same frame time
    }
    so.target = &target_skeleton;
    std::vector<std::string> source_inputs{source_file.string()};
    if (!source_skeleton.empty()) source_inputs.insert(source_inputs.begin(), source_skeleton.string());
    const ScoreResult s = score_files(source_inputs, {scored.string()}, so);
    row.frames = s.output.frames;
    row.columns = score_columns(s);
    row.ok = true;
  } catch (const std::exception& e) {
    row.ok = false;
    row.error = e.what();
  }
  row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return row;
}

// Each scaled body the shard's cases use, once per source motion, so that bone lengths can be checked
// from files alone: its skeleton with the source's first motion frame. A source that cannot be read is
// left to its cases, which report it.
void write_scaled_bodies(const BenchOptions& o, const std::vector<BenchCase>& cases) {
  std::set<std::pair<int, int>> done;
  for (const auto& c : cases) {
    if (c.kind != "suite" || !o.bodies.at(static_cast<std::size_t>(c.body_index)).target_file.empty()) continue;
    if (!done.insert({c.body_index, c.motion_index}).second) continue;
    try {
      const MotionFile source = read_bvh(o.motions.at(static_cast<std::size_t>(c.motion_index)).file);
      if (source.motion.frame_count < 1) continue;  // its cases fail with the retarget's reason
      const BenchBody& body = o.bodies[static_cast<std::size_t>(c.body_index)];
      const Skeleton scaled = scale_skeleton(source.skeleton, map_humanoid(source.skeleton), parse_scale_spec(body.scale));
      Motion one;
      one.channel_count = source.motion.channel_count;
      one.frame_time = source.motion.frame_time;
      one.frame_count = 1;
      const auto f0 = source.motion.frame(std::min(1, source.motion.frame_count - 1));
      one.values.assign(f0.begin(), f0.end());
      const fs::path file = o.out_dir / bench_body_path(c);
      fs::create_directories(file.parent_path());
      write_text_file_atomic(file, write_bvh(scaled, one));
    } catch (const std::exception&) {
    }
  }
}

}  // namespace

double BenchRow::value(std::string_view column) const { return column_value(columns, column); }
double PooledRow::value(std::string_view column) const { return column_value(columns, column); }

std::string bench_file_stem(std::string_view label) {
  std::string s;
  for (unsigned char ch : label) {
    if (std::isalnum(ch) || ch == '-' || ch == '_' || ch == '.') s += static_cast<char>(ch);
    else if (!s.empty() && s.back() != '_') s += '_';
  }
  while (!s.empty() && s.back() == '_') s.pop_back();
  return s.empty() ? "_" : s;
}

fs::path bench_output_path(const BenchCase& c) {
  const std::string body = c.kind == "suite" ? bench_file_stem(c.body) : "commercial";
  return fs::path("cases") / body / (bench_file_stem(c.motion) + "." + c.method + ".bvh");
}

fs::path bench_body_path(const BenchCase& c) {
  return fs::path("bodies") / bench_file_stem(c.body) / (bench_file_stem(c.motion) + ".bvh");
}

std::vector<BenchCase> bench_cases(const BenchOptions& o) {
  std::vector<BenchCase> cases;
  for (std::size_t b = 0; b < o.bodies.size(); ++b)
    for (std::size_t m = 0; m < o.motions.size(); ++m)
      for (RetargetMethod k : o.methods)
        cases.push_back({"suite", o.bodies[b].name, o.motions[m].name, std::string(to_string(k)), static_cast<int>(b),
                         static_cast<int>(m), -1});
  for (std::size_t t = 0; t < o.commercial.size(); ++t) {
    for (RetargetMethod k : o.methods)
      cases.push_back({"commercial", kCommercialBody, o.commercial[t].name, std::string(to_string(k)), -1, -1,
                       static_cast<int>(t)});
    cases.push_back({"commercial", kCommercialBody, o.commercial[t].name, "commercial", -1, -1, static_cast<int>(t)});
  }
  return cases;
}

std::vector<BenchCase> shard_cases(const std::vector<BenchCase>& cases, int index, int count) {
  if (count < 1 || index < 1 || index > count)
    throw Error("shard " + std::to_string(index) + "/" + std::to_string(count) + ": give K/N with 1 <= K <= N");
  std::vector<BenchCase> out;
  for (std::size_t i = 0; i < cases.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(count)) == index - 1) out.push_back(cases[i]);
  return out;
}

std::vector<BenchRow> run_bench(const BenchOptions& o) {
  const std::vector<BenchCase> cases = shard_cases(bench_cases(o), o.shard_index, o.shard_count);
  write_scaled_bodies(o, cases);
  Judges judges;
  if (o.judge_model) judges.regions = build_feasible_regions(*o.judge_model);
  if (o.judge_model2) judges.regions2 = build_feasible_regions(*o.judge_model2);
  std::vector<BenchRow> rows(cases.size());
  // Longest cases first keeps both cores busy to the end: vt and ik solve, copy and commercial only score.
  std::vector<std::size_t> order(cases.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto cost = [&](std::size_t i) { return cases[i].method == "vt" || cases[i].method == "ik" ? 0 : 1; };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return cost(a) < cost(b); });
  std::atomic<std::size_t> next{0};
  std::mutex report;
  int done = 0;
  auto worker = [&] {
    for (std::size_t k; (k = next++) < order.size();) {
      const std::size_t i = order[k];
      rows[i] = run_case(o, cases[i], judges);
      if (o.on_case) {
        std::lock_guard lock(report);
        o.on_case(++done, static_cast<int>(cases.size()), rows[i]);
      }
    }
  };
  const int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int t = 0; t < std::min<int>(threads, static_cast<int>(cases.size())); ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  return rows;
}

}  // namespace vtmotion
