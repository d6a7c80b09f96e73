// Feasible regions: smoothing on the sphere, highest-density cell sets, distances on the sphere.
// The definitions are documented in constraints/README.md ("Feasible regions").
#include <algorithm>
#include <cmath>
#include <numeric>

#include "vtmotion/error.hpp"
#include "vtmotion/region_model.hpp"

namespace vtmotion {

namespace {
constexpr double kDegToRad = M_PI / 180.0;
constexpr double kRadToDeg = 180.0 / M_PI;
}  // namespace

double cell_area_sr(double bin_deg, int zeta_row) {
  const double a = zeta_row * bin_deg * kDegToRad, b = (zeta_row + 1) * bin_deg * kDegToRad;
  // cos(a) - cos(b) = 2 sin((a+b)/2) sin((b-a)/2), accurate for thin rows.
  return bin_deg * kDegToRad * 2.0 * std::sin(0.5 * (a + b)) * std::sin(0.5 * (b - a));
}

double angular_distance_deg(double zeta1_deg, double omega1_deg, double zeta2_deg, double omega2_deg) {
  const double z1 = zeta1_deg * kDegToRad, z2 = zeta2_deg * kDegToRad;
  const double dz = std::sin(0.5 * (z2 - z1));
  const double dw = std::sin(0.5 * (omega2_deg - omega1_deg) * kDegToRad);
  const double h = std::clamp(dz * dz + std::sin(z1) * std::sin(z2) * dw * dw, 0.0, 1.0);
  return 2.0 * std::atan2(std::sqrt(h), std::sqrt(1.0 - h)) * kRadToDeg;
}

std::vector<double> smooth_on_sphere(const std::vector<std::uint64_t>& counts, double bin_deg, double sigma_deg) {
  const RegionModel grid(bin_deg);  // validates the bin size
  const int zb = grid.zeta_bins(), wb = grid.omega_bins();
  if (counts.size() != static_cast<std::size_t>(zb) * wb)
    throw Error("histogram has " + std::to_string(counts.size()) + " cells, expected " + std::to_string(zb * wb));
  if (!std::isfinite(sigma_deg)) throw Error("smoothing must be a finite angle");
  std::vector<double> out(counts.size(), 0.0);
  if (sigma_deg <= 0.0) {
    for (std::size_t i = 0; i < counts.size(); ++i) out[i] = static_cast<double>(counts[i]);
    return out;
  }
  const double cutoff = 3.0 * sigma_deg;
  const double inv2s2 = 1.0 / (2.0 * sigma_deg * sigma_deg);
  struct Tap {
    int row;
    int dw;
    double weight;
  };
  std::vector<Tap> taps;
  std::vector<double> area(zb);
  for (int z = 0; z < zb; ++z) area[z] = cell_area_sr(bin_deg, z);
  for (int zs = 0; zs < zb; ++zs) {
    bool row_has_counts = false;
    for (int w = 0; w < wb && !row_has_counts; ++w) row_has_counts = counts[static_cast<std::size_t>(zs) * wb + w] != 0;
    if (!row_has_counts) continue;
    // Kernel taps of a source cell in row zs (the same for every column: the grid is symmetric in omega).
    taps.clear();
    const double zeta_s = (zs + 0.5) * bin_deg;
    double sum = 0.0;
    for (int zt = 0; zt < zb; ++zt) {
      const double zeta_t = (zt + 0.5) * bin_deg;
      if (std::abs(zeta_t - zeta_s) > cutoff) continue;
      // Distance grows with |dw| up to 180 degrees: walk outwards until beyond the cutoff.
      for (int dw = 0; dw <= wb / 2; ++dw) {
        const double d = angular_distance_deg(zeta_s, 0.0, zeta_t, dw * bin_deg);
        if (d > cutoff) break;
        const double k = std::exp(-d * d * inv2s2) * area[zt];
        taps.push_back({zt, dw, k});
        sum += k;
        if (dw != 0 && dw != wb - dw) {
          taps.push_back({zt, -dw, k});
          sum += k;
        }
      }
    }
    for (auto& t : taps) t.weight /= sum;
    for (int ws = 0; ws < wb; ++ws) {
      const std::uint64_t c = counts[static_cast<std::size_t>(zs) * wb + ws];
      if (c == 0) continue;
      const double cd = static_cast<double>(c);
      for (const Tap& t : taps) {
        int w = ws + t.dw;
        if (w < 0) w += wb;
        if (w >= wb) w -= wb;
        out[static_cast<std::size_t>(t.row) * wb + w] += cd * t.weight;
      }
    }
  }
  return out;
}

FeasibleRegion::FeasibleRegion(const JointHistogram& h, const RegionModel& model, const FeasibleRegionOptions& options)
    : zeta_bins_(model.zeta_bins()), omega_bins_(model.omega_bins()), bin_deg_(model.bin_deg()) {
  if (!(options.mass > 0.0 && options.mass <= 1.0)) throw Error("region mass must be in (0, 1]");
  if (!(options.smoothing_deg >= 0.0)) throw Error("smoothing must be >= 0 degrees");
  const std::size_t n = static_cast<std::size_t>(zeta_bins_) * omega_bins_;
  if (h.counts.size() != n)
    throw Error("joint " + h.joint + ": histogram has " + std::to_string(h.counts.size()) + " cells, the model's grid " +
                std::to_string(n));
  smoothed_ = smooth_on_sphere(h.counts, bin_deg_, options.smoothing_deg);
  inside_.assign(n, 0);
  mass_ = std::accumulate(smoothed_.begin(), smoothed_.end(), 0.0);
  std::vector<double> area(zeta_bins_);
  for (int z = 0; z < zeta_bins_; ++z) area[z] = cell_area_sr(bin_deg_, z);
  std::vector<std::uint32_t> order;
  order.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (smoothed_[i] > 0.0) order.push_back(static_cast<std::uint32_t>(i));
  auto density = [&](std::uint32_t i) { return smoothed_[i] / area[i / omega_bins_]; };
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const double da = density(a), db = density(b);
    return da != db ? da > db : a < b;
  });
  threshold_ = 0.0;
  if (!order.empty()) {
    const double target = options.mass * mass_ * (1.0 - 1e-12);
    double cum = 0.0;
    threshold_ = density(order.back());
    for (std::uint32_t i : order) {
      cum += smoothed_[i];
      if (cum >= target) {
        threshold_ = density(i);
        break;
      }
    }
    // Every cell at least as dense as the last one needed (ties at the cut are all kept).
    for (std::uint32_t i : order) {
      if (density(i) < threshold_) break;
      inside_[i] = 1;
      ++inside_count_;
    }
  }
  if (options.tolerance && !h.tolerance.empty()) {
    if (!(h.tolerance.zeta_deg >= 0.0 && h.tolerance.omega_deg >= 0.0 && h.tolerance.zeta_deg <= 180.0 &&
          h.tolerance.omega_deg <= 360.0))
      throw Error("joint " + h.joint + ": tolerance must be in [0, 180] degrees of zeta and [0, 360] of omega");
    tolerance_ = h.tolerance;
    core_ = inside_;
    inside_ = widen_region(core_, zeta_bins_, omega_bins_, static_cast<int>(std::lround(h.tolerance.zeta_deg / bin_deg_)),
                           static_cast<int>(std::lround(h.tolerance.omega_deg / bin_deg_)));
    inside_count_ = static_cast<int>(std::count(inside_.begin(), inside_.end(), std::uint8_t{1}));
  }
  inside_cols_.assign(zeta_bins_, {});
  outside_cols_.assign(zeta_bins_, {});
  for (int z = 0; z < zeta_bins_; ++z)
    for (int w = 0; w < omega_bins_; ++w)
      (inside_[static_cast<std::size_t>(z) * omega_bins_ + w] ? inside_cols_ : outside_cols_)[z].push_back(w);
}

