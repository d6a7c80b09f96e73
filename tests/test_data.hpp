#pragma once
// Where the tests' input files come from. The real motion files live in ../shared/data
// (VTMOTION_SHARED_DIR, not on a fresh clone); the project carries byte-identical copies of a few of
// them (examples/*.bvh: cmu-mb trials; tests/data/cmu-asfamc: an ASF/AMC pair) and synthetic rigs made
// from them (tests/data/synthetic, tools/make_test_data.py). tests/data/README.md lists them.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace vtmotion::testing_data {

// A file by its path under shared/data ("cmu-mb/02_01.bvh"): the shared copy when present, else the
// project's identical copy (tests/data/REL, or examples/NAME for cmu-mb trials), else the shared path
// (which does not exist: the caller skips).
inline std::filesystem::path data_file(const std::string& rel) {
  namespace fs = std::filesystem;
  const fs::path shared = fs::path(VTMOTION_SHARED_DIR) / "data" / rel;
  if (fs::exists(shared)) return shared;
  const fs::path fixture = fs::path(VTMOTION_SOURCE_DIR) / "tests" / "data" / rel;
  if (fs::exists(fixture)) return fixture;
  if (rel.rfind("cmu-mb/", 0) == 0) {
    const fs::path example = fs::path(VTMOTION_SOURCE_DIR) / "examples" / fs::path(rel).filename();
    if (fs::exists(example)) return example;
  }
  return shared;
}

// A folder of motions: the shared folder when present, else the project's folder of the same name
// under tests/data (which holds a subset), else the shared path.
inline std::filesystem::path data_folder(const std::string& rel) {
  namespace fs = std::filesystem;
  const fs::path shared = fs::path(VTMOTION_SHARED_DIR) / "data" / rel;
  if (fs::exists(shared)) return shared;
  const fs::path fixture = fs::path(VTMOTION_SOURCE_DIR) / "tests" / "data" / rel;
  if (fs::exists(fixture)) return fixture;
  return shared;
}

// The synthetic rigs (tests/data/synthetic): always in the project.
inline std::filesystem::path synthetic_file(const std::string& name) {
  return std::filesystem::path(VTMOTION_SOURCE_DIR) / "tests" / "data" / "synthetic" / name;
}

// Every BVH file the project carries: examples/*.bvh and tests/data/**/*.bvh, sorted.
inline std::vector<std::filesystem::path> project_bvh_files() {
  namespace fs = std::filesystem;
  std::vector<fs::path> out;
  for (const fs::path& dir : {fs::path(VTMOTION_SOURCE_DIR) / "examples", fs::path(VTMOTION_SOURCE_DIR) / "tests" / "data"})
    if (fs::is_directory(dir))
      for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file() && e.path().extension() == ".bvh") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

inline bool have_shared_data() { return std::filesystem::exists(std::filesystem::path(VTMOTION_SHARED_DIR) / "data"); }

}  // namespace vtmotion::testing_data
