// Tests of the smooth feasibility penalty: the direction frame, the signed distance field on the sphere
// and the Ceres cost functor (gradient checks on real CMU postures).
#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <random>

#include "test_data.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/kinematics.hpp"
#include "vtmotion/learn.hpp"
#include "vtmotion/region_penalty.hpp"
#include "vtmotion/vector_torsion.hpp"

using namespace vtmotion;

namespace {

constexpr double kBin = 2.0;
constexpr int kZetaBins = 90, kOmegaBins = 180;

double angle_between_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

// Cells whose centre lies within radius_deg of the direction (zeta, omega): a spherical cap made of cells.
std::vector<std::uint8_t> cap_mask(double zeta_deg, double omega_deg, double radius_deg) {
  const Eigen::Vector3d c = direction_from_vector_torsion(zeta_deg, omega_deg);
  std::vector<std::uint8_t> m(kZetaBins * kOmegaBins, 0);
  for (int z = 0; z < kZetaBins; ++z)
    for (int w = 0; w < kOmegaBins; ++w)
      m[z * kOmegaBins + w] =
          angle_between_deg(direction_from_vector_torsion((z + 0.5) * kBin, (w + 0.5) * kBin), c) <= radius_deg;
  return m;
}

// Two separate caps and a band, a region with concave corners, a hole and pieces at both poles' rows.
std::vector<std::uint8_t> irregular_mask() {
  auto m = cap_mask(100, 60, 30);
  const auto m2 = cap_mask(150, 250, 20);
  for (size_t i = 0; i < m.size(); ++i) m[i] = m[i] | m2[i];
  for (int w = 20; w < 70; ++w) m[0 * kOmegaBins + w] = 1;          // part of the row at zeta = 0
  for (int w = 100; w < 180; ++w) m[89 * kOmegaBins + w] = 1;       // part of the row at zeta = 180
  for (int z = 40; z < 46; ++z)
    for (int w = 25; w < 35; ++w) m[z * kOmegaBins + w] = 0;        // a hole
  return m;
}

Eigen::Vector3d random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Eigen::Vector3d d(g(rng), g(rng), g(rng));
  return d.normalized();
}

template <int N>
using JetN = ceres::Jet<double, N>;

// Value and Jet gradient of the field at u.
std::pair<double, Eigen::Vector3d> field_with_gradient(const RegionDistanceField& f, const Eigen::Vector3d& u) {
  Eigen::Matrix<JetN<3>, 3, 1> uj;
  for (int k = 0; k < 3; ++k) uj[k] = JetN<3>(u[k], k);
  const JetN<3> r = f.signed_distance_deg(uj);
  return {r.a, r.v};
}

}  // namespace

