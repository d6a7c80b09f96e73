// Region model: histogram binning, JSON format, merging, smoothing on the sphere, feasible regions.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "vtmotion/error.hpp"
#include "vtmotion/region_model.hpp"

using namespace vtmotion;

namespace {

// Unit vector of spherical coordinates (polar angle zeta, azimuth omega), independent of the library.
Eigen::Vector3d direction(double zeta_deg, double omega_deg) {
  const double z = zeta_deg * M_PI / 180.0, w = omega_deg * M_PI / 180.0;
  return {std::sin(z) * std::cos(w), std::sin(z) * std::sin(w), std::cos(z)};
}
double vector_angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

RegionModel small_model() {
  RegionModel m(10.0);  // 18 x 36 cells
  m.profile = "cmu-mb";
  m.provenance.inputs = {"a.bvh", "dir/b \"quoted\".bvh"};
  m.provenance.frames = 123;
  m.provenance.files = 2;
  m.provenance.files_failed = 1;
  m.provenance.date = "2026-01-02T03:04:05Z";
  m.provenance.tool_version = "0.1.0";
  JointHistogram& h = m.get_or_add("Head", {"Neck", "Spine1", "Spine"}, false);
  h.counts[m.zeta_bin(175) * m.omega_bins() + m.omega_bin(182)] = 40;
  h.counts[m.zeta_bin(179.9) * m.omega_bins() + m.omega_bin(359.9)] = 7;
  h.counts[0] = 1;
  JointHistogram& f = m.get_or_add("LeftForeArm", {"LeftArm", "Spine1", "Spine"}, true);
  f.counts[5 * m.omega_bins() + 35] = 18446744073709551615ull - 5;  // near the uint64 limit
  return m;
}

}  // namespace

TEST(RegionModel, GetOrAddReferencesStayValidAsJointsAreAdded) {
  // Callers keep the reference while adding more joints (learn, the tests): it must not dangle.
  RegionModel m(10.0);
  JointHistogram& first = m.get_or_add("J0", {"A", "B", "C"}, true);
  const JointHistogram* address = &first;
  for (int k = 1; k < 200; ++k) m.get_or_add("J" + std::to_string(k), {"A", "B", "C"}, true);
  EXPECT_EQ(&first, address);
  EXPECT_EQ(&m.joints.front(), address);
  EXPECT_TRUE(m.add(first, 45.0, 90.0));
  EXPECT_EQ(m.find("J0")->total(), 1u);
  EXPECT_EQ(&m.get_or_add("J0", {"A", "B", "C"}, true), address);
}

TEST(RegionModel, BinsClampAndWrap) {
  RegionModel m(2.0);
  EXPECT_EQ(m.zeta_bins(), 90);
  EXPECT_EQ(m.omega_bins(), 180);
  EXPECT_EQ(m.zeta_bin(0.0), 0);
  EXPECT_EQ(m.zeta_bin(1.999), 0);
  EXPECT_EQ(m.zeta_bin(2.0), 1);
  EXPECT_EQ(m.zeta_bin(180.0), 89);   // 180 clamps into the last row
  EXPECT_EQ(m.zeta_bin(-1e-12), 0);
  EXPECT_EQ(m.zeta_bin(std::nan("")), -1);
  EXPECT_EQ(m.omega_bin(0.0), 0);
  EXPECT_EQ(m.omega_bin(359.999), 179);
  EXPECT_EQ(m.omega_bin(360.0), 0);    // wraps
  EXPECT_EQ(m.omega_bin(-1.0), 179);   // wraps
  EXPECT_EQ(m.omega_bin(725.0), 2);
  EXPECT_EQ(m.omega_bin(std::nextafter(360.0, 0.0)), 179);
  EXPECT_EQ(m.omega_bin(-1e-300), 0);  // fmod gives -0 + 360 = 360 -> wraps into column 0
  EXPECT_EQ(m.omega_bin(INFINITY), -1);
  JointHistogram& h = m.get_or_add("Head", {"Neck", "Spine1", "Spine"}, false);
  EXPECT_TRUE(m.add(h, 91.0, 3.0));
  EXPECT_FALSE(m.add(h, 91.0, std::nan("")));
  EXPECT_TRUE(m.add(h, 179.5, std::nan("")));  // the pole: column 0 of the last row
  EXPECT_TRUE(m.add(h, 0.5, std::nan("")));
  EXPECT_FALSE(m.add(h, 0.5, INFINITY));
  EXPECT_EQ(h.counts[89 * 180], 1u);
  EXPECT_EQ(h.counts[0], 1u);
  EXPECT_FALSE(m.add(h, std::nan(""), 3.0));
  EXPECT_EQ(h.counts[45 * 180 + 1], 1u);
  EXPECT_EQ(h.total(), 3u);
}

