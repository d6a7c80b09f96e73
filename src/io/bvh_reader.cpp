#include <cstdint>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <unordered_set>

#include "io/text_cursor.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/file_text.hpp"
#include "vtmotion/kinematics.hpp"

namespace vtmotion {

namespace {
using detail::TextCursor;

using detail::iequals;

// Blanks between the numbers of a MOTION row, and what may end a number.
inline bool is_row_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }
inline bool is_row_separator(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// Fast path for the plain decimals that fill MOTION rows ("-30.1003", "0", ".5"): an optional
// sign, digits with at most one '.', at most 19 digits, no exponent, followed by a separator or
// the end. The digits form an integer m <= 2^53 and the value is m / 10^f with f <= 22: both are
// exact doubles, so the one IEEE division rounds correctly and the result equals from_chars'
// (Clinger's fast path). Returns the end of the number, or nullptr to use the general path.
inline const char* parse_plain_decimal(const char* s, const char* end, double& out) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                      1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const char* p = s;
  bool negative = false;
  if (*p == '-' || *p == '+') {
    negative = *p == '-';
    ++p;
  }
  // (a second sign, as in "+-5", leaves no digits here and goes to the general path, which rejects it)
  uint64_t m = 0;
  const char* digits_begin = p;
  while (p < end && static_cast<unsigned char>(*p - '0') < 10) m = m * 10 + static_cast<unsigned>(*p++ - '0');
  int count = static_cast<int>(p - digits_begin);
  int fraction = 0;
  if (p < end && *p == '.') {
    const char* f = ++p;
    while (p < end && static_cast<unsigned char>(*p - '0') < 10) m = m * 10 + static_cast<unsigned>(*p++ - '0');
    fraction = static_cast<int>(p - f);
    count += fraction;
  }
  if (count == 0 || count > 19 || (p < end && !is_row_separator(*p))) return nullptr;
  if (m > (uint64_t{1} << 53)) return nullptr;  // fraction <= 19 < 22 holds by the count
  double v = static_cast<double>(m);
  if (fraction > 0) v /= kPow10[fraction];
  out = negative ? -v : v;
  return p;
}

class BvhParser {
 public:
  BvhParser(std::string_view text, const std::string& file, const BvhReadOptions& options)
      : cur_(text, file), file_(file), options_(options) {}

  MotionFile parse() {
    cur_.skip_whitespace();
    if (cur_.at_end()) cur_.fail("empty file: expected HIERARCHY");
    const size_t p = cur_.pos();
    const auto kw = cur_.token();
    if (!iequals(kw, "HIERARCHY")) cur_.fail_at(p, "expected HIERARCHY, found '" + std::string(kw.substr(0, 40)) + "'");
    parse_hierarchy();
    MotionFile out;
    out.source = file_;
    try {
      out.skeleton = Skeleton(std::move(joints_));
    } catch (const Error& e) {
      throw ParseError({file_, 0, 0}, e.what());
    }
    parse_motion(out);
    return out;
  }

 private:
  void parse_hierarchy() {
    for (;;) {
      cur_.skip_whitespace();
      if (cur_.at_end()) cur_.fail("unexpected end of file: missing MOTION");
      const size_t p = cur_.pos();
      const auto kw = cur_.token();
      if (iequals(kw, "ROOT")) {
        parse_joint(-1, 1);
      } else if (iequals(kw, "MOTION")) {
        if (joints_.empty()) cur_.fail_at(p, "MOTION before any ROOT joint");
        return;
      } else if (kw == "}") {
        cur_.fail_at(p, "unbalanced braces: '}' without a matching '{'");
      } else if (iequals(kw, "Frames:") || iequals(kw, "Frames")) {
        cur_.fail_at(p, "missing MOTION before 'Frames:'");
      } else {
        cur_.fail_at(p, "unknown keyword '" + std::string(kw.substr(0, 40)) + "' (expected ROOT or MOTION)");
      }
    }
  }

