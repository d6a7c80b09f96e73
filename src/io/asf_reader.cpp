// ASF (Acclaim skeleton) reader.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>

#include "io/text_cursor.hpp"
#include "vtmotion/asf_amc.hpp"
#include "vtmotion/file_text.hpp"

namespace vtmotion {

namespace {
using detail::TextCursor;

using detail::iequals;

std::string shown(std::string_view t) { return std::string(t.substr(0, 40)); }

std::optional<AsfDof> parse_dof(std::string_view t) {
  static constexpr std::string_view names[] = {"rx", "ry", "rz", "tx", "ty", "tz", "l"};
  for (int i = 0; i < 7; ++i)
    if (iequals(t, names[i])) return static_cast<AsfDof>(i);
  return std::nullopt;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

struct HierarchyLink {
  std::string parent, child;
  SourceLocation parent_where, child_where;
};

class AsfParser {
 public:
  AsfParser(std::string_view text, const std::string& file, const AsfReadOptions& options)
      : cur_(text, file), file_(file), options_(options) {}

  AsfSkeleton parse() {
    out_.source = file_;
    for (;;) {
      cur_.skip_whitespace();
      if (cur_.at_end()) break;
      if (*cur_.ptr() == '#') {
        cur_.skip_line();
        continue;
      }
      const size_t p = cur_.pos();
      const auto kw = cur_.token();
      if (kw.empty() || kw[0] != ':')
        cur_.fail_at(p, "expected a section keyword such as ':root' or ':bonedata', found '" + shown(kw) + "'");
      section(kw, p);
    }
    if (!seen_root_) cur_.fail("missing :root section: not an ASF file");
    finish();
    return std::move(out_);
  }

 private:
  // ---- small readers -------------------------------------------------------------------------
  void expect_line_end(const char* what) {
    cur_.skip_blanks();
    if (cur_.at_line_end()) return;
    const size_t p = cur_.pos();
    const auto t = cur_.token();
    if (!t.empty() && t[0] == '#') {  // trailing comment
      cur_.rest_of_line();
      return;
    }
    cur_.fail_at(p, std::string("unexpected '") + shown(t) + "' after " + what);
  }

  double read_number(const std::string& what) {
    cur_.skip_blanks();
    const size_t p = cur_.pos();
    const auto t = cur_.token();
    if (t.empty()) cur_.fail_at(p, what + " needs a number");
    double v = 0;
    if (!detail::parse_double(t, v)) cur_.fail_at(p, what + ": " + detail::bad_number_message(t));
    return v;
  }

  Eigen::Vector3d read_vector3(const std::string& what) {
    Eigen::Vector3d v;
    for (int a = 0; a < 3; ++a) {
      cur_.skip_blanks();
      const size_t p = cur_.pos();
      const auto t = cur_.token();
      if (t.empty()) cur_.fail_at(p, what + " needs 3 numbers");
      if (!detail::parse_double(t, v[a])) cur_.fail_at(p, what + ": " + detail::bad_number_message(t));
    }
    return v;
  }

  EulerOrder read_order(const std::string& what) {
    cur_.skip_blanks();
    const size_t p = cur_.pos();
    const auto t = cur_.token();
    if (t.empty()) cur_.fail_at(p, what + " needs an axis order such as XYZ");
    const auto o = parse_euler_order(t);
    if (!o) cur_.fail_at(p, what + ": '" + shown(t) + "' is not an axis order (XYZ XZY YXZ YZX ZXY ZYX)");
    return *o;
  }

  // ---- sections ------------------------------------------------------------------------------
  void section(std::string_view kw, size_t p) {
    if (iequals(kw, ":version")) {
      cur_.rest_of_line();
    } else if (iequals(kw, ":name")) {
      out_.name = std::string(cur_.rest_of_line());
    } else if (iequals(kw, ":units")) {
      once(seen_units_, kw, p);
      units();
    } else if (iequals(kw, ":documentation")) {
      documentation();
    } else if (iequals(kw, ":root")) {
      once(seen_root_, kw, p);
      root();
    } else if (iequals(kw, ":bonedata")) {
      once(seen_bonedata_, kw, p);
      bonedata();
    } else if (iequals(kw, ":hierarchy")) {
      once(seen_hierarchy_, kw, p);
      hierarchy();
    } else {
      cur_.fail_at(p, "unknown section '" + shown(kw) +
                          "' (expected :version :name :units :documentation :root :bonedata :hierarchy)");
    }
  }

  void once(bool& seen, std::string_view kw, size_t p) {
    if (seen) cur_.fail_at(p, "'" + std::string(kw) + "' given twice");
    seen = true;
  }

  // Positions the cursor at the next keyword of the current section; false at a new section or the end.
  bool next_keyword() {
    for (;;) {
      cur_.skip_whitespace();
      if (cur_.at_end()) return false;
      const char c = *cur_.ptr();
      if (c == '#') {
        cur_.skip_line();
        continue;
      }
      return c != ':';
    }
  }

  // Positions the cursor at the next keyword of a begin/end block (`where`: "inside a bone") and returns
  // its position, or nullopt after the block's own 'end' line; fails when the block is not closed.
  std::optional<size_t> next_in_block(const char* where) {
    if (!next_keyword()) {
      if (cur_.at_end()) cur_.fail(std::string("unexpected end of file ") + where + ": missing 'end'");
      cur_.fail(std::string("section keyword ") + where + ": missing 'end'");
    }
    const size_t p = cur_.pos();
    if (iequals(cur_.peek_token(), "end")) {
      cur_.token();
      expect_line_end("end");
      return std::nullopt;
    }
    return p;
  }

  // :units pairs may follow on the same line or on the next lines.
  void units() {
    for (;;) {
      cur_.skip_blanks();
      if (cur_.at_line_end() || *cur_.ptr() == '#') {
        cur_.rest_of_line();
        if (!next_keyword()) return;
      }
      const size_t p = cur_.pos();
      const auto key = cur_.token();
      if (iequals(key, "mass")) {
        out_.mass_unit = read_number("units mass");
      } else if (iequals(key, "length")) {
        cur_.skip_blanks();
        const size_t q = cur_.pos();
        out_.length_unit = read_number("units length");
        if (!(out_.length_unit > 0)) cur_.fail_at(q, "units length must be positive");
      } else if (iequals(key, "angle")) {
        cur_.skip_blanks();
        const size_t q = cur_.pos();
        const auto u = cur_.token();
        if (iequals(u, "deg") || iequals(u, "degree") || iequals(u, "degrees")) {
          out_.angles_in_degrees = true;
        } else if (iequals(u, "rad") || iequals(u, "radian") || iequals(u, "radians")) {
          out_.angles_in_degrees = false;
        } else {
          cur_.fail_at(q, "units angle must be deg or rad, found '" + shown(u) + "'");
        }
      } else {
        cur_.fail_at(p, "unknown keyword '" + shown(key) + "' in :units (expected mass, length, angle)");
      }
    }
  }

  void documentation() {
    // Free text up to the next line whose first non-blank character is ':'.
    cur_.skip_line();
    for (;;) {
      cur_.skip_blanks();
      if (cur_.at_end()) return;
      if (*cur_.ptr() == ':') return;
      cur_.skip_line();
    }
  }

  void root() {
    expect_line_end(":root");
    bool seen_order = false, seen_axis = false, seen_pos = false, seen_orient = false;
    while (next_keyword()) {
      const size_t p = cur_.pos();
      const auto kw = cur_.token();
      if (iequals(kw, "order")) {
        once(seen_order, "root order", p);
        for (;;) {
          cur_.skip_blanks();
          if (cur_.at_line_end() || *cur_.ptr() == '#') break;
          const size_t q = cur_.pos();
          const auto t = cur_.token();
          const auto d = parse_dof(t);
          if (!d || *d == AsfDof::l) cur_.fail_at(q, "root order: '" + shown(t) + "' is not one of TX TY TZ RX RY RZ");
          if (std::find(out_.root_order.begin(), out_.root_order.end(), *d) != out_.root_order.end())
            cur_.fail_at(q, "root order lists '" + shown(t) + "' twice");
          out_.root_order.push_back(*d);
        }
      } else if (iequals(kw, "axis")) {
        once(seen_axis, "root axis", p);
        out_.root_axis = read_order("root axis");
      } else if (iequals(kw, "position")) {
        once(seen_pos, "root position", p);
        out_.root_position = read_vector3("root position");
      } else if (iequals(kw, "orientation")) {
        once(seen_orient, "root orientation", p);
        out_.root_orientation_deg = read_vector3("root orientation");
      } else {
        cur_.fail_at(p, "unknown keyword '" + shown(kw) + "' in :root (expected order, axis, position, orientation)");
      }
      expect_line_end(std::string(kw).c_str());
    }
  }

  void bonedata() {
    expect_line_end(":bonedata");
    while (next_keyword()) {
      const size_t p = cur_.pos();
      const auto kw = cur_.token();
      if (!iequals(kw, "begin")) cur_.fail_at(p, "expected 'begin' of a bone in :bonedata, found '" + shown(kw) + "'");
      const SourceLocation where = cur_.location_of(p);
      expect_line_end("begin");
      bone(where);
    }
  }

  void bone(const SourceLocation& where) {
    if (static_cast<int>(out_.bones.size()) >= options_.max_bones)
      throw ParseError(where, "more than " + std::to_string(options_.max_bones) + " bones");
    AsfBone b;
    b.where = where;
    bool have_name = false, have_dir = false, have_len = false, have_axis = false, have_id = false, have_dof = false;
    bool have_limits = false;
    SourceLocation limits_where;
    for (;;) {
      const auto at = next_in_block("inside a bone");
      if (!at) break;
      const size_t p = *at;
      const auto kw = cur_.token();
      if (iequals(kw, "begin")) cur_.fail_at(p, "'begin' inside a bone: missing 'end'");
      if (iequals(kw, "id")) {
        once(have_id, "id", p);
        cur_.skip_blanks();
        const size_t q = cur_.pos();
        const auto t = cur_.token();
        auto r = std::from_chars(t.data(), t.data() + t.size(), b.id);
        if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size())
          cur_.fail_at(q, "id needs a whole number, found '" + shown(t) + "'");
      } else if (iequals(kw, "name")) {
        once(have_name, "name", p);
        cur_.skip_blanks();
        const size_t q = cur_.pos();
        const auto t = cur_.token();
        if (t.empty()) cur_.fail_at(q, "name needs a bone name");
        if (iequals(t, "root")) cur_.fail_at(q, "a bone cannot be named 'root' (the name of the root)");
        if (names_.count(std::string(t))) cur_.fail_at(q, "duplicate bone name '" + shown(t) + "'");
        b.name = std::string(t);
      } else if (iequals(kw, "direction")) {
        once(have_dir, "direction", p);
        b.direction = read_vector3("direction");
      } else if (iequals(kw, "length")) {
        once(have_len, "length", p);
        cur_.skip_blanks();
        const size_t q = cur_.pos();
        b.length = read_number("length");
        if (b.length < 0) cur_.fail_at(q, "length must not be negative");
      } else if (iequals(kw, "axis")) {
        once(have_axis, "axis", p);
        b.axis_deg = read_vector3("axis");
        b.axis_order = read_order("axis");
      } else if (iequals(kw, "dof")) {
        once(have_dof, "dof", p);
        for (;;) {
          cur_.skip_blanks();
          if (cur_.at_line_end() || *cur_.ptr() == '#') break;
          const size_t q = cur_.pos();
          const auto t = cur_.token();
          const auto d = parse_dof(t);
          if (!d) cur_.fail_at(q, "dof: '" + shown(t) + "' is not one of rx ry rz tx ty tz l");
          if (std::find(b.dofs.begin(), b.dofs.end(), *d) != b.dofs.end())
            cur_.fail_at(q, "dof lists '" + shown(t) + "' twice");
          b.dofs.push_back(*d);
        }
        if (b.dofs.empty()) cur_.fail_at(p, "dof lists no degrees of freedom");
      } else if (iequals(kw, "limits")) {
        once(have_limits, "limits", p);
        limits_where = cur_.location_of(p);
        read_limits(b.limits);
        continue;  // read_limits leaves the cursor at the next keyword
      } else if (iequals(kw, "bodymass") || iequals(kw, "cofmass")) {
        read_number(std::string(kw));
      } else {
        cur_.fail_at(p, "unknown keyword '" + shown(kw) +
                            "' in a bone (expected id name direction length axis dof limits end)");
      }
      expect_line_end(std::string(kw).c_str());
    }
    if (!have_name) throw ParseError(where, "bone has no name");
    if (!have_dir) throw ParseError(where, "bone '" + b.name + "' has no direction");
    if (!have_len) throw ParseError(where, "bone '" + b.name + "' has no length");
    const double norm = b.direction.norm();
    if (norm < 1e-12) {
      if (b.length != 0) throw ParseError(where, "bone '" + b.name + "' has a zero direction");
    } else if (std::abs(norm - 1.0) > 1e-4) {
      out_.warnings.push_back({where, "bone '" + b.name + "': direction is not a unit vector (norm " +
                                          std::to_string(norm) + "); normalised"});
      b.direction /= norm;
    }
    if (have_limits) {
      if (b.limits.size() != b.dofs.size())
        throw ParseError(limits_where, "bone '" + b.name + "' has " + std::to_string(b.limits.size()) +
                                           " limits for " + std::to_string(b.dofs.size()) + " dof");
    } else {
      b.limits.assign(b.dofs.size(), {-kInf, kInf});
    }
    if (std::find(b.dofs.begin(), b.dofs.end(), AsfDof::l) != b.dofs.end())
      out_.warnings.push_back({where, "bone '" + b.name + "' has dof 'l' (bone stretch), which AMC conversion rejects"});
    names_.emplace(b.name, static_cast<int>(out_.bones.size()));
    out_.bones.push_back(std::move(b));
  }

  // One bound of a limits pair: a number, or inf/-inf.
  double limit_value(std::string_view t, size_t p) {
    if (iequals(t, "inf") || iequals(t, "+inf") || iequals(t, "infinity")) return kInf;
    if (iequals(t, "-inf") || iequals(t, "-infinity")) return -kInf;
    double v = 0;
    if (!detail::parse_double(t, v)) cur_.fail_at(p, "limits: " + detail::bad_number_message(t));
    return v;
  }

  // Pairs "(lo hi)", possibly spread over lines, parentheses glued to the numbers or not.
  void read_limits(std::vector<std::pair<double, double>>& out) {
    bool open = false;
    double vals[2] = {0, 0};
    int nvals = 0;
    for (;;) {
      cur_.skip_whitespace();
      if (cur_.at_end()) {
        if (open) cur_.fail("unexpected end of file inside limits: missing ')'");
        return;
      }
      if (!open && *cur_.ptr() != '(') {
        if (out.empty()) cur_.fail("limits needs pairs such as (-90 90)");
        return;  // next keyword
      }
      const size_t tp = cur_.pos();
      const auto tok = cur_.token();
      size_t i = 0;
      while (i < tok.size()) {
        const char c = tok[i];
        if (c == '(') {
          if (open) cur_.fail_at(tp + i, "limits: '(' inside a pair");
          open = true;
          nvals = 0;
          ++i;
        } else if (c == ')') {
          if (!open) cur_.fail_at(tp + i, "limits: ')' without '('");
          if (nvals != 2) cur_.fail_at(tp + i, "limits: a pair needs 2 numbers, found " + std::to_string(nvals));
          if (vals[0] > vals[1]) cur_.fail_at(tp + i, "limits: lower bound above upper bound");
          out.emplace_back(vals[0], vals[1]);
          if (out.size() > 1000) cur_.fail_at(tp + i, "limits: too many pairs");
          open = false;
          ++i;
        } else {
          if (!open) cur_.fail_at(tp + i, "limits: expected '(', found '" + shown(tok.substr(i)) + "'");
          size_t e = i;
          while (e < tok.size() && tok[e] != '(' && tok[e] != ')') ++e;
          if (nvals >= 2)
            cur_.fail_at(tp + i, "limits: expected ')' after 2 numbers, found '" + shown(tok.substr(i)) + "'");
          vals[nvals++] = limit_value(tok.substr(i, e - i), tp + i);
          i = e;
        }
      }
    }
  }

  void hierarchy() {
    expect_line_end(":hierarchy");
    if (!next_keyword()) cur_.fail(":hierarchy without 'begin'");
    {
      const size_t p = cur_.pos();
      const auto kw = cur_.token();
      if (!iequals(kw, "begin")) cur_.fail_at(p, "expected 'begin' in :hierarchy, found '" + shown(kw) + "'");
      expect_line_end("begin");
    }
    for (;;) {
      const auto at = next_in_block("in :hierarchy");
      if (!at) return;
      const size_t p = *at;
      const auto parent = cur_.token();
      const SourceLocation parent_where = cur_.location_of(p);
      for (;;) {
        cur_.skip_blanks();
        if (cur_.at_line_end() || *cur_.ptr() == '#') break;
        const size_t q = cur_.pos();
        const auto child = cur_.token();
        links_.push_back({std::string(parent), std::string(child), parent_where, cur_.location_of(q)});
      }
    }
  }

  // ---- tree ----------------------------------------------------------------------------------
  void finish() {
    const int n = static_cast<int>(out_.bones.size());
    constexpr int kRoot = -1, kUnknown = -2;
    auto index_of = [&](const std::string& name) {
      if (name == "root") return kRoot;
      auto it = names_.find(name);
      return it == names_.end() ? kUnknown : it->second;
    };
    std::vector<int> parent(n, -2);  // -2: none yet
    std::vector<std::vector<int>> children(n);
    std::vector<int> root_children;
    std::vector<SourceLocation> link_where(n);
    for (const auto& link : links_) {
      const int pi = index_of(link.parent);
      if (pi == kUnknown) throw ParseError(link.parent_where, "unknown bone '" + shown(link.parent) + "' in :hierarchy");
      const int ci = index_of(link.child);
      if (ci == kUnknown) throw ParseError(link.child_where, "unknown bone '" + shown(link.child) + "' in :hierarchy");
      if (ci == kRoot) throw ParseError(link.child_where, "'root' cannot be the child of a bone (cycle)");
      if (parent[ci] != -2)
        throw ParseError(link.child_where, "bone '" + link.child + "' has a second parent in :hierarchy");
      if (pi == ci) throw ParseError(link.child_where, "bone '" + link.child + "' is its own parent (cycle)");
      parent[ci] = pi;
      link_where[ci] = link.child_where;
      (pi == kRoot ? root_children : children[pi]).push_back(ci);
    }
    // Depth-first from the root, children in the order the hierarchy lists them.
    std::vector<int> order;
    order.reserve(n);
    std::vector<int> depth(n, 0);
    std::vector<int> stack(root_children.rbegin(), root_children.rend());
    for (int c : root_children) depth[c] = 1;
    std::vector<char> visited(n, 0);
    while (!stack.empty()) {
      const int b = stack.back();
      stack.pop_back();
      visited[b] = 1;
      order.push_back(b);
      if (depth[b] > options_.max_depth)
        throw ParseError(link_where[b], "bones nested deeper than " + std::to_string(options_.max_depth) + " levels");
      for (auto it = children[b].rbegin(); it != children[b].rend(); ++it) {
        depth[*it] = depth[b] + 1;
        stack.push_back(*it);
      }
    }
    for (int b = 0; b < n; ++b) {
      if (visited[b]) continue;
      if (parent[b] == -2)
        throw ParseError(out_.bones[b].where, "bone '" + out_.bones[b].name + "' is not reachable from root (no parent in :hierarchy)");
      // Walks up: with one parent per bone the chain ends at a bone without a parent or loops.
      int a = b;
      for (int steps = 0; steps <= n && parent[a] >= 0; ++steps) a = parent[a];
      if (parent[a] == -2)
        throw ParseError(link_where[b], "bone '" + out_.bones[b].name + "' is not reachable from root (its ancestor '" +
                                            out_.bones[a].name + "' has no parent in :hierarchy)");
      throw ParseError(link_where[b], "bone '" + out_.bones[b].name + "' is not reachable from root (cycle in :hierarchy)");
    }
    std::vector<int> new_index(n);
    for (int k = 0; k < n; ++k) new_index[order[k]] = k;
    std::vector<AsfBone> sorted;
    sorted.reserve(n);
    for (int k = 0; k < n; ++k) {
      AsfBone b = std::move(out_.bones[order[k]]);
      const int p = parent[order[k]];
      b.parent = p < 0 ? -1 : new_index[p];
      sorted.push_back(std::move(b));
    }
    out_.bones = std::move(sorted);
    if (!out_.angles_in_degrees) {
      out_.root_orientation_deg = out_.root_orientation_deg * (180.0 / M_PI);
      for (auto& b : out_.bones) {
        b.axis_deg = b.axis_deg * (180.0 / M_PI);
        for (size_t k = 0; k < b.dofs.size(); ++k)
          if (is_rotation(b.dofs[k])) {
            b.limits[k].first = rad_to_deg(b.limits[k].first);
            b.limits[k].second = rad_to_deg(b.limits[k].second);
          }
      }
    }
  }

  TextCursor cur_;
  const std::string& file_;
  AsfReadOptions options_;
  AsfSkeleton out_;
  std::unordered_map<std::string, int> names_;
  std::vector<HierarchyLink> links_;
  bool seen_units_ = false, seen_root_ = false, seen_bonedata_ = false, seen_hierarchy_ = false;
};
}  // namespace

std::string_view to_string(AsfDof dof) {
  static constexpr std::string_view names[] = {"rx", "ry", "rz", "tx", "ty", "tz", "l"};
  return names[static_cast<int>(dof)];
}

Eigen::Matrix3d asf_axis_rotation(const Eigen::Vector3d& angles_deg, EulerOrder written_order) {
  // Applied in the order written: "XYZ" rotates about X first, so C = Rz * Ry * Rx.
  Eigen::Matrix3d c = Eigen::Matrix3d::Identity();
  for (int a : axes_of(written_order)) c = axis_rotation(a, deg_to_rad(angles_deg[a])) * c;
  return c;
}

AsfSkeleton parse_asf(std::string_view text, const std::string& file_name, const AsfReadOptions& options) {
  if (const size_t p = text.find('\0'); p != std::string_view::npos) {
    int line = 1;
    for (size_t i = 0; i < p; ++i) line += text[i] == '\n';
    throw ParseError({file_name, line, 0}, "binary data (NUL byte): not an ASF text file");
  }
  return AsfParser(text, file_name, options).parse();
}

AsfSkeleton read_asf(const std::filesystem::path& path, const AsfReadOptions& options) {
  const FileText text = FileText::read_file(path);
  return parse_asf(text.text(), path.string(), options);
}

}  // namespace vtmotion
