// Region model: per-joint (zeta, omega) histograms, merging, and the JSON file format
// (constraints/README.md describes the format).
#include "vtmotion/region_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string_view>

#include "vtmotion/bvh.hpp"
#include "vtmotion/error.hpp"
#include "vtmotion/rest_calibration.hpp"
#include "vtmotion/text.hpp"

namespace vtmotion {

std::uint64_t JointHistogram::total() const {
  std::uint64_t t = 0;
  for (std::uint64_t c : counts) t += c;
  return t;
}

namespace {

int bins_for(double bin_deg) {
  if (!(bin_deg > 0.0) || !(bin_deg <= 90.0))
    throw Error("bin size must be in (0, 90] degrees, got " + std::to_string(bin_deg));
  const double n = 180.0 / bin_deg;
  const double r = std::round(n);
  if (std::abs(n - r) > 1e-9 * r || r > 1800)
    throw Error("bin size must divide 180 degrees into at most 1800 rows (>= 0.1 degrees), got " + std::to_string(bin_deg));
  return static_cast<int>(r);
}

}  // namespace

double smallest_bin_deg(std::size_t joints) {
  joints = std::max<std::size_t>(joints, 1);
  // n rows give 2 n^2 cells per joint.
  std::uint64_t n = static_cast<std::uint64_t>(std::sqrt(static_cast<double>(kMaxModelCells) / (2.0 * joints)));
  while (n > 1 && 2 * n * n * joints > kMaxModelCells) --n;
  n = std::min<std::uint64_t>(n, 1800);
  while (n > 1 && 180000 % n != 0) --n;  // 180 / n with at most 3 decimals
  return 180.0 / static_cast<double>(n);
}

void check_model_size(double bin_deg, std::size_t joints) {
  const RegionModel grid(bin_deg);  // a valid bin size first
  const std::uint64_t cells = static_cast<std::uint64_t>(grid.zeta_bins()) * grid.omega_bins();
  if (joints == 0 || cells <= kMaxModelCells / joints) return;
  char bin[32], smallest[32];
  std::snprintf(bin, sizeof bin, "%g", bin_deg);
  std::snprintf(smallest, sizeof smallest, "%g", smallest_bin_deg(joints));
  throw ModelSizeError("a model of " + std::to_string(joints) + " joints with " + bin + "-degree cells has " +
                       std::to_string(cells) + " cells per joint: they exceed the limit of 2^26 cells in all; the "
                       "smallest bin for " + std::to_string(joints) + " joints is " + smallest + " degrees");
}

RegionModel::RegionModel(double bin_deg) : bin_deg_(bin_deg) {
  zeta_bins_ = bins_for(bin_deg);
  omega_bins_ = 2 * zeta_bins_;
}

int RegionModel::zeta_bin(double zeta_deg) const {
  if (!std::isfinite(zeta_deg)) return -1;
  const int z = static_cast<int>(std::floor(zeta_deg / bin_deg_));
  return std::clamp(z, 0, zeta_bins_ - 1);
}

int RegionModel::omega_bin(double omega_deg) const {
  if (!std::isfinite(omega_deg)) return -1;
  double w = omega_deg;
  if (!(w >= 0.0 && w < 360.0)) {  // frame_angles already gives [0, 360): skip fmod then
    w = std::fmod(w, 360.0);
    if (w < 0) w += 360.0;
  }
  int c = static_cast<int>(std::floor(w / bin_deg_));
  if (c >= omega_bins_) c -= omega_bins_;  // w within rounding of 360
  if (c < 0) c = 0;
  return c;
}

bool RegionModel::add(JointHistogram& h, double zeta_deg, double omega_deg) const {
  const int z = zeta_bin(zeta_deg);
  int w = omega_bin(omega_deg);
  if (z < 0) return false;
  if (w < 0) {
    // omega undefined: on the axis (or references collinear). In a pole row the direction is the pole
    // (within a cell) whatever omega: count it in column 0 of that row. Elsewhere it is unknown.
    if (std::isinf(omega_deg) || (z != 0 && z != zeta_bins_ - 1)) return false;
    w = 0;
  }
  ++h.counts[static_cast<std::size_t>(z) * omega_bins_ + w];
  return true;
}

JointHistogram* RegionModel::find(const std::string& joint) {
  for (auto& j : joints)
    if (j.joint == joint) return &j;
  return nullptr;
}

const JointHistogram* RegionModel::find(const std::string& joint) const {
  for (const auto& j : joints)
    if (j.joint == joint) return &j;
  return nullptr;
}

JointHistogram& RegionModel::get_or_add(const std::string& joint, const std::array<std::string, 3>& refs, bool buildable) {
  if (JointHistogram* h = find(joint)) {
    if (h->refs != refs)
      throw Error("joint " + joint + ": references " + h->refs[0] + ", " + h->refs[1] + ", " + h->refs[2] +
                  " in the model but " + refs[0] + ", " + refs[1] + ", " + refs[2] + " here");
    return *h;
  }
  check_model_size(bin_deg_, joints.size() + 1);
  JointHistogram h;
  h.joint = joint;
  h.refs = refs;
  h.buildable = buildable;
  h.counts.assign(static_cast<std::size_t>(zeta_bins_) * omega_bins_, 0);
  joints.push_back(std::move(h));
  return joints.back();
}

namespace {
std::string merge_profiles(const std::string& a, const std::string& b) {
  std::set<std::string> names;
  for (const std::string* s : {&a, &b}) {
    std::size_t start = 0;
    while (start <= s->size()) {
      std::size_t end = s->find(',', start);
      if (end == std::string::npos) end = s->size();
      std::string n = s->substr(start, end - start);
      while (!n.empty() && n.front() == ' ') n.erase(n.begin());
      while (!n.empty() && n.back() == ' ') n.pop_back();
      if (!n.empty()) names.insert(n);
      start = end + 1;
    }
  }
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ",") + n;
  return out;
}
}  // namespace

