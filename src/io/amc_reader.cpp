// AMC (Acclaim motion) reader: converts the frames to a BVH-style skeleton and motion.
#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>

#include "io/text_cursor.hpp"
#include "vtmotion/asf_amc.hpp"
#include "vtmotion/file_text.hpp"

namespace vtmotion {

namespace {
using detail::TextCursor;

using detail::iequals;

std::string shown(std::string_view t) { return std::string(t.substr(0, 40)); }

// One converted joint: slot 0 is the root, slot b+1 is bone b.
struct JointPlan {
  std::vector<AsfDof> dofs;      // the AMC value order
  int raw_first = 0;             // first raw value of this joint in a frame's raw buffer
  std::array<int, 3> rot_raw{-1, -1, -1};    // raw index of rx, ry, rz (-1 = none)
  std::array<int, 3> trans_raw{-1, -1, -1};  // raw index of tx, ty, tz
  bool has_translation = false;
  Eigen::Matrix3d c = Eigen::Matrix3d::Identity();      // C
  Eigen::Matrix3d c_inv = Eigen::Matrix3d::Identity();  // C^-1
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();     // rest translation from the parent joint
  int first_channel = 0;  // Xposition (if has_translation) then Zrotation Yrotation Xrotation
  std::string_view name;
};

bool parse_frame_number(std::string_view t, long long& out) {
  const char* b = t.data();
  const char* e = b + t.size();
  b = detail::skip_leading_plus(b, e);
  if (b == e) return false;
  auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}

bool is_whole_number_text(std::string_view t) {
  size_t i = (!t.empty() && (t[0] == '+' || t[0] == '-')) ? 1 : 0;
  if (i >= t.size()) return false;
  for (; i < t.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(t[i]))) return false;
  return true;
}

class AmcConverter {
 public:
  AmcConverter(const AsfSkeleton& asf, std::string_view text, const std::string& file, double frame_time)
      : asf_(asf), text_(text), cur_(text, file), file_(file), frame_time_(frame_time) {}

  MotionFile convert() {
    if (!(frame_time_ > 0) || !std::isfinite(frame_time_)) throw Error("frame time must be positive");
    plan();
    out_.source = file_;
    build_skeleton();
    read_frames();
    return std::move(out_);
  }

 private:
  void plan() {
    const int nb = static_cast<int>(asf_.bones.size());
    plans_.resize(nb + 1);
    int raw = 0, channel = 0;
    for (int s = 0; s <= nb; ++s) {
      JointPlan& p = plans_[s];
      if (s == 0) {
        p.dofs = asf_.root_order;
        p.c = asf_axis_rotation(asf_.root_orientation_deg, asf_.root_axis);
        p.offset = asf_.root_position;
        p.name = "root";
      } else {
        const AsfBone& b = asf_.bones[s - 1];
        if (b.parent >= static_cast<int>(s - 1) || b.parent < -1)
          throw Error("ASF bones are not in depth-first order (parent after child)");
        p.dofs = b.dofs;
        p.c = asf_axis_rotation(b.axis_deg, b.axis_order);
        if (b.parent >= 0) p.offset = asf_.bones[b.parent].length * asf_.bones[b.parent].direction;
        p.name = b.name;
        for (AsfDof d : b.dofs)
          if (d == AsfDof::l)
            throw ParseError(b.where, "bone '" + b.name +
                                          "' has dof 'l' (bone stretch), which the conversion to BVH does not support");
      }
      p.c_inv = p.c.transpose();
      p.raw_first = raw;
      for (size_t k = 0; k < p.dofs.size(); ++k) {
        const int d = static_cast<int>(p.dofs[k]);
        if (d < 3) {
          p.rot_raw[d] = raw + static_cast<int>(k);
        } else if (d < 6) {
          p.trans_raw[d - 3] = raw + static_cast<int>(k);
          p.has_translation = true;
        }
      }
      if (s == 0) p.has_translation = true;  // the root always has 6 channels
      raw += static_cast<int>(p.dofs.size());
      p.first_channel = channel;
      channel += p.has_translation ? 6 : 3;
    }
    raw_count_ = raw;
    channel_count_ = channel;
    // Name lookup without allocation: sorted (name, slot).
    lookup_.reserve(plans_.size());
    for (int s = 0; s <= nb; ++s) lookup_.emplace_back(plans_[s].name, s);
    std::sort(lookup_.begin(), lookup_.end());
  }

  void build_skeleton() {
    const int nb = static_cast<int>(asf_.bones.size());
    std::vector<Joint> joints(nb + 1);
    std::vector<int> child_count(nb + 1, 0);
    for (int s = 0; s <= nb; ++s) {
      Joint& j = joints[s];
      const JointPlan& p = plans_[s];
      j.name = std::string(p.name);
      j.parent = s == 0 ? -1 : asf_.bones[s - 1].parent + 1;
      if (s > 0) ++child_count[j.parent];
      j.offset = p.offset;
      if (p.has_translation) j.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition};
      j.channels.insert(j.channels.end(), {Channel::Zrotation, Channel::Yrotation, Channel::Xrotation});
    }
    for (int s = 1; s <= nb; ++s)
      if (child_count[s] == 0) joints[s].end_sites.push_back(asf_.bones[s - 1].length * asf_.bones[s - 1].direction);
    try {
      out_.skeleton = Skeleton(std::move(joints));
    } catch (const Error& e) {
      throw ParseError({asf_.source, 0, 0}, e.what());
    }
    if (out_.skeleton.channel_count() != channel_count_) throw Error("internal: channel count mismatch");
  }

