#include "cli/common.hpp"

#include "cli/outputs.hpp"

#include <unistd.h>

#include <filesystem>
#include <iostream>

#include "vtmotion/file_text.hpp"

namespace vtmotion::cli {

std::vector<Command>& commands() {
  static std::vector<Command> list;
  return list;
}

static bool ends_with(const std::string& s, const char* suffix) {
  const std::string t(suffix);
  if (s.size() < t.size()) return false;
  for (size_t i = 0; i < t.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - t.size() + i])) != t[i]) return false;
  return true;
}

// The --root-offset choice of the command being run (a process runs one command).
static std::string& root_offset_choice() {
  static std::string choice = "auto";
  return choice;
}

CLI::Option* add_motion_argument(CLI::App& app, const std::string& name, std::vector<std::string>& inputs) {
  app.add_option("--root-offset", root_offset_choice(),
                 "BVH root position: channels 'replace' the root OFFSET, 'add' to it, or 'auto' (add only when the "
                 "OFFSET is non-zero and replacing it would put the rest pose's lowest joint far below the floor)")
      ->check(CLI::IsMember({"replace", "add", "auto"}))
      ->capture_default_str();
  return app.add_option(name, inputs, "a BVH file, or SKELETON.asf MOTION.amc ('-' = standard input)")->required()->expected(1, 2);
}

// A named file, or standard input for "-" (read to its end: pipes and FIFOs work too).
static FileText read_input(const std::string& path) {
  return path == "-" ? FileText::read_descriptor(STDIN_FILENO, "<stdin>") : FileText::read_file(path);
}
static std::string input_name(const std::string& path) { return path == "-" ? "<stdin>" : path; }

const RigProfile* resolve_profile(const std::string& name, RigProfile& storage) {
  if (name.empty()) return nullptr;
  if (const RigProfile* p = find_builtin_profile(name)) return p;
  std::error_code ec;
  if (!std::filesystem::exists(name, ec)) {
    std::string names;
    for (const auto& p : builtin_profiles()) names += (names.empty() ? "" : ", ") + p.name;
    throw Error("unknown profile \"" + name + "\" (built-in: " + names + "; or give a profile JSON file)");
  }
  storage = read_profile(name);
  return &storage;
}

std::vector<ReferenceJoints> reference_table(const Skeleton& skeleton, const HumanoidMapping& mapping, const std::string& table) {
  if (table == "canonical") return canonical_reference_joints(skeleton, mapping, ReferenceTable::conditioned);
  if (table == "paper") return canonical_reference_joints(skeleton, mapping, ReferenceTable::paper);
  if (table == "analysed") return analysed_joints(skeleton, mapping, ReferenceTable::conditioned);
  if (table != "rule") throw Error("unknown reference table '" + table + "' (rule, canonical, paper or analysed)");
  std::vector<ReferenceJoints> refs = reference_joints(skeleton, &mapping);
  sort_paper_first(refs, mapping);
  return refs;
}

CLI::Option* add_table_option(CLI::App& app, std::string& table, const std::string& help) {
  return app.add_option("--table", table, help)->check(CLI::IsMember({"rule", "canonical", "paper", "analysed"}));
}

MotionFile load_motion(const std::vector<std::string>& inputs) {
  MotionFile m;
  BvhReadOptions options;
  options.root_offset = parse_root_offset(root_offset_choice()).value_or(RootOffset::automatic);
  if (inputs.size() == 1) {
    const FileText text = read_input(inputs[0]);
    m = parse_bvh(text.text(), input_name(inputs[0]), options);
  } else if (inputs.size() == 2) {
    std::string asf = inputs[0], amc = inputs[1];
    if ((ends_with(asf, ".amc") && ends_with(amc, ".asf")) || (asf == "-" && ends_with(amc, ".asf")) ||
        (amc == "-" && ends_with(asf, ".amc")))
      std::swap(asf, amc);
    if (asf == "-" && amc == "-") throw Error("only one of SKELETON.asf and MOTION.amc can be standard input");
    const FileText asf_text = read_input(asf);
    const AsfSkeleton skeleton = parse_asf(asf_text.text(), input_name(asf));
    const FileText amc_text = read_input(amc);
    m = parse_amc(skeleton, amc_text.text(), input_name(amc));
  } else {
    throw Error("give one BVH file or SKELETON.asf MOTION.amc");
  }
  use_utf8_names(m);
  for (const auto& w : m.warnings) std::cerr << ParseError(w.where, w.message).what() << " (warning)\n";
  return m;
}

void write_output(const std::string& path, const std::string& content) {
  if (path.empty() || path == "-") {
    std::fwrite(content.data(), 1, content.size(), stdout);
    std::fflush(stdout);
  } else {
    write_text_file_atomic(path, content);
  }
}

bool stderr_is_terminal() { return isatty(STDERR_FILENO) != 0; }

Progress::Progress(std::string label, long long total) : label_(std::move(label)), total_(total), enabled_(stderr_is_terminal() && total > 0) {}

void Progress::update(long long done) {
  if (!enabled_) return;
  const int pct = static_cast<int>(100 * done / total_);
  if (pct == last_percent_) return;
  last_percent_ = pct;
  std::fprintf(stderr, "\r%s %3d%% (%lld/%lld)", label_.c_str(), pct, done, total_);
  std::fflush(stderr);
}

void Progress::finish() {
  if (enabled_ && last_percent_ >= 0) std::fprintf(stderr, "\n");
  enabled_ = false;
}

Progress::~Progress() { finish(); }

}  // namespace vtmotion::cli
