#pragma once
// A smooth feasibility penalty for solvers (DOMAIN.md section 3, "Penalty for a solver").
//
// The penalty of joint v is defined on the bone direction u = (x(v) - x(r1)) / |x(v) - x(r1)| expressed
// in the frame of its references, never on (zeta, omega) (that map is singular at zeta = 0 and 180):
//   e_z = (x(r1) - x(r2)) / |.|                        (polar axis along -a, so zeta = 180 - polar angle)
//   e_x = part of x(r3) - x(r2) perpendicular to e_z    (the plane (r3, r2, r1): omega = 0 is "cis")
//   e_y = e_z x e_x
//   u   = (sin(180 - zeta) cos(omega), sin(180 - zeta) sin(omega), cos(180 - zeta))
// so atan2(u_y, u_x) is exactly the IUPAC torsion angle and atan2(|u_xy|, -u_z) the vector angle.
//
// RegionDistanceField holds the SIGNED angular distance, in degrees, from a direction to the border of a
// feasible region (negative inside, positive outside), precomputed on a cube map (N x N texels per face)
// and interpolated with uniform cubic B-splines per face blended by a smooth partition of unity across the
// faces, so the field is C2 on the whole sphere (poles included) and evaluates on ceres::Jet.
// RegionPenaltyCost is the Ceres cost functor a solver adds per joint.
#include <ceres/ceres.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vtmotion/region_model.hpp"
#include "vtmotion/rest_calibration.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace vtmotion {

namespace penalty_detail {
inline double scalar_part(double x) { return x; }
template <typename T, int N>
double scalar_part(const ceres::Jet<T, N>& x) {
  return scalar_part(x.a);
}
// Uniform cubic B-spline weights of the samples at -1, 0, 1, 2 for t in [0, 1].
template <typename T>
std::array<T, 4> bspline_weights(const T& t) {
  const T one_t = T(1) - t, t2 = t * t, t3 = t2 * t;
  return {one_t * one_t * one_t / T(6), (T(3) * t3 - T(6) * t2 + T(4)) / T(6),
          (T(-3) * t3 + T(3) * t2 + T(3) * t + T(1)) / T(6), t3 / T(6)};
}
// Smooth step: 0 for t <= 0, 1 for t >= 1, 6t^5 - 15t^4 + 10t^3 in between (C2).
template <typename T>
T smootherstep(const T& t) {
  if (t <= T(0)) return T(0);
  if (t >= T(1)) return T(1);
  return t * t * t * (t * (t * T(6) - T(15)) + T(10));
}
}  // namespace penalty_detail

// direction_from_vector_torsion and vector_torsion_from_direction (the direction u above of a (zeta,
// omega) pair and back) are declared in vector_torsion.hpp.

// Bone direction of v in the reference frame of (r3, r2, r1), not normalised (its length is |x(v) - x(r1)|).
// frame_sine = |b1 x b2| / (|b1| |b2|), the sine of the angle between b1 = x(r2) - x(r3) and
// b2 = x(r1) - x(r2): 0 when the references are collinear and the frame is undefined.
// Returns false (u and frame_sine set to 0) when b2, b1 x b2 or the bone is exactly zero.
template <typename T>
bool bone_direction_in_reference_frame(const Eigen::Matrix<T, 3, 1>& x_r3, const Eigen::Matrix<T, 3, 1>& x_r2,
                                       const Eigen::Matrix<T, 3, 1>& x_r1, const Eigen::Matrix<T, 3, 1>& x_v,
                                       Eigen::Matrix<T, 3, 1>& u, T& frame_sine) {
  using std::sqrt;
  using penalty_detail::scalar_part;
  u.setZero();
  frame_sine = T(0);
  const Eigen::Matrix<T, 3, 1> b1 = x_r2 - x_r3;
  const Eigen::Matrix<T, 3, 1> b2 = x_r1 - x_r2;
  const Eigen::Matrix<T, 3, 1> bone = x_v - x_r1;
  const T b1_sq = b1.squaredNorm(), b2_sq = b2.squaredNorm();
  const Eigen::Matrix<T, 3, 1> n1 = b1.cross(b2);
  const T n1_sq = n1.squaredNorm();
  if (!(scalar_part(b2_sq) > 0.0) || !(scalar_part(n1_sq) > 0.0) || !(scalar_part(bone.squaredNorm()) > 0.0))
    return false;
  const T b2_norm = sqrt(b2_sq);
  const Eigen::Matrix<T, 3, 1> e_z = b2 / b2_norm;
  // -b1 is x(r3) - x(r2); its part perpendicular to e_z has length |n1| / |b2|.
  const Eigen::Matrix<T, 3, 1> perp = -b1 + b1.dot(e_z) * e_z;
  const Eigen::Matrix<T, 3, 1> e_x = perp / (sqrt(n1_sq) / b2_norm);
  const Eigen::Matrix<T, 3, 1> e_y = e_z.cross(e_x);
  u << bone.dot(e_x), bone.dot(e_y), bone.dot(e_z);
  frame_sine = sqrt(n1_sq / (b1_sq * b2_sq));
  return true;
}

