#pragma once

// Runs the real maglev-design binary in a subprocess for the tests of tests/tools: a scratch
// directory per test, stdin from a string, stdout and stderr captured, the exit code.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace maglev::design_tool::testing {

inline std::filesystem::path scratch_dir() {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("maglev_design_test_" + std::to_string(::getpid()) + "_" +
       ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

struct ToolRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

/// Runs maglev-design with `args`, feeding `input` on stdin.
inline ToolRun run_tool(const std::string& args, const std::string& input = "") {
  const std::filesystem::path dir = scratch_dir();
  std::ofstream(dir / "in.json") << input;
  const std::string command = std::string(MAGLEV_DESIGN_BIN) + " " + args + " < " +
                              (dir / "in.json").string() + " > " + (dir / "out.txt").string() +
                              " 2> " + (dir / "err.txt").string();
  const int status = std::system(command.c_str());
  ToolRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = read_file(dir / "out.txt");
  run.err = read_file(dir / "err.txt");
  return run;
}

}  // namespace maglev::design_tool::testing
