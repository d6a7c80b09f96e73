// Benchmarks: BVH parsing (ours vs Assimp's importer, same bytes, same run), forward kinematics
// and world_positions.
//
//   ./build/bench_io [--benchmark_min_time=2] [--benchmark_filter=...]
//
// Data: every $VTMOTION_SHARED_DIR/data/cmu-mb/*.bvh, read into memory first, and a large file
// (>= 60 MB) built in memory at start-up from those files: the hierarchy of the first file and
// the MOTION rows of all of them, repeated (they share the 31-joint, 96-channel CMU skeleton).
// Set VTMOTION_LARGE_BVH_OUT=path to also write the large file there (tools/make_large_bvh.sh
// writes the same kind of file from the shell).
//
// Counters: MB/s (bytes_per_second), frames_per_second, and on the Assimp rows ours_over_assimp
// (our throughput / Assimp's on the same bytes). A summary table is printed at the end.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "vtmotion/bvh.hpp"
#include "vtmotion/kinematics.hpp"

#ifdef VTMOTION_HAVE_ASSIMP
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#endif

namespace fs = std::filesystem;

namespace {

struct Dataset {
  std::string name;
  std::vector<std::string> texts;  // whole files, in memory
  std::vector<int> frames;         // per file, from our parse
  size_t bytes = 0;
  long long total_frames = 0;
};

struct Data {
  Dataset cmu;
  Dataset large;
  vtmotion::MotionFile large_parsed;
  std::string error;
};

Data& data() {
  static Data d;
  return d;
}

constexpr size_t kLargeBytes = 60'000'000;

// The MOTION rows of a BVH text (everything after the "Frame Time:" line).
std::string_view motion_rows(std::string_view text) {
  const size_t m = text.find("Frame Time:");
  if (m == std::string_view::npos) return {};
  const size_t nl = text.find('\n', m);
  return nl == std::string_view::npos ? std::string_view() : text.substr(nl + 1);
}

std::string make_large(const std::vector<std::string>& files, size_t target) {
  const std::string& first = files.front();
  const size_t motion = first.find("MOTION");
  std::string rows;
  rows.reserve(target + (1 << 20));
  long long frames = 0;
  while (rows.size() < target) {
    for (const auto& f : files) {
      std::string_view r = motion_rows(f);
      while (!r.empty()) {
        size_t nl = r.find('\n');
        std::string_view line = r.substr(0, nl == std::string_view::npos ? r.size() : nl + 1);
        r.remove_prefix(line.size());
        if (line.find_first_not_of(" \t\r\n") == std::string_view::npos) continue;
        rows.append(line);
        if (rows.back() != '\n') rows.push_back('\n');
        ++frames;
      }
      if (rows.size() >= target) break;
    }
  }
  std::string out = first.substr(0, motion);
  out += "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: 0.0083333\n";
  out += rows;
  return out;
}

void load() {
  Data& d = data();
  const fs::path dir = fs::path(VTMOTION_SHARED_DIR) / "data" / "cmu-mb";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    d.error = "no " + dir.string() + " (set VTMOTION_SHARED_DIR at configure time)";
    return;
  }
  std::vector<fs::path> paths;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".bvh") paths.push_back(e.path());
  std::sort(paths.begin(), paths.end());
  d.cmu.name = "cmu_mb";
  for (const auto& p : paths) {
    d.cmu.texts.push_back(vtmotion::read_text_file(p));
    const auto m = vtmotion::parse_bvh(d.cmu.texts.back(), p.string());
    d.cmu.frames.push_back(m.motion.frame_count);
    d.cmu.bytes += d.cmu.texts.back().size();
    d.cmu.total_frames += m.motion.frame_count;
  }
  d.large.name = "large";
  d.large.texts.push_back(make_large(d.cmu.texts, kLargeBytes));
  d.large_parsed = vtmotion::parse_bvh(d.large.texts[0], "large.bvh");
  d.large.frames.push_back(d.large_parsed.motion.frame_count);
  d.large.bytes = d.large.texts[0].size();
  d.large.total_frames = d.large_parsed.motion.frame_count;
  if (const char* out = std::getenv("VTMOTION_LARGE_BVH_OUT")) {
    std::ofstream f(out, std::ios::binary);
    f << d.large.texts[0];
  }
}

void set_rates(benchmark::State& state, const Dataset& ds) {
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(ds.bytes));
  state.counters["frames_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(ds.total_frames),
                         benchmark::Counter::kIsRate);
  state.counters["MB"] = static_cast<double>(ds.bytes) / 1e6;
}

void bm_parse_ours(benchmark::State& state, const Dataset* ds) {
  if (!data().error.empty()) return state.SkipWithError(data().error.c_str());
  for (auto _ : state) {
    for (const auto& t : ds->texts) {
      auto m = vtmotion::parse_bvh(t, "bench.bvh");
      benchmark::DoNotOptimize(m.motion.values.data());
    }
  }
  set_rates(state, *ds);
}

#ifdef VTMOTION_HAVE_ASSIMP
void bm_parse_assimp(benchmark::State& state, const Dataset* ds) {
  if (!data().error.empty()) return state.SkipWithError(data().error.c_str());
  for (auto _ : state) {
    for (const auto& t : ds->texts) {
      Assimp::Importer importer;  // a new importer per file
      const aiScene* scene = importer.ReadFileFromMemory(t.data(), t.size(), aiProcess_ValidateDataStructure, "bvh");
      if (!scene || scene->mNumAnimations == 0) {
        state.SkipWithError(("Assimp failed: " + std::string(importer.GetErrorString())).c_str());
        return;
      }
      benchmark::DoNotOptimize(scene->mAnimations[0]->mChannels);
    }
  }
  set_rates(state, *ds);
}
#endif

