// libFuzzer target for the ASF/AMC reader.
// The input is "ASF text" NUL "AMC text" (no NUL: the whole input is the ASF and the AMC is
// empty). parse_asf, then parse_amc with that skeleton: each either succeeds or throws
// ParseError. A motion that parses is checked for consistency and must survive write_bvh and
// parse_bvh.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "vtmotion/asf_amc.hpp"
#include "vtmotion/bvh.hpp"

namespace {

[[noreturn]] void fail(const char* what, const std::string& detail = {}) {
  std::fprintf(stderr, "fuzz_asf_amc invariant broken: %s %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const size_t sep = input.find('\0');
  const std::string_view asf_text = input.substr(0, sep);
  const std::string_view amc_text = sep == std::string_view::npos ? std::string_view() : input.substr(sep + 1);

  vtmotion::AsfSkeleton asf;
  try {
    asf = vtmotion::parse_asf(asf_text, "fuzz.asf");
  } catch (const vtmotion::ParseError&) {
    return 0;
  }
  for (size_t i = 0; i < asf.bones.size(); ++i)
    if (asf.bones[i].parent >= static_cast<int>(i)) fail("ASF bone parent not before the bone");

  vtmotion::MotionFile m;
  try {
    m = vtmotion::parse_amc(asf, amc_text, "fuzz.amc");
  } catch (const vtmotion::ParseError&) {
    return 0;
  }
  if (m.motion.channel_count != m.skeleton.channel_count()) fail("motion channel_count != skeleton channel_count");
  if (m.motion.values.size() != static_cast<size_t>(m.motion.frame_count) * static_cast<size_t>(m.motion.channel_count))
    fail("values size != frames * channels");
  for (double v : m.motion.values)
    if (!std::isfinite(v)) fail("non-finite value in AMC motion");
  if (m.skeleton.joint_count() == 0) return 0;

  std::string written;
  try {
    written = vtmotion::write_bvh(m.skeleton, m.motion);
  } catch (const std::exception& e) {
    fail("write_bvh threw on an ASF/AMC motion:", e.what());
  }
  try {
    const auto again = vtmotion::parse_bvh(written, "amc.bvh");
    if (again.motion.frame_count != m.motion.frame_count) fail("frame count changed through BVH");
  } catch (const vtmotion::ParseError& e) {
    fail("BVH written from ASF/AMC does not parse:", e.what());
  }
  return 0;
}