  // Reads a joint name from the rest of the line; a trailing '{' opens the block.
  std::string read_name(bool& brace_on_line) {
    const size_t p = cur_.pos();
    std::string_view name = cur_.rest_of_line();
    brace_on_line = false;
    if (!name.empty() && name.back() == '{') {
      brace_on_line = true;
      name.remove_suffix(1);
      while (!name.empty() && TextCursor::is_space(name.back())) name.remove_suffix(1);
    }
    if (name.empty()) cur_.fail_at(p, "joint without a name");
    // A brace left in the name ("a{ {", "x { y") would not survive being written and read back.
    if (const size_t b = name.find_first_of("{}"); b != std::string_view::npos)
      cur_.fail_at(static_cast<size_t>(name.data() + b - cur_.text().data()),
                   "joint name '" + std::string(name.substr(0, 40)) + "' contains a brace");
    return std::string(name);
  }

  void expect_open_brace(bool already) {
    if (already) return;
    cur_.skip_whitespace();
    const size_t p = cur_.pos();
    const auto t = cur_.token();
    if (t != "{") {
      if (t.empty()) cur_.fail_at(p, "unexpected end of file: expected '{'");
      cur_.fail_at(p, "expected '{', found '" + std::string(t.substr(0, 40)) + "'");
    }
  }

  Eigen::Vector3d read_vector3(const char* what) {
    Eigen::Vector3d v;
    for (int a = 0; a < 3; ++a) {
      cur_.skip_blanks();
      const size_t p = cur_.pos();
      const auto t = cur_.token();
      if (t.empty()) cur_.fail_at(p, std::string(what) + " needs 3 numbers");
      if (!detail::parse_double(t, v[a])) cur_.fail_at(p, std::string(what) + ": " + detail::bad_number_message(t));
    }
    cur_.skip_blanks();
    if (!cur_.at_line_end()) cur_.fail(std::string(what) + " has more than 3 numbers");
    return v;
  }

  void parse_joint(int parent, int depth) {
    cur_.skip_blanks();
    const size_t name_pos = cur_.pos();  // errors about the joint point at its name
    if (depth > options_.max_depth)
      cur_.fail_at(name_pos, "joints nested deeper than " + std::to_string(options_.max_depth) + " levels");
    if (static_cast<int>(joints_.size()) >= options_.max_joints)
      cur_.fail_at(name_pos, "more than " + std::to_string(options_.max_joints) + " joints");
    bool brace = false;
    Joint j;
    j.name = read_name(brace);
    j.parent = parent;
    if (!names_.insert(j.name).second) cur_.fail_at(name_pos, "duplicate joint name '" + j.name + "'");
    expect_open_brace(brace);
    const int index = static_cast<int>(joints_.size());
    joints_.push_back(std::move(j));
    bool have_offset = false, have_channels = false;
    for (;;) {
      cur_.skip_whitespace();
      if (cur_.at_end()) cur_.fail("unexpected end of file inside joint '" + joints_[index].name + "': missing '}'");
      const size_t p = cur_.pos();
      const auto kw = cur_.token();
      if (kw == "}") {
        if (!have_offset) cur_.fail_at(p, "joint '" + joints_[index].name + "' has no OFFSET");
        return;
      } else if (iequals(kw, "OFFSET")) {
        if (have_offset) cur_.fail_at(p, "second OFFSET in joint '" + joints_[index].name + "'");
        joints_[index].offset = read_vector3("OFFSET");
        have_offset = true;
      } else if (iequals(kw, "CHANNELS")) {
        if (have_channels) cur_.fail_at(p, "second CHANNELS in joint '" + joints_[index].name + "'");
        parse_channels(joints_[index]);
        have_channels = true;
      } else if (iequals(kw, "JOINT")) {
        parse_joint(index, depth + 1);
      } else if (iequals(kw, "End")) {
        const size_t q = cur_.pos();
        std::string_view rest = cur_.rest_of_line();
        bool b = false;
        if (!rest.empty() && rest.back() == '{') {
          b = true;
          rest.remove_suffix(1);
          while (!rest.empty() && TextCursor::is_space(rest.back())) rest.remove_suffix(1);
        }
        if (!iequals(rest, "Site")) cur_.fail_at(q, "expected 'End Site'");
        parse_end_site(joints_[index], b);
      } else if (kw == "{") {
        cur_.fail_at(p, "unbalanced braces: '{' without a joint");
      } else if (iequals(kw, "MOTION") || iequals(kw, "ROOT")) {
        cur_.fail_at(p, "unbalanced braces: " + std::string(kw) + " inside joint '" + joints_[index].name + "' (missing '}')");
      } else {
        cur_.fail_at(p, "unknown keyword '" + std::string(kw.substr(0, 40)) + "' in joint '" + joints_[index].name + "'");
      }
    }
  }

