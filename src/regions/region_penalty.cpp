// The signed distance field of a feasible region on a cube map, and the penalty's cost function.
//
// Construction:
// 1. Border points: every edge between an inside and an outside cell of the (zeta, omega) mask (rows at
//    constant zeta, columns at constant omega, omega wrapping) is sampled at border_spacing_deg or finer,
//    so any point of the true border is within spacing / 2 of a sample.
// 2. Nearest border point per cube-map texel: multi-source Dijkstra over the texels (8 neighbours, across
//    face edges through the directions), each texel carrying its nearest seed and the exact angle to it
//    (vector propagation), then two passes that also try the neighbours' seeds.
// 3. The padded face grids (kPad texels beyond each face edge, needed by the blend zone and the B-spline
//    support) take, for each padded texel's own direction, the nearest of the seeds found around it.
// 4. Sign from the mask at the texel's direction: negative inside, positive outside.
#include "vtmotion/region_penalty.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "vtmotion/error.hpp"

namespace vtmotion {

namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDegPerRad;
}

Eigen::Vector3d face_direction(int face, double s, double t) {
  const int a = face / 2;
  const double sign = (face % 2 == 0) ? 1.0 : -1.0;
  Eigen::Vector3d d;
  d[a] = sign;
  d[(a + 1) % 3] = s;
  d[(a + 2) % 3] = t;
  return d.normalized();
}

}  // namespace

RegionDistanceField::RegionDistanceField(std::vector<std::uint8_t> inside, int zeta_bins, int omega_bins, double bin_deg,
                                         const RegionDistanceFieldOptions& options)
    : zeta_bins_(zeta_bins), omega_bins_(omega_bins), bin_deg_(bin_deg), inside_(std::move(inside)) {
  validate_and_place_border(options);
  build_grid();
}

RegionDistanceField RegionDistanceField::from_grid(std::vector<std::uint8_t> inside, int zeta_bins, int omega_bins,
                                                   double bin_deg, const RegionDistanceFieldOptions& options,
                                                   std::vector<double> grid) {
  RegionDistanceField f;
  f.zeta_bins_ = zeta_bins;
  f.omega_bins_ = omega_bins;
  f.bin_deg_ = bin_deg;
  f.inside_ = std::move(inside);
  f.validate_and_place_border(options);
  if (grid.size() != static_cast<size_t>(6) * f.m_ * f.m_)
    throw Error("region distance field: the grid has " + std::to_string(grid.size()) + " texels, expected " +
                std::to_string(6 * f.m_ * f.m_));
  if (!std::all_of(grid.begin(), grid.end(), [](double v) { return std::isfinite(v) && std::abs(v) <= 180.0; }))
    throw Error("region distance field: the grid has a value outside [-180, 180] degrees");
  f.grid_ = std::move(grid);
  return f;
}

void RegionDistanceField::validate_and_place_border(const RegionDistanceFieldOptions& options) {
  if (!(bin_deg_ > 0.0) || zeta_bins_ <= 0 || omega_bins_ <= 0 || std::abs(zeta_bins_ * bin_deg_ - 180.0) > 1e-9 * 180.0 ||
      std::abs(omega_bins_ * bin_deg_ - 360.0) > 1e-9 * 360.0)
    throw Error("region distance field: the grid must be 180/bin x 360/bin cells");
  if (inside_.size() != static_cast<size_t>(zeta_bins_) * omega_bins_)
    throw Error("region distance field: the mask has " + std::to_string(inside_.size()) + " cells, expected " +
                std::to_string(zeta_bins_ * omega_bins_));
  if (std::none_of(inside_.begin(), inside_.end(), [](std::uint8_t c) { return c != 0; }))
    throw Error("region distance field: the region is empty");
  if (options.face_resolution < 8 || options.face_resolution > 1024)
    throw Error("region distance field: face resolution must be in [8, 1024]");
  if (!(options.border_spacing_deg > 0.0) || options.border_spacing_deg > 10.0)
    throw Error("region distance field: border spacing must be in (0, 10] degrees");
  options_ = options;
  n_ = options.face_resolution;
  m_ = n_ + 2 * kPad;
  h_ = 2.0 / n_;
  blend_ = 2.0 * h_;

  // 1. Border points.
  border_.clear();
  const double spacing = options.border_spacing_deg;
  auto in = [&](int z, int w) { return inside_[static_cast<size_t>(z) * omega_bins_ + ((w % omega_bins_) + omega_bins_) % omega_bins_] != 0; };
  for (int z = 0; z < zeta_bins_; ++z) {
    for (int w = 0; w < omega_bins_; ++w) {
      // Edge at constant omega = (w + 1) * bin between columns w and w + 1, zeta over the row.
      if (in(z, w) != in(z, w + 1)) {
        const int k = std::max(1, static_cast<int>(std::ceil(bin_deg_ / spacing)));
        for (int q = 0; q <= k; ++q)
          border_.push_back(direction_from_vector_torsion((z + q / double(k)) * bin_deg_, (w + 1) * bin_deg_));
      }
      // Edge at constant zeta = (z + 1) * bin between rows z and z + 1, omega over the column.
      if (z + 1 < zeta_bins_ && in(z, w) != in(z + 1, w)) {
        const double zeta = (z + 1) * bin_deg_;
        const double length = bin_deg_ * std::sin(zeta / kDegPerRad);
        const int k = std::max(1, static_cast<int>(std::ceil(length / spacing)));
        for (int q = 0; q <= k; ++q) border_.push_back(direction_from_vector_torsion(zeta, (w + q / double(k)) * bin_deg_));
      }
    }
  }
}

