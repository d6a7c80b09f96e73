#pragma once
// Command-line argument checks with short messages, and the usage error (exit code 2).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <string>

#include "vtmotion/error.hpp"
#include "vtmotion/motion.hpp"

namespace vtmotion::cli {

// Bad usage found after CLI11's parsing (a malformed --frames, --order, ...): main exits with code 2.
class UsageError : public Error {
 public:
  using Error::Error;
};

// A number in [lo, hi] (either end may be infinite); the message names the bounds briefly
// ("must be 0 or more, not -1"), where CLI11's Range prints DBL_MAX in full.
inline CLI::Validator number_in(double lo, double hi) {
  const std::string desc = std::isinf(hi) ? fmt::format("NUMBER >= {:g}", lo) : fmt::format("NUMBER in [{:g}, {:g}]", lo, hi);
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(text, v) || std::isnan(v)) return "'" + text + "' is not a number";
        if (v >= lo && v <= hi) return {};
        if (std::isinf(hi)) return fmt::format("must be {:g} or more, not {}", lo, text);
        return fmt::format("must be between {:g} and {:g}, not {}", lo, hi, text);
      },
      desc);
}
inline CLI::Validator non_negative() { return number_in(0.0, std::numeric_limits<double>::infinity()); }

// --frames text; a malformed range is a usage error naming the option.
inline FrameRange frame_range_argument(const std::string& text, bool allow_step) {
  try {
    return parse_frame_range(text.c_str(), allow_step);
  } catch (const Error& e) {
    throw UsageError(std::string("--frames: ") + e.what());
  }
}

}  // namespace vtmotion::cli