  void parse_end_site(Joint& j, bool brace) {
    expect_open_brace(brace);
    bool have_offset = false;
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    for (;;) {
      cur_.skip_whitespace();
      if (cur_.at_end()) cur_.fail("unexpected end of file inside End Site: missing '}'");
      const size_t p = cur_.pos();
      const auto kw = cur_.token();
      if (kw == "}") break;
      if (iequals(kw, "OFFSET") && !have_offset) {
        offset = read_vector3("OFFSET");
        have_offset = true;
      } else {
        cur_.fail_at(p, "unexpected '" + std::string(kw.substr(0, 40)) + "' in End Site (only OFFSET)");
      }
    }
    j.end_sites.push_back(offset);
  }

  void parse_channels(Joint& j) {
    cur_.skip_blanks();
    const size_t p = cur_.pos();
    const auto t = cur_.token();
    int n = -1;
    auto r = std::from_chars(t.data(), t.data() + t.size(), n);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size() || n < 0)
      cur_.fail_at(p, "CHANNELS needs a count, found '" + std::string(t.substr(0, 40)) + "'");
    if (n > 6) cur_.fail_at(p, "CHANNELS " + std::to_string(n) + ": a joint has at most 6 channels");
    for (int k = 0; k < n; ++k) {
      cur_.skip_blanks();
      const size_t q = cur_.pos();
      const auto name = cur_.token();
      if (name.empty())
        cur_.fail_at(q, "CHANNELS " + std::to_string(n) + " lists only " + std::to_string(k) + " channel names");
      const auto c = parse_channel(name);
      if (!c) cur_.fail_at(q, "unknown channel name '" + std::string(name.substr(0, 40)) + "'");
      for (Channel existing : j.channels)
        if (existing == *c) cur_.fail_at(q, "channel '" + std::string(name) + "' listed twice");
      j.channels.push_back(*c);
    }
    cur_.skip_blanks();
    if (!cur_.at_line_end()) {
      const size_t q = cur_.pos();
      const auto extra = cur_.token();
      cur_.fail_at(q, "CHANNELS " + std::to_string(n) + " is followed by more names than its count ('" + std::string(extra.substr(0, 40)) + "')");
    }
  }

  // Consumes `word` (any case) at the cursor when a blank, ':' or the line end follows it.
  bool consume_word(std::string_view word) {
    if (cur_.remaining() < word.size() || !iequals(std::string_view(cur_.ptr(), word.size()), word)) return false;
    const char* after = cur_.ptr() + word.size();
    if (after != cur_.end_ptr() && *after != ':' && *after != '\n' && !TextCursor::is_space(*after)) return false;
    cur_.skip_to(after);
    return true;
  }
  // Consumes blanks and one ':' ("Frames:", "Frames :"); false when no ':' follows.
  bool consume_colon() {
    cur_.skip_blanks();
    if (cur_.at_line_end() || *cur_.ptr() != ':') return false;
    cur_.skip_to(cur_.ptr() + 1);
    return true;
  }

