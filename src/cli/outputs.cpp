#include "cli/outputs.hpp"

#include <filesystem>

#include "cli/arguments.hpp"
#include "core/json_text.hpp"
#include "vtmotion/text.hpp"

namespace vtmotion::cli {

bool same_file(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty() || a == "-" || b == "-") return false;
  std::error_code ec;
  return std::filesystem::equivalent(a, b, ec) && !ec;
}

void refuse_output_over_inputs(const std::string& output, const std::vector<std::string>& inputs, const char* option) {
  for (const auto& in : inputs)
    if (same_file(output, in))
      throw UsageError(std::string(option) + " '" + output + "' is the input '" + in +
                       "' (the same file): writing it would destroy what is read; write to another file");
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
