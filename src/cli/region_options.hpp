#pragma once
// Options shared by the region commands (learn, check, plot): the model.
#include <filesystem>
#include <string>

#include "vtmotion/error.hpp"
#include "vtmotion/region_model.hpp"

namespace vtmotion::cli {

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
