// Learning throughput: vtmotion learn (parse, map, FK, angles, histogram) over the shared BVH folders
// on 2 threads, against Assimp merely loading the same files (a new Assimp::Importer per file, same
// 2 threads) in the same run. Prints a table; the best of --repeat runs (default 5) counts;
// learning and loading alternate within each run.
//   ./build/bench_learn [--threads 2] [--repeat 3] [FOLDERS...]   (default: the shared BVH folders)
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "vtmotion/learn.hpp"

#ifdef VTMOTION_HAVE_ASSIMP
#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#endif

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

#ifdef VTMOTION_HAVE_ASSIMP
// Loads every file with a fresh importer; returns the number of files Assimp loaded.
int assimp_load_all(const std::vector<vtmotion::MotionInput>& inputs, int threads, long long* frames) {
  std::atomic<std::size_t> next{0};
  std::atomic<int> ok{0};
  std::atomic<long long> keys{0};
  auto work = [&] {
    for (std::size_t i = next++; i < inputs.size(); i = next++) {
      Assimp::Importer importer;
      const aiScene* scene = importer.ReadFile(inputs[i].motion.string(), 0);
      if (!scene) continue;
      ++ok;
      if (scene->mNumAnimations > 0 && scene->mAnimations[0]->mNumChannels > 0)
        keys += scene->mAnimations[0]->mChannels[0]->mNumRotationKeys;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(work);
  for (auto& th : pool) th.join();
  *frames = keys;
  return ok;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  int threads = 2, repeat = 5;
  std::vector<std::string> folders;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::atoi(argv[++i]);
    else folders.push_back(argv[i]);
  }
  if (folders.empty()) {
    const fs::path shared = fs::path(VTMOTION_SHARED_DIR) / "data";
    for (const char* d : {"cmu-mb", "bandai-namco", "cmu-ccbase", "cmu-daz", "other-rigs"})
      if (fs::exists(shared / d)) folders.push_back((shared / d).string());
  }
  if (folders.empty()) {
    std::fprintf(stderr, "no input folders (shared data not found at %s)\n", VTMOTION_SHARED_DIR);
    return 1;
  }
  const auto inputs = vtmotion::collect_motion_inputs(folders);
  double bytes = 0;
  for (const auto& in : inputs) bytes += static_cast<double>(fs::file_size(in.motion));

  // Learning and Assimp alternate within each repeat, so a change of machine load hits both alike.
  double best_learn = 1e300, best_assimp = 1e300;
  int loaded = 0;
  long long assimp_frames = 0;
  vtmotion::LearnResult result;
  for (int r = 0; r < repeat; ++r) {
    vtmotion::LearnOptions opt;
    opt.threads = threads;
    auto t0 = Clock::now();
    result = vtmotion::learn_regions(inputs, opt);
    best_learn = std::min(best_learn, seconds_since(t0));
#ifdef VTMOTION_HAVE_ASSIMP
    t0 = Clock::now();
    loaded = assimp_load_all(inputs, threads, &assimp_frames);
    best_assimp = std::min(best_assimp, seconds_since(t0));
#endif
  }
  const double frames = static_cast<double>(result.frames);
  std::printf("inputs: %zu files, %.1f MB, from", inputs.size(), bytes / 1e6);
  for (const auto& f : folders) std::printf(" %s", fs::path(f).filename().c_str());
  std::printf("\nmachine: %u hardware threads; %d threads used; best of %d runs\n\n", std::thread::hardware_concurrency(),
              threads, repeat);
  std::printf("%-34s %9s %10s %12s %9s\n", "task", "files", "time (s)", "frames/s", "MB/s");
  std::printf("%-34s %9llu %10.3f %12.0f %9.1f\n", "vtmotion learn (parse..histogram)",
              static_cast<unsigned long long>(result.files_ok), best_learn, frames / best_learn, bytes / 1e6 / best_learn);
  std::printf("  (%llu frames learned, %llu files skipped: not humanoid or failed)\n",
              static_cast<unsigned long long>(result.frames), static_cast<unsigned long long>(result.files_failed));
#ifdef VTMOTION_HAVE_ASSIMP
  std::printf("%-34s %9d %10.3f %12.0f %9.1f\n", "Assimp ReadFile only (same files)", loaded, best_assimp,
              frames / best_assimp, bytes / 1e6 / best_assimp);
  std::printf("\nratio: learning is %.2fx faster than Assimp merely loading (target >= 3x)\n", best_assimp / best_learn);
  std::printf("(frames/s for both use the frames learned; Assimp read %lld keys of its first channel)\n", assimp_frames);
#else
  (void)best_assimp;
  (void)loaded;
  (void)assimp_frames;
  std::printf("\nAssimp not found at build time: no comparison\n");
#endif
  return 0;
}
