// vtmotion: the command-line tool. Each subcommand lives in its own file and registers itself.
// Exit codes: 0 done; 1 the run failed (a bad or unreadable input file, a write error, nothing to
// learn); 2 bad usage (unknown command or option, missing or malformed arguments); 3 check
// --fail-outside found a joint outside its region. CLI11's own codes never leak.
#include <cstring>
#include <iostream>

#include "cli/arguments.hpp"
#include "cli/common.hpp"

namespace {

constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;

std::string command_list(const std::vector<vtmotion::cli::Command>& cmds) {
  std::string s;
  for (const auto& c : cmds) s += (s.empty() ? "" : ", ") + std::string(c.name);
  return s;
}

int usage_error(const std::string& message, const std::string& command) {
  std::cerr << "error: " << message << "\n(see: vtmotion " << (command.empty() ? "" : command + " ") << "--help)\n";
  return kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vtmotion: motion-capture I/O, kinematics and vector-torsion feasible regions"};
  app.set_version_flag("--version", std::string(VTMOTION_VERSION));
  app.require_subcommand(1);
  std::vector<std::pair<CLI::App*, vtmotion::cli::Runner>> runners;
  auto& cmds = vtmotion::cli::commands();
  std::sort(cmds.begin(), cmds.end(), [](const auto& a, const auto& b) { return std::string(a.name) < b.name; });
  runners.reserve(cmds.size());
  for (const auto& c : cmds) {
    runners.emplace_back(nullptr, nullptr);
    CLI::App* sub = app.add_subcommand(c.name);
    runners.back().first = sub;
    c.setup(*sub, runners.back().second);
  }
  // The first word that is not an option names the command: say so when it is not one.
  if (argc < 2) return usage_error("give a command: " + command_list(cmds), "");
  if (argv[1][0] != '-') {
    bool known = false;
    for (const auto& c : cmds) known = known || std::strcmp(c.name, argv[1]) == 0;
    if (!known) return usage_error("unknown command '" + std::string(argv[1]) + "' (commands: " + command_list(cmds) + ")", "");
  }
  std::string command;
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    for (auto& [sub, r] : runners)
      if (sub->parsed()) command = sub->get_name();
    std::string message = e.what();
    if (dynamic_cast<const CLI::RequiredError*>(&e) && message == "A subcommand is required")
      message = "give a command: " + command_list(cmds);
    return usage_error(message, command);
  }
  try {
    for (auto& [sub, r] : runners)
      if (sub->parsed() && r) {
        command = sub->get_name();
        return r();
      }
  } catch (const vtmotion::cli::UsageError& e) {
    return usage_error(e.what(), command);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitFailed;
  }
  return 0;
}
