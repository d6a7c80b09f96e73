// The project's test fixtures (tests/data): the synthetic rigs carry the motion of their source, and
// tools/make_test_data.py writes exactly the committed files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "test_data.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/kinematics.hpp"

namespace vtmotion {
namespace {

namespace fs = std::filesystem;

constexpr double kCmuUnitMetres = 0.0254 / 0.45;

struct Synthetic {
  const char* file;
  double scale;     // file units per source unit
  int extra_root;   // joints inserted before the source's root
};

TEST(SyntheticRigs, WorldPositionsEqualTheSourceScaled) {
  const MotionFile src = read_bvh(fs::path(VTMOTION_SOURCE_DIR) / "examples" / "02_01.bvh");
  for (const Synthetic& s : {Synthetic{"mixamo_02_01.bvh", kCmuUnitMetres, 0}, Synthetic{"ccbase_02_01.bvh", 100 * kCmuUnitMetres, 0},
                             Synthetic{"daz_02_01.bvh", 100 * kCmuUnitMetres, 0},
                             Synthetic{"bandai_02_01.bvh", 100 * kCmuUnitMetres, 1}}) {
    SCOPED_TRACE(s.file);
    const MotionFile m = read_bvh(testing_data::synthetic_file(s.file));
    ASSERT_EQ(m.motion.frame_count, 120);
    EXPECT_EQ(m.motion.frame_time, src.motion.frame_time);
    ASSERT_EQ(m.skeleton.joint_count(), src.skeleton.joint_count() + s.extra_root);
    KinematicsWorkspace<double> a, b;
    double worst = 0, height = 0;
    for (int f = 0; f < m.motion.frame_count; ++f) {
      forward_kinematics(src.skeleton, src.motion.frame(f).data(), a);
      forward_kinematics(m.skeleton, m.motion.frame(f).data(), b);
      for (int j = 0; j < src.skeleton.joint_count(); ++j) {
        worst = std::max(worst, (s.scale * a.world_position[j] - b.world_position[j + s.extra_root]).norm());
        height = std::max(height, s.scale * a.world_position[j].y());
      }
    }
    // Ten significant digits written: measured at most 1.4e-7 cm on a 170 cm figure.
    EXPECT_LT(worst, 1e-8 * height) << worst;
    // What differs from the source: the rest pose (except on the Mixamo rig, same axes and pose).
    const auto rest = m.skeleton.rest_positions();
    const auto src_rest = src.skeleton.rest_positions();
    double rest_diff = 0;
    for (int j = 0; j < src.skeleton.joint_count(); ++j)
      rest_diff = std::max(rest_diff, (s.scale * src_rest[j] - (rest[j + s.extra_root] - rest[s.extra_root])).norm());
    if (std::string(s.file).rfind("mixamo", 0) == 0) {
      EXPECT_LT(rest_diff, 1e-8 * height);
    } else {
      EXPECT_GT(rest_diff, 0.05 * height) << rest_diff;
    }
  }
}

TEST(SyntheticRigs, GeneratorWritesTheCommittedFiles) {
  if (std::system("python3 --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "python3 not on PATH";
  const std::string cmd = "python3 '" + (fs::path(VTMOTION_SOURCE_DIR) / "tools" / "make_test_data.py").string() + "' --check";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

}  // namespace
}  // namespace vtmotion