struct RegionDistanceFieldOptions {
  int face_resolution = 96;        // texels per cube-face edge (texel ~ 1.2 deg at a face centre, 0.7 at a corner)
  double border_spacing_deg = 0.25;  // spacing of the sample points put on the region's border
  bool operator==(const RegionDistanceFieldOptions&) const = default;
};

// Signed angular distance (degrees) to the border of a region given as an inside mask over
// zeta_bins x omega_bins cells of bin_deg (row z: zeta in [z, z+1) * bin_deg; column w: omega in
// [w, w+1) * bin_deg, wrapping; the last row includes zeta = 180), the layout of FeasibleRegion::inside().
class RegionDistanceField {
 public:
  RegionDistanceField() = default;
  // Throws Error when the mask has the wrong size, bin_deg does not tile the square or no cell is inside.
  RegionDistanceField(std::vector<std::uint8_t> inside, int zeta_bins, int omega_bins, double bin_deg,
                      const RegionDistanceFieldOptions& options = {});
  // From a feasible region's inside() mask (the same cells as FeasibleRegion::contains).
  explicit RegionDistanceField(const FeasibleRegion& region, const RegionDistanceFieldOptions& options = {});

  // A field whose texel grid was built before (by the constructor above, with the same mask and options;
  // see read_cached_distance_field): only the border points are recomputed. Throws Error on the same bad
  // input as the constructor, or when the grid has the wrong size or a non-finite value.
  static RegionDistanceField from_grid(std::vector<std::uint8_t> inside, int zeta_bins, int omega_bins, double bin_deg,
                                       const RegionDistanceFieldOptions& options, std::vector<double> grid);

  bool empty() const { return grid_.empty(); }
  int face_resolution() const { return n_; }
  const RegionDistanceFieldOptions& options() const { return options_; }
  // The padded texel grid: 6 faces x (face_resolution + 8)^2 values in degrees.
  const std::vector<double>& grid() const { return grid_; }
  int zeta_bins() const { return zeta_bins_; }
  int omega_bins() const { return omega_bins_; }
  double bin_deg() const { return bin_deg_; }
  const std::vector<std::uint8_t>& inside() const { return inside_; }
  // The mask's own verdict (same cells as FeasibleRegion::contains).
  bool mask_contains(double zeta_deg, double omega_deg) const;
  bool mask_contains(const Eigen::Vector3d& u) const;
  // The sample points on the border (unit directions), as used by the field.
  const std::vector<Eigen::Vector3d>& border_points() const { return border_; }
  // Brute-force signed distance (degrees) of u to the border points, with the mask's sign. Slow
  // (linear in the border size): for tests and checks, not for solvers.
  double reference_signed_distance_deg(const Eigen::Vector3d& u) const;

  // The interpolated field: degrees, negative inside, positive outside; C2 in u on the whole sphere.
  // u need not be unit (the field is constant along rays); u must not be 0. Works for ceres::Jet.
  template <typename T>
  T signed_distance_deg(const Eigen::Matrix<T, 3, 1>& u) const;

