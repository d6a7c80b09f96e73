#pragma once
// Running the command-line tool as a separate process in tests (VTMOTION_CLI is the built binary).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "vtmotion/bvh.hpp"

namespace vtmotion::test {

struct CliResult {
  int status = -1;  // exit code; -1 when killed by a signal
  std::string out, err;
};

// Single-quoted for sh.
inline std::string sh_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// A test with its own temporary folder and `run("ARGS")` = `vtmotion ARGS` (ARGS is shell text).
class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("vtmotion-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::permissions(dir_, std::filesystem::perms::owner_all, std::filesystem::perm_options::add, ec);
    std::filesystem::remove_all(dir_, ec);
  }
  // The binary under test: VTMOTION_TEST_CLI when set (another build, e.g. from before a fix), else ours.
  static std::string cli() {
    const char* other = std::getenv("VTMOTION_TEST_CLI");
    return other && *other ? other : VTMOTION_CLI;
  }
  CliResult run(const std::string& args) const { return shell(sh_quote(cli()) + " " + args); }
  // Runs a shell command line, capturing its stdout and stderr.
  CliResult shell(const std::string& command) const {
    const std::filesystem::path err = dir_ / "stderr.txt";
    const std::string cmd = "{ " + command + " ; } 2>" + sh_quote(err.string());
    CliResult r;
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[65536];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    const int st = ::pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.err = read_text_file(err);
    return r;
  }
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const std::filesystem::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  std::string q(const std::filesystem::path& p) const { return sh_quote(p.string()); }
  std::filesystem::path dir_;
};

}  // namespace vtmotion::test
