#pragma once
// Options shared by the region commands (learn, check): profiles and models.
#include <filesystem>
#include <string>

#include "vtmotion/error.hpp"
#include "vtmotion/humanoid.hpp"
#include "vtmotion/region_model.hpp"

namespace vtmotion::cli {

// "" -> nullptr (automatic); a built-in profile name; else a profile JSON file read into storage.
inline const RigProfile* resolve_profile(const std::string& name, RigProfile& storage) {
  if (name.empty()) return nullptr;
  if (const RigProfile* p = find_builtin_profile(name)) return p;
  std::error_code ec;
  if (!std::filesystem::exists(name, ec)) {
    std::string names;
    for (const auto& p : builtin_profiles()) names += (names.empty() ? "" : ", ") + p.name;
    throw Error("unknown profile \"" + name + "\" (built-in: " + names + "; or give a profile JSON file)");
  }
  storage = read_profile(name);
  return &storage;
}

// The model at `path`, or the default model (default_model_path) when path is empty.
inline RegionModel load_model_or_default(const std::string& path, std::string* used = nullptr) {
  if (!path.empty()) {
    if (used) *used = path;
    return read_region_model(path);
  }
  const auto p = default_model_path();
  if (!p) return read_default_model();  // throws with the places searched
  if (used) *used = p->string();
  return read_region_model(*p);
}

}  // namespace vtmotion::cli
