// Splitting joint names for matching: prefix, tokens (separators and camelCase), side, stem.
#include "humanoid/names.hpp"

#include <array>
#include <cctype>

namespace vtmotion::detail {
namespace {

bool starts_with_ci(std::string_view s, std::string_view p) {
  if (s.size() < p.size()) return false;
  for (size_t i = 0; i < p.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[i])) != std::tolower(static_cast<unsigned char>(p[i]))) return false;
  return true;
}

bool is_separator(char c) { return c == '_' || c == '.' || c == ' ' || c == '-' || c == ':' || c == '\t'; }
bool is_upper(char c) { return std::isupper(static_cast<unsigned char>(c)) != 0; }
bool is_lower(char c) { return std::islower(static_cast<unsigned char>(c)) != 0; }
bool is_digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

// Prefixes exporters put before every joint name (after any "namespace:" part).
constexpr std::array<std::string_view, 7> kKnownPrefixes = {"CC_Base_", "Bip01_", "Bip01 ", "Bip001_", "Bip001 ",
                                                            "mixamorig_", "mixamorig1_"};

Side side_token(const std::string& t) {
  if (t == "l" || t == "left") return Side::left;
  if (t == "r" || t == "right") return Side::right;
  return Side::none;
}

}  // namespace

NameParts split_name(std::string_view name) {
  NameParts parts;
  std::string_view rest = name;
  if (const auto colon = rest.rfind(':'); colon != std::string_view::npos && colon + 1 < rest.size()) {
    parts.prefix = std::string(rest.substr(0, colon + 1));
    rest.remove_prefix(colon + 1);
  }
  for (std::string_view p : kKnownPrefixes) {
    if (rest.size() > p.size() && starts_with_ci(rest, p)) {
      parts.prefix += std::string(rest.substr(0, p.size()));
      rest.remove_prefix(p.size());
      break;
    }
  }
  std::vector<std::string> tokens;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) tokens.push_back(std::move(cur));
    cur.clear();
  };
  for (size_t i = 0; i < rest.size(); ++i) {
    const char c = rest[i];
    if (is_separator(c)) {
      flush();
      continue;
    }
    if (is_upper(c) && !cur.empty()) {
      const char prev = rest[i - 1];
      const char next = i + 1 < rest.size() ? rest[i + 1] : '\0';
      if (is_lower(prev) || is_digit(prev) || (is_upper(prev) && is_lower(next))) flush();
    }
    cur += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  flush();
  for (const auto& t : tokens) parts.key += t;

  size_t first = 0, last = tokens.size();
  if (tokens.size() >= 2) {
    if (const Side s = side_token(tokens.front()); s != Side::none) {
      parts.side = s;
      first = 1;
    } else if (const Side e = side_token(tokens.back()); e != Side::none) {
      parts.side = e;
      last = tokens.size() - 1;
    }
  }
  if (parts.side == Side::none && !tokens.empty()) {
    // All lower case and glued: "leftupleg", "rightarm".
    const std::string& t = tokens.front();
    for (const auto& [word, side] : {std::pair<std::string_view, Side>{"left", Side::left}, {"right", Side::right}}) {
      if (t.size() > word.size() && t.compare(0, word.size(), word) == 0) {
        parts.side = side;
        std::string stem = t.substr(word.size());
        for (size_t k = 1; k < tokens.size(); ++k) stem += tokens[k];
        parts.stem = stem;
        return parts;
      }
    }
  }
  for (size_t k = first; k < last; ++k) parts.stem += tokens[k];
  return parts;
}

bool same_joint_name(const NameParts& a, const NameParts& b) {
  if (!a.key.empty() && a.key == b.key) return true;
  return a.side != Side::none && a.side == b.side && !a.stem.empty() && a.stem == b.stem;
}

}  // namespace vtmotion::detail
