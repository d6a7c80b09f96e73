#pragma once
// JSON text whose strings are UTF-8 whatever bytes the names held (text.hpp): nlohmann::json refuses to
// dump invalid UTF-8 (type_error 316), so every string and key goes through utf8_from_bytes first.
#include <nlohmann/json.hpp>
#include <string>

#include "vtmotion/text.hpp"

namespace vtmotion {

inline nlohmann::json utf8_json(const nlohmann::json& j) {
  if (j.is_string()) return utf8_from_bytes(j.get_ref<const std::string&>());
  if (j.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& v : j) out.push_back(utf8_json(v));
    return out;
  }
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto it = j.begin(); it != j.end(); ++it) out[utf8_from_bytes(it.key())] = utf8_json(it.value());
    return out;
  }
  return j;
}

// j.dump(indent), with every string as UTF-8.
inline std::string dump_utf8(const nlohmann::json& j, int indent = -1) {
  try {
    return j.dump(indent);
  } catch (const nlohmann::json::type_error&) {  // invalid UTF-8 somewhere: convert and dump again
    return utf8_json(j).dump(indent);
  }
}

}  // namespace vtmotion