void RegionModel::merge(const RegionModel& other) {
  if (other.zeta_bins_ != zeta_bins_ || other.omega_bins_ != omega_bins_)
    throw Error("cannot merge models with different bin sizes (" + std::to_string(bin_deg_) + " and " +
                std::to_string(other.bin_deg_) + " degrees)");
  const bool empty = joints.empty() && provenance.frames == 0;
  if (!empty && calibration != other.calibration)
    throw Error("cannot merge a model with calibration '" + calibration + "' and one with '" + other.calibration +
                "' (angles measured differently)");
  if (!empty && reference_table != other.reference_table)
    throw Error("cannot merge a model of reference table '" + reference_table + "' and one of '" + other.reference_table +
                "' (angles measured in other frames)");
  for (const auto& oh : other.joints) {  // check everything first: a failed merge changes nothing
    const JointHistogram* mine = find(oh.joint);
    if (!mine) continue;
    if (mine->refs != oh.refs)
      throw Error("joint " + oh.joint + ": references " + mine->refs[0] + ", " + mine->refs[1] + ", " + mine->refs[2] +
                  " in one model but " + oh.refs[0] + ", " + oh.refs[1] + ", " + oh.refs[2] + " in the other");
    if (mine->buildable != oh.buildable)
      throw Error("joint " + oh.joint + " is buildable in one model and verify-only in the other");
    // Counts add without wrapping: every cell, and the joint's total, stay below 2^64.
    constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
    std::uint64_t total = 0;
    for (std::size_t i = 0; i < oh.counts.size(); ++i) {
      if (mine->counts[i] > kMax - oh.counts[i])
        throw Error("joint " + oh.joint + ", cell [" + std::to_string(i / omega_bins_) + ", " + std::to_string(i % omega_bins_) +
                    "]: the counts " + std::to_string(mine->counts[i]) + " and " + std::to_string(oh.counts[i]) +
                    " add up to more than 2^64 - 1");
      const std::uint64_t c = mine->counts[i] + oh.counts[i];
      if (total > kMax - c) throw Error("joint " + oh.joint + ": the merged counts add up to more than 2^64 - 1");
      total += c;
    }
  }
  {
    std::size_t added = joints.size();
    for (const auto& oh : other.joints) added += find(oh.joint) ? 0 : 1;
    check_model_size(bin_deg_, added);
  }
  {
    constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
    const ModelProvenance& p = provenance;
    const ModelProvenance& q = other.provenance;
    if (p.frames > kMax - q.frames || p.files > kMax - q.files || p.files_failed > kMax - q.files_failed)
      throw Error("provenance: the merged frame or file counts add up to more than 2^64 - 1");
  }
  for (const auto& oh : other.joints) {
    JointHistogram& h = get_or_add(oh.joint, oh.refs, oh.buildable);
    for (std::size_t i = 0; i < h.counts.size(); ++i) h.counts[i] += oh.counts[i];
    h.tolerance.zeta_deg = std::max(h.tolerance.zeta_deg, oh.tolerance.zeta_deg);
    h.tolerance.omega_deg = std::max(h.tolerance.omega_deg, oh.tolerance.omega_deg);
  }
  if (tolerance_fit.method.empty()) {
    tolerance_fit = other.tolerance_fit;
  } else if (!other.tolerance_fit.method.empty()) {
    for (const auto& s : other.tolerance_fit.subjects)
      if (std::find(tolerance_fit.subjects.begin(), tolerance_fit.subjects.end(), s) == tolerance_fit.subjects.end())
        tolerance_fit.subjects.push_back(s);
    std::sort(tolerance_fit.subjects.begin(), tolerance_fit.subjects.end());
  }
  profile = merge_profiles(profile, other.profile);
  if (empty) calibration = other.calibration;
  if (empty) reference_table = other.reference_table;
  provenance.inputs.insert(provenance.inputs.end(), other.provenance.inputs.begin(), other.provenance.inputs.end());
  provenance.frames += other.provenance.frames;
  provenance.files += other.provenance.files;
  provenance.files_failed += other.provenance.files_failed;
}

