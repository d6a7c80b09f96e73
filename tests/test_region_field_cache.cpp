// The penalty's distance fields built lazily per joint and cached in files next to the model: a cached
// field is the freshly built one bit for bit (value and gradient of the penalty), a stale or damaged
// cache file is never used, and a folder that cannot be written only means no cache.
#include <ceres/ceres.h>
#include <unistd.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>
#include <thread>

#include "vtmotion/region_model.hpp"
#include "vtmotion/region_penalty.hpp"
#include "vtmotion/vector_torsion.hpp"

using namespace vtmotion;
namespace fs = std::filesystem;

namespace {

// A small face resolution keeps each build cheap; the cache logic does not depend on it.
RegionDistanceFieldOptions small_fields() {
  RegionDistanceFieldOptions o;
  o.face_resolution = 24;
  o.border_spacing_deg = 1.0;
  return o;
}

// Two joints with a blob of counts each around (zeta, omega).
RegionModel two_joint_model(double zeta_deg = 90, double omega_deg = 100) {
  RegionModel model(2.0);
  JointHistogram& a = model.get_or_add("LeftArm", {"Spine1", "Spine", "Hips"}, true);
  JointHistogram& b = model.get_or_add("RightArm", {"Spine1", "Spine", "Hips"}, true);
  for (int k = 0; k < 200; ++k) {
    model.add(a, zeta_deg + 0.15 * (k % 40), omega_deg + 0.3 * (k / 5));
    model.add(b, 60 + 0.2 * (k % 30), 200 + 0.25 * (k / 4));
  }
  return model;
}

fs::path fresh_folder(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("vtmotion_field_cache_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

// Penalty residual and its Jacobian (12 values) of `field` at 4 points.
std::array<double, 13> penalty_and_gradient(const std::shared_ptr<const RegionDistanceField>& field,
                                            const std::array<Eigen::Vector3d, 4>& x) {
  std::unique_ptr<ceres::CostFunction> cost(RegionPenaltyCost::Create(field, 2.0, RegionPenaltyOptions{}));
  const double* params[4] = {x[0].data(), x[1].data(), x[2].data(), x[3].data()};
  std::array<double, 13> out{};
  double j[4][3];
  double* jac[4] = {j[0], j[1], j[2], j[3]};
  EXPECT_TRUE(cost->Evaluate(params, &out[0], jac));
  for (int b = 0; b < 4; ++b)
    for (int c = 0; c < 3; ++c) out[1 + 3 * b + c] = j[b][c];
  return out;
}

// Penalties of two fields agree bit for bit on many bone directions (with the frame r3, r2, r1 fixed,
// the bone x(v) - x(r1) sweeps the sphere), and so do the raw field values; returns how many were outside.
int expect_same_penalty(const std::shared_ptr<const RegionDistanceField>& a,
                        const std::shared_ptr<const RegionDistanceField>& b) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  int outside = 0;
  for (int k = 0; k < 400; ++k) {
    const Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const std::array<Eigen::Vector3d, 4> x = {Eigen::Vector3d(0.1, -0.3, 0.05), Eigen::Vector3d(0.0, 0.0, 0.0),
                                              Eigen::Vector3d(0.02, 0.4, -0.01), Eigen::Vector3d(0.02, 0.4, -0.01) + 0.3 * d};
    const auto pa = penalty_and_gradient(a, x), pb = penalty_and_gradient(b, x);
    for (int q = 0; q < 13; ++q) EXPECT_EQ(pa[q], pb[q]) << "direction " << k << " value " << q;
    EXPECT_EQ(a->signed_distance_deg(d), b->signed_distance_deg(d));
    outside += pa[0] > 0.0;
  }
  return outside;
}

}  // namespace

TEST(RegionFieldCache, CachedFieldGivesTheFreshPenaltyBitForBit) {
  const fs::path folder = fresh_folder("same");
  const RegionModel model = two_joint_model();
  const RegionPenaltyModel first(model, FeasibleRegionOptions{}, small_fields(), folder);
  const auto built = first.find("LeftArm");
  ASSERT_NE(built, nullptr);
  EXPECT_EQ(first.built_count(), 1);  // lazy: RightArm not asked for, not built
  EXPECT_EQ(first.cached_count(), 0);
  EXPECT_TRUE(fs::is_regular_file(folder / "LeftArm.field"));
  EXPECT_FALSE(fs::exists(folder / "RightArm.field"));

  const RegionPenaltyModel second(model, FeasibleRegionOptions{}, small_fields(), folder);
  const auto cached = second.find("LeftArm");
  ASSERT_NE(cached, nullptr);
  EXPECT_EQ(second.cached_count(), 1);
  EXPECT_EQ(second.built_count(), 0);

  const FeasibleRegion region(*model.find("LeftArm"), model);
  const auto fresh = std::make_shared<const RegionDistanceField>(region, small_fields());
  EXPECT_EQ(cached->grid(), fresh->grid());
  EXPECT_EQ(cached->inside(), fresh->inside());
  EXPECT_EQ(cached->border_points().size(), fresh->border_points().size());
  const int outside = expect_same_penalty(cached, fresh);
  EXPECT_GT(outside, 100);  // the directions probe the hinge, not only the zero inside
  EXPECT_LT(outside, 400);
  fs::remove_all(folder);
}

TEST(RegionFieldCache, StaleCacheIsNotUsed) {
  const fs::path folder = fresh_folder("stale");
  {
    const RegionPenaltyModel old_model(two_joint_model(90, 100), FeasibleRegionOptions{}, small_fields(), folder);
    ASSERT_NE(old_model.find("LeftArm"), nullptr);
  }
  // Another model (LeftArm's counts moved), the same cache folder: the file of the old model is rebuilt.
  const RegionModel model = two_joint_model(120, 250);
  const RegionPenaltyModel changed(model, FeasibleRegionOptions{}, small_fields(), folder);
  const auto f = changed.find("LeftArm");
  EXPECT_EQ(changed.cached_count(), 0);
  EXPECT_EQ(changed.built_count(), 1);
  const FeasibleRegion region(*model.find("LeftArm"), model);
  const auto fresh = std::make_shared<const RegionDistanceField>(region, small_fields());
  EXPECT_EQ(f->grid(), fresh->grid());
  EXPECT_LT(f->signed_distance_deg(Eigen::Vector3d(direction_from_vector_torsion(125, 260))), 0.0);
  EXPECT_GT(f->signed_distance_deg(Eigen::Vector3d(direction_from_vector_torsion(95, 110))), 0.0);
  // Other region or field options: the same model's file is not used either.
  FeasibleRegionOptions wider;
  wider.smoothing_deg = 6.0;
  const RegionPenaltyModel other_region(model, wider, small_fields(), folder);
  ASSERT_NE(other_region.find("LeftArm"), nullptr);
  EXPECT_EQ(other_region.cached_count(), 0);
  RegionDistanceFieldOptions finer = small_fields();
  finer.face_resolution = 16;
  EXPECT_FALSE(read_cached_distance_field(folder / "LeftArm.field", region.inside(), region.zeta_bins(),
                                          region.omega_bins(), region.bin_deg(), finer));
  fs::remove_all(folder);
}

TEST(RegionFieldCache, CorruptCacheIsRebuilt) {
  const fs::path folder = fresh_folder("corrupt");
  const RegionModel model = two_joint_model();
  const FeasibleRegion region(*model.find("LeftArm"), model);
  const fs::path file = folder / "LeftArm.field";
  auto read = [&] {
    return read_cached_distance_field(file, region.inside(), region.zeta_bins(), region.omega_bins(), region.bin_deg(),
                                      small_fields());
  };
  ASSERT_NE(RegionPenaltyModel(model, FeasibleRegionOptions{}, small_fields(), folder).find("LeftArm"), nullptr);
  ASSERT_TRUE(read());
  const auto size = fs::file_size(file);
  // One texel changed in the middle of the grid (a plausible value: only the checksum can tell).
  {
    std::fstream io(file, std::ios::binary | std::ios::in | std::ios::out);
    io.seekp(static_cast<std::streamoff>(size / 2 / 8 * 8));
    const double bad = 1.0;
    io.write(reinterpret_cast<const char*>(&bad), sizeof bad);
  }
  EXPECT_FALSE(read());
  const RegionPenaltyModel again(model, FeasibleRegionOptions{}, small_fields(), folder);
  const auto rebuilt = again.find("LeftArm");
  EXPECT_EQ(again.built_count(), 1);
  EXPECT_EQ(again.cached_count(), 0);
  EXPECT_EQ(rebuilt->grid(), RegionDistanceField(region, small_fields()).grid());
  ASSERT_TRUE(read());  // rewritten whole
  // Truncated, empty and foreign files.
  fs::resize_file(file, size - 1);
  EXPECT_FALSE(read());
  fs::resize_file(file, 0);
  EXPECT_FALSE(read());
  std::ofstream(file) << "{\"not\": \"a field\"}";
  EXPECT_FALSE(read());
  fs::remove_all(folder);
}

TEST(RegionFieldCache, UnwritableFolderMeansNoCacheNotAnError) {
  const fs::path folder = fresh_folder("unwritable");
  fs::create_directories(folder);
  std::ofstream(folder / "a-file") << "x";
  const RegionModel model = two_joint_model();
  const RegionPenaltyModel fields(model, FeasibleRegionOptions{}, small_fields(), folder / "a-file" / "cache");
  ASSERT_NE(fields.find("LeftArm"), nullptr);
  EXPECT_EQ(fields.built_count(), 1);
  EXPECT_EQ(fields.fields().size(), 2u);
  EXPECT_EQ(fields.built_count(), 2);
  fs::remove_all(folder);
}

TEST(RegionFieldCache, ConcurrentFindsBuildOnce) {
  const RegionModel model = two_joint_model();
  const RegionPenaltyModel fields(model, FeasibleRegionOptions{}, small_fields());
  std::vector<std::shared_ptr<const RegionDistanceField>> got(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) threads.emplace_back([&, t] { got[t] = fields.find(t % 2 ? "LeftArm" : "RightArm"); });
  for (auto& t : threads) t.join();
  EXPECT_EQ(fields.built_count(), 2);
  EXPECT_EQ(got[0], got[2]);
  EXPECT_EQ(got[1], got[3]);
  EXPECT_NE(got[0], got[1]);
  EXPECT_EQ(fields.find("Nobody"), nullptr);
}

TEST(RegionFieldCache, RetargetCliCachesNextToTheModelAndGivesTheSameMotion) {
  // The shipped model cut down to two joints (cheap to build), in a folder of its own.
  const fs::path dir = fresh_folder("cli");
  fs::create_directories(dir);
  RegionModel model = read_region_model(fs::path(VTMOTION_SOURCE_DIR) / "constraints" / "default-model.json");
  std::erase_if(model.joints, [](const JointHistogram& h) { return h.joint != "LeftForeArm" && h.joint != "RightUpLeg"; });
  ASSERT_EQ(model.joints.size(), 2u);
  write_region_model(model, dir / "model.json");
  auto run = [&](const std::string& out) {
    const std::string cmd = std::string(VTMOTION_CLI) + " retarget " +
                            (fs::path(VTMOTION_SOURCE_DIR) / "examples" / "02_01.bvh").string() +
                            " --scale all=0.8 --method vt --frames 0:6 --model " + (dir / "model.json").string() +
                            " -o " + (dir / out).string() + " > /dev/null";
    return std::system(cmd.c_str());
  };
  ASSERT_EQ(run("built.bvh"), 0);
  EXPECT_TRUE(fs::is_regular_file(dir / "model.json.fields" / "LeftForeArm.field"));
  EXPECT_TRUE(fs::is_regular_file(dir / "model.json.fields" / "RightUpLeg.field"));
  const auto written = fs::last_write_time(dir / "model.json.fields" / "LeftForeArm.field");
  ASSERT_EQ(run("cached.bvh"), 0);
  EXPECT_EQ(fs::last_write_time(dir / "model.json.fields" / "LeftForeArm.field"), written);  // read, not rebuilt
  auto bytes = [&](const std::string& f) {
    std::ifstream in(dir / f, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_FALSE(bytes("built.bvh").empty());
  EXPECT_EQ(bytes("built.bvh"), bytes("cached.bvh"));
  fs::remove_all(dir);
}