 private:
  static constexpr int kPad = 4;  // padding texels around each face (blend zone plus B-spline support)
  double texel(int face, int i, int j) const { return grid_[(static_cast<size_t>(face) * m_ + j) * m_ + i]; }
  void validate_and_place_border(const RegionDistanceFieldOptions& options);
  void build_grid();

  RegionDistanceFieldOptions options_;
  int zeta_bins_ = 0, omega_bins_ = 0;
  double bin_deg_ = 0;
  std::vector<std::uint8_t> inside_;
  std::vector<Eigen::Vector3d> border_;
  int n_ = 0;            // texels per face edge
  int m_ = 0;            // n_ + 2 * kPad
  double h_ = 0;         // texel size in gnomonic face coordinates (2 / n_)
  double blend_ = 0;     // half-width of the blend zone in face coordinates (2 texels)
  std::vector<double> grid_;  // 6 faces x m_ x m_ texel values (degrees)
};

// Face f of the cube: axis f / 2, sign + for even f. Face coordinates (s, t) = (u[a+1], u[a+2]) / (sign * u[a]).
template <typename T>
T RegionDistanceField::signed_distance_deg(const Eigen::Matrix<T, 3, 1>& u) const {
  using penalty_detail::scalar_part;
  using penalty_detail::bspline_weights;
  using penalty_detail::smootherstep;
  const double inner = 1.0 - blend_, width = 2.0 * blend_;
  T total(0), weight_sum(0);
  for (int face = 0; face < 6; ++face) {
    const int a = face / 2;
    const double sign = (face % 2 == 0) ? 1.0 : -1.0;
    const T axial = sign * u[a];
    const double axial0 = scalar_part(axial);
    if (!(axial0 > 0.0)) continue;
    const T s = u[(a + 1) % 3] / axial, t = u[(a + 2) % 3] / axial;
    const double s0 = std::abs(scalar_part(s)), t0 = std::abs(scalar_part(t));
    if (s0 >= 1.0 + blend_ || t0 >= 1.0 + blend_) continue;
    using std::abs;
    const T ws = T(1) - smootherstep((abs(s) - T(inner)) / T(width));
    const T wt = T(1) - smootherstep((abs(t) - T(inner)) / T(width));
    const T w = ws * wt;
    if (!(scalar_part(w) > 0.0)) continue;
    // Uniform cubic B-spline on the padded texel grid (C2; it reproduces linear functions, so the field
    // is unbiased where it is locally linear, as near the border, and rounds its kinks off over a texel).
    // Texel i has centre s = -1 + (i - kPad + 0.5) h.
    const T x = (s + T(1)) / T(h_) - T(0.5) + T(kPad);
    const T y = (t + T(1)) / T(h_) - T(0.5) + T(kPad);
    int i0 = static_cast<int>(std::floor(scalar_part(x)));
    int j0 = static_cast<int>(std::floor(scalar_part(y)));
    i0 = std::clamp(i0, 1, m_ - 3);
    j0 = std::clamp(j0, 1, m_ - 3);
    const std::array<T, 4> wx = bspline_weights(T(x - T(i0)));
    const std::array<T, 4> wy = bspline_weights(T(y - T(j0)));
    T value(0);
    for (int b = 0; b < 4; ++b) {
      T row(0);
      for (int c = 0; c < 4; ++c) row += wx[c] * T(texel(face, i0 - 1 + c, j0 - 1 + b));
      value += wy[b] * row;
    }
    total += w * value;
    weight_sum += w;
  }
  return total / weight_sum;
}