  void parse_motion(MotionFile& out) {
    // Frames: N ("Frames:168" and "Frames : 168" occur in the wild too)
    cur_.skip_whitespace();
    size_t p = cur_.pos();
    if (!consume_word("Frames")) {
      const auto kw = cur_.peek_token();
      cur_.fail_at(p, kw.empty() ? "missing 'Frames:' after MOTION" : "expected 'Frames:', found '" + std::string(kw.substr(0, 40)) + "'");
    }
    if (!consume_colon()) cur_.fail("expected ':' after Frames");
    cur_.skip_blanks();
    p = cur_.pos();
    auto t = cur_.token();
    long long frames = -1;
    auto r = std::from_chars(t.data(), t.data() + t.size(), frames);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size() || frames < 0)
      cur_.fail_at(p, "Frames: needs a non-negative whole number, found '" + std::string(t.substr(0, 40)) + "'");
    const int channels = out.skeleton.channel_count();
    if (frames > 500'000'000 ||
        (channels > 0 && static_cast<double>(frames) * channels * 2.0 > static_cast<double>(cur_.remaining()) + 16.0))
      cur_.fail_at(p, "Frames: " + std::to_string(frames) + " rows of " + std::to_string(channels) +
                          " values cannot fit in the " + std::to_string(cur_.remaining()) + " bytes left (truncated file?)");
    // Frame Time: T (also "Frame Time:0.0083")
    cur_.skip_whitespace();
    p = cur_.pos();
    bool ok = false;
    if (consume_word("Frame")) {
      cur_.skip_blanks();
      ok = consume_word("Time") && consume_colon();
    }
    if (!ok) {
      cur_.skip_to(cur_.text().data() + p);
      const auto kw = cur_.peek_token();
      cur_.fail_at(p, kw.empty() ? "missing 'Frame Time:'" : "expected 'Frame Time:', found '" + std::string(kw.substr(0, 40)) + "'");
    }
    cur_.skip_blanks();
    p = cur_.pos();
    t = cur_.token();
    double ft = 0;
    if (t.empty()) cur_.fail_at(p, "Frame Time: needs a number");
    if (!detail::parse_double(t, ft)) cur_.fail_at(p, "Frame Time: " + detail::bad_number_message(t));
    if (!(ft > 0)) cur_.fail_at(p, "Frame Time must be positive, found " + std::string(t));
    cur_.skip_blanks();
    if (!cur_.at_line_end()) cur_.fail("unexpected text after Frame Time");
    cur_.newline();

    Motion& m = out.motion;
    m.frame_count = static_cast<int>(frames);
    m.channel_count = channels;
    m.frame_time = ft;
    // One allocation of the whole matrix, not zero-filled: each row is parsed into `row_values` and
    // appended (a resize() would clear 8 bytes per value only to overwrite them).
    m.values.reserve(static_cast<size_t>(frames) * channels);
    std::vector<double> row_values(static_cast<size_t>(channels));
    double* const dst = row_values.data();
    rows_begin_ = cur_.pos();
    int row = 0;
    const char* const end = cur_.end_ptr();
    while (row < frames) {
      // Skip blank lines.
      cur_.skip_blanks();
      if (cur_.at_end()) break;
      if (*cur_.ptr() == '\n') {
        cur_.newline();
        continue;
      }
      const char* const row_begin = cur_.ptr();
      const size_t row_start = cur_.pos();
      int k = 0;
      const char* s = row_begin;
      const char* after_last = s;  // just after the last value read, where a missing one would go
      // Hot loop: parse the row straight from the buffer.
      for (;;) {
        while (s < end && is_row_blank(*s)) ++s;
        if (s >= end || *s == '\n') break;
        double v;
        const char* e = parse_plain_decimal(s, end, v);
        if (e == nullptr) {
          // Exponents, long mantissas and bad text: the exact general path.
          const char* b = detail::skip_leading_plus(s, end);
          auto res = std::from_chars(b, end, v, std::chars_format::general);
          e = res.ptr;
          if (res.ec != std::errc() || (e < end && !is_row_separator(*e)) || !std::isfinite(v)) {
            const char* te = s;
            while (te < end && !is_row_separator(*te)) ++te;
            cur_.fail_at(row_start + (s - row_begin), "frame " + std::to_string(row) + ": " +
                                                          detail::bad_number_message(std::string_view(s, te - s)));
          }
        }
        if (k >= channels)
          cur_.fail_at(row_start + (s - row_begin), "frame " + std::to_string(row) + " has more than the " +
                                                        std::to_string(channels) + " values the hierarchy's channels need");
        dst[k++] = v;
        s = e;
        after_last = e;
      }
      if (k < channels)
        cur_.fail_at(row_start + (after_last - row_begin), "frame " + std::to_string(row) + " has " + std::to_string(k) +
                                                               " values, the hierarchy's channels need " + std::to_string(channels));
      m.values.insert(m.values.end(), dst, dst + channels);
      ++row;
      cur_.skip_to(s);  // s is at the row's '\n' (or the end): no second scan of the row
      cur_.newline();
    }
    if (row < frames)
      cur_.fail("file ends after " + std::to_string(row) + " frames but Frames: says " + std::to_string(frames) + " (truncated file?)");
    rows_end_ = cur_.pos();
    // Anything after the declared frames.
    int extra = 0;
    SourceLocation first_extra;
    while (!cur_.at_end()) {
      cur_.skip_blanks();
      if (cur_.at_line_end()) {
        cur_.newline();
        continue;
      }
      if (extra == 0) first_extra = cur_.here();
      ++extra;
      cur_.skip_line();
    }
    if (extra > 0)
      out.warnings.push_back({first_extra, std::to_string(extra) + (extra == 1 ? " row" : " rows") + " after the " +
                                               std::to_string(frames) + " frames that Frames: declares ignored"});
  }


 public:
  // The bytes of the MOTION rows (after the Frame Time line, up to the last declared row): set when
  // parse() returns. A NUL byte there cannot pass the row parser, so only the rest needs a NUL scan.
  size_t rows_begin() const { return rows_begin_; }
  size_t rows_end() const { return rows_end_; }

 private:
  size_t rows_begin_ = 0;
  size_t rows_end_ = 0;
  TextCursor cur_;
  const std::string& file_;
  BvhReadOptions options_;
  std::vector<Joint> joints_;
  std::unordered_set<std::string> names_;
};
}  // namespace

