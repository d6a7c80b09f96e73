// Vector angle zeta and torsion angle omega: sign convention, exact inverse, real-data round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "test_data.hpp"
#include "vtmotion/asf_amc.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/vector_torsion.hpp"

using namespace vtmotion;
using V = Eigen::Vector3d;

namespace {

// Shared files, or the project's identical copies of some of them when ../shared is absent (test_data.hpp).
std::filesystem::path shared(const std::string& rel) {
  return rel.rfind("data/", 0) == 0 ? testing_data::data_file(rel.substr(5)) : std::filesystem::path(VTMOTION_SHARED_DIR) / rel;
}

// Independent reference: IUPAC torsion by projection onto the plane normal to the central bond,
// unsigned angle from the normalised dot product, sign from the triple product; vector angle from
// the law of cosines. Written without the library's formula (acos is fine for a test away from 0/180).
void reference_angles(const V& r3, const V& r2, const V& r1, const V& v, double& zeta, double& omega) {
  const double a = (r2 - r1).norm(), b = (v - r1).norm(), c = (v - r2).norm();
  zeta = std::acos((a * a + b * b - c * c) / (2 * a * b)) * 180.0 / M_PI;
  const V axis = (r1 - r2).normalized();
  V p = r3 - r2;
  p -= p.dot(axis) * axis;  // front bond projected
  V q = v - r1;
  q -= q.dot(axis) * axis;  // back bond projected
  const double cosw = p.normalized().dot(q.normalized());
  double w = std::acos(std::clamp(cosw, -1.0, 1.0)) * 180.0 / M_PI;
  // Positive (clockwise seen along r2 -> r1) when (p x q) points along the axis.
  if (p.cross(q).dot(axis) < 0) w = 360.0 - w;
  omega = w;
}

double wrap_diff(double a, double b) {
  double d = std::fmod(a - b, 360.0);
  if (d > 180) d -= 360;
  if (d < -180) d += 360;
  return d;
}

}  // namespace

// Hand-made configurations, one per quadrant of omega. r3 = (1,0,0), r2 = origin, r1 = (0,0,1):
// the central bond points along +z. Looking along r2 -> r1, rotating the front bond (+x) clockwise
// by 90 degrees (IUPAC positive) brings it to +y (x right, z into the page puts y down), so a bone
// along +y has omega = 90, along -x 180, along -y 270, along +x (cis, eclipsed) 0.
TEST(VectorTorsion, QuadrantsFollowIupac) {
  const V r3(1, 0, 0), r2(0, 0, 0), r1(0, 0, 1);
  struct Case {
    V bone;
    double zeta, omega;
  };
  const double s = std::sqrt(0.5);
  const std::vector<Case> cases = {
      {V(1, 0, 0), 90, 0},       {V(s, s, 0), 90, 45},        {V(0, 1, 0), 90, 90},   {V(-s, s, 0), 90, 135},
      {V(-1, 0, 0), 90, 180},    {V(-s, -s, 0), 90, 225},     {V(0, -1, 0), 90, 270}, {V(s, -s, 0), 90, 315},
      {V(0, 1, 1), 135, 90},     {V(0, -1, -1), 45, 270},     {V(-1, 0, 1), 135, 180},
  };
  for (const auto& c : cases) {
    double z = 0, w = 0, zc = 0, wc = 0;
    vector_torsion_deg<double>(r3, r2, r1, V(r1 + 2.5 * c.bone), z, w);
    vector_torsion_checked(r3, r2, r1, V(r1 + 2.5 * c.bone), zc, wc);
    EXPECT_NEAR(z, c.zeta, 1e-12) << c.bone.transpose();
    EXPECT_NEAR(w, c.omega, 1e-12) << c.bone.transpose();
    EXPECT_NEAR(zc, c.zeta, 1e-12);
    EXPECT_NEAR(wc, c.omega, 1e-12);
    EXPECT_GE(w, 0.0);
    EXPECT_LT(w, 360.0);
  }
  // Straight chain: zeta = 180 (omega undefined -> NaN in the checked version).
  double z = 0, w = 0;
  vector_torsion_checked(r3, r2, r1, V(0, 0, 3), z, w);
  EXPECT_NEAR(z, 180.0, 1e-12);
  EXPECT_TRUE(std::isnan(w));
}

TEST(VectorTorsion, MirrorImageGivesThreeSixtyMinusOmega) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 200; ++k) {
    const V r3(u(rng), u(rng), u(rng)), r2(u(rng), u(rng), u(rng)), r1(u(rng), u(rng), u(rng)), v(u(rng), u(rng), u(rng));
    const auto m = [](const V& x) { return V(-x.x(), x.y(), x.z()); };
    double z1, w1, z2, w2;
    vector_torsion_checked(r3, r2, r1, v, z1, w1);
    vector_torsion_checked(m(r3), m(r2), m(r1), m(v), z2, w2);
    EXPECT_NEAR(z1, z2, 1e-9);
    EXPECT_NEAR(wrap_diff(w2, 360.0 - w1), 0.0, 1e-9);
  }
}