  int find_slot(std::string_view name) const {
    auto it = std::lower_bound(lookup_.begin(), lookup_.end(), name,
                               [](const std::pair<std::string_view, int>& a, std::string_view n) { return a.first < n; });
    if (it == lookup_.end() || it->first != name) return -1;
    return it->second;
  }

  void read_frames() {
    bool degrees = asf_.angles_in_degrees;
    bool in_frames = false;
    long long previous_number = 0;
    std::vector<double> raw(raw_count_, 0.0);
    std::vector<char> seen(plans_.size(), 0);
    std::vector<char> seen_earlier(plans_.size(), 0);  // bones with a line in some earlier frame
    std::vector<Eigen::Vector3d> previous_euler(plans_.size(), Eigen::Vector3d::Zero());
    bool have_previous = false;
    SourceLocation frame_where;
    Motion& m = out_.motion;
    m.channel_count = channel_count_;
    m.frame_time = frame_time_;
    // Memory budget: frames cost channel_count doubles each even when their lines are absent.
    const double budget = 4.0 * static_cast<double>(text_.size()) + 4e6;
    int frames_with_missing = 0;
    SourceLocation first_missing;
    std::string first_missing_bone;

    auto finish_frame = [&]() {
      for (size_t s = 0; s < plans_.size(); ++s) {
        if (!seen[s] && !plans_[s].dofs.empty()) {
          if (frames_with_missing == 0) {
            first_missing = frame_where;
            first_missing_bone = std::string(plans_[s].name);
          }
          ++frames_with_missing;
          break;
        }
      }
      for (size_t s = 0; s < plans_.size(); ++s) seen_earlier[s] |= seen[s];
      emit(raw, degrees, previous_euler, have_previous);
      have_previous = true;
    };

    for (;;) {
      cur_.skip_whitespace();
      if (cur_.at_end()) break;
      const char c = *cur_.ptr();
      if (c == '#') {
        cur_.skip_line();
        continue;
      }
      const size_t p = cur_.pos();
      if (c == ':') {
        const auto kw = cur_.token();
        if (in_frames) cur_.fail_at(p, "header line '" + shown(kw) + "' after the first frame");
        if (iequals(kw, ":DEGREES")) degrees = true;
        else if (iequals(kw, ":RADIANS")) degrees = false;
        cur_.skip_line();
        continue;
      }
      const auto first = cur_.token();
      cur_.skip_blanks();
      const bool alone = cur_.at_line_end();
      if (alone && is_whole_number_text(first)) {
        long long number = 0;
        if (!parse_frame_number(first, number)) cur_.fail_at(p, "frame number '" + shown(first) + "' is out of range");
        if (in_frames) {
          if (previous_number == std::numeric_limits<long long>::max() || number != previous_number + 1)
            cur_.fail_at(p, "frame number " + std::to_string(number) + " follows frame " + std::to_string(previous_number) +
                                " (frames must be consecutive)");
          finish_frame();
        }
        if (static_cast<double>(m.frame_count + 1) * channel_count_ > budget)
          cur_.fail_at(p, "too many frames for the file's size (" + std::to_string(m.frame_count + 1) + " frames of " +
                              std::to_string(channel_count_) + " channels)");
        in_frames = true;
        previous_number = number;
        frame_where = cur_.location_of(p);
        std::fill(raw.begin(), raw.end(), 0.0);
        std::fill(seen.begin(), seen.end(), 0);
        cur_.newline();
        continue;
      }
      // A bone line.
      const int slot = find_slot(first);
      if (slot < 0) {
        if (!in_frames) cur_.fail_at(p, "expected a frame number or a header line, found '" + shown(first) + "'");
        cur_.fail_at(p, "unknown bone '" + shown(first) + "' (not in the ASF)");
      }
      if (!in_frames) cur_.fail_at(p, "bone '" + shown(first) + "' before the first frame number");
      const JointPlan& plan = plans_[slot];
      if (plan.dofs.empty()) cur_.fail_at(p, "bone '" + shown(first) + "' has no dof in the ASF but has values here");
      if (seen[slot]) cur_.fail_at(p, "bone '" + shown(first) + "' appears twice in frame " + std::to_string(previous_number));
      seen[slot] = 1;
      const int n = static_cast<int>(plan.dofs.size());
      int k = 0;
      for (;;) {
        cur_.skip_blanks();
        if (cur_.at_line_end()) break;
        const size_t q = cur_.pos();
        const auto t = cur_.token();
        if (k >= n)
          cur_.fail_at(q, "bone '" + shown(first) + "' has more than its " + std::to_string(n) + " dof values");
        double v = 0;
        if (!detail::parse_double(t, v)) cur_.fail_at(q, "bone '" + shown(first) + "': " + detail::bad_number_message(t));
        raw[plan.raw_first + k] = v;
        ++k;
      }
      if (k < n)
        cur_.fail("bone '" + shown(first) + "' has " + std::to_string(k) + " values for its " + std::to_string(n) + " dof");
      cur_.newline();
    }
    if (!in_frames) cur_.fail("no frames in the AMC file");
    // A last frame without a bone that earlier frames have is a cut file, as a truncated BVH is: an
    // error at the end of the file, not a frame of zeros.
    for (size_t s = 0; s < plans_.size(); ++s)
      if (seen_earlier[s] && !seen[s])
        cur_.fail("file ends inside frame " + std::to_string(previous_number) + ": bone '" + std::string(plans_[s].name) +
                  "' has no line there but earlier frames have one (truncated file?)");
    finish_frame();
    if (frames_with_missing > 0)
      out_.warnings.push_back({first_missing, std::to_string(frames_with_missing) + " frames lack some bone lines (first: '" +
                                                  first_missing_bone + "'); their values were taken as 0"});
  }