// ---------------------------------------------------------------------------------------------
// JSON

namespace {

// Names are bytes, written as UTF-8 (text.hpp).
std::string quoted(const std::string& s) { return nlohmann::json(utf8_from_bytes(s)).dump(); }

}  // namespace

std::string region_model_to_json(const RegionModel& m) {
  check_model_size(m.bin_deg(), m.joints.size());  // what the reader would refuse is never written
  std::string o;
  o.reserve(1 << 20);
  bool tolerances = !m.tolerance_fit.method.empty();
  for (const auto& h : m.joints) tolerances = tolerances || !h.tolerance.empty();
  o += "{\n  \"format\": \"vtmotion-regions\",\n  \"version\": ";
  o += !m.reference_table.empty() ? std::to_string(RegionModel::kFormatVersion)
       : tolerances                 ? std::string("2")
                                    : std::string("1");
  o += ",\n  \"bin_deg\": ";
  append_number(o, m.bin_deg());
  o += ",\n  \"zeta_bins\": " + std::to_string(m.zeta_bins());
  o += ",\n  \"omega_bins\": " + std::to_string(m.omega_bins());
  o += ",\n  \"counts_layout\": \"sparse [zeta_bin, omega_bin, count]\"";
  o += ",\n  \"profile\": " + quoted(m.profile);
  if (!m.calibration.empty()) o += ",\n  \"calibration\": " + quoted(m.calibration);
  if (!m.reference_table.empty()) o += ",\n  \"reference_table\": " + quoted(m.reference_table);
  if (!m.tolerance_fit.method.empty()) {
    const ToleranceFit& t = m.tolerance_fit;
    o += ",\n  \"tolerance_fit\": {\"method\": " + quoted(t.method) + ", \"share\": ";
    append_number(o, t.share);
    o += ", \"subject_share\": ";
    append_number(o, t.subject_share);
    o += ", \"mass\": ";
    append_number(o, t.mass);
    o += ", \"smoothing_deg\": ";
    append_number(o, t.smoothing_deg);
    o += ", \"subjects\": [";
    for (std::size_t i = 0; i < t.subjects.size(); ++i) o += (i ? ", " : "") + quoted(t.subjects[i]);
    o += "]}";
  }
  const auto& p = m.provenance;
  o += ",\n  \"provenance\": {\n    \"tool_version\": " + quoted(p.tool_version);
  o += ",\n    \"date\": " + quoted(p.date);
  o += ",\n    \"frames\": " + std::to_string(p.frames);
  o += ",\n    \"files\": " + std::to_string(p.files);
  o += ",\n    \"files_failed\": " + std::to_string(p.files_failed);
  o += ",\n    \"inputs\": [";
  for (std::size_t i = 0; i < p.inputs.size(); ++i) o += (i ? ",\n      " : "\n      ") + quoted(p.inputs[i]);
  o += p.inputs.empty() ? "]" : "\n    ]";
  o += "\n  },\n  \"joints\": [";
  for (std::size_t k = 0; k < m.joints.size(); ++k) {
    const JointHistogram& h = m.joints[k];
    o += k ? ",\n    {" : "\n    {";
    o += "\"name\": " + quoted(h.joint) + ", \"refs\": [" + quoted(h.refs[0]) + ", " + quoted(h.refs[1]) + ", " +
         quoted(h.refs[2]) + "], \"buildable\": " + (h.buildable ? "true" : "false") +
         ", \"total\": " + std::to_string(h.total());
    if (tolerances) {
      o += ", \"tolerance\": {\"zeta_deg\": ";
      append_number(o, h.tolerance.zeta_deg);
      o += ", \"omega_deg\": ";
      append_number(o, h.tolerance.omega_deg);
      o += "}";
    }
    o += ",\n     \"counts\": [";
    bool first = true;
    for (int z = 0; z < m.zeta_bins(); ++z) {
      bool row_started = false;
      for (int w = 0; w < m.omega_bins(); ++w) {
        const std::uint64_t c = h.counts[static_cast<std::size_t>(z) * m.omega_bins() + w];
        if (c == 0) continue;
        if (!first) o += ',';
        if (!row_started) o += "\n      ";
        row_started = true;
        first = false;
        o += '[' + std::to_string(z) + ',' + std::to_string(w) + ',' + std::to_string(c) + ']';
      }
    }
    o += first ? "]}" : "\n     ]}";
  }
  o += m.joints.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return o;
}

