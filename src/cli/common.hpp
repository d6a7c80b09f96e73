#pragma once
// Shared helpers of the subcommands: loading inputs, writing outputs, progress.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "vtmotion/asf_amc.hpp"
#include "vtmotion/bvh.hpp"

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

// Loads "FILE.bvh" or "SKELETON.asf MOTION.amc"; prints warnings to stderr.
MotionFile load_motion(const std::vector<std::string>& inputs);
// Writes to a file atomically, or to stdout when path is "-" or empty.
void write_output(const std::string& path, const std::string& content);
bool stderr_is_terminal();

// Progress on stderr when it is a terminal; quiet otherwise.
class Progress {
 public:
  Progress(std::string label, long long total);
  void update(long long done);
  ~Progress();

 private:
  std::string label_;
  long long total_;
  bool enabled_;
  int last_percent_ = -1;
};

}  // namespace vtmotion::cli
