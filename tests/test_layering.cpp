// Layers point down (core, io, humanoid, vt, regions, report, cli): a library file includes only
// public headers of its own layer or of the layers below. Checked on the source tree itself.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

const fs::path kSource = VTMOTION_SOURCE_DIR;

// The layer of each public header of the layers named in the project's rules (headers added by later
// layers, such as retargeting, are not listed and not checked).
const std::map<std::string, int>& header_layers() {
  static const std::map<std::string, int> m = {
      {"error.hpp", 0},          {"skeleton.hpp", 0},      {"motion.hpp", 0},       {"rotation.hpp", 0},
      {"kinematics.hpp", 0},     {"bvh.hpp", 1},           {"asf_amc.hpp", 1},      {"humanoid.hpp", 2},
      {"humanoid_test.hpp", 2},
      {"vector_torsion.hpp", 3}, {"rest_calibration.hpp", 3}, {"region_model.hpp", 4}, {"learn.hpp", 4},
      {"check.hpp", 4},          {"region_penalty.hpp", 4}, {"validate.hpp", 5},     {"svg.hpp", 5},
      {"heatmap.hpp", 5},        {"filmstrip.hpp", 5},     {"statistics.hpp", 0},   {"charts.hpp", 5}};
  return m;
}

const std::map<std::string, int>& folder_layers() {
  static const std::map<std::string, int> m = {{"core", 0}, {"io", 1},      {"humanoid", 2},
                                               {"vt", 3},   {"regions", 4}, {"report", 5}};
  return m;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// "file includes header (layer L) above its own layer L0" for every offending include.
std::vector<std::string> violations(const fs::path& file, int own_layer) {
  std::vector<std::string> out;
  static const std::regex include(R"re(#include\s+"vtmotion/([A-Za-z0-9_]+\.hpp)")re");
  const std::string text = read(file);
  for (auto it = std::sregex_iterator(text.begin(), text.end(), include); it != std::sregex_iterator(); ++it) {
    const auto h = header_layers().find((*it)[1].str());
    if (h != header_layers().end() && h->second > own_layer)
      out.push_back(file.filename().string() + " includes " + h->first + " (layer " + std::to_string(h->second) +
                    " above " + std::to_string(own_layer) + ")");
  }
  return out;
}

}  // namespace

TEST(Layering, LibraryFilesIncludeOnlyTheirLayerOrBelow) {
  ASSERT_TRUE(fs::is_directory(kSource / "src" / "vt")) << kSource;
  std::vector<std::string> bad;
  for (const auto& [folder, layer] : folder_layers())
    for (const auto& e : fs::directory_iterator(kSource / "src" / folder))
      for (const auto& v : violations(e.path(), layer)) bad.push_back("src/" + folder + "/" + v);
  for (const auto& [header, layer] : header_layers()) {
    const fs::path p = kSource / "include" / "vtmotion" / header;
    if (fs::exists(p))
      for (const auto& v : violations(p, layer)) bad.push_back("include/vtmotion/" + v);
  }
  EXPECT_TRUE(bad.empty()) << [&] {
    std::string s;
    for (const auto& b : bad) s += b + "\n";
    return s;
  }();
}

TEST(Layering, CheckingLivesInItsOwnFiles) {
  // check_motion and CheckResult are declared in check.hpp, not in learn.hpp, and defined in check.cpp.
  const std::string learn_hpp = read(kSource / "include" / "vtmotion" / "learn.hpp");
  const std::string check_hpp = read(kSource / "include" / "vtmotion" / "check.hpp");
  EXPECT_EQ(learn_hpp.find("check_motion"), std::string::npos);
  EXPECT_EQ(learn_hpp.find("struct CheckResult"), std::string::npos);
  EXPECT_NE(check_hpp.find("CheckResult check_motion("), std::string::npos);
  EXPECT_NE(check_hpp.find("struct CheckResult"), std::string::npos);
  EXPECT_EQ(read(kSource / "src" / "regions" / "learn.cpp").find("CheckResult check_motion("), std::string::npos);
  EXPECT_NE(read(kSource / "src" / "regions" / "check.cpp").find("CheckResult check_motion("), std::string::npos);
  // The angle conversions belong with the angles.
  EXPECT_NE(read(kSource / "include" / "vtmotion" / "vector_torsion.hpp").find("direction_from_vector_torsion("),
            std::string::npos);
}