// A NUL byte means binary data, whatever else is wrong: reported at the first NUL at or after `from`.
static void fail_on_nul(std::string_view text, size_t from, const std::string& file_name) {
  const size_t p = text.find('\0', from);
  if (p == std::string_view::npos) return;
  int line = 1;
  size_t line_start = text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;  // columns count after a BOM, as elsewhere
  for (size_t i = 0; i < p; ++i)
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  throw ParseError({file_name, line, static_cast<int>(p - line_start) + 1}, "binary data (NUL byte): not a BVH text file");
}

namespace {

// The root reading `automatic` picks for the first root (see RootOffset in bvh.hpp), with its reason.
std::pair<RootOffset, std::string> choose_root_offset(const Skeleton& sk, const Motion& motion) {
  if (sk.joint_count() == 0) return {RootOffset::replace, "no joints"};
  const JointLayout& layout = sk.layout(0);
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // the OFFSET on the axes with a position channel
  for (int a = 0; a < 3; ++a)
    if (layout.position_channel[a] >= 0) offset[a] = sk.joint(0).offset[a];
  if (!layout.has_position()) return {RootOffset::replace, "the root has no position channels"};
  const double length = offset.norm();
  if (length == 0) return {RootOffset::replace, "the root OFFSET is 0 on its position channels, so both readings agree"};
  const Eigen::Vector3d up = offset / length;
  // The lowest point (joints and End Sites) of the first root's subtree along `up`, with the channels
  // replacing the OFFSET, in up to 15 frames spread over the clip (the rest pose when there are none);
  // the median of those. Adding the OFFSET moves every point by `length` along `up`.
  int subtree = 1;
  while (subtree < sk.joint_count() && sk.joint(subtree).parent >= 0) ++subtree;
  KinematicsWorkspace<double> ws;
  ws.resize(sk.joint_count());
  std::vector<Eigen::Vector3d> ends;
  const std::vector<double> rest(static_cast<size_t>(sk.channel_count()), 0.0);
  std::vector<double> lows;
  const int samples = std::min(motion.frame_count, 15);
  for (int k = 0; k < std::max(samples, 1); ++k) {
    const double* row = samples == 0 ? rest.data() : motion.frame(static_cast<int>(static_cast<long long>(k) * (motion.frame_count - 1) / std::max(samples - 1, 1))).data();
    forward_kinematics_fast(sk, row, ws);
    end_site_positions(sk, ws, ends);
    double low = std::numeric_limits<double>::infinity();
    for (int i = 0; i < subtree; ++i) low = std::min(low, ws.world_position[i].dot(up));
    for (const auto& e : ends) low = std::min(low, e.dot(up));  // (End Sites of other roots too: rare, harmless)
    lows.push_back(low);
  }
  std::nth_element(lows.begin(), lows.begin() + lows.size() / 2, lows.end());
  const double replace_low = lows[lows.size() / 2], add_low = replace_low + length;
  const bool add = replace_low < -0.5 * length && std::abs(add_low) < std::abs(replace_low);
  auto g = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return std::string(buf);
  };
  const std::string where = "root OFFSET (" + g(offset.x()) + ", " + g(offset.y()) + ", " + g(offset.z()) +
                            "); lowest joint along it " + g(replace_low) + " when the channels replace the OFFSET, " +
                            g(add_low) + " when they add to it (median of " + std::to_string(std::max(samples, 1)) +
                            (samples == 0 ? " rest pose)" : samples == 1 ? " frame)" : " frames)");
  return {add ? RootOffset::add : RootOffset::replace, where};
}