// forward_kinematics_fast for one frame per iteration, cycling through the large motion.
void bm_fk(benchmark::State& state) {
  if (!data().error.empty()) return state.SkipWithError(data().error.c_str());
  const auto& m = data().large_parsed;
  vtmotion::KinematicsWorkspace<double> ws;
  ws.resize(m.skeleton.joint_count());
  const int frames = m.motion.frame_count;
  int f = 0;
  for (auto _ : state) {
    vtmotion::forward_kinematics_fast(m.skeleton, m.motion.frame(f).data(), ws);
    benchmark::DoNotOptimize(ws.world_position.back().data());
    benchmark::ClobberMemory();
    if (++f == frames) f = 0;
  }
  state.counters["frames_per_second"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["joints"] = m.skeleton.joint_count();
}

// The whole world_positions call (allocates the frames x joints result) on the large motion.
void bm_world_positions(benchmark::State& state) {
  if (!data().error.empty()) return state.SkipWithError(data().error.c_str());
  const auto& m = data().large_parsed;
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto p = vtmotion::world_positions(m.skeleton, m.motion, {}, threads);
    benchmark::DoNotOptimize(p.data());
  }
  state.counters["frames_per_second"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * m.motion.frame_count, benchmark::Counter::kIsRate);
}

// Console output plus: ours_over_assimp on the Assimp rows, and the rows kept for the summary.
class Reporter : public benchmark::ConsoleReporter {
 public:
  struct Row {
    double bytes_per_second = 0, frames_per_second = 0, ratio = 0;
  };
  std::map<std::string, Row> rows;
  std::vector<std::string> order;

  std::set<std::string> medians_;

  Reporter() : ConsoleReporter(isatty(1) ? OO_ColorTabular : OO_Tabular) {}

  void ReportRuns(const std::vector<Run>& reports) override {
    std::vector<Run> runs = reports;
    for (auto& r : runs) {
      // With --benchmark_repetitions the summary keeps the median; otherwise the (last) run.
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      if (r.error_occurred || (r.run_type != Run::RT_Iteration && !median)) continue;
      const std::string name = r.run_name.str();
      if (!median && medians_.count(name)) continue;
      if (median) medians_.insert(name);
      Row row;
      if (auto it = r.counters.find("bytes_per_second"); it != r.counters.end()) row.bytes_per_second = it->second.value;
      if (auto it = r.counters.find("frames_per_second"); it != r.counters.end()) row.frames_per_second = it->second.value;
      const std::string tag = "/assimp";
      if (name.size() > tag.size() && name.compare(name.size() - tag.size(), tag.size(), tag) == 0) {
        const std::string ours = name.substr(0, name.size() - tag.size()) + "/ours";
        if (auto o = rows.find(ours); o != rows.end() && row.bytes_per_second > 0) {
          row.ratio = o->second.bytes_per_second / row.bytes_per_second;
          r.counters["ours_over_assimp"] = benchmark::Counter(row.ratio);
        }
      }
      if (!rows.count(name)) order.push_back(name);
      rows[name] = row;
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

void print_summary(const Reporter& rep) {
  const Data& d = data();
  std::printf("\nSummary (%u hardware threads; parse = parse_bvh from memory; Assimp = new Importer per file,\n"
              "ReadFileFromMemory, aiProcess_ValidateDataStructure; FK = forward_kinematics_fast, 1 thread)\n",
              std::thread::hardware_concurrency());
  std::printf("data: cmu_mb = %zu files, %.1f MB, %lld frames; large = %.1f MB, %lld frames, %d joints\n",
              d.cmu.texts.size(), d.cmu.bytes / 1e6, d.cmu.total_frames, d.large.bytes / 1e6, d.large.total_frames,
              d.large_parsed.skeleton.joint_count());
  std::printf("%-34s %12s %14s %16s\n", "benchmark", "MB/s", "frames/s", "ours/Assimp");
  for (const auto& name : rep.order) {
    const auto& r = rep.rows.at(name);
    char mbs[32] = "-", ratio[32] = "";
    if (r.bytes_per_second > 0) std::snprintf(mbs, sizeof mbs, "%.1f", r.bytes_per_second / 1e6);
    if (r.ratio > 0) std::snprintf(ratio, sizeof ratio, "%.2fx", r.ratio);
    std::printf("%-34s %12s %14.0f %16s\n", name.c_str(), mbs, r.frames_per_second, ratio);
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  load();
  if (!data().error.empty()) std::fprintf(stderr, "bench_io: %s; benchmarks are skipped\n", data().error.c_str());
  Data& d = data();
  for (Dataset* ds : {&d.cmu, &d.large}) {
    const std::string n = ds->name.empty() ? "missing" : ds->name;
    benchmark::RegisterBenchmark(("parse/" + n + "/ours").c_str(), bm_parse_ours, ds)->Unit(benchmark::kMillisecond);
#ifdef VTMOTION_HAVE_ASSIMP
    benchmark::RegisterBenchmark(("parse/" + n + "/assimp").c_str(), bm_parse_assimp, ds)->Unit(benchmark::kMillisecond);
#endif
  }
  benchmark::RegisterBenchmark("fk/forward_kinematics_fast", bm_fk);
  benchmark::RegisterBenchmark("world_positions/large", bm_world_positions)
      ->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
  Reporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  print_summary(rep);
  benchmark::Shutdown();
  return 0;
}
