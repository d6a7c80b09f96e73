// vtmotion: the command-line tool. Each subcommand lives in its own file and registers itself.
#include <iostream>

#include "cli/common.hpp"

int main(int argc, char** argv) {
  CLI::App app{"vtmotion: motion-capture I/O, kinematics and vector-torsion feasible regions"};
  app.set_version_flag("--version", std::string(VTMOTION_VERSION));
  app.require_subcommand(1);
  vtmotion::cli::Runner run;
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (auto& [sub, r] : runners)
      if (sub->parsed() && r) return r();
  } catch (const vtmotion::ParseError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