bool RegionDistanceField::mask_contains(double zeta_deg, double omega_deg) const {
  if (inside_.empty() || !std::isfinite(zeta_deg) || !std::isfinite(omega_deg)) return false;
  const int z = std::clamp(static_cast<int>(std::floor(zeta_deg / bin_deg_)), 0, zeta_bins_ - 1);
  int w = static_cast<int>(std::floor(omega_deg / bin_deg_)) % omega_bins_;
  if (w < 0) w += omega_bins_;
  return inside_[static_cast<size_t>(z) * omega_bins_ + w] != 0;
}

bool RegionDistanceField::mask_contains(const Eigen::Vector3d& u) const {
  double zeta, omega;
  vector_torsion_from_direction(u, zeta, omega);
  return mask_contains(zeta, omega);
}

double RegionDistanceField::reference_signed_distance_deg(const Eigen::Vector3d& u) const {
  const Eigen::Vector3d d = u.normalized();
  if (border_.empty()) return -180.0;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& p : border_) best = std::min(best, angle_deg(d, p));
  return mask_contains(d) ? -best : best;
}

void RegionDistanceField::build_grid() {
  grid_.assign(static_cast<size_t>(6) * m_ * m_, -180.0);
  if (border_.empty()) return;  // every cell inside: a constant field, the penalty is 0 everywhere

  // 2. Texels of the unpadded cube map and their neighbours.
  const int texels = 6 * n_ * n_;
  auto index = [&](int face, int i, int j) { return (face * n_ + j) * n_ + i; };
  auto centre = [&](int i) { return -1.0 + (i + 0.5) * h_; };
  auto texel_of = [&](const Eigen::Vector3d& d) {
    int a = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(d[k]) > std::abs(d[a])) a = k;
    const int face = 2 * a + (d[a] < 0.0 ? 1 : 0);
    const double axial = std::abs(d[a]);
    const double s = d[(a + 1) % 3] / axial, t = d[(a + 2) % 3] / axial;
    const int i = std::clamp(static_cast<int>(std::floor((s + 1.0) / h_)), 0, n_ - 1);
    const int j = std::clamp(static_cast<int>(std::floor((t + 1.0) / h_)), 0, n_ - 1);
    return index(face, i, j);
  };
  std::vector<Eigen::Vector3d> dir(texels);
  std::vector<std::array<int, 8>> neighbours(texels);
  for (int face = 0; face < 6; ++face)
    for (int j = 0; j < n_; ++j)
      for (int i = 0; i < n_; ++i) {
        const int id = index(face, i, j);
        dir[id] = face_direction(face, centre(i), centre(j));
        int k = 0;
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            if (di == 0 && dj == 0) continue;
            const int nb = texel_of(face_direction(face, centre(i + di), centre(j + dj)));
            neighbours[id][k++] = nb == id ? -1 : nb;
          }
      }

  // Seeds, then Dijkstra with vector propagation (each texel keeps its nearest border point). Distances
  // are compared as 1 - cos(angle), monotone in the angle and cheap; angles are taken at the end.
  auto gap = [&](const Eigen::Vector3d& d, int p) { return 1.0 - d.dot(border_[p]); };
  std::vector<double> best(texels, std::numeric_limits<double>::infinity());
  std::vector<int> seed(texels, -1);
  for (int p = 0; p < static_cast<int>(border_.size()); ++p) {
    const int id = texel_of(border_[p]);
    const double g = gap(dir[id], p);
    if (g < best[id]) best[id] = g, seed[id] = p;
  }
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (int id = 0; id < texels; ++id)
    if (seed[id] >= 0) queue.push({best[id], id});
  while (!queue.empty()) {
    const auto [g, id] = queue.top();
    queue.pop();
    if (g > best[id]) continue;
    for (int nb : neighbours[id]) {
      if (nb < 0) continue;
      const double gn = gap(dir[nb], seed[id]);
      if (gn < best[nb]) {
        best[nb] = gn;
        seed[nb] = seed[id];
        queue.push({gn, nb});
      }
    }
  }
  // Candidate seeds around a texel: its own and those of its neighbours and their neighbours.
  auto nearest_around = [&](int id, const Eigen::Vector3d& d) {
    double b = std::numeric_limits<double>::infinity();
    int s = -1;
    auto consider = [&](int t) {
      if (t < 0 || seed[t] < 0 || seed[t] == s) return;
      const double g = gap(d, seed[t]);
      if (g < b) b = g, s = seed[t];
    };
    consider(id);
    for (int nb : neighbours[id]) {
      consider(nb);
      if (nb >= 0)
        for (int nb2 : neighbours[nb]) consider(nb2);
    }
    return std::pair<double, int>(b, s);
  };
  for (int pass = 0; pass < 2; ++pass)
    for (int id = 0; id < texels; ++id) {
      const auto [b, s] = nearest_around(id, dir[id]);
      if (b < best[id]) best[id] = b, seed[id] = s;
    }

  // 3. and 4. The padded face grids with signs.
  for (int face = 0; face < 6; ++face)
    for (int j = 0; j < m_; ++j)
      for (int i = 0; i < m_; ++i) {
        const Eigen::Vector3d d = face_direction(face, centre(i - kPad), centre(j - kPad));
        const int s = nearest_around(texel_of(d), d).second;
        // Every texel has a seed (the texel graph is connected and the border is not empty); the
        // brute-force fallback only guards the invariant.
        const double dist = s >= 0 ? angle_deg(d, border_[s]) : std::abs(reference_signed_distance_deg(d));
        grid_[(static_cast<size_t>(face) * m_ + j) * m_ + i] = mask_contains(d) ? -dist : dist;
      }
}