TEST(RegionPenaltyFrame, DirectionRoundTripAndPoles) {
  for (double zeta : {0.0, 0.5, 30.0, 90.0, 179.5, 180.0})
    for (double omega : {0.0, 45.0, 135.0, 225.0, 315.0, 359.0}) {
      const Eigen::Vector3d u = direction_from_vector_torsion(zeta, omega);
      EXPECT_NEAR(u.norm(), 1.0, 1e-15);
      double z2, w2;
      vector_torsion_from_direction(u, z2, w2);
      EXPECT_NEAR(z2, zeta, 1e-12);
      if (zeta > 0.0 && zeta < 180.0) {
        EXPECT_NEAR(w2, omega, 1e-9);
      }
    }
  // zeta = 180 is the straight chain: the bone along the polar axis e_z (continuing r2 -> r1).
  EXPECT_NEAR((direction_from_vector_torsion(180, 0) - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((direction_from_vector_torsion(0, 77) - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-15);
  double z, w;
  vector_torsion_from_direction(Eigen::Vector3d(0, 0, 2), z, w);
  EXPECT_EQ(z, 180.0);
  EXPECT_EQ(w, 0.0);
}

TEST(RegionPenaltyFrame, AgreesWithVectorTorsionAngles) {
  // The frame's spherical coordinates are exactly (zeta, omega) of vector_torsion_deg, in every quadrant.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coord(-1.0, 1.0);
  int checked = 0;
  for (int k = 0; k < 2000; ++k) {
    Eigen::Vector3d x3(coord(rng), coord(rng), coord(rng)), x2(coord(rng), coord(rng), coord(rng)),
        x1(coord(rng), coord(rng), coord(rng)), xv(coord(rng), coord(rng), coord(rng));
    double zeta, omega;
    vector_torsion_deg(x3, x2, x1, xv, zeta, omega);
    Eigen::Vector3d u;
    double sine;
    ASSERT_TRUE(bone_direction_in_reference_frame(x3, x2, x1, xv, u, sine));
    EXPECT_NEAR(u.norm(), (xv - x1).norm(), 1e-12);
    const double expected_sine = (x2 - x3).cross(x1 - x2).norm() / ((x2 - x3).norm() * (x1 - x2).norm());
    EXPECT_NEAR(sine, expected_sine, 1e-12);
    if (sine < 1e-3 || zeta < 0.1 || zeta > 179.9) continue;  // omega ill-conditioned there
    double z2, w2;
    vector_torsion_from_direction(u, z2, w2);
    EXPECT_NEAR(z2, zeta, 1e-9);
    const double dw = std::remainder(w2 - omega, 360.0);
    EXPECT_NEAR(dw, 0.0, 1e-7) << omega;
    ++checked;
  }
  EXPECT_GT(checked, 1900);
  // Hand-made: r3 = (1,0,0), r2 = 0, r1 = (0,0,1); v at (0, 1, 1) is omega = 90 in the IUPAC sense?
  // n1 = b1 x b2 = (-1,0,0) x (0,0,1) = (0,1,0); n2 = b2 x b3 = (0,0,1) x (0,1,0) = (-1,0,0);
  // b1 . n2 = 1 > 0 and n1 . n2 = 0, so omega = 90; the frame gives u = (0, 1, 0): zeta 90, omega 90.
  Eigen::Vector3d u;
  double sine;
  ASSERT_TRUE(bone_direction_in_reference_frame<double>({1, 0, 0}, {0, 0, 0}, {0, 0, 1}, {0, 1, 1}, u, sine));
  EXPECT_NEAR((u - Eigen::Vector3d(0, 1, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(sine, 1.0, 1e-15);
  // Degenerate: collinear references and a zero bone.
  EXPECT_FALSE(bone_direction_in_reference_frame<double>({0, 0, -1}, {0, 0, 0}, {0, 0, 1}, {0, 1, 1}, u, sine));
  EXPECT_FALSE(bone_direction_in_reference_frame<double>({1, 0, 0}, {0, 0, 0}, {0, 0, 1}, {0, 0, 1}, u, sine));
}

TEST(RegionDistanceField, RejectsBadMasks) {
  EXPECT_THROW(RegionDistanceField(std::vector<std::uint8_t>(10, 1), kZetaBins, kOmegaBins, kBin), Error);
  EXPECT_THROW(RegionDistanceField(std::vector<std::uint8_t>(kZetaBins * kOmegaBins, 0), kZetaBins, kOmegaBins, kBin),
               Error);
  EXPECT_THROW(RegionDistanceField(std::vector<std::uint8_t>(80 * 180, 1), 80, 180, kBin), Error);
  RegionDistanceFieldOptions o;
  o.face_resolution = 2;
  EXPECT_THROW(RegionDistanceField(cap_mask(90, 90, 30), kZetaBins, kOmegaBins, kBin, o), Error);
  // A full region: constant field, penalty 0 everywhere.
  const RegionDistanceField full(std::vector<std::uint8_t>(kZetaBins * kOmegaBins, 1), kZetaBins, kOmegaBins, kBin);
  EXPECT_NEAR(full.signed_distance_deg(Eigen::Vector3d(0.3, -0.2, 0.9)), -180.0, 1e-12);
}

TEST(RegionDistanceField, CapDistanceIsTheAngleToTheCap) {
  // A cap of radius 40 deg made of 2-deg cells: the border is within about a cell of the circle, so
  // the signed distance is angle(u, centre) - 40 to within ~1.5 deg, and to the brute-force distance
  // to the border samples much closer.
  const RegionDistanceField f(cap_mask(120, 200, 40), kZetaBins, kOmegaBins, kBin);
  const Eigen::Vector3d c = direction_from_vector_torsion(120, 200);
  std::mt19937_64 rng(1);
  double max_vs_cap = 0, max_vs_reference = 0;
  for (int k = 0; k < 400; ++k) {
    const Eigen::Vector3d u = random_direction(rng);
    const double d = f.signed_distance_deg(u);
    const double ref = f.reference_signed_distance_deg(u);
    const double cap = angle_between_deg(u, c) - 40.0;
    if (cap > 135.0) continue;  // near the antipode the distance is a kink (every border point equally far)
    max_vs_cap = std::max(max_vs_cap, std::abs(d - cap));
    max_vs_reference = std::max(max_vs_reference, std::abs(d - ref));
  }
  EXPECT_LT(max_vs_cap, 1.6);
  EXPECT_LT(max_vs_reference, 0.5);
  // The centre is the field's peak (a cone point), which the B-spline rounds off by about a texel.
  EXPECT_LT(f.signed_distance_deg(c), -37.5);
  EXPECT_NEAR(f.signed_distance_deg(c), -40.0, 2.5);
}

TEST(RegionDistanceField, SignAgreesWithTheMaskAndReference) {
  const RegionDistanceField f(irregular_mask(), kZetaBins, kOmegaBins, kBin);
  std::mt19937_64 rng(2);
  int disagreements = 0, far_from_border = 0;
  double max_err = 0, sum_err = 0;
  const int n = 3000;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d u = random_direction(rng);
    const double d = f.signed_distance_deg(u);
    const double ref = f.reference_signed_distance_deg(u);
    max_err = std::max(max_err, std::abs(d - ref));
    sum_err += std::abs(d - ref);
    if (std::abs(d) < 0.5) continue;  // within interpolation tolerance of the border
    ++far_from_border;
    if ((d < 0) != f.mask_contains(u)) ++disagreements;
  }
  EXPECT_EQ(disagreements, 0);
  EXPECT_GT(far_from_border, n * 9 / 10);
  EXPECT_LT(max_err, 0.6);
  EXPECT_LT(sum_err / n, 0.1);
}

TEST(RegionDistanceField, FiniteAndSmoothAtThePoles) {
  // The border crosses both pole rows (irregular_mask), so the poles are near the border.
  const RegionDistanceField f(irregular_mask(), kZetaBins, kOmegaBins, kBin);
  for (double z : {0.0, 180.0}) {
    const Eigen::Vector3d pole = direction_from_vector_torsion(z, 0);
    const auto [v, g] = field_with_gradient(f, pole);
    ASSERT_TRUE(std::isfinite(v));
    ASSERT_TRUE(g.allFinite());
    EXPECT_NEAR(v, f.reference_signed_distance_deg(pole), 0.75);  // a border corner sits on each pole
    // Gradient equals central differences, and the field is continuous around the pole in every azimuth.
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[k] = h;
      const double fd = (f.signed_distance_deg(Eigen::Vector3d(pole + e)) - f.signed_distance_deg(Eigen::Vector3d(pole - e))) / (2 * h);
      EXPECT_NEAR(g[k], fd, 1e-4 * std::max(1.0, std::abs(fd)));
    }
    for (double w = 0; w < 360; w += 15) {
      const double near = f.signed_distance_deg(direction_from_vector_torsion(z == 0 ? 0.01 : 179.99, w));
      EXPECT_NEAR(near, v, 0.02);
    }
  }
}

TEST(RegionDistanceField, JetGradientMatchesCentralDifferences) {
  const RegionDistanceField f(irregular_mask(), kZetaBins, kOmegaBins, kBin);
  std::mt19937_64 rng(3);
  const double h = 1e-6;
  for (int k = 0; k < 300; ++k) {
    Eigen::Vector3d u = random_direction(rng);
    if (k < 40) {  // also directions on cube edges and corners, where the face blend is active
      u = Eigen::Vector3d(1.0, k % 2 ? 1.0 : -1.0, (k % 4) < 2 ? 1.0 : 0.97 + 0.001 * k).normalized();
      if (k >= 20) u = Eigen::Vector3d(-1.0, 1.0 + 0.002 * k, -0.3).normalized();
    }
    const auto [v, g] = field_with_gradient(f, u);
    ASSERT_TRUE(std::isfinite(v));
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[a] = h;
      const double fd = (f.signed_distance_deg(Eigen::Vector3d(u + e)) - f.signed_distance_deg(Eigen::Vector3d(u - e))) / (2 * h);
      EXPECT_NEAR(g[a], fd, 2e-4 * std::max(1.0, std::abs(fd))) << "k=" << k << " axis " << a;
    }
    // The field is constant along rays: the gradient is tangent to the sphere.
    EXPECT_NEAR(g.dot(u), 0.0, 1e-6 * std::max(1.0, g.norm()));
  }
}

TEST(RegionDistanceField, ContinuousAcrossTheBorderAndFaceEdges) {
  // Walk great circles through the whole sphere in 0.01-deg steps: the field is 1-Lipschitz in angle
  // (up to interpolation), so no step may jump, also where a path crosses cube-face edges or the border.
  const RegionDistanceField f(irregular_mask(), kZetaBins, kOmegaBins, kBin);
  std::mt19937_64 rng(4);
  int crossings = 0;
  for (int path = 0; path < 6; ++path) {
    const Eigen::Vector3d a = random_direction(rng);
    const Eigen::Vector3d b = (random_direction(rng) - a * a.dot(random_direction(rng))).normalized();
    const Eigen::Vector3d p = (b - a * a.dot(b)).normalized();
    double prev = f.signed_distance_deg(a);
    for (int s = 1; s <= 36000; ++s) {
      const double t = s * 0.01 * M_PI / 180.0;
      const double d = f.signed_distance_deg(Eigen::Vector3d(std::cos(t) * a + std::sin(t) * p));
      EXPECT_LT(std::abs(d - prev), 0.03) << "path " << path << " step " << s;
      if ((d < 0) != (prev < 0)) ++crossings;
      prev = d;
    }
  }
  EXPECT_GT(crossings, 4);
}

namespace {

// A chain of four points with the bone of v at (zeta, omega) and a given angle between b1 and b2.
struct Chain {
  Eigen::Vector3d x3, x2, x1, xv;
};
Chain chain(double zeta_deg, double omega_deg, double frame_deg = 70.0, bool general_position = false) {
  Chain c;
  c.x2 = Eigen::Vector3d(0.1, -0.2, 0.3);
  c.x1 = c.x2 + Eigen::Vector3d(0, 0, 1.3);
  const double f = frame_deg * M_PI / 180.0;
  c.x3 = c.x2 - 0.8 * Eigen::Vector3d(-std::sin(f), 0, std::cos(f));  // b1 at frame_deg from b2
  const Eigen::Vector3d u = direction_from_vector_torsion(zeta_deg, omega_deg);
  c.xv = c.x1 + 0.7 * u;  // frame: e_z = z, e_x = x (x3 is on +x), e_y = y
  if (general_position) {  // a rigid motion, so that no Jacobian entry is zero by symmetry
    const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
    const Eigen::Vector3d t(0.4, 1.1, -0.6);
    for (Eigen::Vector3d* x : {&c.x3, &c.x2, &c.x1, &c.xv}) *x = r * *x + t;
  }
  return c;
}
double penalty(const RegionDistanceField& f, const RegionPenaltyOptions& o, const Chain& c) {
  return region_penalty_residual(f, o, c.x3, c.x2, c.x1, c.xv);
}

}  // namespace

TEST(RegionPenalty, ZeroInsideGrowingOutside) {
  const RegionDistanceField f(cap_mask(90, 180, 30), kZetaBins, kOmegaBins, kBin);
  RegionPenaltyOptions o;
  // The chain's frame really reproduces (zeta, omega).
  {
    const Chain c = chain(75, 200);
    double z, w;
    vector_torsion_deg(c.x3, c.x2, c.x1, c.xv, z, w);
    EXPECT_NEAR(z, 75, 1e-9);
    EXPECT_NEAR(w, 200, 1e-9);
  }
  EXPECT_EQ(penalty(f, o, chain(90, 180)), 0.0);
  EXPECT_EQ(penalty(f, o, chain(70, 170)), 0.0);
  EXPECT_EQ(penalty(f, o, chain(90, 205)), 0.0);
  // Moving away from the cap along zeta: 0 until the border (~30 deg), then increasing, about
  // (distance - softness / 2) once beyond the soft start.
  double prev = 0;
  for (double zeta = 90; zeta >= 0; zeta -= 1) {
    const double p = penalty(f, o, chain(zeta, 180));
    if (90 - zeta < 28) {
      EXPECT_EQ(p, 0.0) << zeta;
    }
    if (90 - zeta > 33) {
      EXPECT_GT(p, prev) << zeta;
      EXPECT_NEAR(p, (90 - zeta - 30) - 0.5, 1.6) << zeta;
    }
    EXPECT_GE(p, prev - 1e-12);
    prev = p;
  }
  // Margin: positive margin tolerates that much outside.
  o.margin_deg = 10;
  EXPECT_EQ(penalty(f, o, chain(52, 180)), 0.0);
  EXPECT_GT(penalty(f, o, chain(45, 180)), 0.0);
}

TEST(RegionPenalty, FadesOutForCollinearReferences) {
  const RegionDistanceField f(cap_mask(90, 180, 30), kZetaBins, kOmegaBins, kBin);
  RegionPenaltyOptions o;
  EXPECT_EQ(o.fade_begin_deg, 1.0);  // the one rule: kUndefinedFrameDeg / 2 and kUndefinedFrameDeg
  EXPECT_EQ(o.fade_end_deg, 2.0);
  o.fade_begin_deg = 2.0;  // wider, to sample the fade finely
  o.fade_end_deg = 8.0;
  const double full = penalty(f, o, chain(20, 180, 70));
  ASSERT_GT(full, 30);
  EXPECT_NEAR(penalty(f, o, chain(20, 180, 8.5)), full, 1e-9);
  EXPECT_EQ(penalty(f, o, chain(20, 180, 1.9)), 0.0);
  EXPECT_EQ(penalty(f, o, chain(20, 180, 0.0)), 0.0);
  double prev = 0;
  for (double a = 1.0; a <= 9.0; a += 0.05) {
    const double p = penalty(f, o, chain(20, 180, a));
    EXPECT_GE(p, prev - 1e-9);
    EXPECT_LT(p - prev, 0.05 * full);  // smooth: small steps
    prev = p;
  }
}

namespace {

// Probes the cost with ceres::GradientChecker. With `absolute_floor` > 0 an entry also passes when user and
// numeric derivatives differ by less than absolute_floor * max(1, |numeric|): for the poles, where the
// derivatives in r3 are zero in theory and rounding noise (1e-14 vs 1e-11) fails any relative test.
bool probe_cost(ceres::CostFunction* cost, const Chain& c, double precision, double* residual_out,
                std::string* log = nullptr, double absolute_floor = 0.0) {
  // GradientChecker differentiates with Ridders' extrapolation; its default first step (1e-2, at least
  // 1e-2 absolute) spans several texels of the field, whose B-splines are C2 but not C3 across texel
  // lines, so start the extrapolation well inside a texel.
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 1e-6;
  ceres::GradientChecker checker(cost, static_cast<const std::vector<const ceres::Manifold*>*>(nullptr), nd);
  const double* params[4] = {c.x3.data(), c.x2.data(), c.x1.data(), c.xv.data()};
  ceres::GradientChecker::ProbeResults results;
  bool ok = checker.Probe(params, precision, &results);
  if (residual_out) *residual_out = results.residuals.size() ? results.residuals[0] : NAN;
  if (log) *log = results.error_log;
  if (!ok && absolute_floor > 0.0 && results.jacobians.size() == 4 && results.numeric_jacobians.size() == 4) {
    ok = true;
    for (int b = 0; b < 4; ++b)
      for (int k = 0; k < 3; ++k) {
        const double user = results.jacobians[b](0, k), num = results.numeric_jacobians[b](0, k);
        const double tol = std::max(precision * std::max(std::abs(user), std::abs(num)),
                                    absolute_floor * std::max(1.0, std::abs(num)));
        if (!(std::abs(user - num) <= tol)) ok = false;
      }
  }
  return ok;
}

}  // namespace

TEST(RegionPenalty, GradientCheckerOnSyntheticChains) {
  auto field = std::make_shared<const RegionDistanceField>(irregular_mask(), kZetaBins, kOmegaBins, kBin);
  std::unique_ptr<ceres::CostFunction> cost(RegionPenaltyCost::Create(field, 4.0));
  int probed = 0;
  for (double zeta : {0.0, 3.0, 45.0, 68.0, 71.0, 100.0, 140.0, 177.0, 180.0})
    for (double omega : {10.0, 60.0, 95.0, 200.0, 300.0}) {
      for (double frame : {1.2, 60.0}) {  // 1.2: inside the fade (0.5 to 2 deg)
        const Chain c = chain(zeta, omega, frame, true);
        double r;
        std::string log;
        const bool pole = zeta == 0.0 || zeta == 180.0;
        EXPECT_TRUE(probe_cost(cost.get(), c, 1e-5, &r, &log, pole ? 1e-9 : 0.0)) << zeta << " " << omega << "\n" << log;
        EXPECT_TRUE(std::isfinite(r));
        EXPECT_GE(r, 0.0);
        ++probed;
      }
    }
  EXPECT_EQ(probed, 90);
}

namespace {

// For a calibrated penalty: on a grid of probes (zeta, omega) the residual must be the plain hinge of the
// field at expected_direction(zeta, omega, chain) (computed independently by the caller), the calibration
// must change the residual by more than 1 degree for over a tenth of the probes, and the smooth cost must
// pass GradientChecker.
template <typename ExpectedDirection>
void check_calibrated_penalty(const std::shared_ptr<const RegionDistanceField>& field, RegionPenaltyOptions calibrated,
                              double omega_first, double omega_step, double tolerance, ExpectedDirection expected_direction) {
  RegionPenaltyOptions plain;
  plain.softness_deg = 0.0;  // plain hinge: residual = max(0, distance)
  calibrated.softness_deg = 0.0;
  int differ = 0, probed = 0;
  for (double zeta = 5.0; zeta < 180.0; zeta += 20.0)
    for (double omega = omega_first; omega < 360.0; omega += omega_step) {
      const Chain c = chain(zeta, omega, 60.0, true);
      const double expected = std::max(0.0, field->signed_distance_deg(expected_direction(zeta, omega, c)));
      const double got = region_penalty_residual(*field, calibrated, c.x3, c.x2, c.x1, c.xv);
      EXPECT_NEAR(got, expected, tolerance) << zeta << " " << omega;
      if (std::abs(got - region_penalty_residual(*field, plain, c.x3, c.x2, c.x1, c.xv)) > 1.0) ++differ;
      ++probed;
    }
  EXPECT_GT(differ, probed / 10);  // the calibration matters
  calibrated.softness_deg = 1.0;
  std::unique_ptr<ceres::CostFunction> cost(RegionPenaltyCost::Create(field, 2.0, calibrated));
  for (double zeta : {30.0, 71.0, 120.0})
    for (double omega : {60.0, 200.0}) {
      std::string log;
      EXPECT_TRUE(probe_cost(cost.get(), chain(zeta, omega, 60.0, true), 1e-5, nullptr, &log)) << zeta << " " << omega << "\n" << log;
    }
}

}  // namespace

TEST(RegionPenalty, CalibrationRotatesTheDirectionBeforeTheField) {
  // A model learned with rest calibration is read in the canonical frame: the residual must be the
  // hinge of the field at R u, u the bone direction in the rig's frame.
  auto field = std::make_shared<const RegionDistanceField>(irregular_mask(), kZetaBins, kOmegaBins, kBin);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(25.0 * M_PI / 180.0, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  RegionPenaltyOptions rotated;
  rotated.canonical_from_rig_frame = R;
  check_calibrated_penalty(field, rotated, 0.0, 30.0, 1e-9, [&](double, double, const Chain& c) {
    Eigen::Vector3d u;
    double sine;
    EXPECT_TRUE(bone_direction_in_reference_frame(c.x3, c.x2, c.x1, c.xv, u, sine));
    return Eigen::Vector3d(R * u);
  });
}

TEST(RegionPenalty, ZetaShiftMovesTheDirectionAlongItsMeridian) {
  auto field = std::make_shared<const RegionDistanceField>(irregular_mask(), kZetaBins, kOmegaBins, kBin);
  for (double shift : {-17.0, 23.5}) {
    SCOPED_TRACE(shift);
    RegionPenaltyOptions shifted;
    shifted.zeta_shift_deg = shift;
    // Expected from the angles, independent of the direction arithmetic in the residual.
    check_calibrated_penalty(field, shifted, 10.0, 40.0, 1e-6, [&](double zeta, double omega, const Chain&) {
      return direction_from_vector_torsion(std::clamp(zeta + shift, 0.0, 180.0), omega);
    });
  }
}

namespace {

std::filesystem::path shared_dir() { return VTMOTION_SHARED_DIR; }

}  // namespace

TEST(RegionPenalty, GradientCheckerOnRealPosturesAcrossTheBorder) {
  const auto file = testing_data::data_file("cmu-mb/02_01.bvh");  // or examples/02_01.bvh, identical
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "shared data not found: " << file;
  const MotionFile m = read_bvh(file);
  const Skeleton& sk = m.skeleton;
  // RightForeArm: r1 RightArm, r2 Spine1, r3 Spine (Table I), world positions by forward kinematics.
  const int v = *sk.find("RightForeArm"), r1 = *sk.find("RightArm"), r2 = *sk.find("Spine1"), r3 = *sk.find("Spine");
  KinematicsWorkspace<double> ws;
  std::vector<Chain> postures;
  std::vector<std::pair<double, double>> angles;
  for (int fr = 1; fr < m.motion.frame_count; fr += 40) {
    forward_kinematics(sk, m.motion.frame(fr).data(), ws);
    Chain c{ws.world_position[r3], ws.world_position[r2], ws.world_position[r1], ws.world_position[v]};
    double z, w;
    vector_torsion_deg(c.x3, c.x2, c.x1, c.xv, z, w);
    postures.push_back(c);
    angles.push_back({z, w});
  }
  ASSERT_GE(postures.size(), 8u);
  // A hand-made region: a 12-deg cap centred on the first posture's direction shifted by 10 deg in zeta,
  // so the postures fall near, inside and across its border.
  const auto [z0, w0] = angles[0];
  auto field = std::make_shared<const RegionDistanceField>(cap_mask(z0 + 10.0, w0, 12.0), kZetaBins, kOmegaBins, kBin);
  std::unique_ptr<ceres::CostFunction> cost(RegionPenaltyCost::Create(field, 1.0));
  int inside = 0, outside = 0;
  for (const Chain& c : postures) {
    // Also move the hand's bone by small rotations about the forearm's reference axis to cross the border.
    for (double shift : {-14.0, -8.0, -3.0, 0.0, 3.0, 8.0}) {
      double z, w;
      vector_torsion_deg(c.x3, c.x2, c.x1, c.xv, z, w);
      Eigen::Vector3d u;
      double sine;
      ASSERT_TRUE(bone_direction_in_reference_frame(c.x3, c.x2, c.x1, c.xv, u, sine));
      Chain moved = c;
      // Rebuild v from the shifted zeta with place_from_vector_torsion's conventions via the frame.
      const Eigen::Vector3d e_z = (c.x1 - c.x2).normalized();
      const Eigen::Vector3d perp = (c.x3 - c.x2) - (c.x3 - c.x2).dot(e_z) * e_z;
      const Eigen::Vector3d e_x = perp.normalized(), e_y = e_z.cross(e_x);
      const Eigen::Vector3d d = direction_from_vector_torsion(std::clamp(z + shift, 0.0, 180.0), w);
      moved.xv = c.x1 + (c.xv - c.x1).norm() * (d.x() * e_x + d.y() * e_y + d.z() * e_z);
      double r;
      std::string log;
      EXPECT_TRUE(probe_cost(cost.get(), moved, 1e-5, &r, &log)) << log;
      (r > 0 ? outside : inside)++;
    }
  }
  EXPECT_GT(inside, 3);
  EXPECT_GT(outside, 3);
}

TEST(RegionDistanceField, SignAgreesWithFeasibleRegionContains) {
  // A histogram from random bone directions around two centres; its feasible region (smoothed, 99.5% of
  // the mass) against the field built from it.
  RegionModel model(2.0);
  JointHistogram& h = model.get_or_add("RightForeArm", {"RightArm", "Spine1", "Spine"}, true);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d c1 = direction_from_vector_torsion(80, 300), c2 = direction_from_vector_torsion(170, 40);
  for (int k = 0; k < 20000; ++k) {
    const Eigen::Vector3d c = (k % 3 == 0) ? c2 : c1;
    const double spread = (k % 3 == 0) ? 0.08 : 0.25;
    const Eigen::Vector3d u = (c + spread * Eigen::Vector3d(g(rng), g(rng), g(rng))).normalized();
    double z, w;
    vector_torsion_from_direction(u, z, w);
    ASSERT_TRUE(model.add(h, z, w));
  }
  const FeasibleRegion region(h, model);
  ASSERT_GT(region.inside_cell_count(), 100);
  const RegionDistanceField f(region);
  int checked = 0, disagreements = 0, inside = 0;
  for (int k = 0; k < 4000; ++k) {
    const Eigen::Vector3d u = k < 2000 ? random_direction(rng) : ((k % 3 == 0 ? c2 : c1) + 0.3 * Eigen::Vector3d(g(rng), g(rng), g(rng))).normalized();
    double z, w;
    vector_torsion_from_direction(u, z, w);
    const double d = f.signed_distance_deg(u);
    EXPECT_EQ(f.mask_contains(z, w), region.contains(z, w));
    if (std::abs(d) < 0.5) continue;  // interpolation tolerance
    ++checked;
    inside += d < 0;
    if ((d < 0) != region.contains(z, w)) ++disagreements;
    // Outside, the field is the distance to the region's cells; FeasibleRegion measures to cell centres
    // minus half a cell, which differs from the distance to the cell edges by up to (sqrt(2) - 1) * bin / 2.
    if (d > 0) {
      EXPECT_NEAR(d, region.distance_outside_deg(z, w), 0.9) << z << " " << w;
    }
  }
  EXPECT_GT(checked, 3500);
  EXPECT_GT(inside, 500);
  EXPECT_EQ(disagreements, 0);
}

TEST(RegionPenaltyModel, OneFieldPerJointWithCounts) {
  RegionModel model(2.0);
  JointHistogram& a = model.get_or_add("LeftArm", {"Spine1", "Spine", "Hips"}, true);
  model.get_or_add("RightArm", {"Spine1", "Spine", "Hips"}, true);  // no counts: left out
  for (int k = 0; k < 100; ++k) model.add(a, 90 + 0.1 * k, 100 + 0.2 * k);
  const RegionPenaltyModel penalties(model, FeasibleRegionOptions{});
  ASSERT_EQ(penalties.fields().size(), 1u);
  ASSERT_NE(penalties.find("LeftArm"), nullptr);
  EXPECT_EQ(penalties.find("RightArm"), nullptr);
  const auto f = penalties.find("LeftArm");
  EXPECT_LT(f->signed_distance_deg(Eigen::Vector3d(direction_from_vector_torsion(95, 110))), 0.0);
  const FeasibleRegion region(*model.find("LeftArm"), model);
  EXPECT_NEAR(f->signed_distance_deg(Eigen::Vector3d(direction_from_vector_torsion(95, 200))),
              region.distance_outside_deg(95, 200), 0.9);
  EXPECT_GT(region.distance_outside_deg(95, 200), 60.0);
}

TEST(RegionPenalty, GradientCheckerOnALearnedRegion) {
  // A region learned from real motions (subjects 02 and 49, learn_regions), probed on postures of a
  // held-out subject (16): frames inside, near and across the border of RightForeArm's region and of
  // LeftUpLeg's (whose frame, Hips-Spine-Spine1, is nearly collinear: the fade is active there).
  const auto dir = shared_dir() / "data/cmu-mb";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "shared data not found: " << dir;
  std::vector<MotionInput> train;
  for (const char* f : {"02_01.bvh", "02_05.bvh", "02_07.bvh", "49_02.bvh", "49_08.bvh"}) train.push_back({dir / f, ""});
  LearnOptions lo;
  lo.threads = 2;
  lo.table = ReferenceTable::paper;  // the probe postures below were chosen on Table I's regions
  const LearnResult learned = learn_regions(train, lo);
  ASSERT_EQ(learned.files_ok, 5u);
  const RegionPenaltyModel penalties(learned.model);
  const MotionFile m = read_bvh(dir / "16_15.bvh");
  const Skeleton& sk = m.skeleton;
  KinematicsWorkspace<double> ws;
  int probed = 0, outside = 0, inside = 0, fading = 0;  // fading: frames whose frame angle is below 2 deg
  for (const auto& [joint, r1n, r2n, r3n] : std::vector<std::array<const char*, 4>>{
           {"RightForeArm", "RightArm", "Spine1", "Spine"}, {"LeftUpLeg", "Hips", "Spine", "Spine1"}}) {
    const auto field = penalties.find(joint);
    ASSERT_NE(field, nullptr) << joint;
    std::unique_ptr<ceres::CostFunction> cost(RegionPenaltyCost::Create(field, 1.0));
    const FeasibleRegion region(*learned.model.find(joint), learned.model);
    const int v = *sk.find(joint), r1 = *sk.find(r1n), r2 = *sk.find(r2n), r3 = *sk.find(r3n);
    for (int fr = 1; fr < m.motion.frame_count; fr += 20) {
      forward_kinematics(sk, m.motion.frame(fr).data(), ws);
      const Chain c{ws.world_position[r3], ws.world_position[r2], ws.world_position[r1], ws.world_position[v]};
      Eigen::Vector3d u;
      double sine;
      ASSERT_TRUE(bone_direction_in_reference_frame(c.x3, c.x2, c.x1, c.xv, u, sine));
      const double d = field->signed_distance_deg(u);
      // The penalty agrees with the region away from its border.
      double z, w;
      vector_torsion_deg(c.x3, c.x2, c.x1, c.xv, z, w);
      if (std::abs(d) > 1.0) {
        EXPECT_EQ(d < 0, region.contains(z, w)) << joint << " frame " << fr;
      }
      // Swing the bone about r1 (world axis perpendicular to it) until the field changes sign, then probe
      // just before, at and beyond the border crossing, and the real posture itself.
      const Eigen::Vector3d bone = c.xv - c.x1;
      const Eigen::Vector3d axis = bone.cross(Eigen::Vector3d(0.3, 1.0, -0.2)).normalized();
      auto swung = [&](double deg) {
        Chain s = c;
        s.xv = c.x1 + Eigen::AngleAxisd(deg * M_PI / 180.0, axis) * bone;
        return s;
      };
      auto distance = [&](const Chain& s) {
        Eigen::Vector3d us;
        double ss;
        bone_direction_in_reference_frame(s.x3, s.x2, s.x1, s.xv, us, ss);
        return field->signed_distance_deg(us);
      };
      std::vector<double> probes = {0.0};
      for (double a = 1.0; a <= 150.0; a += 1.0)
        if ((distance(swung(a)) > 0) != (d > 0)) {
          for (double delta : {-3.0, -0.4, 0.3, 2.0, 8.0}) probes.push_back(a + delta);
          break;
        }
      for (double a : probes) {
        const Chain s = swung(a);
        double res;
        std::string log;
        // Floor 1e-6: just past the border the residual and its derivatives are tiny (the hinge starts as
        // x^3), and Ridders' estimates of derivatives ~1e-4 carry ~1e-8 of absolute noise there.
        EXPECT_TRUE(probe_cost(cost.get(), s, 1e-5, &res, &log, 1e-6)) << joint << " frame " << fr << " swing " << a << "\n" << log;
        ++probed;
        (res > 0 ? outside : inside)++;
      }
      fading += std::asin(std::min(1.0, sine)) * 180.0 / M_PI < 2.0;
    }
  }
  EXPECT_GT(probed, 100);
  EXPECT_GT(inside, 30);
  EXPECT_GT(outside, 30);
}
