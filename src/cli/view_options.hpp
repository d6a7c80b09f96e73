#pragma once
// Shared by the commands that write viewer pages (view, retarget --view): where three.js is found.
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "vtmotion/error.hpp"
#include "vtmotion/view_page.hpp"

namespace vtmotion::cli {

// The three.js package for a page: --three DIR when given, else $VTMOTION_THREE_DIR, else the first of
// <folder of the executable>/threejs (tools/install_clients.sh's build/threejs), ./build/threejs and
// /tmp/threejs-client that holds the package. Throws Error naming the places tried.
inline std::filesystem::path resolve_three_dir(const std::string& option) {
  namespace fs = std::filesystem;
  if (!option.empty()) {
    if (auto p = find_three_package(option)) return *p;
    throw Error("--three " + option + ": three.js not found there (a folder with build/three.module.js, or an npm prefix "
                "with node_modules/three)");
  }
  if (const char* env = std::getenv("VTMOTION_THREE_DIR"); env && *env) {
    if (auto p = find_three_package(env)) return *p;
    throw Error(std::string("VTMOTION_THREE_DIR=") + env + ": three.js not found there (a folder with build/three.module.js, "
                "or an npm prefix with node_modules/three)");
  }
  std::vector<fs::path> tried;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) tried.push_back(exe.parent_path() / "threejs");
  tried.emplace_back("build/threejs");
  tried.emplace_back("/tmp/threejs-client");
  std::string names;
  for (const auto& t : tried) {
    if (auto p = find_three_package(t)) return *p;
    names += (names.empty() ? "" : ", ") + t.string();
  }
  throw Error("three.js not found (tried " + names + "): the page embeds it; install it with tools/install_clients.sh "
              "or npm install --prefix DIR three, then give --three DIR or set VTMOTION_THREE_DIR");
}

}  // namespace vtmotion::cli
