#pragma once
// What the subcommands write: outputs that are not inputs, CSV fields, JSON text, names as UTF-8.
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "vtmotion/bvh.hpp"

namespace vtmotion::cli {

// Every file a run reads and every file it writes, checked together before any work (check()): an output
// that is an input, or two outputs that are one file, is a usage error (exit 2) naming both. Paths are
// compared as the files they reach: through another spelling, `..`, symbolic links (also a dangling link
// to where an input or another output is) and hard links. "-" and "" (standard input or output) are
// never compared.
class RunFiles {
 public:
  void input(const std::string& path, std::string what = "input");
  void inputs(const std::vector<std::string>& paths, const std::string& what = "input");
  void output(const std::string& path, std::string option = "-o");
  // A folder whose motions are all read (recursively): no output may lie inside it.
  void input_folder(const std::string& path, std::string what);
  // A folder the run writes and replaces files in: no input may lie inside it.
  void output_folder(const std::string& path, std::string what);
  void check() const;  // throws UsageError

 private:
  struct Entry {
    std::string path, what;
    bool folder = false;
  };
  std::vector<Entry> inputs_, outputs_;
};

// One output against inputs (RunFiles with one output).
void refuse_output_over_inputs(const std::string& output, const std::vector<std::string>& inputs,
                               const char* option = "-o");
// Whether two paths name one file: an existing one (also through links), or, when it does not exist yet,
// the same place (after following links and `..`).
bool same_file(const std::string& a, const std::string& b);
// Fails (Error, exit 1) before any work when `path` cannot be written as a file: it is a folder, or its
// folder does not exist. "" and "-" pass.
void require_writable_place(const std::string& path, const char* option);
// Whether `inner` is `folder` or lies inside it (through links and `..`).
bool inside_folder(const std::string& inner, const std::string& folder);

// Appends one CSV field (RFC 4180): quoted, with quotes doubled, when it holds a comma, a quote, CR or
// LF (or starts or ends with a space); names as UTF-8.
void append_csv_field(std::string& csv, std::string_view field);

// JSON text with every string as UTF-8 (text.hpp), never nlohmann's type_error 316.
std::string json_text(const nlohmann::json& j, int indent = 2);

// Joint names as UTF-8 (text.hpp: bytes that are not UTF-8 read as Windows-1252), with a warning per
// renamed joint, so every output, a model learned from the file and --highlight see one name.
void use_utf8_names(MotionFile& m);

}  // namespace vtmotion::cli