TEST(RegionModel, BinSizeMustDivide180) {
  EXPECT_NO_THROW(RegionModel(1.0));
  EXPECT_NO_THROW(RegionModel(0.5));
  EXPECT_NO_THROW(RegionModel(4.0));
  EXPECT_THROW(RegionModel(7.0), Error);
  EXPECT_THROW(RegionModel(0.0), Error);
  EXPECT_THROW(RegionModel(-2.0), Error);
  EXPECT_THROW(RegionModel(std::nan("")), Error);
  EXPECT_THROW(RegionModel(1e-6), Error);  // too many rows
  EXPECT_THROW(RegionModel(0.05), Error);
  EXPECT_NO_THROW(RegionModel(0.1));
}

TEST(RegionModel, JsonRoundTrip) {
  const RegionModel m = small_model();
  const std::string text = region_model_to_json(m);
  const RegionModel r = region_model_from_json(text, "m.json");
  EXPECT_EQ(r.bin_deg(), 10.0);
  EXPECT_EQ(r.profile, "cmu-mb");
  EXPECT_EQ(r.provenance.inputs, m.provenance.inputs);
  EXPECT_EQ(r.provenance.frames, 123u);
  EXPECT_EQ(r.provenance.files, 2u);
  EXPECT_EQ(r.provenance.files_failed, 1u);
  EXPECT_EQ(r.provenance.date, m.provenance.date);
  EXPECT_EQ(r.provenance.tool_version, "0.1.0");
  ASSERT_EQ(r.joints.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(r.joints[k].joint, m.joints[k].joint);
    EXPECT_EQ(r.joints[k].refs, m.joints[k].refs);
    EXPECT_EQ(r.joints[k].buildable, m.joints[k].buildable);
    EXPECT_EQ(r.joints[k].counts, m.joints[k].counts);
  }
  EXPECT_EQ(region_model_to_json(r), text);  // stable output
}

TEST(RegionModel, JsonReadableWithoutOurCode) {
  // What a Python or JavaScript reader does: generic JSON, sparse triples into a dense array.
  const RegionModel m = small_model();
  const nlohmann::json j = nlohmann::json::parse(region_model_to_json(m));
  EXPECT_EQ(j["format"], "vtmotion-regions");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["bin_deg"], 10);
  EXPECT_EQ(j["zeta_bins"], 18);
  EXPECT_EQ(j["omega_bins"], 36);
  const auto& head = j["joints"][0];
  EXPECT_EQ(head["name"], "Head");
  EXPECT_EQ(head["refs"], nlohmann::json({"Neck", "Spine1", "Spine"}));
  EXPECT_EQ(head["buildable"], false);
  EXPECT_EQ(head["total"], 48);
  std::vector<std::vector<std::uint64_t>> dense(18, std::vector<std::uint64_t>(36, 0));
  for (const auto& t : head["counts"]) dense[t[0].get<int>()][t[1].get<int>()] = t[2].get<std::uint64_t>();
  EXPECT_EQ(dense[17][18], 40u);  // zeta 175 -> row 17, omega 182 -> column 18
  EXPECT_EQ(dense[17][35], 7u);
  EXPECT_EQ(dense[0][0], 1u);
  EXPECT_EQ(j["joints"][1]["counts"][0][2].get<std::uint64_t>(), 18446744073709551610ull);
}

TEST(RegionModel, BadJsonGivesLineAndColumn) {
  const std::string bad = "{\n  \"format\": \"vtmotion-regions\",\n  \"version\": 1,,\n}";
  try {
    region_model_from_json(bad, "bad.json");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().file, "bad.json");
    EXPECT_EQ(e.where().line, 3);
    EXPECT_EQ(e.where().column, 16);  // the second comma: 2 spaces, "version": (10), space, 1, comma
    EXPECT_NE(e.message().find("invalid JSON"), std::string::npos) << e.what();
  }
}

