#pragma once

// A stage command run as a user runs it, for the tests of exit statuses and one-line errors.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace bodyspace::testing {

struct CommandRun {
  int status = -1;     // the exit status; -1 when the command did not exit normally
  std::string output;  // stdout and stderr
};

// Runs BODYSPACE_TEST_BIN_DIR/<program> with `args` through the shell.
inline CommandRun RunStageCommand(const std::string& program, const std::string& args) {
  CommandRun r;
  const std::string cmd =
      std::string(BODYSPACE_TEST_BIN_DIR) + "/" + program + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 512> buffer;
  while (fgets(buffer.data(), buffer.size(), pipe) != nullptr) r.output += buffer.data();
  const int status = pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace bodyspace::testing
