// Runs the built `pelletizer` executable for the end-to-end tests of this folder.
#pragma once
#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace pellet::test {

// `pelletizer ARGS`, its stdout and stderr together; *rc gets the exit code (-1 if killed).
inline std::string pelletizer_output(const std::string& args, int* rc) {
  const std::string cmd = std::string(PELLET_BINARY_DIR) + "/src/pelletizer " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) out += buf;
  const int status = pclose(p);
  *rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

}  // namespace pellet::test