TEST(VectorTorsion, AgreesWithIndependentComputation) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  int compared = 0;
  for (int k = 0; k < 2000; ++k) {
    const V r3(u(rng), u(rng), u(rng)), r2(u(rng), u(rng), u(rng)), r1(u(rng), u(rng), u(rng)), v(u(rng), u(rng), u(rng));
    double z, w, zr, wr;
    vector_torsion_checked(r3, r2, r1, v, z, w);
    reference_angles(r3, r2, r1, v, zr, wr);
    if (zr < 1 || zr > 179) continue;  // the acos reference is poor there
    EXPECT_NEAR(z, zr, 1e-7);
    EXPECT_NEAR(wrap_diff(w, wr), 0.0, 1e-6);
    ++compared;
  }
  EXPECT_GT(compared, 1800);
}

TEST(VectorTorsion, PlaceIsTheExactInverse) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 1000; ++k) {
    const V r3(u(rng), u(rng), u(rng)), r2(u(rng), u(rng), u(rng)), r1(u(rng), u(rng), u(rng)), v(u(rng), u(rng), u(rng));
    double z, w;
    vector_torsion_checked(r3, r2, r1, v, z, w);
    const V back = place_from_vector_torsion(r3, r2, r1, z, w, (v - r1).norm());
    EXPECT_LT((back - v).norm(), 1e-12 * 10) << k;
  }
  // The other direction: angles -> position -> angles.
  const V r3(1, 2, 0), r2(0, 0.5, 0.2), r1(0.3, -1, 1);
  for (double z = 5; z < 180; z += 17)
    for (double w = 0; w < 360; w += 23) {
      const V p = place_from_vector_torsion(r3, r2, r1, z, w, 0.7);
      double z2, w2;
      vector_torsion_checked(r3, r2, r1, p, z2, w2);
      EXPECT_NEAR(z2, z, 1e-10);
      EXPECT_NEAR(wrap_diff(w2, w), 0.0, 1e-10);
      EXPECT_NEAR((p - r1).norm(), 0.7, 1e-14);
    }
}

TEST(VectorTorsion, DegenerateCasesGiveNaNNotACrash) {
  const V r3(0, 0, 0), r2(0, 0, 1), r1(0, 0, 2);  // collinear references
  double z, w;
  vector_torsion_checked(r3, r2, r1, V(1, 0, 2), z, w);
  EXPECT_NEAR(z, 90.0, 1e-12);
  EXPECT_TRUE(std::isnan(w));
  vector_torsion_checked(V(1, 0, 0), r2, r1, r1, z, w);  // zero bone
  EXPECT_TRUE(std::isnan(z));
  EXPECT_TRUE(std::isnan(w));
  vector_torsion_checked(V(1, 0, 0), r1, r1, V(1, 1, 1), z, w);  // r2 == r1
  EXPECT_TRUE(std::isnan(z));
  EXPECT_TRUE(std::isnan(w));
  // Nearly collinear (1e-12 rad): NaN too, never inf.
  vector_torsion_checked(V(1e-12, 0, 0), r2, r1, V(1, 0, 2), z, w);
  EXPECT_TRUE(std::isnan(w));
  EXPECT_FALSE(std::isinf(z));
  // Inverse: collinear references give NaN except on the poles.
  EXPECT_TRUE(place_from_vector_torsion(r3, r2, r1, 90, 10, 1).hasNaN());
  EXPECT_LT((place_from_vector_torsion(r3, r2, r1, 180, std::nan(""), 1) - V(0, 0, 3)).norm(), 1e-15);
  EXPECT_TRUE(place_from_vector_torsion(r3, r1, r1, 90, 10, 1).hasNaN());
}