  // Converts one frame's raw AMC values into a motion row.
  void emit(const std::vector<double>& raw, bool degrees, std::vector<Eigen::Vector3d>& previous_euler,
            bool have_previous) {
    Motion& m = out_.motion;
    m.values.resize(m.values.size() + static_cast<size_t>(channel_count_));
    double* row = m.values.data() + static_cast<size_t>(m.frame_count) * channel_count_;
    ++m.frame_count;
    const double to_deg = degrees ? 1.0 : 180.0 / M_PI;
    for (size_t s = 0; s < plans_.size(); ++s) {
      const JointPlan& p = plans_[s];
      double* out = row + p.first_channel;
      if (p.has_translation) {
        Eigen::Vector3d t;
        for (int a = 0; a < 3; ++a) t[a] = p.trans_raw[a] >= 0 ? raw[p.trans_raw[a]] : 0.0;
        Eigen::Vector3d local;
        if (s == 0) {
          // The root: AMC TX TY TZ are its position; axes without a dof keep :root position.
          for (int a = 0; a < 3; ++a) local[a] = p.trans_raw[a] >= 0 ? t[a] : p.offset[a];
        } else {
          local = p.offset + p.c * t;
        }
        out[0] = local[0];
        out[1] = local[1];
        out[2] = local[2];
        out += 3;
      }
      Eigen::Vector3d angles;  // rx ry rz in degrees
      for (int a = 0; a < 3; ++a) angles[a] = p.rot_raw[a] >= 0 ? raw[p.rot_raw[a]] * to_deg : 0.0;
      Eigen::Vector3d zyx;
      if (angles.isZero(0.0)) {
        zyx = have_previous ? nearest_equivalent_euler(Eigen::Vector3d::Zero(), previous_euler[s]) : Eigen::Vector3d::Zero();
      } else {
        const Eigen::Matrix3d mb = euler_to_matrix(EulerOrder::ZYX, Eigen::Vector3d(angles[2], angles[1], angles[0]));
        const Eigen::Matrix3d local = p.c * mb * p.c_inv;
        zyx = have_previous ? matrix_to_euler(EulerOrder::ZYX, local, previous_euler[s])
                            : matrix_to_euler(EulerOrder::ZYX, local);
      }
      previous_euler[s] = zyx;
      out[0] = zyx[0];
      out[1] = zyx[1];
      out[2] = zyx[2];
    }
  }

  const AsfSkeleton& asf_;
  std::string_view text_;
  TextCursor cur_;
  const std::string& file_;
  double frame_time_;
  std::vector<JointPlan> plans_;
  std::vector<std::pair<std::string_view, int>> lookup_;
  int raw_count_ = 0;
  int channel_count_ = 0;
  MotionFile out_;
};
}  // namespace

MotionFile parse_amc(const AsfSkeleton& asf, std::string_view amc_text, const std::string& file_name, double frame_time) {
  if (const size_t p = amc_text.find('\0'); p != std::string_view::npos) {
    int line = 1;
    for (size_t i = 0; i < p; ++i) line += amc_text[i] == '\n';
    throw ParseError({file_name, line, 0}, "binary data (NUL byte): not an AMC text file");
  }
  MotionFile m = AmcConverter(asf, amc_text, file_name, frame_time).convert();
  m.warnings.insert(m.warnings.begin(), asf.warnings.begin(), asf.warnings.end());
  return m;
}

MotionFile read_asf_amc(const std::filesystem::path& asf, const std::filesystem::path& amc, double frame_time) {
  const AsfSkeleton skeleton = read_asf(asf);
  const FileText text = FileText::read_file(amc);
  return parse_amc(skeleton, text.text(), amc.string(), frame_time);
}

}  // namespace vtmotion
