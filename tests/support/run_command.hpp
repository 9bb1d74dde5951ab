#pragma once
// Runs a command-line tool as a user would (validation on, lavapipe on one thread) and
// returns its exit code and what it printed.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace sb::test {

struct RunResult {
  int exitCode;
  std::string stdoutText;
  std::string stderrText;
};

/// Runs `exe args` with its output captured in files under `scratch` (removed after).
inline RunResult runTool(const std::string& exe, const std::string& args, const std::filesystem::path& scratch) {
  const auto out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const std::string command =
      "SB_VALIDATION=1 LP_NUM_THREADS=0 '" + exe + "' " + args + " > '" + out.string() + "' 2> '" + err.string() + "'";
  const int status = std::system(command.c_str());
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  };
  RunResult result{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return result;
}

}  // namespace sb::test