ceres::CostFunction* RegionPenaltyCost::Create(std::shared_ptr<const RegionDistanceField> field, double weight,
                                               const RegionPenaltyOptions& options) {
  if (!field || field->empty()) throw Error("region penalty: no distance field");
  if (!(weight >= 0.0) || !std::isfinite(weight)) throw Error("region penalty: the weight must be finite and >= 0");
  if (!(options.softness_deg >= 0.0) || !std::isfinite(options.margin_deg) ||
      !(options.fade_begin_deg >= 0.0 && options.fade_end_deg > options.fade_begin_deg && options.fade_end_deg <= 90.0))
    throw Error("region penalty: bad options (softness >= 0, 0 <= fade begin < fade end <= 90)");
  return new ceres::AutoDiffCostFunction<RegionPenaltyCost, 1, 3, 3, 3, 3>(
      new RegionPenaltyCost(std::move(field), weight, options));
}

RegionPenaltyOptions calibrated_penalty_options(const RestCalibration& calibration, std::size_t k, RegionPenaltyOptions base) {
  if (k < calibration.calibrated.size() && calibration.calibrated[k]) base.canonical_from_rig_frame = calibration.canonical_from_rig[k];
  else if (k < calibration.shifted.size() && calibration.shifted[k]) base.zeta_shift_deg = calibration.zeta_shift_deg[k];
  return base;
}

}  // namespace vtmotion
