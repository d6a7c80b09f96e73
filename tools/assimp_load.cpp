// A whole Assimp load of one file, as a process: the peer of `vtmotion info` in
// tools/bench_whole_process.sh. Imports with the same flag as bench_io (aiProcess_ValidateDataStructure,
// no other post-processing) and prints what it found, so the load cannot be skipped.
//
//   g++ -O2 -std=c++17 tools/assimp_load.cpp -o build/assimp_load -lassimp
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: assimp_load FILE\n");
    return 2;
  }
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(argv[1], aiProcess_ValidateDataStructure);
  if (scene == nullptr || scene->mNumAnimations == 0) {
    std::fprintf(stderr, "assimp_load: %s\n", importer.GetErrorString());
    return 1;
  }
  const aiAnimation* a = scene->mAnimations[0];
  unsigned keys = 0;
  for (unsigned c = 0; c < a->mNumChannels; ++c) keys = a->mChannels[c]->mNumRotationKeys > keys ? a->mChannels[c]->mNumRotationKeys : keys;
  std::printf("channels %u, frames %u, ticks/s %.6f\n", a->mNumChannels, keys, a->mTicksPerSecond);
  return 0;
}
