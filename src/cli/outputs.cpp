#include "cli/outputs.hpp"

#include <filesystem>

#include "cli/arguments.hpp"
#include "core/json_text.hpp"
#include "vtmotion/text.hpp"

namespace vtmotion::cli {

namespace fs = std::filesystem;

namespace {

// Where a path leads: the canonical path of an existing file; for one that does not exist, its dangling
// links followed (up to 40, as the atomic writer does) and the rest made absolute without `..`.
fs::path place_of(const fs::path& path) {
  std::error_code ec;
  fs::path p = fs::absolute(path, ec);
  if (ec) return path;
  for (int hops = 0; hops < 40; ++hops) {
    if (fs::exists(p, ec)) return fs::canonical(p, ec);
    if (!fs::is_symlink(fs::symlink_status(p, ec))) break;
    const fs::path target = fs::read_symlink(p, ec);
    if (ec) break;
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
  const fs::path w = fs::weakly_canonical(p, ec);
  return ec ? p.lexically_normal() : w;
}

bool comparable(const std::string& p) { return !p.empty() && p != "-"; }

}  // namespace

bool same_file(const std::string& a, const std::string& b) {
  if (!comparable(a) || !comparable(b)) return false;
  std::error_code ec;
  if (fs::equivalent(a, b, ec) && !ec) return true;  // one existing file, also through a hard link
  return place_of(a) == place_of(b);
}

bool inside_folder(const std::string& inner, const std::string& folder) {
  if (!comparable(inner) || !comparable(folder)) return false;
  const fs::path f = place_of(folder), i = place_of(inner);
  auto fi = f.begin(), ii = i.begin();
  for (; fi != f.end(); ++fi, ++ii)
    if (fi->empty() && std::next(fi) == f.end()) return true;  // a trailing separator
    else if (ii == i.end() || *fi != *ii) return false;
  return true;
}

void require_writable_place(const std::string& path, const char* option) {
  if (!comparable(path)) return;
  std::error_code ec;
  const fs::path place = place_of(path);
  if (fs::is_directory(place, ec)) throw Error(std::string(option) + ": cannot write '" + path + "': it is a folder");
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(place.parent_path(), ec))
    throw Error(std::string(option) + ": cannot write '" + path + "': the folder '" + dir.string() + "' does not exist");
}

void RunFiles::input(const std::string& path, std::string what) { inputs_.push_back({path, std::move(what)}); }
void RunFiles::inputs(const std::vector<std::string>& paths, const std::string& what) {
  for (const auto& p : paths) input(p, what);
}
void RunFiles::output(const std::string& path, std::string option) { outputs_.push_back({path, std::move(option)}); }
void RunFiles::input_folder(const std::string& path, std::string what) {
  inputs_.push_back({path, std::move(what), true});
}
void RunFiles::output_folder(const std::string& path, std::string what) {
  outputs_.push_back({path, std::move(what), true});
}

namespace {

// Why writing `out` would touch `other` (an input, or an output written earlier), or "" when it would not.
std::string conflict(const std::string& out, bool out_folder, const std::string& other, bool other_folder) {
  if (same_file(out, other)) return "same";
  if (out_folder && inside_folder(other, out)) return "other inside out";
  if (other_folder && inside_folder(out, other)) return "out inside other";
  return {};
}

}  // namespace

void RunFiles::check() const {
  auto quoted = [](const Entry& e) { return e.what + " '" + e.path + "'"; };
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    const Entry& out = outputs_[i];
    for (const Entry& in : inputs_) {
      const std::string why = conflict(out.path, out.folder, in.path, in.folder);
      if (why == "same")
        throw UsageError(quoted(out) + " is the " + quoted(in) +
                         " (the same file): writing it would destroy what is read; write to another file");
      if (why == "other inside out")
        throw UsageError(quoted(in) + " lies inside " + quoted(out) +
                         ", which this run writes: it could be overwritten; write elsewhere");
      if (why == "out inside other")
        throw UsageError(quoted(out) + " lies inside " + quoted(in) +
                         ", whose motions are all read: a later run would read these outputs as inputs; write elsewhere");
    }
    for (std::size_t k = 0; k < i; ++k) {
      const Entry& other = outputs_[k];
      const std::string why = conflict(out.path, out.folder, other.path, other.folder);
      if (why == "same")
        throw UsageError(quoted(out) + " and " + quoted(other) +
                         " are the same file: one would overwrite the other; give each output its own file");
      if (!why.empty())
        throw UsageError(quoted(why == "other inside out" ? other : out) + " lies inside " +
                         quoted(why == "other inside out" ? out : other) + ": one would overwrite the other");
    }
  }
}

void refuse_output_over_inputs(const std::string& output, const std::vector<std::string>& inputs, const char* option) {
  RunFiles files;
  files.inputs(inputs);
  files.output(output, option);
  files.check();
}

void append_csv_field(std::string& csv, std::string_view field) {
  const std::string text = utf8_from_bytes(field);
  const bool quote = text.find_first_of(",\"\r\n") != std::string::npos ||
                     (!text.empty() && (text.front() == ' ' || text.back() == ' '));
  if (!quote) {
    csv += text;
    return;
  }
  csv += '"';
  for (char c : text) {
    if (c == '"') csv += '"';
    csv += c;
  }
  csv += '"';
}

std::string json_text(const nlohmann::json& j, int indent) { return dump_utf8(j, indent); }

void use_utf8_names(MotionFile& m) {
  bool changed = false;
  for (const Joint& j : m.skeleton.joints()) changed = changed || !is_valid_utf8(j.name);
  if (!changed) return;
  std::vector<Joint> joints = m.skeleton.joints();
  for (Joint& j : joints) {
    if (is_valid_utf8(j.name)) continue;
    std::string shown;
    for (unsigned char c : j.name) {
      static const char* hex = "0123456789ABCDEF";
      if (c < 0x80) shown += static_cast<char>(c);
      else shown += std::string("\\x") + hex[c >> 4] + hex[c & 15];
    }
    std::string utf8 = utf8_from_bytes(j.name);
    m.warnings.push_back({{m.source, 0, 0}, "joint name '" + shown + "' is not UTF-8; read as Windows-1252: '" + utf8 + "'"});
    j.name = std::move(utf8);
  }
  m.skeleton = Skeleton(std::move(joints));
}

}  // namespace vtmotion::cli