// Real data: every frame of 02_01, every buildable joint converted to angles and rebuilt from the
// root outward with its bone length and the rebuilt reference positions, gives the same positions.
TEST(VectorTorsion, RoundTripOnCmuMotion) {
  const auto path = shared("data/cmu-mb/02_01.bvh");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data not found: " << path;
  const MotionFile m = read_bvh(path);
  const Skeleton& sk = m.skeleton;
  const auto refs = reference_joints(sk);
  const int n = sk.joint_count();
  const auto zero = zero_length_joints(sk);
  std::vector<int> ref_of(n, -1);
  for (size_t k = 0; k < refs.size(); ++k) ref_of[refs[k].joint] = static_cast<int>(k);
  const double height = sk.rest_height();
  const std::vector<V> x = world_positions(sk, m.motion);
  std::vector<double> zeta(refs.size()), omega(refs.size());
  std::vector<V> rebuilt(n);
  double worst = 0;
  int built = 0;
  for (int f = 0; f < m.motion.frame_count; ++f) {
    const V* xf = x.data() + static_cast<size_t>(f) * n;
    // The exact inverse of the checked forward map (frame_angles would also apply the undefined-torsion
    // rule of kUndefinedFrameDeg, which a round trip of the maths does not need).
    for (std::size_t k = 0; k < refs.size(); ++k)
      vector_torsion_checked(xf[refs[k].refs[2]], xf[refs[k].refs[1]], xf[refs[k].refs[0]], xf[refs[k].joint], zeta[k], omega[k]);
    for (int j = 0; j < n; ++j) {
      const int k = ref_of[j];
      if (k >= 0 && refs[k].buildable) {
        const auto& r = refs[k].refs;
        const double length = (xf[j] - xf[r[0]]).norm();
        rebuilt[j] = place_from_vector_torsion(rebuilt[r[2]], rebuilt[r[1]], rebuilt[r[0]], zeta[k], omega[k], length);
        ++built;
      } else if (zero[j]) {
        rebuilt[j] = rebuilt[sk.parent(j)];  // shares its parent's position
      } else {
        rebuilt[j] = xf[j];  // the root and the verify-only joints seed the build
      }
    }
    for (int j = 0; j < n; ++j) {
      const double d = (rebuilt[j] - xf[j]).norm();
      ASSERT_TRUE(std::isfinite(d)) << "frame " << f << " joint " << sk.joint(j).name;
      worst = std::max(worst, d);
    }
  }
  EXPECT_EQ(built, 14 * m.motion.frame_count);  // 12 paper joints + 2 index fingers
  EXPECT_LT(worst, 1e-9 * height);
  // motion_angles gives the same as frame_angles; the angles are finite except where the T-pose
  // (frame 0) puts a bone exactly on its axis (arms straight: ForeArm, Hand, Index1 have zeta 180).
  const MotionAngles a = motion_angles(sk, m.motion, refs, {}, 2);
  ASSERT_EQ(a.frames, m.motion.frame_count);
  frame_angles(refs, x.data() + static_cast<size_t>(100) * n, zeta.data(), omega.data());
  for (size_t k = 0; k < refs.size(); ++k) {
    EXPECT_EQ(a.zeta(100, static_cast<int>(k)), zeta[k]);
    EXPECT_EQ(a.omega(100, static_cast<int>(k)), omega[k]);
  }
  int nan_t_pose = 0;
  for (int f = 0; f < a.frames; ++f)
    for (size_t k = 0; k < refs.size(); ++k) {
      ASSERT_TRUE(std::isfinite(a.zeta(f, static_cast<int>(k))));
      const double w = a.omega(f, static_cast<int>(k));
      if (f == 0 && std::isnan(w)) {
        ++nan_t_pose;
        // On its axis, or a frame within kUndefinedFrameDeg of collinear (a straight T-pose arm).
        const auto& r = refs[k].refs;
        const V* x0 = x.data();
        EXPECT_TRUE(std::abs(a.zeta(f, static_cast<int>(k)) - 180.0) < 1e-6 ||
                    frame_angle_deg(x0[r[2]], x0[r[1]], x0[r[0]]) < kUndefinedFrameDeg)
            << sk.joint(refs[k].joint).name;
        continue;
      }
      ASSERT_TRUE(std::isfinite(w)) << f << " " << sk.joint(refs[k].joint).name;
      ASSERT_GE(w, 0.0);
      ASSERT_LT(w, 360.0);
    }
  EXPECT_GT(nan_t_pose, 0);
}

