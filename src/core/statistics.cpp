#include "vtmotion/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vtmotion {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(q, 0.0, 100.0) / 100.0 * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  if (i + 1 >= v.size()) return v.back();
  const double a = pos - static_cast<double>(i);
  return v[i] + a * (v[i + 1] - v[i]);
}

}  // namespace vtmotion
