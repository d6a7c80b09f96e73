// Retargeting speed on one core: frames per CPU second of copy, ik and vt on the 31-joint CMU skeleton
// (examples/02_01.bvh, 344 frames, onto the knee-shift body thigh=1.4,shin=0.8), and the start-up
// (the 18 penalty distance fields). copy is the peer: what most tools do, measured in the same run.
//   ninja -C build bench_retarget && ./build/bench_retarget --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <filesystem>

#include "vtmotion/body_scale.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/retarget.hpp"

namespace {

struct Case {
  vtmotion::MotionFile source, target;
  vtmotion::RegionModel model;
  std::unique_ptr<vtmotion::RegionPenaltyModel> fields;
  Case() {
    source = vtmotion::read_bvh(std::filesystem::path(VTMOTION_SOURCE_DIR) / "examples" / "02_01.bvh");
    const auto map = vtmotion::map_humanoid(source.skeleton);
    target.skeleton = vtmotion::scale_skeleton(source.skeleton, map, vtmotion::parse_scale_spec("thigh=1.4,shin=0.8"));
    model = vtmotion::read_default_model();
    fields = std::make_unique<vtmotion::RegionPenaltyModel>(model);
    fields->fields();  // built here (they are lazy), not in the first timed solve
  }
};

const Case& the_case() {
  static const Case c;
  return c;
}

void run(benchmark::State& state, vtmotion::RetargetMethod method) {
  const Case& c = the_case();
  vtmotion::RetargetOptions o;
  o.method = method;
  o.model = &c.model;
  o.fields = c.fields.get();
  long long frames = 0;
  for (auto _ : state) {
    auto r = vtmotion::retarget(c.source, c.target, o);
    benchmark::DoNotOptimize(r.motion.values.data());
    frames += r.motion.frame_count;
  }
  state.counters["frames_per_cpu_s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["joints"] = c.source.skeleton.joint_count();
  state.counters["frames"] = c.source.motion.frame_count;
}

void BM_RetargetCopy(benchmark::State& s) { run(s, vtmotion::RetargetMethod::copy); }
void BM_RetargetIk(benchmark::State& s) { run(s, vtmotion::RetargetMethod::ik); }
void BM_RetargetVt(benchmark::State& s) { run(s, vtmotion::RetargetMethod::vt); }
void BM_PenaltyFieldsStartUp(benchmark::State& s) {
  const Case& c = the_case();
  for (auto _ : s) {
    vtmotion::RegionPenaltyModel m(c.model);
    benchmark::DoNotOptimize(m.fields().data());
  }
}
// The same fields read back from a cache folder (written once before the timing).
void BM_PenaltyFieldsFromCache(benchmark::State& s) {
  const Case& c = the_case();
  const auto folder = std::filesystem::temp_directory_path() / ("vtmotion_bench_fields_" + std::to_string(::getpid()));
  vtmotion::RegionPenaltyModel(c.model, {}, {}, folder).fields();
  for (auto _ : s) {
    vtmotion::RegionPenaltyModel m(c.model, {}, {}, folder);
    benchmark::DoNotOptimize(m.fields().data());
    if (m.cached_count() != static_cast<int>(m.fields().size())) s.SkipWithError("the cache was not used");
  }
  std::filesystem::remove_all(folder);
}
BENCHMARK(BM_RetargetCopy)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RetargetIk)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RetargetVt)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PenaltyFieldsStartUp)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_PenaltyFieldsFromCache)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
