// Runs the built `pelletizer` executable for the end-to-end tests of this folder, on a tiny
// scene.
#pragma once
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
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

// A tiny wet pan scene (10 spheres of 8 mm, 300 of 4 mm, the coarse shipped pan, 0.05 s of
// settling, frames every 1/40 s) written to dir/tiny.cfg; output_extra: more [output] lines.
inline std::string tiny_scene_file(const std::filesystem::path& dir, double duration,
                                   const std::string& output_extra = "") {
  std::filesystem::create_directories(dir);
  const std::filesystem::path cfg = dir / "tiny.cfg";
  std::ofstream(cfg)
      << "[pan]\nmesh = " << PELLET_SOURCE_DIR << "/geometry/meshes/pan_280x70_coarse.stl\n"
      << "[particles]\ndiameters = 0.008,0.004\ncounts = 10,300\nsettle_time = 0.05\n"
      << "[liquid]\nwater_content = 0.08\n"
      << "[run]\nduration = " << duration << "\nthreads = 2\n[output]\nfps = 40\n"
      << output_extra;
  return cfg.string();
}

}  // namespace pellet::test