bool FeasibleRegion::contains(double zeta_deg, double omega_deg) const {
  if (inside_.empty() || std::isnan(zeta_deg)) return false;
  const double z = std::clamp(zeta_deg, 0.0, 180.0);
  int row = std::min(static_cast<int>(z / bin_deg_), zeta_bins_ - 1);
  if (!std::isfinite(omega_deg)) return !inside_cols_[row].empty();  // undefined omega: zeta alone
  double w = std::fmod(omega_deg, 360.0);
  if (w < 0) w += 360.0;
  int col = static_cast<int>(w / bin_deg_);
  if (col >= omega_bins_) col -= omega_bins_;
  return inside_[static_cast<std::size_t>(row) * omega_bins_ + col] != 0;
}

double FeasibleRegion::nearest_deg(double zeta_deg, double omega_deg, bool want_inside) const {
  const auto& cols = want_inside ? inside_cols_ : outside_cols_;
  double zeta = std::clamp(zeta_deg, 0.0, 180.0);
  double omega = omega_deg;
  const int own_row = std::min(static_cast<int>(zeta / bin_deg_), zeta_bins_ - 1);
  if (!std::isfinite(omega)) {  // on the axis: the pole (omega irrelevant there)
    zeta = own_row == 0 ? 0.0 : 180.0;
    omega = 0.0;
  }
  omega = std::fmod(omega, 360.0);
  if (omega < 0) omega += 360.0;
  const double t = omega / bin_deg_ - 0.5;  // position in column-centre units
  double best = std::numeric_limits<double>::infinity();
  auto visit = [&](int row) {
    const auto& c = cols[row];
    if (c.empty()) return;
    const double zc = (row + 0.5) * bin_deg_;
    // The nearest column on the circle is next to the insertion point of t (the distance within a row
    // grows with the omega difference).
    auto it = std::lower_bound(c.begin(), c.end(), t, [](int col, double v) { return col < v; });
    const int hi = it == c.end() ? c.front() : *it;
    const int lo = it == c.begin() ? c.back() : *(it - 1);
    for (int col : {lo, hi}) best = std::min(best, angular_distance_deg(zeta, omega, zc, (col + 0.5) * bin_deg_));
  };
  visit(own_row);
  for (int k = 1; k < zeta_bins_; ++k) {
    const int up = own_row - k, down = own_row + k;
    const double bound_up = up >= 0 ? zeta - (up + 0.5) * bin_deg_ : std::numeric_limits<double>::infinity();
    const double bound_down = down < zeta_bins_ ? (down + 0.5) * bin_deg_ - zeta : std::numeric_limits<double>::infinity();
    if (std::min(bound_up, bound_down) >= best) break;  // colatitude difference bounds the distance
    if (bound_up < best) visit(up);
    if (bound_down < best) visit(down);
  }
  return best;
}

