// `pelletizer run`: builds the scene, settles the charge in the resting pan, spins it, and
// writes the VTU/PVD series, the per-frame log, checkpoints and progress.
//
// Output directory (output.dir): scene.cfg (the effective scene), particles/pan/bridges .pvd
// series, log.csv, checkpoint.bin. Exit codes: 0 done, 2 bad input, 3 a guard stopped the run
// (diagnostic printed, last frame and checkpoint written), 130 interrupted (checkpoint written;
// continue with --resume).
#pragma once
#include <string>

#include "scene/scene.hpp"

namespace pellet {

struct RunOptions {
  bool resume = false;  // continue from output.dir/checkpoint.bin
  bool quiet = false;   // no progress or start-up report
};

int run_scene(const Scene& scene, const RunOptions& options);

// Set by SIGINT/SIGTERM; the run checkpoints and stops at the next chunk boundary.
void request_stop();

// A wall-clock time as the progress lines print it: "42s", "3m05s", "2h10m", "?" if not finite.
std::string human_time(double seconds);

}  // namespace pellet
