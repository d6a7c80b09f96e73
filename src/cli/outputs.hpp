#pragma once
// What the subcommands write: outputs that are not inputs, CSV fields, JSON text, names as UTF-8.
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "vtmotion/bvh.hpp"

namespace vtmotion::cli {

// Refuses (a usage error, exit 2) an output that is one of the inputs: the same file, also through a
// symbolic or hard link (std::filesystem::equivalent), so a run never destroys what it reads.
void refuse_output_over_inputs(const std::string& output, const std::vector<std::string>& inputs,
                               const char* option = "-o");
// Whether two paths name one existing file.
bool same_file(const std::string& a, const std::string& b);

// Appends one CSV field (RFC 4180): quoted, with quotes doubled, when it holds a comma, a quote, CR or
// LF (or starts or ends with a space); names as UTF-8.
void append_csv_field(std::string& csv, std::string_view field);

// JSON text with every string as UTF-8 (text.hpp), never nlohmann's type_error 316.
std::string json_text(const nlohmann::json& j, int indent = 2);

// Joint names as UTF-8 (text.hpp: bytes that are not UTF-8 read as Windows-1252), with a warning per
// renamed joint, so every output, a model learned from the file and --highlight see one name.
void use_utf8_names(MotionFile& m);

}  // namespace vtmotion::cli