double FeasibleRegion::distance_outside_deg(double zeta_deg, double omega_deg) const {
  if (std::isnan(zeta_deg)) return std::numeric_limits<double>::quiet_NaN();
  if (inside_count_ == 0) return std::numeric_limits<double>::infinity();
  if (contains(zeta_deg, omega_deg)) return 0.0;
  if (!std::isfinite(omega_deg)) {
    // Undefined omega (the pole, or a frame below kUndefinedFrameDeg): the distance along the meridian to
    // the nearest zeta row holding an inside cell, which is the distance at the most favourable omega.
    const double z = std::clamp(zeta_deg, 0.0, 180.0);
    double best = std::numeric_limits<double>::infinity();
    for (int row = 0; row < zeta_bins_; ++row)
      if (!inside_cols_[row].empty()) best = std::min(best, std::abs(z - (row + 0.5) * bin_deg_));
    return std::max(0.0, best - 0.5 * bin_deg_);
  }
  return std::max(0.0, nearest_deg(zeta_deg, omega_deg, true) - 0.5 * bin_deg_);
}

double FeasibleRegion::signed_distance_deg(double zeta_deg, double omega_deg) const {
  const double out = distance_outside_deg(zeta_deg, omega_deg);
  if (!(out == 0.0)) return out;
  if (!contains(zeta_deg, omega_deg)) return 0.0;
  if (inside_count_ == zeta_bins_ * omega_bins_) return -std::numeric_limits<double>::infinity();
  return -std::max(0.0, nearest_deg(zeta_deg, omega_deg, false) - 0.5 * bin_deg_);
}

double FeasibleRegion::share_of_square() const {
  if (inside_.empty()) return 0.0;
  return static_cast<double>(inside_count_) / static_cast<double>(inside_.size());
}

double FeasibleRegion::core_share_of_sphere() const {
  const std::vector<std::uint8_t>& core = core_inside();
  double a = 0.0;
  for (int z = 0; z < zeta_bins_; ++z) {
    int n = 0;
    for (int w = 0; w < omega_bins_; ++w) n += core[static_cast<std::size_t>(z) * omega_bins_ + w] != 0;
    a += cell_area_sr(bin_deg_, z) * n;
  }
  return a / (4.0 * M_PI);
}

double FeasibleRegion::share_of_sphere() const {
  double a = 0.0;
  for (int z = 0; z < zeta_bins_; ++z) a += cell_area_sr(bin_deg_, z) * static_cast<double>(inside_cols_.empty() ? 0 : inside_cols_[z].size());
  return a / (4.0 * M_PI);
}

}  // namespace vtmotion
