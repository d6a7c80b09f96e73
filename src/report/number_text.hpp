#pragma once
// Numbers as text for the reports of this folder (internal).
#include <cstdio>
#include <string>

namespace vtmotion::report_detail {

// "12.34%" for a share of 0.1234.
inline std::string percent(double share, int decimals = 2) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f%%", decimals, 100.0 * share);
  return buf;
}
// "3.14" for 3.14159 with 2 decimals.
inline std::string fixed(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace vtmotion::report_detail