TEST(RegionModel, BadContentPointsAtTheValue) {
  RegionModel m = small_model();
  std::string text = region_model_to_json(m);
  // Put an out-of-range zeta bin into LeftForeArm's first triple.
  const std::size_t at = text.find("[5,35,");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 6, "[99,35,");
  int line = 1, col = 1;
  for (std::size_t i = 0; i < at; ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  try {
    region_model_from_json(text, "m.json");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_EQ(e.where().column, col) << e.what();
    EXPECT_NE(e.message().find("/joints/1/counts/0"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("zeta_bin 99 out of range"), std::string::npos) << e.what();
  }
}

TEST(RegionModel, RejectsWrongFiles) {
  const std::string good = region_model_to_json(small_model());
  auto expect_error = [](const std::string& text, const std::string& what) {
    try {
      region_model_from_json(text, "x.json");
      ADD_FAILURE() << "no error for " << what;
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const auto p = t.find(from);
    EXPECT_NE(p, std::string::npos) << from;
    return t.replace(p, from.size(), to);
  };
  expect_error("[1,2,3]", "a region model is a JSON object");
  expect_error("", "invalid JSON");
  expect_error(with("\"vtmotion-regions\"", "\"something\""), "not a vtmotion region model");
  // Version 2 (tolerances) is read too; the next one is not.
  expect_error(with("\"version\": 1", "\"version\": 4"), "format version 4 is not supported");
  expect_error(with("\"version\": 1", "\"version\": 0"), "format version 0 is not supported");
  expect_error(with("\"bin_deg\": 10", "\"bin_deg\": 7"), "bin size must divide 180");
  expect_error(with("\"zeta_bins\": 18", "\"zeta_bins\": 17"), "does not match bin_deg");
  expect_error(with("\"total\": 48", "\"total\": 49"), "differs from the sum");
  expect_error(with("[17,18,40]", "[17,18,-40]"), "must not be negative");
  expect_error(with("[17,18,40]", "[17,36,40]"), "omega_bin 36 out of range");
  expect_error(with("[17,18,40]", "[17,35,40]"), "listed twice");
  expect_error(with("[17,18,40]", "[17,18]"), "expected [zeta_bin, omega_bin, count]");
  expect_error(with("\"LeftForeArm\"", "\"Head\""), "appears twice");
  expect_error(with("[\"Neck\", \"Spine1\", \"Spine\"]", "[\"Neck\"]"), "three reference joint names");
  expect_error(with("\"buildable\": false", "\"buildable\": 0"), "expected true or false");
  std::string many = "{\"format\": \"vtmotion-regions\", \"version\": 1, \"bin_deg\": 0.5, \"joints\": [";
  for (int k = 0; k < 300; ++k) many += std::string(k ? "," : "") + "{}";
  expect_error(many + "]}", "exceed the limit");
  try {
    region_model_from_json(with("[17,18,40]", "[17,18,4e99999]"), "x.json");
    ADD_FAILURE() << "no error";
  } catch (const ParseError& e) {
    EXPECT_NE(e.message().find("number overflow"), std::string::npos) << e.what();
    EXPECT_GE(e.where().line, 2);
  }
  EXPECT_THROW(read_region_model("/nonexistent/model.json"), ParseError);
}

TEST(RegionModel, MergeAddsCounts) {
  RegionModel a = small_model();
  RegionModel b = small_model();
  b.profile = "cmu-asf";
  b.provenance.inputs = {"c.amc"};
  JointHistogram& extra = b.get_or_add("Neck", {"Spine1", "Spine", "Hips"}, true);
  extra.counts[3] = 5;
  // Both hold 2^64 - 6 in one LeftForeArm cell: their sum does not fit, and a failed merge changes nothing.
  EXPECT_THROW(a.merge(b), Error);
  EXPECT_EQ(a.find("Neck"), nullptr);
  b.find("LeftForeArm")->counts[5 * 36 + 35] = 0;
  a.merge(b);
  EXPECT_EQ(a.find("LeftForeArm")->counts[5 * 36 + 35], 18446744073709551615ull - 5);
  EXPECT_EQ(a.find("Head")->counts[17 * 36 + 18], 80u);
  EXPECT_EQ(a.find("Neck")->counts[3], 5u);
  EXPECT_EQ(a.profile, "cmu-asf,cmu-mb");
  EXPECT_EQ(a.provenance.frames, 246u);
  EXPECT_EQ(a.provenance.files, 4u);
  EXPECT_EQ(a.provenance.inputs.size(), 3u);
  RegionModel other_bins(5.0);
  EXPECT_THROW(a.merge(other_bins), Error);
  RegionModel other_refs(10.0);
  other_refs.get_or_add("Head", {"Neck", "Spine", "Hips"}, false);
  EXPECT_THROW(a.merge(other_refs), Error);
}

TEST(RegionGeometry, CellAreasCoverTheSphere) {
  for (double bin : {1.0, 2.0, 10.0, 45.0}) {
    RegionModel m(bin);
    double total = 0;
    for (int z = 0; z < m.zeta_bins(); ++z) total += cell_area_sr(bin, z) * m.omega_bins();
    EXPECT_NEAR(total, 4 * M_PI, 1e-12) << bin;
  }
  // Row 0 of 2-degree cells: 2 deg * (1 - cos 2 deg), by hand.
  EXPECT_NEAR(cell_area_sr(2.0, 0), (2.0 * M_PI / 180.0) * (1.0 - std::cos(2.0 * M_PI / 180.0)), 1e-15);
}

TEST(RegionGeometry, AngularDistance) {
  EXPECT_NEAR(angular_distance_deg(0, 0, 180, 0), 180.0, 1e-12);
  EXPECT_NEAR(angular_distance_deg(90, 0, 90, 90), 90.0, 1e-12);
  EXPECT_NEAR(angular_distance_deg(90, 359, 90, 1), 2.0, 1e-12);  // across the omega wrap
  EXPECT_NEAR(angular_distance_deg(0.5, 0, 0.5, 180), 1.0, 1e-12);  // across the pole
  EXPECT_NEAR(angular_distance_deg(1e-9, 0, 1e-9, 90), std::sqrt(2.0) * 1e-9, 1e-20);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> z(0, 180), w(0, 360);
  for (int i = 0; i < 200; ++i) {
    const double z1 = z(rng), w1 = w(rng), z2 = z(rng), w2 = w(rng);
    EXPECT_NEAR(angular_distance_deg(z1, w1, z2, w2), vector_angle_deg(direction(z1, w1), direction(z2, w2)), 1e-9);
  }
}

TEST(RegionSmoothing, PreservesMassAndWraps) {
  RegionModel m(2.0);
  std::vector<std::uint64_t> c(90 * 180, 0);
  c[45 * 180 + 0] = 1000;   // at the omega seam
  c[10 * 180 + 77] = 500;
  const auto s = smooth_on_sphere(c, 2.0, 2.0);
  double total = 0;
  for (double v : s) total += v;
  EXPECT_NEAR(total, 1500.0, 1e-9);
  // Near the equator cells have nearly equal areas: the spread across the seam mirrors itself.
  EXPECT_GT(s[45 * 180 + 179], 10.0);
  EXPECT_NEAR(s[45 * 180 + 179], s[45 * 180 + 1], 1e-9);
  // Ratio of two targets = kernel ratio * area ratio (same source).
  const double d1 = vector_angle_deg(direction(91, 1), direction(91, 3));
  const double d2 = vector_angle_deg(direction(91, 1), direction(93, 5));
  const double expect = std::exp(-(d2 * d2 - d1 * d1) / 8.0) * cell_area_sr(2.0, 46) / cell_area_sr(2.0, 45);
  EXPECT_NEAR(s[46 * 180 + 2] / s[45 * 180 + 1], expect, 1e-9);
  // Beyond three standard deviations nothing arrives.
  EXPECT_EQ(s[45 * 180 + 4], 0.0);   // 8 degrees away
  EXPECT_GT(s[45 * 180 + 3], 0.0);   // 6 degrees away
}

TEST(RegionSmoothing, PoleCellsMeet) {
  std::vector<std::uint64_t> c(90 * 180, 0);
  c[0] = 100;  // row 0 (zeta 0..2), column 0
  const auto s = smooth_on_sphere(c, 2.0, 2.0);
  // The opposite column of row 0 is only 2 degrees away across the pole.
  const double d_opp = vector_angle_deg(direction(1, 1), direction(1, 181));
  const double d_next = vector_angle_deg(direction(1, 1), direction(1, 3));
  EXPECT_NEAR(d_opp, 2.0, 1e-12);
  EXPECT_NEAR(s[90] / s[1], std::exp(-(d_opp * d_opp - d_next * d_next) / 8.0), 1e-9);
  // Every column of row 0 receives some mass.
  for (int w = 0; w < 180; ++w) EXPECT_GT(s[w], 0.0) << w;
  double total = 0;
  for (double v : s) total += v;
  EXPECT_NEAR(total, 100.0, 1e-9);
  const auto none = smooth_on_sphere(c, 2.0, 0.0);
  EXPECT_EQ(none[0], 100.0);
  EXPECT_EQ(none[1], 0.0);
}

TEST(FeasibleRegion, SingleCellAndDistances) {
  RegionModel m(2.0);
  JointHistogram& h = m.get_or_add("X", {"A", "B", "C"}, true);
  h.counts[45 * 180 + 0] = 10;  // zeta 90..92, omega 0..2, centre (91, 1)
  FeasibleRegion r(h, m, {0.995, 0.0});
  EXPECT_EQ(r.inside_cell_count(), 1);
  EXPECT_TRUE(r.contains(91, 1));
  EXPECT_TRUE(r.contains(90.0, 0.0));
  EXPECT_TRUE(r.contains(91, 360.5));
  EXPECT_FALSE(r.contains(91, 359.5));
  EXPECT_FALSE(r.contains(std::nan(""), 1));
  EXPECT_EQ(r.distance_outside_deg(91, 1), 0.0);
  EXPECT_NEAR(r.distance_outside_deg(101, 1), 9.0, 1e-12);  // 10 degrees to the centre minus half a cell
  EXPECT_NEAR(r.distance_outside_deg(91, 181), vector_angle_deg(direction(91, 181), direction(91, 1)) - 1.0, 1e-9);
  EXPECT_NEAR(r.distance_outside_deg(91, 351), vector_angle_deg(direction(91, 351), direction(91, 1)) - 1.0, 1e-9);
  EXPECT_NEAR(r.distance_outside_deg(0.0, 123.0), 90.0, 1e-9);  // the pole is 91 degrees from the centre
  // An undefined omega is judged on zeta alone: the distance along the meridian to the inside row.
  EXPECT_NEAR(r.distance_outside_deg(0.5, std::nan("")), 89.5, 1e-9);
  EXPECT_NEAR(r.distance_outside_deg(45.0, std::nan("")), 45.0, 1e-9);
  EXPECT_EQ(r.distance_outside_deg(91.5, std::nan("")), 0.0);
  EXPECT_NEAR(r.share_of_square(), 1.0 / (90 * 180), 1e-15);
  EXPECT_NEAR(r.share_of_sphere(), cell_area_sr(2.0, 45) / (4 * M_PI), 1e-15);
  EXPECT_NEAR(r.signed_distance_deg(91, 1), -(vector_angle_deg(direction(91, 1), direction(91, 3)) - 1.0), 1e-9);
  EXPECT_NEAR(r.signed_distance_deg(101, 1), 9.0, 1e-12);
}

TEST(FeasibleRegion, KeepsTheDensestCellsHoldingTheMass) {
  RegionModel m(2.0);
  JointHistogram& h = m.get_or_add("X", {"A", "B", "C"}, true);
  h.counts[45 * 180 + 10] = 1000;
  h.counts[30 * 180 + 100] = 4;  // 0.4% of the mass: below the 0.5% left out
  const FeasibleRegion r(h, m, {0.995, 0.0});
  EXPECT_EQ(r.inside_cell_count(), 1);
  EXPECT_TRUE(r.contains(91, 21));
  EXPECT_FALSE(r.contains(61, 201));
  const FeasibleRegion all(h, m, {1.0, 0.0});
  EXPECT_EQ(all.inside_cell_count(), 2);
  h.counts[30 * 180 + 100] = 6;  // 0.6%: now needed
  EXPECT_EQ(FeasibleRegion(h, m, {0.995, 0.0}).inside_cell_count(), 2);
}

TEST(FeasibleRegion, DensityIsPerSolidAngle) {
  // Equal counts in every cell: the pole rows (small cells) are densest, so the region takes rows
  // from both poles inwards; its share of the sphere is smaller than its share of the square.
  RegionModel m(10.0);
  JointHistogram& h = m.get_or_add("X", {"A", "B", "C"}, true);
  std::fill(h.counts.begin(), h.counts.end(), 1);
  const FeasibleRegion r(h, m, {10.0 / 18.0, 0.0});  // the mass of 10 of the 18 rows
  EXPECT_TRUE(r.contains(5, 100));
  EXPECT_TRUE(r.contains(175, 100));
  EXPECT_TRUE(r.contains(45, 100));
  EXPECT_TRUE(r.contains(135, 100));
  EXPECT_FALSE(r.contains(51, 100));
  EXPECT_FALSE(r.contains(90, 100));
  EXPECT_NEAR(r.share_of_square(), 10.0 / 18.0, 1e-12);  // rows 0-4 and 13-17
  // Two polar caps of 50 degrees: 2 * 2 pi (1 - cos 50) / (4 pi).
  EXPECT_NEAR(r.share_of_sphere(), 1.0 - std::cos(50 * M_PI / 180), 1e-12);
}

TEST(FeasibleRegion, DistanceMatchesBruteForce) {
  RegionModel m(2.0);
  JointHistogram& h = m.get_or_add("X", {"A", "B", "C"}, true);
  std::mt19937 rng(11);
  // A few blobs, one across the seam and one over a pole.
  std::normal_distribution<double> n(0, 6);
  const double centres[][2] = {{90, 0}, {5, 200}, {140, 120}};
  for (const auto& c : centres)
    for (int i = 0; i < 3000; ++i) m.add(h, std::clamp(c[0] + n(rng), 0.0, 180.0), c[1] + n(rng));
  const FeasibleRegion r(h, m);
  ASSERT_GT(r.inside_cell_count(), 10);
  std::uniform_real_distribution<double> uz(0, 180), uw(0, 360);
  for (int k = 0; k < 300; ++k) {
    const double z = uz(rng), w = uw(rng);
    double best = INFINITY, best_out = INFINITY;
    for (int zb = 0; zb < 90; ++zb)
      for (int wb = 0; wb < 180; ++wb) {
        const double d = vector_angle_deg(direction(z, w), direction(2 * zb + 1, 2 * wb + 1));
        double& target = r.inside()[zb * 180 + wb] ? best : best_out;
        target = std::min(target, d);
      }
    if (r.contains(z, w)) {
      EXPECT_EQ(r.distance_outside_deg(z, w), 0.0);
      EXPECT_NEAR(r.signed_distance_deg(z, w), -std::max(0.0, best_out - 1.0), 1e-9);
    } else {
      EXPECT_NEAR(r.distance_outside_deg(z, w), std::max(0.0, best - 1.0), 1e-9) << z << " " << w;
    }
  }
}

TEST(FeasibleRegion, EmptyAndMismatched) {
  RegionModel m(2.0);
  JointHistogram& h = m.get_or_add("X", {"A", "B", "C"}, true);
  const FeasibleRegion r(h, m);
  EXPECT_EQ(r.inside_cell_count(), 0);
  EXPECT_FALSE(r.contains(90, 90));
  EXPECT_TRUE(std::isinf(r.distance_outside_deg(90, 90)));
  RegionModel other(10.0);
  EXPECT_THROW(FeasibleRegion(h, other), Error);
  EXPECT_THROW(FeasibleRegion(h, m, {1.5, 2.0}), Error);
  EXPECT_THROW(FeasibleRegion(h, m, {0.9, -1.0}), Error);
}

TEST(RegionModel, MutatedFilesOnlyThrowParseError) {
  // Byte flips, insertions, deletions and truncations of a valid file: every outcome is a model or a
  // ParseError with a location inside the text (never another exception, a crash or a hang).
  const std::string good = region_model_to_json(small_model());
  std::mt19937 rng(5);
  const std::string alphabet = "{}[],:\"0123456789-.eE \n\\truefalsn";
  int errors = 0;
  for (int iter = 0; iter < 3000; ++iter) {
    std::string t = good;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !t.empty(); ++e) {
      const std::size_t at = rng() % t.size();
      switch (rng() % 4) {
        case 0: t[at] = alphabet[rng() % alphabet.size()]; break;
        case 1: t.insert(at, 1, alphabet[rng() % alphabet.size()]); break;
        case 2: t.erase(at, 1 + rng() % 8); break;
        default: t.resize(at); break;
      }
    }
    try {
      const RegionModel m = region_model_from_json(t, "mutated.json");
      for (const auto& h : m.joints) EXPECT_EQ(h.counts.size(), static_cast<std::size_t>(m.zeta_bins()) * m.omega_bins());
    } catch (const ParseError& e) {
      ++errors;
      EXPECT_GE(e.where().line, 1) << e.what();
      EXPECT_GE(e.where().column, 1) << e.what();
      int lines = 1;
      for (char c : t) lines += c == '\n';
      EXPECT_LE(e.where().line, lines) << e.what();
    }
  }
  EXPECT_GT(errors, 2000);
}
