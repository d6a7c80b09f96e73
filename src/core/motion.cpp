#include "vtmotion/motion.hpp"

#include <charconv>
#include <cstring>
#include <string>

#include "vtmotion/error.hpp"

namespace vtmotion {

namespace {
bool parse_int(const char* b, const char* e, int& out) {
  if (b == e) return false;
  auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}
}  // namespace

FrameRange parse_frame_range(const char* text, bool allow_step) {
  const std::string s(text);
  FrameRange r;
  const auto c1 = s.find(':');
  if (c1 == std::string::npos) throw Error("frame range '" + s + "' must be A:B" + (allow_step ? "[:STEP]" : ""));
  const auto c2 = s.find(':', c1 + 1);
  const char* p = s.c_str();
  const char* a_end = p + c1;
  const char* b_beg = a_end + 1;
  const char* b_end = c2 == std::string::npos ? p + s.size() : p + c2;
  if (a_end != p && !parse_int(p, a_end, r.begin)) throw Error("bad start frame in '" + s + "'");
  if (b_end != b_beg && !parse_int(b_beg, b_end, r.end)) throw Error("bad end frame in '" + s + "'");
  if (c2 != std::string::npos) {
    if (!allow_step) throw Error("frame range '" + s + "' takes no step here");
    if (!parse_int(b_end + 1, p + s.size(), r.step) || r.step <= 0) throw Error("bad step in '" + s + "' (must be a positive integer)");
  }
  if (r.begin < 0 || (r.end < 0 && b_end != b_beg)) throw Error("frames are numbered from 0: '" + s + "'");
  return r;
}

FrameRange resolve(const FrameRange& r, int frame_count) {
  FrameRange out = r;
  if (out.end < 0 || out.end > frame_count) out.end = r.end < 0 ? frame_count : frame_count;
  if (r.end > frame_count) throw Error("frame range ends at " + std::to_string(r.end) + " but the motion has " + std::to_string(frame_count) + " frames");
  if (out.begin >= out.end) throw Error("frame range [" + std::to_string(out.begin) + ", " + std::to_string(out.end) + ") is empty (the motion has " + std::to_string(frame_count) + " frames)");
  if (out.step <= 0) out.step = 1;
  return out;
}

}  // namespace vtmotion