struct RegionPenaltyOptions {
  // The penalty starts at signed distance margin_deg: 0 = at the border, > 0 tolerates that much outside,
  // < 0 keeps the direction that far inside.
  double margin_deg = 0.0;
  // The hinge starts smoothly over this many degrees so the residual is C2 (its second derivative rises
  // from 0 and falls back to 0 over [0, s]):
  // h(x) = 0 (x <= 0), x^3 / s^2 - x^4 / (2 s^3) (0 < x < s), x - s / 2 (x >= s). 0 = plain hinge max(0, x).
  double softness_deg = 1.0;
  // The term fades out smoothly as the references become collinear: weight 0 below fade_begin_deg,
  // 1 above fade_end_deg, smootherstep in between, on the angle asin(frame_sine) between b1 and b2.
  // The defaults follow the one rule for undefined torsion (vector_torsion.hpp, kUndefinedFrameDeg):
  // full weight wherever check judges omega, nothing where the frame is at half of that angle.
  double fade_begin_deg = 0.5 * kUndefinedFrameDeg;
  double fade_end_deg = kUndefinedFrameDeg;
  // For models learned with rest calibration (RegionModel::calibration), the joint's RestCalibration:
  // canonical_from_rig[k] rotates the bone direction before the field is read (calibrated[k]), or
  // zeta_shift_deg[k] moves it along its meridian, zeta -> clamp(zeta + shift, 0, 180), omega kept
  // (shifted[k]; smooth except where the clamp acts and within 1e-9 rad of the poles, where it is skipped).
  Eigen::Matrix3d canonical_from_rig_frame = Eigen::Matrix3d::Identity();
  double zeta_shift_deg = 0.0;
};

// The unweighted residual (degrees): fade(frame angle) * h(signed_distance - margin). 0 where the
// frame or the bone is exactly degenerate. Works for ceres::Jet.
template <typename T>
T region_penalty_residual(const RegionDistanceField& field, const RegionPenaltyOptions& options,
                          const Eigen::Matrix<T, 3, 1>& x_r3, const Eigen::Matrix<T, 3, 1>& x_r2,
                          const Eigen::Matrix<T, 3, 1>& x_r1, const Eigen::Matrix<T, 3, 1>& x_v) {
  using penalty_detail::scalar_part;
  using penalty_detail::smootherstep;
  Eigen::Matrix<T, 3, 1> u;
  T frame_sine;
  if (!bone_direction_in_reference_frame(x_r3, x_r2, x_r1, x_v, u, frame_sine)) return T(0);
  const double sin_begin = std::sin(options.fade_begin_deg * M_PI / 180.0);
  const double sin_end = std::sin(options.fade_end_deg * M_PI / 180.0);
  const double sine0 = scalar_part(frame_sine);
  if (sine0 <= sin_begin) return T(0);
  T fade(1);
  if (sine0 < sin_end) fade = smootherstep((frame_sine - T(sin_begin)) / T(sin_end - sin_begin));
  if (!options.canonical_from_rig_frame.isIdentity(0.0)) u = options.canonical_from_rig_frame.cast<T>() * u;
  if (options.zeta_shift_deg != 0.0) {
    using std::atan2;
    using std::cos;
    using std::sin;
    using std::sqrt;
    const T r_sq = u.x() * u.x() + u.y() * u.y();
    const T norm = u.norm();
    if (scalar_part(r_sq) > 1e-18 * scalar_part(norm) * scalar_part(norm)) {
      const T r = sqrt(r_sq);
      T zeta = atan2(r, -u.z()) + T(options.zeta_shift_deg * M_PI / 180.0);
      if (scalar_part(zeta) < 0.0) zeta = T(0.0);
      if (scalar_part(zeta) > M_PI) zeta = T(M_PI);
      const T s = sin(zeta) * norm / r;
      u = Eigen::Matrix<T, 3, 1>(u.x() * s, u.y() * s, -cos(zeta) * norm);
    }
  }
  const T x = field.signed_distance_deg(u) - T(options.margin_deg);
  if (!(scalar_part(x) > 0.0)) return T(0);
  const double soft = options.softness_deg;
  const T hinge = (soft > 0.0 && scalar_part(x) < soft) ? x * x * x * (T(1.0 / (soft * soft)) - x * T(0.5 / (soft * soft * soft)))
                                                          : x - T(0.5 * soft);
  return fade * hinge;
}

// Ceres cost functor: the feasibility term of one joint. Parameter blocks: the world positions of r3,
// r2, r1 and v (3 each, any length unit: the residual is scale-invariant), so a retargeting problem
// chains it after forward kinematics. One residual, in degrees: sqrt(weight) * region_penalty_residual;
// the cost 0.5 * weight * h^2 is exactly 0 inside the region (plus margin) and grows quadratically with
// the angular distance outside. The field is shared, not copied; it must outlive nothing (shared_ptr).
class RegionPenaltyCost {
 public:
  RegionPenaltyCost(std::shared_ptr<const RegionDistanceField> field, double weight, const RegionPenaltyOptions& options)
      : field_(std::move(field)), sqrt_weight_(std::sqrt(weight)), options_(options) {}