// Left and right twins come out roughly mirrored (omega_right ~ 360 - omega_left) on real walking.
TEST(VectorTorsion, LeftRightTwinsRoughlyMirrored) {
  const auto path = shared("data/cmu-mb/02_01.bvh");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data not found: " << path;
  const MotionFile m = read_bvh(path);
  const HumanoidMapping map = map_humanoid(m.skeleton);
  const auto refs = canonical_reference_joints(m.skeleton, map, ReferenceTable::paper);
  const MotionAngles a = motion_angles(m.skeleton, m.motion, refs, {1, -1, 1});  // skip the T-pose frame 0
  auto index = [&](const std::string& c) {
    for (size_t k = 0; k < refs.size(); ++k)
      if (map.canonical_of_joint[refs[k].joint] == c) return static_cast<int>(k);
    return -1;
  };
  for (const char* twin : {"Arm", "ForeArm", "Hand", "Foot", "ToeBase"}) {
    const int l = index(std::string("Left") + twin), r = index(std::string("Right") + twin);
    ASSERT_GE(l, 0);
    ASSERT_GE(r, 0);
    // Circular mean of omega_left + omega_right (should be near 0 mod 360), and of the raw left omega.
    double cs = 0, sn = 0, cl = 0, sl = 0;
    for (int f = 0; f < a.frames; ++f) {
      const double s = (a.omega(f, l) + a.omega(f, r)) * M_PI / 180.0;
      cs += std::cos(s);
      sn += std::sin(s);
      cl += std::cos(a.omega(f, l) * M_PI / 180.0);
      sl += std::sin(a.omega(f, l) * M_PI / 180.0);
    }
    const double mean_sum = std::atan2(sn, cs) * 180.0 / M_PI;
    EXPECT_LT(std::abs(mean_sum), 30.0) << twin;
    // Not trivially so where omega is far from 0 / 180 (measured: Arm 106, Hand 260, Foot 82;
    // ForeArm 5 and ToeBase 170 sit near the mirror-symmetric values, so they prove little).
    const double mean_left = std::atan2(sl, cl) * 180.0 / M_PI;
    if (std::string(twin) == "Arm" || std::string(twin) == "Hand" || std::string(twin) == "Foot") {
      EXPECT_GT(std::abs(wrap_diff(mean_left, 0)), 60.0) << twin;
      EXPECT_GT(std::abs(wrap_diff(mean_left, 180)), 60.0) << twin;
    }
  }
}

// The same trial read from the ASF/AMC and from the MotionBuilder BVH: the canonical tables give the
// same angles for the joints whose positions agree (legs, Spine, Spine1: DOMAIN.md section 7);
// the arms, neck and head differ because the BVH drops the ASF's thorax bone (measured: LeftArm's
// zeta by up to 26 degrees), which is what a model learned on one applied to the other would see.
TEST(VectorTorsion, AsfAndMotionBuilderAgreeWhereTheirPositionsDo) {
  const auto asf = shared("data/cmu-asfamc/02.asf"), amc = shared("data/cmu-asfamc/02_01.amc"),
             bvh = shared("data/cmu-mb/02_01.bvh");
  if (!std::filesystem::exists(asf) || !std::filesystem::exists(bvh)) GTEST_SKIP() << "shared data not found";
  MotionFile a;
  try {
    a = read_asf_amc(asf, amc);
  } catch (const std::exception& e) {
    GTEST_SKIP() << "ASF/AMC reader not available: " << e.what();
  }
  const MotionFile b = read_bvh(bvh);
  const HumanoidMapping ma = map_humanoid(a.skeleton), mb = map_humanoid(b.skeleton);
  ASSERT_EQ(ma.profile, "cmu-asf");
  ASSERT_EQ(mb.profile, "cmu-mb");
  const auto ra = canonical_reference_joints(a.skeleton, ma, ReferenceTable::paper), rb = canonical_reference_joints(b.skeleton, mb, ReferenceTable::paper);
  ASSERT_EQ(ra.size(), 18u);
  ASSERT_EQ(rb.size(), 18u);
  const int frames = std::min(a.motion.frame_count, b.motion.frame_count - 1);
  const MotionAngles xa = motion_angles(a.skeleton, a.motion, ra, {0, frames, 1});
  const MotionAngles xb = motion_angles(b.skeleton, b.motion, rb, {1, frames + 1, 1});  // AMC frame k = BVH k+1
  double worst_same = 0, worst_arm = 0;
  for (size_t k = 0; k < 18; ++k) {
    const std::string& c = paper_joint_order()[k];
    ASSERT_EQ(ma.canonical_of_joint[ra[k].joint], c);
    const bool same = c.find("Leg") != std::string::npos || c.find("Foot") != std::string::npos ||
                      c.find("Toe") != std::string::npos || c == "Spine" || c == "Spine1";
    for (int f = 0; f < frames; ++f) {
      const double dz = std::abs(xa.zeta(f, static_cast<int>(k)) - xb.zeta(f, static_cast<int>(k)));
      const double dw = std::abs(wrap_diff(xa.omega(f, static_cast<int>(k)), xb.omega(f, static_cast<int>(k))));
      if (same) worst_same = std::max({worst_same, dz, dw});
      if (c == "LeftArm") worst_arm = std::max(worst_arm, dz);
    }
  }
  EXPECT_LT(worst_same, 0.01);  // measured 2.2e-3 degrees
  EXPECT_GT(worst_arm, 5.0);    // measured 25.7 degrees
}