void apply_root_offset(MotionFile& m, const BvhReadOptions& options) {
  RootOffset reading = options.root_offset;
  std::string reason;
  if (reading == RootOffset::automatic) {
    auto [chosen, why] = choose_root_offset(m.skeleton, m.motion);
    reading = chosen;
    reason = "auto: " + why;
  } else {
    reason = "chosen (--root-offset " + std::string(to_string(reading)) + ")";
  }
  m.root_offset = reading;
  m.root_offset_reason = std::move(reason);
  if (reading != RootOffset::add) return;
  const Skeleton& sk = m.skeleton;
  Motion& mo = m.motion;
  for (int i = 0; i < sk.joint_count(); ++i) {
    if (sk.joint(i).parent >= 0) continue;
    const JointLayout& layout = sk.layout(i);
    for (int a = 0; a < 3; ++a) {
      const int c = layout.position_channel[a];
      const double o = sk.joint(i).offset[a];
      if (c < 0 || o == 0) continue;
      for (int f = 0; f < mo.frame_count; ++f) mo.frame(f)[c] += o;
    }
  }
}

}  // namespace

std::string_view to_string(RootOffset r) {
  switch (r) {
    case RootOffset::replace: return "replace";
    case RootOffset::add: return "add";
    case RootOffset::automatic: return "auto";
  }
  return "auto";
}

std::optional<RootOffset> parse_root_offset(std::string_view s) {
  if (s == "replace") return RootOffset::replace;
  if (s == "add") return RootOffset::add;
  if (s == "auto") return RootOffset::automatic;
  return std::nullopt;
}

MotionFile parse_bvh(std::string_view text, const std::string& file_name, const BvhReadOptions& options) {
  BvhParser parser(text, file_name, options);
  MotionFile m;
  try {
    m = parser.parse();
  } catch (const ParseError&) {
    fail_on_nul(text, 0, file_name);  // binary data is named as such, not as the first thing it broke
    throw;
  }
  // The rows parsed, so they hold no NUL; the hierarchy and anything after the rows might.
  const std::string_view head = text.substr(0, parser.rows_begin());
  if (head.find('\0') != std::string_view::npos) fail_on_nul(text, 0, file_name);
  fail_on_nul(text, parser.rows_end(), file_name);
  apply_root_offset(m, options);
  return m;
}

std::string read_text_file(const std::filesystem::path& path) {
  const FileText t = FileText::read_file(path);
  return std::string(t.text());
}

MotionFile read_bvh(const std::filesystem::path& path, const BvhReadOptions& options) {
  const FileText text = FileText::read_file(path);
  return parse_bvh(text.text(), path.string(), options);
}

}  // namespace vtmotion
