#pragma once
// Helpers shared by the metrics sources (not public).
#include <cstdio>
#include <sstream>
#include <string>

namespace vtmotion::metrics_detail {

// Concatenates anything an ostream prints (numbers with up to 6 significant digits).
template <typename... Args>
std::string cat(const Args&... args) {
  std::ostringstream s;
  (s << ... << args);
  return s.str();
}

// A number with a fixed count of decimals.
inline std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace vtmotion::metrics_detail

#include <Eigen/Core>
#include <vector>

#include "vtmotion/metrics.hpp"

namespace vtmotion::metrics_detail {

// A source time as a pair of frames: (1 - a) * frame i + a * frame i + 1 (i + 1 clamped to the last).
struct SourceSample {
  int i = 0;
  double a = 0;
  int nearest() const { return a < 0.5 ? i : i + 1; }
};
SourceSample sample_at(const MeasuredMotion& source, double seconds);
Eigen::Vector3d position_at(const MeasuredMotion& source, const SourceSample& s, int joint);

// The output frames [first, last] compared with the source, and where each falls in the source.
struct TimeBase {
  double offset = 0;
  int first = 0, last = -1;
  std::vector<SourceSample> samples;  // one per compared output frame
  int count() const { return last - first + 1; }
};
TimeBase time_base(const MeasuredMotion& source, const MeasuredMotion& output, double offset);

}  // namespace vtmotion::metrics_detail