  template <typename T>
  bool operator()(const T* x_r3, const T* x_r2, const T* x_r1, const T* x_v, T* residual) const {
    using V = Eigen::Matrix<T, 3, 1>;
    residual[0] = T(sqrt_weight_) * region_penalty_residual(*field_, options_, V(Eigen::Map<const V>(x_r3)),
                                                             V(Eigen::Map<const V>(x_r2)), V(Eigen::Map<const V>(x_r1)),
                                                             V(Eigen::Map<const V>(x_v)));
    return true;
  }

  // Throws Error for a null or empty field or a negative weight.
  static ceres::CostFunction* Create(std::shared_ptr<const RegionDistanceField> field, double weight = 1.0,
                                     const RegionPenaltyOptions& options = {});

 private:
  std::shared_ptr<const RegionDistanceField> field_;
  double sqrt_weight_;
  RegionPenaltyOptions options_;
};

// `base` with the calibration of entry k of a RestCalibration (its rotation or its zeta shift), for a
// model learned with rest calibration; `base` unchanged where entry k is not calibrated.
RegionPenaltyOptions calibrated_penalty_options(const RestCalibration& calibration, std::size_t k,
                                                RegionPenaltyOptions base = {});

// Version of the texel grid that RegionDistanceField builds: bump it whenever the construction
// (src/regions/region_penalty.cpp) changes, so that cached fields of the old construction are rebuilt.
inline constexpr std::uint32_t kDistanceFieldBuildVersion = 1;

// A field cache file holds one field: the build version, the mask and options it was built from, the
// texel grid and a checksum of all of it. read_cached_distance_field returns the field only when the file
// is intact and was built from exactly this mask and these options (nullopt otherwise: missing, stale,
// truncated or corrupt; never throws). write_cached_distance_field writes a temporary file in the same
// folder and renames it over `file` (readers see the old file or the new one, never a partial one);
// false when it cannot (a read-only folder, a full disk), never throws.
std::optional<RegionDistanceField> read_cached_distance_field(const std::filesystem::path& file,
                                                              const std::vector<std::uint8_t>& inside, int zeta_bins,
                                                              int omega_bins, double bin_deg,
                                                              const RegionDistanceFieldOptions& options);
bool write_cached_distance_field(const std::filesystem::path& file, const RegionDistanceField& field);

// The folder of field cache files kept next to a model file: "<model file>.fields".
std::filesystem::path distance_field_cache_folder(const std::filesystem::path& model_file);

// The distance fields of every joint of a model (the feasible regions built with `region_options`),
// looked up by joint name: what a solver needs to add one RegionPenaltyCost per joint.
// Fields are built lazily, one joint at a time on its first find(): a solver whose target has a few of
// the model's joints pays for those alone. find() is thread-safe; once a joint's field is built it does
// not allocate. With a cache folder (distance_field_cache_folder of the model file), a joint's field is
// read from "<folder>/<joint>.field" when that file was built from the same region and options, and is
// written there after a build otherwise (silently skipped where the folder cannot be written).
// Copies share the fields.
class RegionPenaltyModel {
 public:
  RegionPenaltyModel() = default;
  // Joints whose region is empty (no counts) are left out.
  explicit RegionPenaltyModel(const RegionModel& model, const FeasibleRegionOptions& region_options = {},
                              const RegionDistanceFieldOptions& field_options = {},
                              const std::filesystem::path& cache_folder = {});
  // nullptr for a joint the model does not have or whose region is empty.
  std::shared_ptr<const RegionDistanceField> find(const std::string& joint) const;
  // Every joint's field (builds those not built yet), in the model's joint order.
  const std::vector<std::pair<std::string, std::shared_ptr<const RegionDistanceField>>>& fields() const;
  // How many fields were built here and how many read from the cache (so far).
  int built_count() const;
  int cached_count() const;

 private:
  struct State;
  std::shared_ptr<State> state_;
};

}  // namespace vtmotion