void write_region_model(const RegionModel& model, const std::filesystem::path& path) {
  write_text_file_atomic(path, region_model_to_json(model));
}

namespace {

// Converts a byte offset into 1-based line and column (columns count bytes).
SourceLocation location_of(const std::string& text, std::size_t offset, const std::string& file) {
  offset = std::min(offset, text.size());
  int line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < offset; ++i)
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  return {file, line, static_cast<int>(offset - line_start) + 1};
}

// Finds the byte offset of the value at a JSON pointer path in (already validated) JSON text, so
// errors about content point at the right place. Tokens are object keys or array indices.
class JsonLocator {
 public:
  explicit JsonLocator(const std::string& t) : t_(t) {}
  std::size_t find(const std::vector<std::string>& path) {
    i_ = 0;
    ws();
    for (const auto& tok : path) {
      if (i_ >= t_.size()) return t_.size();
      if (t_[i_] == '{') {
        ++i_;
        bool found = false;
        while (true) {
          ws();
          if (i_ >= t_.size() || t_[i_] == '}') break;
          const std::string key = str();
          ws();
          if (i_ < t_.size() && t_[i_] == ':') ++i_;
          ws();
          if (key == tok) {
            found = true;
            break;
          }
          skip_value();
          ws();
          if (i_ < t_.size() && t_[i_] == ',') ++i_;
        }
        if (!found) return i_;
      } else if (t_[i_] == '[') {
        ++i_;
        const long idx = std::strtol(tok.c_str(), nullptr, 10);
        for (long k = 0; k < idx; ++k) {
          ws();
          if (i_ >= t_.size() || t_[i_] == ']') return i_;
          skip_value();
          ws();
          if (i_ < t_.size() && t_[i_] == ',') ++i_;
        }
        ws();
      } else {
        return i_;
      }
    }
    return i_;
  }

 private:
  void ws() {
    while (i_ < t_.size() && (t_[i_] == ' ' || t_[i_] == '\n' || t_[i_] == '\r' || t_[i_] == '\t')) ++i_;
  }
  std::string str() {
    const std::size_t start = i_;
    if (i_ >= t_.size() || t_[i_] != '"') return {};
    ++i_;
    while (i_ < t_.size() && t_[i_] != '"') i_ += t_[i_] == '\\' ? 2 : 1;
    ++i_;
    try {
      return nlohmann::json::parse(t_.substr(start, i_ - start)).get<std::string>();
    } catch (const std::exception&) {
      return {};
    }
  }
  void skip_value() {
    ws();
    if (i_ >= t_.size()) return;
    const char c = t_[i_];
    if (c == '"') {
      str();
    } else if (c == '{' || c == '[') {
      int depth = 0;
      while (i_ < t_.size()) {
        const char d = t_[i_];
        if (d == '"') {
          str();
          continue;
        }
        if (d == '{' || d == '[') ++depth;
        if (d == '}' || d == ']') --depth;
        ++i_;
        if (depth == 0) return;
      }
    } else {
      while (i_ < t_.size() && t_[i_] != ',' && t_[i_] != '}' && t_[i_] != ']' && t_[i_] != ' ' && t_[i_] != '\n') ++i_;
    }
  }
  const std::string& t_;
  std::size_t i_ = 0;
};

