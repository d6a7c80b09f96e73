// Where commands find the shipped region model when no --model is given.
#include <cstdlib>
#include <system_error>

#include "vtmotion/error.hpp"
#include "vtmotion/region_model.hpp"

namespace vtmotion {

namespace {
std::vector<std::filesystem::path> candidates(const std::filesystem::path& executable, ReferenceTable table) {
  namespace fs = std::filesystem;
  const std::string file = table == ReferenceTable::paper ? "paper-model.json" : "default-model.json";
  std::vector<fs::path> out;
  fs::path exe = executable;
  std::error_code ec;
  if (exe.empty()) exe = fs::read_symlink("/proc/self/exe", ec);
  if (!exe.empty()) {
    const fs::path dir = fs::absolute(exe, ec).parent_path();
    out.push_back(dir / ".." / "constraints" / file);
    out.push_back(dir / "constraints" / file);
    out.push_back(dir / ".." / "share" / "vtmotion" / file);
  }
#ifdef VTMOTION_SOURCE_CONSTRAINTS_DIR
  out.push_back(fs::path(VTMOTION_SOURCE_CONSTRAINTS_DIR) / file);
#endif
  return out;
}
}  // namespace

std::optional<std::filesystem::path> default_model_path(const std::filesystem::path& executable, ReferenceTable table) {
  if (table == ReferenceTable::conditioned)
    if (const char* env = std::getenv("VTMOTION_MODEL"); env && *env) return std::filesystem::path(env);
  for (const auto& p : candidates(executable, table)) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec)) return p.lexically_normal();
  }
  return std::nullopt;
}

RegionModel read_default_model(ReferenceTable table) {
  if (auto p = default_model_path({}, table)) return read_region_model(*p);
  std::string where;
  for (const auto& p : candidates({}, table)) where += "\n  " + p.lexically_normal().string();
  throw Error("no region model given and no default model found (set VTMOTION_MODEL or pass --model); looked in:" + where);
}

}  // namespace vtmotion
