// Tolerances of feasible regions: widening a region's core and fitting the widening by
// leave-one-subject-out (region_model.hpp, constraints/README.md "Tolerance").
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "vtmotion/error.hpp"
#include "vtmotion/region_model.hpp"

namespace vtmotion {

namespace {

constexpr int kFar = std::numeric_limits<int>::max() / 4;

// Per row, the circular distance in columns from every cell to the nearest inside cell of the same row
// (kFar for a row without inside cells).
std::vector<int> row_distances(const std::vector<std::uint8_t>& inside, int zb, int ob) {
  std::vector<int> d(inside.size(), kFar);
  for (int z = 0; z < zb; ++z) {
    const std::size_t row = static_cast<std::size_t>(z) * ob;
    int last = -1, next = -1;  // positions on the circle unrolled twice
    for (int i = 0; i < 2 * ob; ++i) {
      const int w = i % ob;
      if (inside[row + w]) last = i;
      if (last >= 0) d[row + w] = std::min(d[row + w], i - last);
    }
    for (int i = 2 * ob - 1; i >= 0; --i) {
      const int w = i % ob;
      if (inside[row + w]) next = i;
      if (next >= 0) d[row + w] = std::min(d[row + w], next - i);
    }
  }
  return d;
}

// m_k[cell] = min over rows within k of the cell's row of the row distance, updated from m_{k-1}.
void extend_rows(const std::vector<int>& row_dist, std::vector<int>& m, int zb, int ob, int k) {
  for (int z = 0; z < zb; ++z)
    for (int dz : {-k, k}) {
      const int r = z + dz;
      if (r < 0 || r >= zb) continue;
      const std::size_t a = static_cast<std::size_t>(z) * ob, b = static_cast<std::size_t>(r) * ob;
      for (int w = 0; w < ob; ++w) m[a + w] = std::min(m[a + w], row_dist[b + w]);
    }
}

}  // namespace

std::vector<std::uint8_t> widen_region(const std::vector<std::uint8_t>& inside, int zeta_bins, int omega_bins, int zeta_cells,
                                       int omega_cells) {
  if (inside.size() != static_cast<std::size_t>(zeta_bins) * omega_bins) throw Error("widen_region: mask of the wrong size");
  if (zeta_cells < 0 || omega_cells < 0) throw Error("widen_region: negative widening");
  const std::vector<int> rd = row_distances(inside, zeta_bins, omega_bins);
  std::vector<int> m = rd;
  for (int k = 1; k <= std::min(zeta_cells, zeta_bins); ++k) extend_rows(rd, m, zeta_bins, omega_bins, k);
  std::vector<std::uint8_t> out(inside.size(), 0);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = m[i] <= omega_cells ? 1 : 0;
  return out;
}

ToleranceFitResult fit_region_tolerance(const std::vector<std::vector<std::uint64_t>>& subject_counts, const RegionModel& grid,
                                        const FeasibleRegionOptions& region, const ToleranceFitOptions& options) {
  if (!(options.share > 0.0 && options.share <= 1.0) || !(options.subject_share > 0.0 && options.subject_share <= 1.0))
    throw Error("tolerance fit: share and subject share must be in (0, 1]");
  if (!(options.max_zeta_deg >= 0.0) || !(options.max_omega_deg >= 0.0)) throw Error("tolerance fit: negative search limit");
  const int zb = grid.zeta_bins(), ob = grid.omega_bins();
  const std::size_t n = static_cast<std::size_t>(zb) * ob;
  const int kz_max = std::min(zb, static_cast<int>(std::floor(options.max_zeta_deg / grid.bin_deg() + 1e-9)));
  const int kw_max = std::min(ob / 2, static_cast<int>(std::floor(options.max_omega_deg / grid.bin_deg() + 1e-9)));
  FeasibleRegionOptions core_options = region;
  core_options.tolerance = false;

  ToleranceFitResult result;
  std::vector<std::uint64_t> pooled(n, 0);
  std::vector<std::size_t> people;
  for (std::size_t s = 0; s < subject_counts.size(); ++s) {
    if (subject_counts[s].size() != n) throw Error("tolerance fit: a histogram does not match the grid");
    std::uint64_t t = 0;
    for (std::size_t i = 0; i < n; ++i) {
      pooled[i] += subject_counts[s][i];
      t += subject_counts[s][i];
    }
    if (t > 0) people.push_back(s);
  }
  result.subjects = static_cast<int>(people.size());
  JointHistogram all;
  all.counts = pooled;
  if (std::all_of(pooled.begin(), pooled.end(), [](std::uint64_t c) { return c == 0; })) return result;
  const FeasibleRegion full(all, grid, core_options);
  result.core_share_of_sphere = result.share_of_sphere = full.share_of_sphere();
  if (static_cast<int>(people.size()) < options.min_subjects) return result;

  // area[k][t]: solid angle of the full core widened by (k rows, t columns).
  const int kw_count = kw_max + 1;
  std::vector<double> area(static_cast<std::size_t>(kz_max + 1) * kw_count, 0.0);
  {
    const std::vector<int> rd = row_distances(full.inside(), zb, ob);
    std::vector<int> m = rd;
    for (int k = 0; k <= kz_max; ++k) {
      if (k > 0) extend_rows(rd, m, zb, ob, k);
      double* a = &area[static_cast<std::size_t>(k) * kw_count];
      for (int z = 0; z < zb; ++z) {
        const double cell = cell_area_sr(grid.bin_deg(), z);
        for (int w = 0; w < ob; ++w) {
          const int d = m[static_cast<std::size_t>(z) * ob + w];
          if (d <= kw_max) a[d] += cell;
        }
      }
      for (int t = 1; t < kw_count; ++t) a[t] += a[t - 1];
    }
  }
  // reached[k][t]: people with at least `share` of their counts inside the others' widened core.
  std::vector<int> reached(area.size(), 0);
  std::vector<double> covered(area.size());
  for (std::size_t s : people) {
    JointHistogram others;
    others.counts.resize(n);
    std::uint64_t own_total = 0;
    for (std::size_t i = 0; i < n; ++i) {
      others.counts[i] = pooled[i] - subject_counts[s][i];
      own_total += subject_counts[s][i];
    }
    if (others.total() == 0) continue;
    const FeasibleRegion loo(others, grid, core_options);
    const std::vector<int> rd = row_distances(loo.inside(), zb, ob);
    std::vector<int> m = rd;
    std::fill(covered.begin(), covered.end(), 0.0);
    for (int k = 0; k <= kz_max; ++k) {
      if (k > 0) extend_rows(rd, m, zb, ob, k);
      double* c = &covered[static_cast<std::size_t>(k) * kw_count];
      for (std::size_t i = 0; i < n; ++i) {
        const std::uint64_t cnt = subject_counts[s][i];
        if (cnt == 0) continue;
        if (m[i] <= kw_max) c[m[i]] += static_cast<double>(cnt);
      }
      for (int t = 1; t < kw_count; ++t) c[t] += c[t - 1];
    }
    const double need = options.share * static_cast<double>(own_total) * (1.0 - 1e-12);
    for (std::size_t i = 0; i < covered.size(); ++i)
      if (covered[i] >= need) ++reached[i];
  }
  const int required = static_cast<int>(std::ceil(options.subject_share * static_cast<double>(people.size()) - 1e-9));
  std::size_t best = area.size() - 1;
  bool found = false;
  for (std::size_t i = 0; i < area.size(); ++i) {
    if (reached[i] < required) continue;
    const int k = static_cast<int>(i / kw_count), t = static_cast<int>(i % kw_count);
    const int bk = static_cast<int>(best / kw_count), bt = static_cast<int>(best % kw_count);
    if (!found || area[i] < area[best] * (1.0 - 1e-12) ||
        (std::abs(area[i] - area[best]) <= 1e-12 * area[best] && k + t < bk + bt)) {
      best = i;
      found = true;
    }
  }
  result.tolerance.zeta_deg = static_cast<double>(best / kw_count) * grid.bin_deg();
  result.tolerance.omega_deg = static_cast<double>(best % kw_count) * grid.bin_deg();
  result.subjects_reached = reached[best];
  result.share_of_sphere = area[best] / (4.0 * M_PI);
  return result;
}

std::vector<ToleranceFitResult> fit_model_tolerances(RegionModel& pooled, const std::vector<RegionModel>& per_subject,
                                                     const std::vector<std::string>& subject_names,
                                                     const FeasibleRegionOptions& region, const ToleranceFitOptions& options) {
  if (per_subject.size() != subject_names.size()) throw Error("tolerance fit: one name per subject model");
  std::vector<ToleranceFitResult> out;
  for (JointHistogram& h : pooled.joints) {
    std::vector<std::vector<std::uint64_t>> counts;
    for (const RegionModel& m : per_subject) {
      if (m.zeta_bins() != pooled.zeta_bins()) throw Error("tolerance fit: subject models of another bin size");
      const JointHistogram* sh = m.find(h.joint);
      if (sh) counts.push_back(sh->counts);
    }
    ToleranceFitResult r = fit_region_tolerance(counts, pooled, region, options);
    h.tolerance = r.tolerance;
    out.push_back(r);
  }
  pooled.tolerance_fit.method = kToleranceMethod;
  pooled.tolerance_fit.share = options.share;
  pooled.tolerance_fit.subject_share = options.subject_share;
  pooled.tolerance_fit.mass = region.mass;
  pooled.tolerance_fit.smoothing_deg = region.smoothing_deg;
  pooled.tolerance_fit.subjects = subject_names;
  return out;
}

}  // namespace vtmotion
