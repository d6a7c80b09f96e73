// Rotations: the six intrinsic Euler orders against hand-written matrices, extraction, quaternions,
// gimbal lock and the choice of the equivalent triple nearest the previous frame.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "vtmotion/rotation.hpp"

namespace vtmotion {
namespace {

constexpr double kPi = 3.14159265358979323846;
const EulerOrder kOrders[6] = {EulerOrder::XYZ, EulerOrder::XZY, EulerOrder::YXZ,
                               EulerOrder::YZX, EulerOrder::ZXY, EulerOrder::ZYX};

// Elementary rotations written out by hand (column vectors, right-handed), angle in degrees.
Eigen::Matrix3d Rx(double deg) {
  const double c = std::cos(deg * kPi / 180), s = std::sin(deg * kPi / 180);
  Eigen::Matrix3d m;
  m << 1, 0, 0,
       0, c, -s,
       0, s, c;
  return m;
}
Eigen::Matrix3d Ry(double deg) {
  const double c = std::cos(deg * kPi / 180), s = std::sin(deg * kPi / 180);
  Eigen::Matrix3d m;
  m << c, 0, s,
       0, 1, 0,
       -s, 0, c;
  return m;
}
Eigen::Matrix3d Rz(double deg) {
  const double c = std::cos(deg * kPi / 180), s = std::sin(deg * kPi / 180);
  Eigen::Matrix3d m;
  m << c, -s, 0,
       s, c, 0,
       0, 0, 1;
  return m;
}
Eigen::Matrix3d R(char axis, double deg) { return axis == 'X' ? Rx(deg) : axis == 'Y' ? Ry(deg) : Rz(deg); }

// The product in the listed order, e.g. "ZXY" with angles (z, x, y) -> Rz(z) * Rx(x) * Ry(y).
Eigen::Matrix3d by_hand(const char* order, const Eigen::Vector3d& a) {
  return R(order[0], a[0]) * R(order[1], a[1]) * R(order[2], a[2]);
}

double max_abs_diff(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) { return (a - b).cwiseAbs().maxCoeff(); }

TEST(Rotation, HandMatricesAt90Degrees) {
  // The hand-written elementary matrices themselves, at 90 degrees, as integers.
  Eigen::Matrix3d x90, y90, z90;
  x90 << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  y90 << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  z90 << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_LT(max_abs_diff(Rx(90), x90), 1e-15);
  EXPECT_LT(max_abs_diff(Ry(90), y90), 1e-15);
  EXPECT_LT(max_abs_diff(Rz(90), z90), 1e-15);
  // Right-handed: Rz(90) takes X to Y, Rx(90) takes Y to Z, Ry(90) takes Z to X.
  EXPECT_LT((Rz(90) * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((Rx(90) * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_LT((Ry(90) * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  for (int a = 0; a < 3; ++a) {
    EXPECT_LT(max_abs_diff(axis_rotation(a, kPi / 2), a == 0 ? x90 : a == 1 ? y90 : z90), 1e-15) << a;
  }
}

TEST(Rotation, SixOrdersFullyHandComputedAt90) {
  // Every product of two quarter turns, multiplied out on paper (first angle 90, second 90, third 0):
  // e.g. ZXY: Rz(90) * Rx(90) = [0 -1 0; 1 0 0; 0 0 1] * [1 0 0; 0 0 -1; 0 1 0] = [0 0 1; 1 0 0; 0 1 0].
  struct Case {
    EulerOrder order;
    double m[9];
  };
  const Case cases[] = {
      {EulerOrder::XYZ, {0, 0, 1, 1, 0, 0, 0, 1, 0}},    // Rx90 * Ry90
      {EulerOrder::XZY, {0, -1, 0, 0, 0, -1, 1, 0, 0}},  // Rx90 * Rz90
      {EulerOrder::YXZ, {0, 1, 0, 0, 0, -1, -1, 0, 0}},  // Ry90 * Rx90
      {EulerOrder::YZX, {0, 0, 1, 1, 0, 0, 0, 1, 0}},    // Ry90 * Rz90
      {EulerOrder::ZXY, {0, 0, 1, 1, 0, 0, 0, 1, 0}},    // Rz90 * Rx90
      {EulerOrder::ZYX, {0, -1, 0, 0, 0, 1, -1, 0, 0}},  // Rz90 * Ry90
  };
  for (const auto& c : cases) {
    Eigen::Matrix3d expected;
    expected << c.m[0], c.m[1], c.m[2], c.m[3], c.m[4], c.m[5], c.m[6], c.m[7], c.m[8];
    const Eigen::Matrix3d got = euler_to_matrix<double>(c.order, Eigen::Vector3d(90, 90, 0));
    EXPECT_LT(max_abs_diff(got, expected), 1e-15) << to_string(c.order) << "\n" << got;
    EXPECT_LT(max_abs_diff(by_hand(to_string(c.order).data(), {90, 90, 0}), expected), 1e-15) << to_string(c.order);
  }
  // Third angle too: ZXY (90, 90, 90) = [0 0 1; 1 0 0; 0 1 0] * Ry90 = [-1 0 0; 0 0 1; 0 1 0].
  Eigen::Matrix3d zxy;
  zxy << -1, 0, 0, 0, 0, 1, 0, 1, 0;
  EXPECT_LT(max_abs_diff(euler_to_matrix<double>(EulerOrder::ZXY, Eigen::Vector3d(90, 90, 90)), zxy), 1e-15);
  // XYZ (90, 0, -90) = Rx90 * Rz(-90) = [1 0 0; 0 0 -1; 0 1 0] * [0 1 0; -1 0 0; 0 0 1] = [0 1 0; 0 0 -1; -1 0 0].
  Eigen::Matrix3d xyz;
  xyz << 0, 1, 0, 0, 0, -1, -1, 0, 0;
  EXPECT_LT(max_abs_diff(euler_to_matrix<double>(EulerOrder::XYZ, Eigen::Vector3d(90, 0, -90)), xyz), 1e-15);
}

TEST(Rotation, SixOrdersAgainstHandProducts) {
  // Distinct angles per axis so a swapped axis or sign shows.
  const Eigen::Vector3d per_axis(30, -45, 60);  // about X, Y, Z
  for (EulerOrder o : kOrders) {
    const auto name = to_string(o);
    Eigen::Vector3d a;
    for (int k = 0; k < 3; ++k) a[k] = per_axis[name[k] - 'X'];
    const Eigen::Matrix3d expected = by_hand(name.data(), a);
    EXPECT_LT(max_abs_diff(euler_to_matrix<double>(o, a), expected), 1e-15) << name;
    // The order names the product: the matrices of different orders differ.
    for (EulerOrder other : kOrders) {
      if (other == o) continue;
      const auto on = to_string(other);
      Eigen::Vector3d b;
      for (int k = 0; k < 3; ++k) b[k] = per_axis[on[k] - 'X'];
      EXPECT_GT(max_abs_diff(euler_to_matrix<double>(other, b), expected), 0.05) << name << " vs " << on;
    }
  }
}

TEST(Rotation, OrderNamesAndAxes) {
  for (EulerOrder o : kOrders) {
    const auto name = to_string(o);
    const auto ax = axes_of(o);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(ax[k], name[k] - 'X');
    EXPECT_EQ(parse_euler_order(name), o);
    std::string lower(name);
    for (char& c : lower) c = static_cast<char>(c - 'X' + 'x');
    EXPECT_EQ(parse_euler_order(lower), o);
    EXPECT_EQ(euler_order_from_axes(ax[0], ax[1], ax[2]), o);
  }
  EXPECT_FALSE(parse_euler_order("XXY"));
  EXPECT_FALSE(parse_euler_order("XY"));
  EXPECT_FALSE(parse_euler_order("XYW"));
  EXPECT_FALSE(parse_euler_order("XYZZ"));
}

TEST(Rotation, MatrixToEulerRoundTripRandom) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> outer(-179.9, 179.9), middle(-89.5, 89.5);
  for (EulerOrder o : kOrders) {
    for (int n = 0; n < 2000; ++n) {
      const Eigen::Vector3d a(outer(rng), middle(rng), outer(rng));
      const Eigen::Matrix3d m = euler_to_matrix<double>(o, a);
      const Eigen::Vector3d back = matrix_to_euler(o, m);
      ASSERT_LT((back - a).cwiseAbs().maxCoeff(), 1e-9) << to_string(o) << " " << a.transpose() << " -> " << back.transpose();
      // With a nearby previous triple: still the same triple.
      const Eigen::Vector3d prev = a + Eigen::Vector3d(3, -2, 4);
      const Eigen::Vector3d near = matrix_to_euler(o, m, prev);
      ASSERT_LT((near - a).cwiseAbs().maxCoeff(), 1e-9) << to_string(o) << " " << a.transpose();
      // Previous shifted by whole turns: the answer follows the shift.
      const Eigen::Vector3d turns(360, -720, 360);
      const Eigen::Vector3d shifted = matrix_to_euler(o, m, Eigen::Vector3d(prev + turns));
      ASSERT_LT((shifted - (a + turns)).cwiseAbs().maxCoeff(), 1e-9) << to_string(o) << " " << a.transpose();
    }
  }
}

TEST(Rotation, MatrixToEulerNearLockReproducesMatrix) {
  // Middle angle within 1e-6 degrees of the lock: the triple may move, the matrix must not.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> outer(-179, 179), tiny(-1e-6, 1e-6);
  for (EulerOrder o : kOrders) {
    for (int n = 0; n < 500; ++n) {
      const double sign = n % 2 ? 1.0 : -1.0;
      const Eigen::Vector3d a(outer(rng), sign * 90 + tiny(rng), outer(rng));
      const Eigen::Matrix3d m = euler_to_matrix<double>(o, a);
      const Eigen::Vector3d back = matrix_to_euler(o, m, a + Eigen::Vector3d(1, 0, -1));
      ASSERT_LT(max_abs_diff(euler_to_matrix<double>(o, back), m), 1e-12)
          << to_string(o) << " " << a.transpose() << " -> " << back.transpose();
    }
  }
}

TEST(Rotation, QuaternionConsistency) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> outer(-179.9, 179.9), middle(-89.5, 89.5);
  for (EulerOrder o : kOrders) {
    const auto name = to_string(o);
    for (int n = 0; n < 500; ++n) {
      const Eigen::Vector3d a(outer(rng), middle(rng), outer(rng));
      const Eigen::Quaterniond q = euler_to_quaternion(o, a);
      EXPECT_NEAR(q.norm(), 1.0, 1e-15);
      ASSERT_LT(max_abs_diff(q.toRotationMatrix(), by_hand(name.data(), a)), 1e-14) << name;
      // A vector rotated by the quaternion and by the matrix.
      const Eigen::Vector3d v(0.3, -1.2, 2.5);
      ASSERT_LT((q * v - euler_to_matrix<double>(o, a) * v).norm(), 1e-14);
      ASSERT_LT((quaternion_to_euler(o, q) - a).cwiseAbs().maxCoeff(), 1e-9) << name;
      // -q is the same rotation; a non-unit quaternion is normalised first.
      const Eigen::Quaterniond neg(-q.w(), -q.x(), -q.y(), -q.z());
      ASSERT_LT((quaternion_to_euler(o, neg) - a).cwiseAbs().maxCoeff(), 1e-9) << name;
      const Eigen::Quaterniond scaled(3 * q.w(), 3 * q.x(), 3 * q.y(), 3 * q.z());
      ASSERT_LT((quaternion_to_euler(o, scaled) - a).cwiseAbs().maxCoeff(), 1e-9) << name;
    }
  }
  // A half turn about X in every order that starts with X: (180, 0, 0) or its twin.
  const Eigen::Quaterniond half_x(0, 1, 0, 0);
  const Eigen::Vector3d e = quaternion_to_euler(EulerOrder::XYZ, half_x, Eigen::Vector3d(170, 0, 0));
  EXPECT_NEAR(e[0], 180, 1e-9);
  EXPECT_NEAR(e[1], 0, 1e-9);
  EXPECT_NEAR(e[2], 0, 1e-9);
}

TEST(Rotation, GimbalLockKeepsFirstAngle) {
  for (EulerOrder o : kOrders) {
    const auto name = to_string(o);
    for (double middle : {90.0, -90.0}) {
      for (double first : {-150.0, -20.0, 0.0, 35.0, 170.0}) {
        const Eigen::Vector3d a(first, middle, 40.0);
        const Eigen::Matrix3d m = by_hand(name.data(), a);
        // Previous frame: a different first angle near the lock; the first angle must stay there.
        const Eigen::Vector3d prev(first + 25.0, middle * 0.99, 10.0);
        const Eigen::Vector3d got = matrix_to_euler(o, m, prev);
        EXPECT_DOUBLE_EQ(got[0], prev[0]) << name << " " << a.transpose();
        EXPECT_NEAR(got[1], middle, 1e-6) << name;
        EXPECT_LT(max_abs_diff(euler_to_matrix<double>(o, got), m), 1e-12)
            << name << " " << a.transpose() << " -> " << got.transpose();
        // The third angle is the one that makes up the difference: c' = c -/+ (a' - a), up to 360.
        // (At +90 in an even order, only a + c matters; at -90 only a - c; odd orders swap.)
        EXPECT_LT(std::abs(got[2] - prev[2]), 180.0 + 1e-9) << name;
        // Without a previous frame: the first angle is 0 and the matrix is reproduced.
        const Eigen::Vector3d fresh = matrix_to_euler(o, m);
        EXPECT_NEAR(fresh[0], 0.0, 1e-12) << name;
        EXPECT_LT(max_abs_diff(euler_to_matrix<double>(o, fresh), m), 1e-12) << name;
      }
    }
  }
}

TEST(Rotation, NearestEquivalentHandCases) {
  // The twin (a + 180, 180 - b, c + 180) when it is nearer.
  Eigen::Vector3d r = nearest_equivalent_euler({10, 20, 30}, {185, 165, 215});
  EXPECT_NEAR(r[0], 190, 1e-12);
  EXPECT_NEAR(r[1], 160, 1e-12);
  EXPECT_NEAR(r[2], 210, 1e-12);
  // A 360 shift of one angle.
  r = nearest_equivalent_euler({170, 5, -10}, {-175, 4, -8});
  EXPECT_NEAR(r[0], -190, 1e-12);
  EXPECT_NEAR(r[1], 5, 1e-12);
  EXPECT_NEAR(r[2], -10, 1e-12);
  // Several turns away.
  r = nearest_equivalent_euler({10, 20, 30}, {730, -700, 1070});
  EXPECT_NEAR(r[0], 730, 1e-12);
  EXPECT_NEAR(r[1], -700, 1e-12);
  EXPECT_NEAR(r[2], 1110, 1e-12);
  // Already nearest: unchanged.
  r = nearest_equivalent_euler({10, 20, 30}, {12, 18, 33});
  EXPECT_EQ(r, Eigen::Vector3d(10, 20, 30));
  // Twin and shifts: (-170, 10, 170) has twin (10, 170, 350); near (5, 175, -5) that is (10, 170, -10).
  r = nearest_equivalent_euler({-170, 10, 170}, {5, 175, -5});
  EXPECT_NEAR(r[0], 10, 1e-12);
  EXPECT_NEAR(r[1], 170, 1e-12);
  EXPECT_NEAR(r[2], -10, 1e-12);
  // Every result is the same rotation, in every order.
  for (EulerOrder o : kOrders) {
    const Eigen::Vector3d a(-170, 10, 170);
    const Eigen::Vector3d t = nearest_equivalent_euler(a, {5, 175, -5});
    EXPECT_LT(max_abs_diff(euler_to_matrix<double>(o, t), euler_to_matrix<double>(o, a)), 1e-12) << to_string(o);
  }
}

TEST(Rotation, NearestEquivalentIsNearestOfAllCandidates) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> any(-500, 500);
  for (int n = 0; n < 2000; ++n) {
    const Eigen::Vector3d a(any(rng), any(rng), any(rng)), prev(any(rng), any(rng), any(rng));
    const Eigen::Vector3d got = nearest_equivalent_euler(a, prev);
    double best = 1e300;
    for (int twin = 0; twin < 2; ++twin) {
      const Eigen::Vector3d t = twin ? Eigen::Vector3d(a[0] + 180, 180 - a[1], a[2] + 180) : a;
      for (int i = -4; i <= 4; ++i)
        for (int j = -4; j <= 4; ++j)
          for (int k = -4; k <= 4; ++k)
            best = std::min(best, (t + Eigen::Vector3d(360.0 * i, 360.0 * j, 360.0 * k) - prev).squaredNorm());
    }
    ASSERT_NEAR((got - prev).squaredNorm(), best, 1e-6 * (1 + best)) << a.transpose() << " / " << prev.transpose();
    ASSERT_LT(max_abs_diff(euler_to_matrix<double>(EulerOrder::ZXY, got), euler_to_matrix<double>(EulerOrder::ZXY, a)), 1e-11);
  }
}

// A smooth path R(t) = R0 * rotation(t * axis), t over 0..360 degrees in 1-degree steps; every frame's
// triple from matrix_to_euler(previous) must reproduce the matrix and move by only a few degrees.
double max_step_along(EulerOrder o, const Eigen::Matrix3d& r0, const Eigen::Vector3d& axis, double step_deg,
                      bool use_previous) {
  std::optional<Eigen::Vector3d> prev;
  double worst = 0;
  for (double t = 0; t <= 720 + 1e-9; t += step_deg) {
    const Eigen::Matrix3d m = r0 * Eigen::AngleAxisd(t * kPi / 180, axis.normalized()).toRotationMatrix();
    const Eigen::Vector3d e = matrix_to_euler(o, m, use_previous ? prev : std::nullopt);
    EXPECT_LT(max_abs_diff(euler_to_matrix<double>(o, e), m), 1e-12) << to_string(o) << " t=" << t;
    if (prev) worst = std::max(worst, (e - *prev).cwiseAbs().maxCoeff());
    prev = e;
  }
  return worst;
}

TEST(Rotation, SmoothPathThrough180NeverJumps) {
  for (EulerOrder o : kOrders) {
    const auto ax = axes_of(o);
    // About each listed axis alone (the first axis sweeps a through +/-180; the middle one goes
    // through the lock at 90 and past it via the twin; the last sweeps c through 180).
    for (int k = 0; k < 3; ++k) {
      const double worst = max_step_along(o, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Unit(ax[k]), 1.0, true);
      EXPECT_LT(worst, 1.0 + 1e-6) << to_string(o) << " about axis " << ax[k];
      // Without the previous frame the extraction wraps at 180 (or folds at 90): the test is meaningful.
      EXPECT_GT(max_step_along(o, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Unit(ax[k]), 1.0, false), 170.0);
    }
  }
}

TEST(Rotation, SmoothEulerCurvesAreRecovered) {
  // Matrices of known smooth Euler curves that wrap through 180 in the outer angles and, in the second
  // curve, take the middle angle past 90 (where the principal triple flips to its twin). Tracking the
  // previous frame must give back the curve itself.
  for (EulerOrder o : kOrders) {
    for (int curve = 0; curve < 2; ++curve) {
      std::optional<Eigen::Vector3d> prev;
      double worst_step = 0, worst_error = 0;
      for (double t = 0; t <= 720; t += 0.7) {
        const double rt = t * kPi / 180;
        const Eigen::Vector3d truth = curve == 0 ? Eigen::Vector3d(t, 30 * std::sin(rt), -2 * t + 15)
                                                 : Eigen::Vector3d(0.5 * t - 40, 60 + 45 * std::sin(2 * rt), 170 + t);
        const Eigen::Matrix3d m = by_hand(to_string(o).data(), truth);
        const Eigen::Vector3d e = matrix_to_euler(o, m, prev ? prev : std::optional<Eigen::Vector3d>(truth));
        ASSERT_LT(max_abs_diff(euler_to_matrix<double>(o, e), m), 1e-12) << to_string(o) << " t=" << t;
        worst_error = std::max(worst_error, (e - truth).cwiseAbs().maxCoeff());
        if (prev) worst_step = std::max(worst_step, (e - *prev).cwiseAbs().maxCoeff());
        prev = e;
      }
      EXPECT_LT(worst_error, 1e-6) << to_string(o) << " curve " << curve;
      EXPECT_LT(worst_step, 2.0) << to_string(o) << " curve " << curve;  // the curve moves <= 1.4 per step
    }
  }
}

}  // namespace
}  // namespace vtmotion