class ModelReader {
 public:
  ModelReader(const std::string& text, const std::string& file) : text_(text), file_(file) {}

  [[noreturn]] void fail(const std::vector<std::string>& path, const std::string& message) const {
    std::string pointer;
    for (const auto& p : path) pointer += '/' + p;
    JsonLocator loc(text_);
    throw ParseError(location_of(text_, loc.find(path), file_), (pointer.empty() ? "" : pointer + ": ") + message);
  }

  const nlohmann::json& member(const nlohmann::json& obj, const std::vector<std::string>& path, const char* key,
                               bool required = true) const {
    static const nlohmann::json null_value;
    auto it = obj.find(key);
    if (it == obj.end()) {
      if (required) fail(path, std::string("missing \"") + key + "\"");
      return null_value;
    }
    return *it;
  }

  std::uint64_t uint(const nlohmann::json& v, const std::vector<std::string>& path) const {
    if (!v.is_number_unsigned()) {
      if (v.is_number_integer()) fail(path, "must not be negative");
      fail(path, std::string("expected a non-negative integer, got ") + v.type_name());
    }
    return v.get<std::uint64_t>();
  }

  // A finite number in [lo, hi] at obj[key] (required).
  double number(const nlohmann::json& obj, std::vector<std::string> path, const char* key, double lo, double hi) const {
    const auto& v = member(obj, path, key);
    path.push_back(key);
    if (!v.is_number()) fail(path, std::string("expected a number, got ") + v.type_name());
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi)
      fail(path, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return x;
  }
  double fraction(const nlohmann::json& obj, const char* key) const { return number(obj, {"tolerance_fit"}, key, 0.0, 1.0); }

  std::string string(const nlohmann::json& v, const std::vector<std::string>& path) const {
    if (!v.is_string()) fail(path, std::string("expected a string, got ") + v.type_name());
    return v.get<std::string>();
  }

