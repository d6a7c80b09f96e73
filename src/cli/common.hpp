#pragma once
// Shared helpers of the subcommands: loading inputs, writing outputs, progress.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "vtmotion/asf_amc.hpp"
#include "vtmotion/bvh.hpp"
#include "vtmotion/humanoid.hpp"
#include "vtmotion/vector_torsion.hpp"

namespace vtmotion::cli {

// A subcommand registers itself with the app; `run` is set to what the command does.
using Runner = std::function<int()>;
struct Command {
  const char* name;
  void (*setup)(CLI::App& app, Runner& run);
};
std::vector<Command>& commands();
struct Register {
  Register(const char* name, void (*setup)(CLI::App&, Runner&)) { commands().push_back({name, setup}); }
};

// The positional motion argument every command takes: "FILE.bvh" or "SKELETON.asf MOTION.amc".
CLI::Option* add_motion_argument(CLI::App& app, const std::string& name, std::vector<std::string>& inputs);
// Loads "FILE.bvh" or "SKELETON.asf MOTION.amc"; prints warnings to stderr.
MotionFile load_motion(const std::vector<std::string>& inputs);
// --profile: "" -> nullptr (detected); a built-in profile name; else a profile JSON file read into storage.
const RigProfile* resolve_profile(const std::string& name, RigProfile& storage);
// --table: "rule" (reference_joints, paper joints first), "canonical" or "analysed".
std::vector<ReferenceJoints> reference_table(const Skeleton& skeleton, const HumanoidMapping& mapping, const std::string& table);
// The --table option with its three choices.
CLI::Option* add_table_option(CLI::App& app, std::string& table, const std::string& help);
// Writes to a file atomically, or to stdout when path is "-" or empty.
void write_output(const std::string& path, const std::string& content);
bool stderr_is_terminal();

// Progress on stderr when it is a terminal; quiet otherwise.
class Progress {
 public:
  Progress(std::string label, long long total);
  void update(long long done);
  void finish();  // ends the progress line (before a summary is printed); the destructor calls it
  ~Progress();

 private:
  std::string label_;
  long long total_;
  bool enabled_;
  int last_percent_ = -1;
};

}  // namespace vtmotion::cli
