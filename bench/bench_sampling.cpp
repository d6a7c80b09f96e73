// Sampling speed on one core, postures per CPU second, on the 31-joint CMU skeleton (examples/02_01.bvh)
// with the shipped model:
//   BM_DrawPositions   method vt before the Euler conversion: 16 joints drawn from their densities and placed
//   BM_DrawAndJudge    the same plus the region check of all 18 joints and the capsule test on the positions
//   BM_SampleVt        whole accepted postures: draws, Euler conversion, forward kinematics, checks, redraws
//   BM_SampleUniform   the peer: uniform random Euler angles with the same checks (no redraws), same run
//   ninja -C build bench_sampling && taskset -c 1 ./build/bench_sampling --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <filesystem>

#include "vtmotion/bvh.hpp"
#include "vtmotion/region_model.hpp"
#include "vtmotion/sampling.hpp"

namespace {

struct Case {
  vtmotion::MotionFile skeleton;
  vtmotion::RegionModel model;
  Case() {
    skeleton = vtmotion::read_bvh(std::filesystem::path(VTMOTION_SOURCE_DIR) / "examples" / "02_01.bvh");
    model = vtmotion::read_default_model();
  }
};

const Case& the_case() {
  static const Case c;
  return c;
}

const vtmotion::PostureSampler& sampler(vtmotion::SampleMethod method) {
  static const vtmotion::PostureSampler vt = [] {
    vtmotion::SampleOptions o;
    return vtmotion::PostureSampler(the_case().skeleton, &the_case().model, o);
  }();
  static const vtmotion::PostureSampler uniform = [] {
    vtmotion::SampleOptions o;
    o.method = vtmotion::SampleMethod::uniform;
    o.reject_outside = false;
    o.reject_self_intersection = false;
    return vtmotion::PostureSampler(the_case().skeleton, &the_case().model, o);
  }();
  return method == vtmotion::SampleMethod::vt ? vt : uniform;
}

void BM_DrawPositions(benchmark::State& state) {
  const auto& s = sampler(vtmotion::SampleMethod::vt);
  vtmotion::SampleRandom random(1);
  std::vector<Eigen::Vector3d> x;
  long long n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.draw_positions(random, x));
    ++n;
  }
  state.counters["postures_per_cpu_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}

void BM_DrawAndJudge(benchmark::State& state) {
  const auto& s = sampler(vtmotion::SampleMethod::vt);
  vtmotion::SampleRandom random(1);
  std::vector<Eigen::Vector3d> x;
  long long n = 0, ok = 0;
  for (auto _ : state) {
    s.draw_positions(random, x);
    ok += s.judge_positions(x.data()).ok();
    ++n;
  }
  state.counters["postures_per_cpu_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
  state.counters["share_passing"] = n ? static_cast<double>(ok) / n : 0.0;
}

void run(benchmark::State& state, vtmotion::SampleMethod method) {
  const auto& s = sampler(method);
  std::vector<double> channels(static_cast<std::size_t>(s.skeleton().channel_count()));
  vtmotion::SampleCounts counts;
  std::uint64_t i = 0;
  for (auto _ : state) {
    vtmotion::SampleRandom random(1, i++);
    s.sample(random, channels.data(), counts);
    benchmark::DoNotOptimize(channels.data());
  }
  state.counters["postures_per_cpu_s"] = benchmark::Counter(static_cast<double>(counts.postures), benchmark::Counter::kIsRate);
  state.counters["attempts_per_posture"] = counts.postures ? static_cast<double>(counts.attempts) / counts.postures : 0.0;
}

void BM_SampleVt(benchmark::State& s) { run(s, vtmotion::SampleMethod::vt); }
void BM_SampleUniform(benchmark::State& s) { run(s, vtmotion::SampleMethod::uniform); }

}  // namespace

BENCHMARK(BM_DrawPositions)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DrawAndJudge)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SampleVt)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SampleUniform)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