  RegionModel read() {
    nlohmann::json doc;
    try {
      doc = nlohmann::json::parse(text_);
    } catch (const nlohmann::json::parse_error& e) {
      // e.byte is the 1-based index of the last character read.
      std::string msg = e.what();
      if (auto p = msg.find("syntax error"); p != std::string::npos) msg = msg.substr(p);
      else if (auto q = msg.find("] "); q != std::string::npos) msg = msg.substr(q + 2);
      throw ParseError(location_of(text_, e.byte > 0 ? e.byte - 1 : 0, file_), "invalid JSON: " + msg);
    } catch (const nlohmann::json::exception& e) {
      // Out of range numbers ("number overflow parsing '1e999999'") carry no position: find the text.
      std::string msg = e.what();
      if (auto q = msg.find("] "); q != std::string::npos) msg = msg.substr(q + 2);
      SourceLocation where{file_, 0, 0};
      const auto a = msg.find('\''), b = msg.rfind('\'');
      if (a != std::string::npos && b > a + 1)
        if (const auto at = text_.find(msg.substr(a + 1, b - a - 1)); at != std::string::npos) where = location_of(text_, at, file_);
      throw ParseError(where, "invalid JSON: " + msg);
    }
    if (!doc.is_object()) fail({}, "a region model is a JSON object");
    const auto& fmt_v = member(doc, {"format"}, "format");
    if (!fmt_v.is_string() || fmt_v.get<std::string>() != "vtmotion-regions")
      fail({"format"}, "not a vtmotion region model (\"format\" must be \"vtmotion-regions\")");
    const std::uint64_t version = uint(member(doc, {}, "version"), {"version"});
    if (version < 1 || version > static_cast<std::uint64_t>(RegionModel::kFormatVersion))
      fail({"version"}, "format version " + std::to_string(version) + " is not supported (this program reads versions 1 to " +
                            std::to_string(RegionModel::kFormatVersion) + "; a newer vtmotion wrote it)");
    const auto& bin_v = member(doc, {}, "bin_deg");
    if (!bin_v.is_number()) fail({"bin_deg"}, "expected a number");
    std::optional<RegionModel> model;
    try {
      model.emplace(bin_v.get<double>());
    } catch (const Error& e) {
      fail({"bin_deg"}, e.what());
    }
    RegionModel& m = *model;
    if (doc.contains("zeta_bins") && uint(doc["zeta_bins"], {"zeta_bins"}) != static_cast<std::uint64_t>(m.zeta_bins()))
      fail({"zeta_bins"}, "does not match bin_deg (expected " + std::to_string(m.zeta_bins()) + ")");
    if (doc.contains("omega_bins") && uint(doc["omega_bins"], {"omega_bins"}) != static_cast<std::uint64_t>(m.omega_bins()))
      fail({"omega_bins"}, "does not match bin_deg (expected " + std::to_string(m.omega_bins()) + ")");
    if (doc.contains("counts_layout") && string(doc["counts_layout"], {"counts_layout"}).rfind("sparse", 0) != 0)
      fail({"counts_layout"}, "only the sparse layout is supported");
    if (doc.contains("profile")) m.profile = string(doc["profile"], {"profile"});
    if (doc.contains("calibration")) {
      m.calibration = string(doc["calibration"], {"calibration"});
      if (!m.calibration.empty() && !is_rest_calibration(m.calibration))
        fail({"calibration"}, "unknown calibration '" + m.calibration + "' (this program knows '" +
                                  std::string(kRestCalibrationName) + "' and '" + std::string(kRestBoneCalibrationName) + "')");
    }
    if (doc.contains("reference_table")) {
      if (version < 3) fail({"reference_table"}, "a reference table needs format version 3");
      m.reference_table = string(doc["reference_table"], {"reference_table"});
      if (!parse_reference_table(m.reference_table))
        fail({"reference_table"}, "unknown reference table '" + m.reference_table + "' (this program knows 'conditioned' and 'paper')");
    }
    if (doc.contains("tolerance_fit")) {
      if (version < 2) fail({"tolerance_fit"}, "tolerances need format version 2");
      const auto& t = doc["tolerance_fit"];
      if (!t.is_object()) fail({"tolerance_fit"}, "expected an object");
      ToleranceFit& f = m.tolerance_fit;
      f.method = string(member(t, {"tolerance_fit"}, "method"), {"tolerance_fit", "method"});
      if (f.method != kToleranceMethod)
        fail({"tolerance_fit", "method"}, "unknown tolerance method '" + f.method + "' (this program knows '" +
                                              std::string(kToleranceMethod) + "')");
      f.share = fraction(t, "share");
      f.subject_share = fraction(t, "subject_share");
      f.mass = fraction(t, "mass");
      f.smoothing_deg = number(t, {"tolerance_fit", "smoothing_deg"}, "smoothing_deg", 0.0, 90.0);
      if (t.contains("subjects")) {
        const auto& sv = t["subjects"];
        if (!sv.is_array()) fail({"tolerance_fit", "subjects"}, "expected an array of names");
        for (std::size_t i = 0; i < sv.size(); ++i) f.subjects.push_back(string(sv[i], {"tolerance_fit", "subjects", std::to_string(i)}));
      }
    }
    if (doc.contains("provenance")) {
      const auto& p = doc["provenance"];
      if (!p.is_object()) fail({"provenance"}, "expected an object");
      auto& pv = m.provenance;
      if (p.contains("tool_version")) pv.tool_version = string(p["tool_version"], {"provenance", "tool_version"});
      if (p.contains("date")) pv.date = string(p["date"], {"provenance", "date"});
      if (p.contains("frames")) pv.frames = uint(p["frames"], {"provenance", "frames"});
      if (p.contains("files")) pv.files = uint(p["files"], {"provenance", "files"});
      if (p.contains("files_failed")) pv.files_failed = uint(p["files_failed"], {"provenance", "files_failed"});
      if (p.contains("inputs")) {
        const auto& in = p["inputs"];
        if (!in.is_array()) fail({"provenance", "inputs"}, "expected an array of file names");
        for (std::size_t i = 0; i < in.size(); ++i) pv.inputs.push_back(string(in[i], {"provenance", "inputs", std::to_string(i)}));
      }
    }
    const auto& joints = member(doc, {}, "joints");
    if (!joints.is_array()) fail({"joints"}, "expected an array");
    // Memory guard against hostile files: the limit learn and merge keep too (kMaxModelCells; the
    // default grid allows 4142 joints).
    try {
      check_model_size(m.bin_deg(), joints.size());
    } catch (const ModelSizeError& e) {
      fail({"joints"}, e.what());
    }
    for (std::size_t k = 0; k < joints.size(); ++k) {
      const std::string ks = std::to_string(k);
      std::uint64_t sum = 0;  // checked: a sum that wraps modulo 2^64 could match a crafted total
      const auto& j = joints[k];
      if (!j.is_object()) fail({"joints", ks}, "expected an object");
      const std::string name = string(member(j, {"joints", ks}, "name"), {"joints", ks, "name"});
      if (name.empty()) fail({"joints", ks, "name"}, "empty joint name");
      if (m.find(name)) fail({"joints", ks, "name"}, "joint " + name + " appears twice");
      const auto& refs_v = member(j, {"joints", ks}, "refs");
      if (!refs_v.is_array() || refs_v.size() != 3) fail({"joints", ks, "refs"}, "expected three reference joint names");
      std::array<std::string, 3> refs;
      for (int r = 0; r < 3; ++r) refs[r] = string(refs_v[r], {"joints", ks, "refs", std::to_string(r)});
      bool buildable = false;
      if (j.contains("buildable")) {
        if (!j["buildable"].is_boolean()) fail({"joints", ks, "buildable"}, "expected true or false");
        buildable = j["buildable"].get<bool>();
      }
      JointHistogram& h = m.get_or_add(name, refs, buildable);
      if (j.contains("tolerance")) {
        const std::vector<std::string> at{"joints", ks, "tolerance"};
        if (version < 2) fail(at, "tolerances need format version 2");
        const auto& t = j["tolerance"];
        if (!t.is_object()) fail(at, "expected {\"zeta_deg\": ..., \"omega_deg\": ...}");
        h.tolerance.zeta_deg = number(t, at, "zeta_deg", 0.0, 180.0);
        h.tolerance.omega_deg = number(t, at, "omega_deg", 0.0, 360.0);
      }
      const auto& counts = member(j, {"joints", ks}, "counts");
      if (!counts.is_array()) fail({"joints", ks, "counts"}, "expected an array of [zeta_bin, omega_bin, count]");
      for (std::size_t c = 0; c < counts.size(); ++c) {
        const std::vector<std::string> at{"joints", ks, "counts", std::to_string(c)};
        const auto& t = counts[c];
        if (!t.is_array() || t.size() != 3) fail(at, "expected [zeta_bin, omega_bin, count]");
        const std::uint64_t z = uint(t[0], at), w = uint(t[1], at), n = uint(t[2], at);
        if (z >= static_cast<std::uint64_t>(m.zeta_bins()))
          fail(at, "zeta_bin " + std::to_string(z) + " out of range [0, " + std::to_string(m.zeta_bins()) + ")");
        if (w >= static_cast<std::uint64_t>(m.omega_bins()))
          fail(at, "omega_bin " + std::to_string(w) + " out of range [0, " + std::to_string(m.omega_bins()) + ")");
        std::uint64_t& cell = h.counts[z * static_cast<std::uint64_t>(m.omega_bins()) + w];
        if (cell != 0) fail(at, "cell [" + std::to_string(z) + ", " + std::to_string(w) + "] listed twice");
        if (sum > std::numeric_limits<std::uint64_t>::max() - n)
          fail(at, "the counts of joint " + name + " add up to more than 2^64 - 1");
        sum += n;
        cell = n;
      }
      if (j.contains("total") && uint(j["total"], {"joints", ks, "total"}) != h.total())
        fail({"joints", ks, "total"}, "total " + std::to_string(j["total"].get<std::uint64_t>()) +
                                          " differs from the sum of the counts " + std::to_string(h.total()));
    }
    return std::move(*model);
  }

 private:
  const std::string& text_;
  const std::string& file_;
};

}  // namespace

RegionModel region_model_from_json(const std::string& text, const std::string& file_name) {
  try {
    return ModelReader(text, file_name).read();
  } catch (const nlohmann::json::exception& e) {  // not expected after the checks; never let one escape
    throw ParseError({file_name, 0, 0}, std::string("invalid region model: ") + e.what());
  }
}

RegionModel read_region_model(const std::filesystem::path& path) {
  return region_model_from_json(read_text_file(path), path.string());
}

}  // namespace vtmotion
